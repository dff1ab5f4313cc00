/*
 * cycle.h: the whole machine over shaft revolutions (paper sec. 4-6).
 *
 * Per output step of the shaft angle phi (piston 0's angle from its outer
 * dead centre):
 *   1. the chamber pressures and the high-pressure port advance over the
 *      step (chamber.h, CVODE BDF), with the gap leakages of the step's
 *      start held constant;
 *   2. the positions of piston(s), slipper(s) and block advance over the
 *      step with ARKODE (explicit Heun-Euler 2(1), error control on the
 *      film heights), the chamber pressures interpolated linearly within
 *      the step; each evaluation of the right-hand side solves every
 *      body's force balance (motion.h) under its external loads
 *      (cycle_loads.h) for its squeeze velocities;
 *   3. every gap is solved at the step's end and its flows, friction and
 *      losses recorded.
 * The symmetric mode simulates piston 0 and slipper 0; piston i is piston
 * 0's history shifted by 2 pi i / z (taken from the last revolution where
 * the shift reaches back beyond the start). The full mode simulates every
 * piston and slipper. The block is always one body over all bores.
 * Revolutions continue until the motion has settled (cycle_settle.c:
 * periodic within periodic_tol, the slipper's and the block's mean films
 * drifting less than drift_tol a revolution and their squeeze carrying
 * less than squeeze_tol of their load), after at least revolutions_min
 * true revolutions; past
 * revolutions_max the run fails as not settled, naming the quantity that
 * still moves. While the block's mean film settles its squeeze is sped up
 * (block_speedup); only the true revolutions after count. The paper's
 * protocol instead runs revolutions_min revolutions from the initial
 * films and reports whether they settled. Between revolutions the load
 * orifice is throttled, as a test rig's pressure control does, until the
 * port's mean pressure is p_high. Units SI, angles in radians, pressures
 * absolute.
 */
#ifndef SWASHGAP_CYCLE_H
#define SWASHGAP_CYCLE_H

#include <stddef.h>

#include "block_gap.h"
#include "chamber.h"
#include "film.h"
#include "gap_elastic.h"
#include "piston_gap.h"
#include "slipper_gap.h"
#include "sparse.h"

/* The deepest overlap of two parts the contact model (paper sec. 5: the
 * film held at 0.1 um, the overlap as an elastic deformation) is trusted
 * with; a run whose parts overlap more fails as collapsed. */
#define CYCLE_COLLAPSE_M 1e-6

/* The film beyond which a slipper or the block has lifted off: nothing
 * the film can do holds it any more (a load that pulls, or a moment no
 * tilt of the film balances); the run fails as lifted off. */
#define CYCLE_LIFTOFF_M 1e-4

struct cycle_machine {
    int z;
    double R_B_m;        /* pitch radius */
    double beta_max_rad; /* swash angle at full displacement */
    struct piston_geometry piston;
    double piston_length_m; /* inner end face to ball centre */
    double piston_mass_kg;
    double piston_com_m; /* centre of mass from the ball centre,
                            towards the inner end (l_sc, eq. 24) */
    struct slipper_geometry slipper;
    double slipper_mass_kg;
    double hold_down_N;            /* constant hold-down (a spring on the
                                      retainer), per slipper */
    double retainer_play_m;        /* film height at g1..g3 where the retainer
                                      stops the slipper (0: no stop) */
    double retainer_stiffness_N_m; /* its stiffness at each point */
    double ball_height_m;          /* ball centre above the sliding face */
    struct block_geometry block;
    double spring_force_N;         /* block spring */
    double block_support_m;        /* where the shaft carries the block (its
                                      spline), from the bushings' chamber end
                                      (section A) towards the swash plate */
    struct valve_plate vp;         /* its kidney radii are the block's R2, R3 */
    double V_dead_m3;              /* chamber volume at inner dead centre */
    double V_hp_m3;                /* high-pressure port and line */
    double contact_stiffness_Pa_m; /* contact pressure per overlap */
    /* elastic faces (gap_elastic.h, issue 13) of the gaps elastic names
     * (CYCLE_ELASTIC_*; 0: none): the slipper on the swash plate, the
     * block on the valve plate; the pistons and bores stay rigid */
    int elastic;
    struct gap_elastic_options slipper_elastic, block_elastic;
};

#define CYCLE_ELASTIC_SLIPPER 1
#define CYCLE_ELASTIC_BLOCK   2

struct cycle_operating {
    enum chamber_mode mode;
    double omega_rad_s;
    double p_high_Pa, p_low_Pa, p_case_Pa;
    double fraction;                    /* displacement fraction 0..1 */
    double T_high_C, T_low_C, T_case_C; /* inflow temperatures */
};

