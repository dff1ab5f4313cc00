/*
 * cycle_int.h: the inside of the cycle driver, shared by its files.
 *
 *   cycle.c         the driver: set-up, the step loop (chamber pressures,
 *                   positions, the gaps at the step's end), the bodies'
 *                   balances, the revolution loop
 *   cycle_loads.c   the external loads on the bodies (cycle_loads.h)
 *   cycle_record.c  what a step and a revolution record: series, the
 *                   history of piston 0 for the symmetric mode, fields,
 *                   the summary (paper eq. 32-35)
 *   cycle_settle.c  when the motion has settled: periodicity, the drift
 *                   and squeeze of each body, the block's speed-up, the
 *                   two-revolution average, the rig's pressure control,
 *                   the progress estimate
 *   cycle_guess.c   where the fast stepping's balances start their Newton:
 *                   candidates from the history, each body's best
 * The driver owns one struct cyc; each concept keeps its state in its own
 * member struct, which only its file writes.
 */
#ifndef SWASHGAP_CYCLE_INT_H
#define SWASHGAP_CYCLE_INT_H

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include "body.h"
#include "chamber.h"
#include "cycle.h"
#include "cycle_loads.h"
#include "kinematics.h"
#include "motion.h"

/* Quantities of piston 0 (and slipper 0) kept per output step, so that in
 * the symmetric mode piston i can be piston 0 shifted by 2 pi i / z, and
 * what the settled criterion needs of every body. */
enum cycle_hist {
    H_Q_K,
    H_Q_G,
    H_FT_AX,
    H_FTG_X,
    H_FTG_Y,
    H_P_FRIC_K,
    H_P_FRIC_G,
    H_F_N,
    H_LOSS_K,
    H_LOSS_G,
    H_FLOW_K,
    H_FLOW_G,
    H_Q_CASE_K,
    H_Q_CASE_G,
    H_LOSS_B,
    H_FLOW_B,
    H_SQ, /* squeeze power of piston 0 + slipper 0, and the block's */
    H_SQ_B,
    /* per body kind, the mean film: the piston's mean eccentricity, the
     * plane bodies' mean height */
    H_MEAN_K,
    H_MEAN_G,
    H_MEAN_B,
    H_COUNT
};

/* The chamber pressures at the ends of the current output step. */
struct cycle_step {
    double t0, dt;
    double p0[CHAMBER_MAX], p1[CHAMBER_MAX], php0, php1;
};

/* The records of the current (index 0) and the last (index 1) revolution:
 * series, piston 0's history, fields of the current one. */
struct cycle_record {
    double *ser[2][CS_COUNT];
    double *hist[2][H_COUNT];
    int have_prev; /* index 1 holds a whole revolution */
    struct cycle_field *fields;
    size_t n_fields, cap_fields;
};

/* The revolutions' control (cycle_settle.c). */
struct cycle_settle {
    double speedup;             /* factor on the block's mean squeeze: > 1
                                   while it settles (cycle.h), 1 after */
    int final_revs;             /* revolutions since the speed-up ended */
    double resid, resid_prev;   /* periodicity of the last two revolutions */
    int what;                   /* the series that changed most */
    double drift[BODY_KINDS];   /* mean film's change over the last
                                   revolution, relative */
    double squeeze[BODY_KINDS]; /* the creep's squeeze force over the
                                   mean load */
    /* sums over the revolution's steps, per kind (body 0 of each): the
     * film's Jacobian, the squeeze velocities and the load's size */
    double J_sum[BODY_KINDS][BODY_MAX_DOF * BODY_MAX_DOF];
    double dq_sum[BODY_KINDS][BODY_MAX_DOF], load_sum[BODY_KINDS];
    int samples;
    double fraction; /* the progress reported so far */
    double *y_end;   /* positions at the last revolution's end */
    int restarts;    /* of ARKODE after an averaging */
};