/* How a step is taken. Fast: the positions by one Heun step of the
 * output step, kept when its error estimate passes ARKODE's test (else
 * ARKODE's steps); and every balance of a step solved at the temperature
 * field of the step's start, which takes one step of its fixed point at
 * the step's end (film_update_temperature()): it moves with the shaft
 * angle, not with Newton's trial velocities. Careful: ARKODE's steps, and
 * every gap solve of a step's end iterating Reynolds and energy to the
 * viscosity tolerance. */
enum cycle_stepping { CYCLE_STEPPING_FAST, CYCLE_STEPPING_CAREFUL };

enum cycle_protocol {
    CYCLE_PROTOCOL_SETTLED, /* until settled (cycle_settle.c) */
    CYCLE_PROTOCOL_PAPER    /* the paper's: revolutions_min revolutions
                               from the initial films, no speed-up */
};

struct cycle_numerics {
    struct film_options film; /* cavitation, thermal, tolerances */
    int grid_piston[2], grid_slipper[2], grid_block[2];
    double step_rad; /* output step of the shaft angle */
    int revolutions_min, revolutions_max;
    double periodic_tol; /* relative change between revolutions */
    double drift_tol;    /* change of a body's mean film a revolution */
    double squeeze_tol;  /* mean squeeze force over the mean load */
    enum cycle_protocol protocol;
    int full; /* 1: every piston and slipper */
    enum cycle_stepping stepping;
    double film_tol; /* position error per step, as a fraction
                        of the piston clearance and of the
                        initial slipper and block films */
    double newton_tol;
    double block_speedup;    /* factor on the block's mean squeeze
                                velocity while it settles (1: none) */
    double fields_every_rad; /* fields over the last revolution; 0 none */
    double e0_m[4];          /* initial piston eccentricities */
    double h_slipper0_m;     /* initial slipper film (parallel) */
    double h_block0_m;       /* initial block film (parallel) */
};

/* What a cycle reports while it runs; returning nonzero stops it. */
struct cycle_progress {
    int revolution;       /* 1.. */
    double phi_deg;       /* within the revolution */
    double fraction;      /* done of the revolutions expected: those left
                             estimated from the residual's decay between
                             revolutions; never decreases, < 1 until the end */
    double residual;      /* periodicity of the last revolution */
    const double *values; /* the step just recorded: CS_COUNT values, by
                             enum cycle_series (borrowed, for the call) */
};

typedef int (*cycle_progress_fn)(void *ctx, const struct cycle_progress *p);

/* Series over the last revolution, one value per output step. */
enum cycle_series {
#define CYCLE_SERIES(X)                                                        \
    X(CS_PHI, "angle_deg", "deg")                                              \
    X(CS_P_CHAMBER, "p_chamber_Pa", "Pa")                                      \
    X(CS_P_HP, "p_hp_port_Pa", "Pa")                                           \
    X(CS_Q_OUT, "Q_outlet_m3_s", "m3/s")                                       \
    X(CS_Q_SK, "Q_SK_piston_m3_s", "m3/s")                                     \
    X(CS_Q_SG, "Q_SG_slipper_m3_s", "m3/s")                                    \
    X(CS_Q_SK_ALL, "Q_SK_m3_s", "m3/s")                                        \
    X(CS_Q_SG_ALL, "Q_SG_m3_s", "m3/s")                                        \
    X(CS_Q_SB, "Q_SB_m3_s", "m3/s")                                            \
    X(CS_Q_SE, "Q_Se_m3_s", "m3/s")                                            \
    X(CS_E1, "e1_m", "m")                                                      \
    X(CS_E2, "e2_m", "m")                                                      \
    X(CS_E3, "e3_m", "m")                                                      \
    X(CS_E4, "e4_m", "m")                                                      \
    X(CS_HG1, "h_slipper1_m", "m")                                             \
    X(CS_HG2, "h_slipper2_m", "m")                                             \
    X(CS_HG3, "h_slipper3_m", "m")                                             \
    X(CS_HB1, "h_block1_m", "m")                                               \
    X(CS_HB2, "h_block2_m", "m")                                               \
    X(CS_HB3, "h_block3_m", "m")                                               \
    X(CS_F_TKX, "F_TKx_N", "N")                                                \
    X(CS_F_TKY, "F_TKy_N", "N")                                                \
    X(CS_F_TG, "F_TG_N", "N")                                                  \
    X(CS_M_SK, "M_SK_Nm", "N m")                                               \
    X(CS_M_SG, "M_SG_Nm", "N m")                                               \
    X(CS_M_SB, "M_SB_Nm", "N m")                                               \
    X(CS_F_N, "F_N_slipper_N", "N")                                            \
    X(CS_F_RET, "F_retainer_N", "N")                                           \
    X(CS_M_SX, "M_Sx_Nm", "N m")                                               \
    X(CS_P_LOSS, "P_loss_W", "W")                                              \
    X(CS_H_MIN_K, "h_min_piston_m", "m")                                       \
    X(CS_H_MIN_G, "h_min_slipper_m", "m")                                      \
    X(CS_H_MIN_B, "h_min_block_m", "m")                                        \
    X(CS_P_MAX_K, "p_max_piston_Pa", "Pa")                                     \
    X(CS_P_MAX_G, "p_max_slipper_Pa", "Pa")                                    \
    X(CS_P_MAX_B, "p_max_block_Pa", "Pa")
#define CYCLE_SERIES_ENUM(id, name, unit) id,
    CYCLE_SERIES(CYCLE_SERIES_ENUM)
#undef CYCLE_SERIES_ENUM
        CS_COUNT
};

/* Name and unit of series s. */
const char *cycle_series_name(int s);
const char *cycle_series_unit(int s);

/* A field of one gap at one shaft angle of the last revolution. */
struct cycle_field {
    int gap; /* 0 piston, 1 slipper, 2 block */
    double phi_deg;
    int ni, nj;
    float *p, *h, *T, *mu, *theta; /* ni * nj each */
    float *w; /* the faces' deflection (m), NULL for rigid faces */
};

struct cycle_summary {
    double Q_SK_m3_s, Q_SG_m3_s, Q_SB_m3_s, Q_Se_m3_s; /* means, all parts */
    double M_SK_Nm, M_SG_Nm, M_SB_Nm, M_S_Nm;          /* eq. 33 */
    double P_S_W;          /* eq. 34: omega M_S* + dp Q_Se */
    double P_dissipated_W; /* sum of the gaps' mean dissipation */
    double P_leak_W;       /* mean pressure work of the gap flows,
                              -sum p Q over every boundary (negative where
                              a piston's motion pumps oil up from the
                              case) */
    double P_squeeze_W;    /* mean work of the squeeze motion (zero over
                              a periodic revolution, to its residual);
                              P_dissipated = omega M_S* + P_leak +
                              P_squeeze, to the gaps' discretisation */
    double Q_ideal_m3_s, Q_out_m3_s;
    double eta_v, eta_hm, eta_t;
    double M_Sx_mean_Nm; /* eq. 35 */
    double ripple;       /* (Qmax - Qmin) / Qmean of the outlet */
    double periodic_residual;
    /* the settled criterion of the last revolution, per body kind
     * (piston, slipper, block): its mean film's relative change and its
     * mean squeeze force over its mean load */
    double drift[3], squeeze[3];
    int revolutions, steps;
    /* cost */
    long gap_solves[3], newton_iterations[3], ode_steps, ode_rhs;
    long careful_steps; /* output steps the fast stepping gave to ARKODE */
    /* what the films' linear systems (Reynolds and energy) did, per kind:
     * factorisations, GMRES on an older LU, row updates of the last LU,
     * Gauss-Seidel sweeps and their fallbacks (sparse.h) */
    struct sparse_stats linear[3];
    long deflection_solves[3]; /* film solves of the coupled solves
                                  (elastic faces), all zero for rigid */
    long chamber_steps;
    double wall_s[4]; /* piston, slipper, block, chamber */
    double wall_total_s;
};

struct cycle_result {
    int n;                    /* output steps per revolution */
    double *series[CS_COUNT]; /* n values each */
    struct cycle_field *fields;
    size_t n_fields;
    struct cycle_summary sum;
};

/* Fills n with the defaults of docs/case-format.md. */
void cycle_numerics_default(struct cycle_numerics *n);

/* Runs the cycle. On success returns 0 and fills res (free with
 * cycle_result_free()). On failure returns a SOLVER_E code with the gap,
 * the revolution and shaft angle and the reason in msg; SOLVER_ESTOPPED if
 * progress asked to stop. Thread-safe: all state is local to the call. */
int cycle_run(const struct cycle_machine *m, const struct cycle_operating *op,
              const struct fluid *fl, const struct cycle_numerics *nu,
              cycle_progress_fn progress, void *ctx, struct cycle_result *res,
              char *msg, size_t msz);

/* 1 if the summary's revolution passes the settled criterion of nu
 * (periodicity, drift and squeeze), else 0: what a run of the paper's
 * protocol reports. */
int cycle_settled(const struct cycle_summary *s,
                  const struct cycle_numerics *nu);

/* Frees what cycle_run() put into res; accepts an empty result. */
void cycle_result_free(struct cycle_result *res);

#endif