/* The positions' integrator. */
struct cycle_ode {
    SUNContext sctx;
    void *ark;
    N_Vector y, atol;
    /* the last right-hand side: the evaluation at a step's end is the
     * next step's first stage, so it is solved once */
    double *cache_y, *cache_ydot, cache_t;
    int cache_ok;
    int failed;           /* a right-hand side failed: why in msg */
    char ark_msg[256];    /* ARKODE's own reason */
    long steps, rhs;      /* counters before its restarts, and the fast
                             steps' */
    long careful;         /* output steps the fast stepping gave to ARKODE */
    int stale;            /* fast steps since ARKODE's last: restart it */
    double *y0, *f0, *fs; /* the fast step: start, first and second stage */
    /* a refused fast step's bodies that passed their own share of the
     * test: in ARKODE's steps over it their positions follow the fast
     * step's Heun slope, unsolved (cycle.c, fast_positions()) */
    unsigned char *frozen;
    double *slope;
    int nfrozen;
    int keep_h; /* ARKODE's restart keeps its last step */
};

/* The fast stepping's first guesses (cycle_guess.c): which balance is
 * solved (the fast step's, guessed; a careful step's end, not guessed but
 * kept), the history of each body's squeeze velocities (nv each, in the
 * ODE state's order) and each candidate's running score. */
enum cycle_guess_at { CYCLE_GUESS_NONE, CYCLE_GUESS_STAGE, CYCLE_GUESS_END };
#define CYCLE_GUESS_CANDS 3
struct cycle_guess {
    enum cycle_guess_at at;
    double *end[3]; /* the last three step ends, newest first */
    double *next;   /* the balance just solved: the next step end */
    int hist;       /* step ends in end[] since the history began */
    double *cand;   /* this balance's candidates, CANDS a body */
    unsigned *have; /* per body: the mask of candidates built */
    /* per body and candidate: the running mean of log10 of the residual
     * it would have started from */
    double *score;
};

/* What the run cost. */
struct cycle_cost {
    long solves[BODY_KINDS], newton[BODY_KINDS];
    double wall[4]; /* piston, slipper, block, chamber */
};

struct cyc {
    const struct cycle_machine *m;
    const struct cycle_operating *op;
    const struct fluid *fl;
    const struct cycle_numerics *nu;
    struct kinematics kin;
    struct cycle_loads loads;
    struct chamber *ch;
    int z, np, n; /* pistons, simulated pistons, steps/rev */
    int rev, k;   /* revolution (1..), step within it */
    /* bodies: pistons 0..np-1, slippers np..2np-1, the block 2np; their
     * positions in the ODE state in the same order */
    struct body **body;
    int nbody, *off;
    double (*F_ext)[BODY_MAX_DOF]; /* each body's last external load */
    struct film_options fo;
    struct motion_options mo;
    struct cycle_step step;
    struct cycle_record rec;
    struct cycle_settle set;
    struct cycle_ode ode;
    struct cycle_guess guess;
    struct cycle_cost cost;
    char msg[1024];
};

static inline struct body *cycle__piston(const struct cyc *c, int k)
{
    return c->body[k];
}

static inline struct body *cycle__slipper(const struct cyc *c, int k)
{
    return c->body[c->np + k];
}

static inline struct body *cycle__block(const struct cyc *c)
{
    return c->body[2 * c->np];
}

/* The positions' relative tolerance (the absolute one: film_tol). */
#define CYCLE_RTOL 1e-3
/* Restarts of ARKODE on a shorter step after a failed right-hand side */
#define CYCLE_RHS_RETRIES 3

/* ---- cycle.c ------------------------------------------------------------- */

double cycle__wrap(double a);
/* The shaft angle of piston 0 at time t. */
double cycle__phi(const struct cyc *c, double t);
/* Solves every body at (t, y) for the record and keeps the result as the
 * next step's first stage; 0 or a SOLVER_E code with the reason in msg. */
int cycle__evaluate(struct cyc *c, double t, const double *y);
/* Restarts the positions' integrator at (t, y) after y was changed. */
int cycle__restart(struct cyc *c, double t);
/* What a balance of every body does besides the squeeze velocities:
 * confirm each prediction by a solve (a balance whose results are
 * recorded), and the temperature's step (a careful step's end). */
#define CYCLE_CONFIRM     1
#define CYCLE_TEMPERATURE 2
#define CYCLE_END         (CYCLE_CONFIRM | CYCLE_TEMPERATURE)
/* Every body's force balance at (t, y), the squeeze velocities into ydot;
 * what: the flags above (see cycle.c). 0 or a SOLVER_E code, c->msg. */
int cycle__balance_all(struct cyc *c, double t, const double *y, double *ydot,
                       int what);
/* With the energy equation on: each film's temperature field takes its
 * one step from the last solve (the fast stepping). 0 or a SOLVER_E code
 * with the reason in c->msg. */
int cycle__temperatures(struct cyc *c, double t);

/* ---- cycle_positions.c --------------------------------------------------- */

/* The fast stepping's Heun step over [t0, t1]: 0 (y at t1), 1 (y back at
 * t0: take the careful step) or SOLVER_ENOMEM. */
int cycle__fast_positions(struct cyc *c, double t0, double t1);
/* ARKODE's positions over [t0, t1]: 0 or a SOLVER_E code with the reason
 * in msg. */
int cycle__careful_positions(struct cyc *c, double t0, double t1, char *msg,
                             size_t msz);
/* After ARKODE's step of the bodies the fast step refused: their balance
 * at t1, the others' kept; 0 or a SOLVER_E code with the reason in
 * c->msg. */
int cycle__careful_end(struct cyc *c, double t1, const double *y);

/* ---- cycle_record.c ------------------------------------------------------ */

int cycle__record_init(struct cyc *c);
void cycle__record_free(struct cyc *c);
/* Value of history quantity q of piston 0 at shaft angle a (wrapped),
 * linear in the steps; for angles not yet reached in this revolution the
 * last revolution's value, or in the first revolution the latest. */
double cycle__history(const struct cyc *c, int q, double a);
/* Records step c->k from the bodies' results at its end. */
int cycle__record_step(struct cyc *c, double t, const double *y);
/* At the end of a revolution: the machine sums over the pistons. */
void cycle__record_finish(struct cyc *c);
/* This revolution becomes the last one; the fields are dropped. */
void cycle__record_rotate(struct cyc *c);
/* The mean of a series over the current revolution. */
double cycle__mean(const double *v, int n);
void cycle__summarize(struct cyc *c, struct cycle_result *res);
/* Hands the current revolution's series and fields over to res. */
void cycle__record_take(struct cyc *c, struct cycle_result *res);

/* ---- cycle_settle.c ------------------------------------------------------ */

void cycle__settle_init(struct cyc *c);
/* After a revolution's records are finished: the residuals, and whether
 * the run is done (1), goes on (0) or has failed (a SOLVER_E code with the
 * reason in msg). */
int cycle__settle_revolution(struct cyc *c, char *msg, size_t msz);
/* Between revolutions: pressure control, averaging, the next first
 * stage. */
int cycle__settle_next(struct cyc *c, double t, char *msg, size_t msz);
/* Adds the step's end to the sums of the settled criterion. */
void cycle__settle_sample(struct cyc *c);
/* The progress of the current revolution, done of it. */
double cycle__settle_progress(struct cyc *c, double done);

/* ---- cycle_guess.c ------------------------------------------------------- */

int cycle__guess_init(struct cyc *c);
void cycle__guess_free(struct cyc *c);
/* Body ib's first guess (dq: in, the last solved velocities) for the
 * balance named by c->guess.at; left as it is outside the fast steps.
 * Returns 1 when dq was changed. */
int cycle__guess(struct cyc *c, int ib, double *dq);
/* After body ib's balance is solved: scores the candidates, keeps the
 * solution in the history. */
void cycle__guess_solved(struct cyc *c, int ib);
/* After a balance of every body that succeeded (full: a step's end or an
 * evaluation outside the steps): a careful step's end joins the history,
 * an evaluation outside the steps begins it again. */
void cycle__guess_done(struct cyc *c, int full);
/* The fast step's balance just solved is the step's end: into the
 * history. */
void cycle__guess_commit(struct cyc *c);

#endif
