/*
 * cycle.c: the cycle driver (see cycle.h for the scheme).
 *
 * Frames and signs. Piston frame (paper Fig. 7): x_K tangential in the
 * direction of rotation, y_K radial outward, z along the bore from the
 * bushing's chamber end (section A) towards the swash plate. At outer dead
 * centre the piston's inner end face is at the bushing's chamber end, so
 * the film always spans the whole bushing and the ball centre sits at
 * z_ball = l_K - s(phi). External forces on piston k (eq. 19-25):
 *   F_AKz = (p_D - p_case) A_K + m_K d2s/dt2 + F_T,axial (towards the plate)
 *   F_SKy = F_AKz tan(beta)                   (lateral swash plate reaction)
 *   F_x = -F_SKy sin(phi) + F_TG,x,  F_y = F_SKy cos(phi) + F_w + F_TG,y
 *   M_x = -z_ball (F_y - F_w) - (z_ball - l_sc) F_w,  M_y = z_ball F_x
 * with F_w = (m_K + m_G) omega^2 R_B (eq. 21) and F_TG the slipper's
 * friction passed on through the ball. Slipper (z_G off the plate):
 *   F_z = -F_AKz / cos(beta) - F_hold + m_G omega^2 R_B sin(beta) cos(phi)
 *         - p_case pi R_o^2,
 *   (M_x, M_y) = l_b (F_TG,y, -F_TG,x): the couple of the face friction and
 *   the ball's reaction at height l_b.
 * Block (z off the valve plate, moments about its axis on the face): the
 * bores press it on with (p_i - p_case)(A_K - A_kidney) at (R_B, phi_i),
 * the spring with F_spring, the pistons' friction on the bores lifts it
 * with their F_T,axial, the case pressure presses its face. Friction
 * forces in the external loads are those of the body's last gap solve
 * (one evaluation behind), so the force balance stays an equation in the
 * squeeze velocities alone. The piston spins with the shaft relative to
 * the block (paper sec. 6.1), the slipper with the retainer; the slipper
 * slides at omega R_B sqrt(cos^2 phi + sin^2 phi / cos^2 beta) (its path
 * on the tilted plate is an ellipse).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include "cycle.h"
#include "errors.h"
#include "kinematics.h"
#include "motion.h"

#define TWO_PI (2.0 * M_PI)

static const char *const series_names[] = {
#define CYCLE_SERIES_NAME(id, name, unit) name,
    CYCLE_SERIES(CYCLE_SERIES_NAME)
#undef CYCLE_SERIES_NAME
};
static const char *const series_units[] = {
#define CYCLE_SERIES_UNIT(id, name, unit) unit,
    CYCLE_SERIES(CYCLE_SERIES_UNIT)
#undef CYCLE_SERIES_UNIT
};

const char *cycle_series_name(int s)
{
    return s >= 0 && s < CS_COUNT ? series_names[s] : "";
}

const char *cycle_series_unit(int s)
{
    return s >= 0 && s < CS_COUNT ? series_units[s] : "";
}

void cycle_numerics_default(struct cycle_numerics *n)
{
    memset(n, 0, sizeof(*n));
    film_options_default(&n->film);
    n->film.warm_start = 1;
    n->grid_piston[0] = PISTON_GAP_DEFAULT_NI;
    n->grid_piston[1] = PISTON_GAP_DEFAULT_NJ;
    n->grid_slipper[0] = SLIPPER_GAP_DEFAULT_NI;
    n->grid_slipper[1] = SLIPPER_GAP_DEFAULT_NJ;
    n->grid_block[0] = BLOCK_GAP_DEFAULT_NI;
    n->grid_block[1] = BLOCK_GAP_DEFAULT_NJ;
    n->step_rad = 0.5 * M_PI / 180.0;
    n->revolutions_min = 3;
    n->revolutions_max = 12;
    n->periodic_tol = 0.01;
    n->full = 0;
    n->film_tol = 0.01;
    n->newton_tol = 1e-6;
    n->block_speedup = 10.0;
    n->fields_every_rad = 10.0 * M_PI / 180.0;
    n->h_slipper0_m = 10e-6;
    n->h_block0_m = 2e-6;
}

/* Quantities of piston 0 (and slipper 0) kept per output step, so that in
 * the symmetric mode piston i can be piston 0 shifted by 2 pi i / z. */
enum hist {
    H_Q_K,
    H_Q_G,
    H_FT_AX,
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
    H_COUNT
};

struct body_piston {
    struct piston_gap *gap;
    struct piston_state st;
    struct piston_result res;
    int solved;
};

struct body_slipper {
    struct slipper_gap *gap;
    struct slipper_state st;
    struct slipper_result res;
    int solved;
};

struct cyc {
    const struct cycle_machine *m;
    const struct cycle_operating *op;
    const struct fluid *fl;
    const struct cycle_numerics *nu;
    struct kinematics kin;
    struct chamber *ch;
    int z, np, n; /* pistons, simulated pistons, steps/rev */
    double dt, A_K, beta, tanb;
    struct body_piston *pis;
    struct body_slipper *sli;
    struct block_gap *blk;
    struct block_state bst;
    struct block_result bres;
    int blk_solved;
    struct film_options fo;
    struct motion_options mo;
    /* chamber pressures at the ends of the current step */
    double p0[CHAMBER_MAX], p1[CHAMBER_MAX], php0, php1, t0;
    /* history of piston 0 over the current and the last revolution */
    double *hist[2][H_COUNT];
    int have_prev, rev, k; /* revolution (1..), step within it */
    /* the current revolution's series */
    double *ser[2][CS_COUNT];
    struct cycle_field *fields;
    size_t n_fields, cap_fields;
    /* the last right-hand side: the evaluation at a step's end is the
     * next step's first stage, so it is solved once */
    double *cache_y, *cache_ydot, cache_t;
    int cache_ok;
    /* SUNDIALS */
    SUNContext sctx;
    void *ark;
    N_Vector y, atol;
    /* cost */
    long solves[3], newton[3];
    double wall[4];
    int failed;               /* a right-hand side failed: why in msg */
    char ark_msg[256];        /* ARKODE's own reason */
    double speedup;           /* factor on the block's squeeze velocities: > 1
                                 while it settles (cycle.h), 1 after */
    int final_revs;           /* revolutions since the speed-up ended */
    double resid, resid_prev; /* periodicity of the last two revolutions */
    double fraction;          /* the progress reported so far */
    double *y_end;            /* positions at the end of the last revolution */
    int restarts;             /* of ARKODE after an averaging */
    long ode_steps, ode_rhs;  /* ARKODE's counters before its restarts */
    char msg[512];
};

static double now(void)
{
    struct timespec t;

    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double wrap(double a)
{
    a = fmod(a, TWO_PI);
    return a < 0.0 ? a + TWO_PI : a;
}

/* The shaft angle of piston 0 at time t. */
static double phi_at(const struct cyc *c, double t)
{
    return c->op->omega_rad_s * t;
}

/* The fractional index into a revolution's records of shaft angle a:
 * record k holds the state at the end of step k, angle (k + 1) step. */
static double step_index(const struct cyc *c, double a)
{
    double x = wrap(a) / (TWO_PI / c->n) - 1.0;

    return x < 0.0 ? x + c->n : x;
}

/* Value of history quantity q of piston 0 at shaft angle a (wrapped),
 * linear in the steps; for angles not yet reached in this revolution the
 * last revolution's value, or in the first revolution piston 0's latest. */
static double history(const struct cyc *c, int q, double a)
{
    double x = step_index(c, a), f;
    int k0 = (int)floor(x), k1, reached;
    const double *cur = c->hist[0][q], *prev = c->hist[1][q];
    double v0, v1;

    f = x - k0;
    k0 %= c->n;
    k1 = (k0 + 1) % c->n;
    reached = c->k; /* steps 0..k-1 of this revolution are recorded */
    if (k1 < reached && k0 < reached) {
        v0 = cur[k0];
        v1 = cur[k1];
    } else if (c->have_prev) {
        v0 = k0 < reached ? cur[k0] : prev[k0];
        v1 = k1 < reached ? cur[k1] : prev[k1];
    } else {
        return reached > 0 ? cur[reached - 1] : 0.0;
    }
    return v0 + f * (v1 - v0);
}

/* Chamber pressure of bore i at time t within the current step. */
static double p_bore(const struct cyc *c, int i, double t)
{
    double w = (t - c->t0) / c->dt;

    w = w < 0.0 ? 0.0 : (w > 1.0 ? 1.0 : w);
    return c->p0[i] + w * (c->p1[i] - c->p0[i]);
}

static double p_hp(const struct cyc *c, double t)
{
    double w = (t - c->t0) / c->dt;

    w = w < 0.0 ? 0.0 : (w > 1.0 ? 1.0 : w);
    return c->php0 + w * (c->php1 - c->php0);
}

/* ---- the bodies' external loads --------------------------------------- */

/* Axial force on piston k towards the swash plate (eq. 19). */
static double piston_axial(const struct cyc *c, double phi, double pD,
                           double F_T_axial)
{
    return (pD - c->op->p_case_Pa) * c->A_K +
           c->m->piston_mass_kg * kinematics_acceleration(&c->kin, phi) +
           F_T_axial;
}

static void piston_load(const struct cyc *c, double phi, double pD,
                        const struct piston_result *pr,
                        const struct slipper_result *sr, double F[4])
{
    const struct cycle_machine *m = c->m;
    double w = c->op->omega_rad_s;
    double F_AKz = piston_axial(c, phi, pD, pr ? pr->F_T_axial_N : 0.0);
    double F_SKy = F_AKz * c->tanb;
    double F_w = (m->piston_mass_kg + m->slipper_mass_kg) * w * w * m->R_B_m;
    double z_ball = m->piston_length_m - kinematics_stroke(&c->kin, phi);
    double F_TGx = sr ? sr->F_T_x_N : 0.0, F_TGy = sr ? sr->F_T_y_N : 0.0;
    double Fx = -F_SKy * sin(phi) + F_TGx;
    double Fy = F_SKy * cos(phi) + F_w + F_TGy;

    F[0] = Fx;
    F[1] = Fy;
    F[2] = -z_ball * (Fy - F_w) - (z_ball - m->piston_com_m) * F_w;
    F[3] = z_ball * Fx;
}

static void slipper_load(const struct cyc *c, double phi, double pD,
                         const struct piston_result *pr,
                         const struct slipper_result *sr, double F[3])
{
    const struct cycle_machine *m = c->m;
    double w = c->op->omega_rad_s, Ro = m->slipper.outer_radius_m;
    double F_AKz = piston_axial(c, phi, pD, pr ? pr->F_T_axial_N : 0.0);

    F[0] = -F_AKz / cos(c->beta) - m->hold_down_N +
           m->slipper_mass_kg * w * w * m->R_B_m * sin(c->beta) * cos(phi) -
           c->op->p_case_Pa * M_PI * Ro * Ro;
    F[1] = sr ? m->ball_height_m * sr->F_T_y_N : 0.0;
    F[2] = sr ? -m->ball_height_m * sr->F_T_x_N : 0.0;
}

/* Axial friction of piston i on its bore at time t (for the block). */
static double piston_friction(const struct cyc *c, int i, double phi)
{
    if (c->nu->full)
        return c->pis[i].solved ? c->pis[i].res.F_T_axial_N : 0.0;
    if (i == 0)
        return c->pis[0].solved ? c->pis[0].res.F_T_axial_N : 0.0;
    return history(c, H_FT_AX, phi + TWO_PI * i / c->z);
}

static void block_load(const struct cyc *c, double t, double kidney_A,
                       double F[3])
{
    const struct cycle_machine *m = c->m;
    const double *r = m->block.r_seal_m;
    double phi = phi_at(c, t), pc = c->op->p_case_Pa, Rout, face;
    int i;

    Rout = m->block.r_bearing_m[1] > m->block.r_bearing_m[0]
               ? m->block.r_bearing_m[1]
               : r[3];
    face = M_PI * (Rout * Rout - r[0] * r[0]) - c->z * kidney_A;
    F[0] = -m->spring_force_N - pc * face;
    F[1] = F[2] = 0.0;
    for (i = 0; i < c->z; i++) {
        double th = phi + TWO_PI * i / c->z;
        double Fi = -(p_bore(c, i, t) - pc) * (c->A_K - kidney_A) -
                    piston_friction(c, i, th);
        double x = m->R_B_m * cos(th), y = m->R_B_m * sin(th);

        F[0] += Fi;
        F[1] += y * Fi;
        F[2] -= x * Fi;
    }
}

/* ---- the bodies' states ----------------------------------------------- */

static void piston_set(struct cyc *c, struct body_piston *b, double phi,
                       double pD, const double *e)
{
    memcpy(b->st.e_m, e, 4 * sizeof(double));
    b->st.v_axial_m_s = -kinematics_velocity(&c->kin, phi);
    b->st.omega_rad_s = c->op->omega_rad_s;
    b->st.p_chamber_Pa = pD;
    b->st.p_case_Pa = c->op->p_case_Pa;
    b->st.T_chamber_C = c->op->T_low_C;
    b->st.T_case_C = c->op->T_case_C;
}

static void slipper_set(struct cyc *c, struct body_slipper *b, double phi,
                        double pD, const double *h)
{
    double w = c->op->omega_rad_s, cb = cos(c->beta);

    memcpy(b->st.h_m, h, 3 * sizeof(double));
    b->st.u_m_s[0] =
        w * c->m->R_B_m *
        sqrt(cos(phi) * cos(phi) + sin(phi) * sin(phi) / (cb * cb));
    b->st.u_m_s[1] = 0.0;
    b->st.omega_rad_s = w;
    b->st.p_chamber_Pa = pD;
    b->st.p_case_Pa = c->op->p_case_Pa;
    b->st.T_chamber_C = c->op->T_low_C;
    b->st.T_case_C = c->op->T_case_C;
}

static void block_set(struct cyc *c, double t, const double *h)
{
    struct block_state *s = &c->bst;
    int i;

    memcpy(s->h_m, h, 3 * sizeof(double));
    s->omega_rad_s = c->op->omega_rad_s;
    s->phi_deg = wrap(phi_at(c, t)) * 180.0 / M_PI;
    for (i = 0; i < c->z; i++) {
        s->p_bore_Pa[i] = p_bore(c, i, t);
        s->T_bore_C[i] = c->op->T_low_C;
    }
    s->p_high_Pa = p_hp(c, t);
    s->p_low_Pa = c->op->p_low_Pa;
    s->p_case_Pa = c->op->p_case_Pa;
    s->T_high_C = c->op->T_high_C;
    s->T_low_C = c->op->T_low_C;
    s->T_case_C = c->op->T_case_C;
}

/* A film crushed beyond what the contact model describes. */
static int collapsed(struct cyc *c, const char *part, int k, double phi,
                     const struct gap_summary *s)
{
    char who[32];

    if (k >= 0)
        snprintf(who, sizeof(who), "%s %d", part, k);
    else
        snprintf(who, sizeof(who), "%s", part);
    snprintf(c->msg, sizeof(c->msg),
             "%s, revolution %d, shaft angle %.2f deg: the film collapsed: "
             "the parts overlap by %.3g um over %.3g mm^2, beyond the "
             "contact model's %.3g um",
             who, c->rev, wrap(phi) * 180.0 / M_PI, s->contact_depth_m * 1e6,
             s->contact_area_m2 * 1e6, CYCLE_COLLAPSE_M * 1e6);
    return SOLVER_ECOLLAPSE;
}

/* Solves every body's force balance at time t and positions y (layout:
 * pistons 4 each, slippers 3 each, block 3), writing the squeeze
 * velocities into ydot. Returns 0 or a SOLVER_E code with the reason in
 * c->msg. */
static int balance_all(struct cyc *c, double t, const double *y, double *ydot,
                       int full)
{
    double phi = phi_at(c, t), F[4], t0, dmean;
    struct motion_stats ms;
    struct motion_options mo = c->mo;
    struct film_options fo = c->fo;
    char why[256];
    int k, rc, off = 0;

    /* Inside a step the temperature field stays that of the step's start
     * and a predicted balance is not confirmed: the stages need only the
     * squeeze velocities. The step's end is solved in full. */
    mo.confirm = full;
    if (!full)
        fo.thermal = 0;

    for (k = 0; k < c->np; k++, off += 4) {
        struct body_piston *b = &c->pis[k];
        double ph = phi + TWO_PI * k / c->z, pD = p_bore(c, k, t);

        piston_set(c, b, ph, pD, y + off);
        piston_load(c, ph, pD, b->solved ? &b->res : NULL,
                    c->sli[k].solved ? &c->sli[k].res : NULL, F);
        t0 = now();
        rc = motion_piston(b->gap, &b->st, F, c->fl, &fo, &mo, &b->res, &ms,
                           why, sizeof(why));
        c->wall[0] += now() - t0;
        c->solves[0] += ms.solves;
        c->newton[0] += ms.iterations;
        if (rc) {
            snprintf(c->msg, sizeof(c->msg),
                     "piston %d, revolution %d, shaft angle %.2f deg: %s", k,
                     c->rev, wrap(ph) * 180.0 / M_PI, why);
            return rc;
        }
        b->solved = 1;
        if (full && b->res.s.contact_depth_m > CYCLE_COLLAPSE_M)
            return collapsed(c, "piston", k, ph, &b->res.s);
        memcpy(ydot + off, b->st.de_m_s, 4 * sizeof(double));
    }
    for (k = 0; k < c->np; k++, off += 3) {
        struct body_slipper *b = &c->sli[k];
        double ph = phi + TWO_PI * k / c->z, pD = p_bore(c, k, t);

        slipper_set(c, b, ph, pD, y + off);
        slipper_load(c, ph, pD, c->pis[k].solved ? &c->pis[k].res : NULL,
                     b->solved ? &b->res : NULL, F);
        t0 = now();
        rc = motion_slipper(b->gap, &b->st, F, c->fl, &fo, &mo, &b->res, &ms,
                            why, sizeof(why));
        c->wall[1] += now() - t0;
        c->solves[1] += ms.solves;
        c->newton[1] += ms.iterations;
        if (rc) {
            snprintf(c->msg, sizeof(c->msg),
                     "slipper %d, revolution %d, shaft angle %.2f deg: %s", k,
                     c->rev, wrap(ph) * 180.0 / M_PI, why);
            return rc;
        }
        b->solved = 1;
        if (full && b->res.s.contact_depth_m > CYCLE_COLLAPSE_M)
            return collapsed(c, "slipper", k, ph, &b->res.s);
        memcpy(ydot + off, b->st.dh_m_s, 3 * sizeof(double));
    }
    block_set(c, t, y + off);
    block_load(c, t,
               c->blk_solved ? c->bres.kidney_area_m2
                             : c->m->vp.kidney_rad / 2.0 *
                                   (pow(c->m->block.r_seal_m[2], 2) -
                                    pow(c->m->block.r_seal_m[1], 2)),
               F);
    t0 = now();
    rc = motion_block(c->blk, &c->bst, F, c->fl, &fo, &mo, &c->bres, &ms, why,
                      sizeof(why));
    c->wall[2] += now() - t0;
    c->solves[2] += ms.solves;
    c->newton[2] += ms.iterations;
    if (rc) {
        snprintf(c->msg, sizeof(c->msg),
                 "block, revolution %d, shaft angle %.2f deg: %s", c->rev,
                 wrap(phi) * 180.0 / M_PI, why);
        return rc;
    }
    c->blk_solved = 1;
    if (full && c->bres.s.contact_depth_m > CYCLE_COLLAPSE_M)
        return collapsed(c, "block", -1, phi, &c->bres.s);
    /* the settling speed-up acts on the mean film alone: the tilt follows
     * the kidneys nine times a revolution and settles on its own */
    dmean = (c->bst.dh_m_s[0] + c->bst.dh_m_s[1] + c->bst.dh_m_s[2]) / 3.0;
    for (k = 0; k < 3; k++)
        ydot[off + k] = c->bst.dh_m_s[k] + (c->speedup - 1.0) * dmean;
    return SOLVER_OK;
}

/* ARKODE's right-hand side: > 0 asks for a smaller step (a gap that
 * failed may recover closer to the last good state). */
static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user)
{
    struct cyc *c = user;
    size_t nv = (size_t)N_VGetLength(y);
    double *yv = N_VGetArrayPointer(y), *dv = N_VGetArrayPointer(ydot);
    int rc;

    if (c->cache_ok && t == c->cache_t &&
        memcmp(yv, c->cache_y, nv * sizeof(double)) == 0) {
        memcpy(dv, c->cache_ydot, nv * sizeof(double));
        return 0;
    }
    rc = balance_all(c, t, yv, dv, 0);
    c->cache_ok = 0;
    if (rc) {
        c->failed = rc;
        return rc == SOLVER_ENOMEM ? -1 : 1;
    }
    c->failed = 0;
    return 0;
}

/* Solves every body at (t, y) for the record, and keeps the result as
 * the next step's first stage. */
static int evaluate_and_cache(struct cyc *c, double t, const double *y)
{
    size_t nv = (size_t)N_VGetLength(c->y);
    int rc = balance_all(c, t, y, c->cache_ydot, 1);

    c->cache_ok = rc == 0;
    if (!rc) {
        c->cache_t = t;
        memcpy(c->cache_y, y, nv * sizeof(double));
    }
    return rc;
}

/* ---- recording --------------------------------------------------------- */

static double sum_shifted(const struct cyc *c, const double *v, double phi)
{
    double s = 0.0, x, f;
    int i, k0, k1;

    for (i = 0; i < c->z; i++) {
        x = step_index(c, phi + TWO_PI * i / c->z);
        k0 = (int)floor(x);
        f = x - k0;
        k0 %= c->n;
        k1 = (k0 + 1) % c->n;
        s += v[k0] + f * (v[k1] - v[k0]);
    }
    return s;
}

static int keep_field(struct cyc *c, int gap, const struct film *f,
                      double phi_deg)
{
    struct cycle_field *fd;
    size_t n = (size_t)f->n, k;

    if (c->n_fields == c->cap_fields) {
        size_t cap = c->cap_fields ? 2 * c->cap_fields : 64;
        struct cycle_field *nf = realloc(c->fields, cap * sizeof(*nf));

        if (!nf)
            return SOLVER_ENOMEM;
        c->fields = nf;
        c->cap_fields = cap;
    }
    fd = &c->fields[c->n_fields];
    memset(fd, 0, sizeof(*fd));
    fd->gap = gap;
    fd->phi_deg = phi_deg;
    fd->ni = f->g.ni;
    fd->nj = f->g.nj;
    fd->p = malloc(n * sizeof(float));
    fd->h = malloc(n * sizeof(float));
    fd->T = malloc(n * sizeof(float));
    fd->mu = malloc(n * sizeof(float));
    fd->theta = malloc(n * sizeof(float));
    c->n_fields++;
    if (!fd->p || !fd->h || !fd->T || !fd->mu || !fd->theta)
        return SOLVER_ENOMEM;
    for (k = 0; k < n; k++) {
        fd->p[k] = (float)f->p[k];
        fd->h[k] = (float)f->h[k];
        fd->T[k] = (float)f->T[k];
        fd->mu[k] = (float)f->mu[k];
        fd->theta[k] = (float)f->theta[k];
    }
    return SOLVER_OK;
}

static void free_fields(struct cycle_field *f, size_t n)
{
    size_t k;

    for (k = 0; k < n; k++) {
        free(f[k].p);
        free(f[k].h);
        free(f[k].T);
        free(f[k].mu);
        free(f[k].theta);
    }
}

/* Records step k of the revolution from the gap results at its end. */
static int record(struct cyc *c, double t, const double *y)
{
    double **s = c->ser[0], w = c->op->omega_rad_s, phi = wrap(phi_at(c, t));
    const struct piston_result *pr = &c->pis[0].res;
    const struct slipper_result *sr = &c->sli[0].res;
    const struct block_result *br = &c->bres;
    struct chamber_flows fl;
    double Ro = c->m->slipper.outer_radius_m, every = c->nu->fields_every_rad;
    int k = c->k, i, off = 4 * c->np + 3 * c->np, rc;

    chamber_get_flows(c->ch, &fl);
    s[CS_PHI][k] = phi * 180.0 / M_PI;
    s[CS_P_CHAMBER][k] = c->p1[0];
    s[CS_P_HP][k] = c->php1;
    s[CS_Q_OUT][k] = fl.Q_load;
    s[CS_Q_SK][k] = pr->Q_case_m3_s;
    s[CS_Q_SG][k] = sr->Q_case_m3_s;
    s[CS_Q_SB][k] = br->Q_case_m3_s;
    for (i = 0; i < 4; i++)
        s[CS_E1 + i][k] = y[i];
    for (i = 0; i < 3; i++) {
        s[CS_HG1 + i][k] = y[4 * c->np + i];
        s[CS_HB1 + i][k] = y[off + i];
    }
    s[CS_F_TKX][k] = pr->F_T_circ_N;
    s[CS_F_TKY][k] = pr->F_T_axial_N;
    s[CS_F_TG][k] = hypot(sr->F_T_x_N, sr->F_T_y_N);
    s[CS_M_SB][k] = br->s.friction_power_W / w;
    s[CS_H_MIN_K][k] = pr->s.h_min_m;
    s[CS_H_MIN_G][k] = sr->s.h_min_m;
    s[CS_H_MIN_B][k] = br->s.h_min_m;
    s[CS_P_MAX_K][k] = pr->s.p_max_Pa;
    s[CS_P_MAX_G][k] = sr->s.p_max_Pa;
    s[CS_P_MAX_B][k] = br->s.p_max_Pa;
    s[CS_F_N][k] = sr->F_z_N - c->op->p_case_Pa * M_PI * Ro * Ro;
    /* piston 0's history, for the symmetric mode and the sums */
    c->hist[0][H_Q_K][k] = pr->Q_chamber_m3_s;
    c->hist[0][H_Q_G][k] = sr->Q_orifice_m3_s;
    c->hist[0][H_FT_AX][k] = pr->F_T_axial_N;
    c->hist[0][H_P_FRIC_K][k] = pr->s.friction_power_W;
    c->hist[0][H_P_FRIC_G][k] = sr->s.friction_power_W;
    c->hist[0][H_F_N][k] = s[CS_F_N][k];
    c->hist[0][H_LOSS_K][k] = pr->s.power_loss_W;
    c->hist[0][H_LOSS_G][k] = sr->s.power_loss_W;
    c->hist[0][H_FLOW_K][k] = pr->s.flow_power_W;
    c->hist[0][H_FLOW_G][k] = sr->s.flow_power_W;
    c->hist[0][H_Q_CASE_K][k] = pr->Q_case_m3_s;
    c->hist[0][H_Q_CASE_G][k] = sr->Q_case_m3_s;
    c->hist[0][H_LOSS_B][k] = br->s.power_loss_W;
    c->hist[0][H_FLOW_B][k] = br->s.flow_power_W;
    c->hist[0][H_SQ][k] = pr->s.squeeze_power_W + sr->s.squeeze_power_W;
    c->hist[0][H_SQ_B][k] = br->s.squeeze_power_W;
    if (c->nu->full) {
        double qk = 0, qg = 0, mk = 0, mg = 0, msx = 0, loss = 0;

        for (i = 0; i < c->z; i++) {
            const struct piston_result *p = &c->pis[i].res;
            const struct slipper_result *q = &c->sli[i].res;
            double th = phi + TWO_PI * i / c->z;
            double FN = q->F_z_N - c->op->p_case_Pa * M_PI * Ro * Ro;

            qk += p->Q_case_m3_s;
            qg += q->Q_case_m3_s;
            mk += p->s.friction_power_W / w;
            mg += q->s.friction_power_W / w;
            msx += FN * c->m->R_B_m * cos(th) / cos(c->beta);
            loss += p->s.power_loss_W + q->s.power_loss_W;
        }
        s[CS_Q_SK_ALL][k] = qk;
        s[CS_Q_SG_ALL][k] = qg;
        s[CS_M_SK][k] = mk;
        s[CS_M_SG][k] = mg;
        s[CS_M_SX][k] = msx;
        s[CS_P_LOSS][k] = loss + br->s.power_loss_W;
    }
    if (every > 0.0) {
        double a = fmod(phi + 1e-9, every);

        if (a < c->nu->step_rad * 0.999) {
            double deg = phi * 180.0 / M_PI;

            rc = keep_field(c, 0, piston_gap_film(c->pis[0].gap), deg);
            if (!rc)
                rc = keep_field(c, 1, slipper_gap_film(c->sli[0].gap), deg);
            if (!rc)
                rc = keep_field(c, 2, block_gap_film(c->blk), deg);
            if (rc)
                return rc;
        }
    }
    return SOLVER_OK;
}

/* At the end of a revolution: the machine sums of the symmetric mode. */
static void finish_revolution(struct cyc *c)
{
    double **s = c->ser[0], w = c->op->omega_rad_s;
    int k;

    for (k = 0; k < c->n; k++) {
        double phi = s[CS_PHI][k] * M_PI / 180.0;

        if (!c->nu->full) {
            double msx = 0.0;
            int i;

            s[CS_Q_SK_ALL][k] = sum_shifted(c, c->hist[0][H_Q_CASE_K], phi);
            s[CS_Q_SG_ALL][k] = sum_shifted(c, c->hist[0][H_Q_CASE_G], phi);
            s[CS_M_SK][k] = sum_shifted(c, c->hist[0][H_P_FRIC_K], phi) / w;
            s[CS_M_SG][k] = sum_shifted(c, c->hist[0][H_P_FRIC_G], phi) / w;
            for (i = 0; i < c->z; i++) {
                double th = phi + TWO_PI * i / c->z, x, f;
                int k0, k1;

                x = step_index(c, th);
                k0 = (int)floor(x);
                f = x - k0;
                k0 %= c->n;
                k1 = (k0 + 1) % c->n;
                msx += (c->hist[0][H_F_N][k0] +
                        f * (c->hist[0][H_F_N][k1] - c->hist[0][H_F_N][k0])) *
                       c->m->R_B_m * cos(th) / cos(c->beta);
            }
            s[CS_M_SX][k] = msx;
            s[CS_P_LOSS][k] = sum_shifted(c, c->hist[0][H_LOSS_K], phi) +
                              sum_shifted(c, c->hist[0][H_LOSS_G], phi) +
                              c->hist[0][H_LOSS_B][k];
        }
        s[CS_Q_SE][k] = s[CS_Q_SK_ALL][k] + s[CS_Q_SG_ALL][k] + s[CS_Q_SB][k];
    }
}

static double mean(const double *v, int n)
{
    double s = 0.0;
    int k;

    for (k = 0; k < n; k++)
        s += v[k];
    return s / n;
}

/* Periodicity: the largest change between this revolution and the last
 * of the film heights (the piston's relative to its clearance, the
 * slipper's and the block's relative to their mean film over the
 * revolution) and of the mean losses of each gap (relative to the
 * machine's total leakage and total torque loss: a gap that leaks a
 * thousandth of the total need not repeat its own tiny leakage to 1 %).
 * *what is the series that changes most. */
static double periodic_residual(const struct cyc *c, int *what)
{
    static const int pos[] = {CS_E1,  CS_E2,  CS_E3,  CS_E4,  CS_HG1,
                              CS_HG2, CS_HG3, CS_HB1, CS_HB2, CS_HB3};
    static const int leak[] = {CS_Q_SK_ALL, CS_Q_SG_ALL, CS_Q_SB};
    static const int torque[] = {CS_M_SK, CS_M_SG, CS_M_SB};
    double r = 0.0, Q = 0.0, M = 0.0, d;
    size_t q;
    int k;

    *what = CS_PHI;
    for (q = 0; q < 3; q++) {
        Q += fabs(mean(c->ser[0][leak[q]], c->n));
        M += fabs(mean(c->ser[0][torque[q]], c->n));
    }
    for (q = 0; q < sizeof(pos) / sizeof(pos[0]); q++) {
        const double *s0 = c->ser[0][pos[q]], *s1 = c->ser[1][pos[q]];
        double scale =
            pos[q] < CS_HG1 ? c->m->piston.clearance_m : fabs(mean(s0, c->n));

        for (k = 0; k < c->n; k++) {
            d = fabs(s0[k] - s1[k]) / scale;
            if (d > r) {
                r = d;
                *what = pos[q];
            }
        }
    }
    for (q = 0; q < 3; q++) {
        d = fabs(mean(c->ser[0][leak[q]], c->n) -
                 mean(c->ser[1][leak[q]], c->n)) /
            Q;
        if (Q > 0.0 && d > r) {
            r = d;
            *what = leak[q];
        }
        d = fabs(mean(c->ser[0][torque[q]], c->n) -
                 mean(c->ser[1][torque[q]], c->n)) /
            M;
        if (M > 0.0 && d > r) {
            r = d;
            *what = torque[q];
        }
    }
    return r;
}

/* The progress of revolution c->rev, done of it: the revolutions run over
 * those expected. While the residual falls, the revolutions left are
 * those its decay rate needs to reach the tolerance (plus the counted
 * ones still to come while the block is sped up); before it has a rate,
 * the minimum. Bounded by revolutions_max, never decreasing, and below 1
 * until the run ends: a progress bar, not a promise. */
static double progress_fraction(struct cyc *c, double done)
{
    const struct cycle_numerics *nu = c->nu;
    double ran = c->rev - 1 + done, left = nu->revolutions_min, f;

    if (isfinite(c->resid) && isfinite(c->resid_prev) &&
        c->resid < c->resid_prev && c->resid > nu->periodic_tol) {
        left = log(nu->periodic_tol / c->resid) / log(c->resid / c->resid_prev);
        if (c->speedup != 1.0)
            left += nu->revolutions_min;
    } else if (c->speedup == 1.0) {
        left = fmax(1.0, nu->revolutions_min - c->final_revs);
    }
    left = fmin(left, fmax(1.0, nu->revolutions_max - (c->rev - 1)));
    f = fmin(0.99, ran / (c->rev - 1 + fmax(left, done)));
    if (f > c->fraction)
        c->fraction = f;
    return c->fraction;
}

/* ---- between revolutions ---------------------------------------------- */

/* The test rig's pressure control: the load (or supply) orifice is
 * throttled so that the port's mean pressure over the revolution becomes
 * the operating p_high (at a fixed flow dp ~ 1/A^2). */
static void control_pressure(struct cyc *c)
{
    double mean_p = mean(c->ser[1][CS_P_HP], c->n), far, want;
    double A = chamber_load_area(c->ch);

    far = c->op->mode == CHAMBER_PUMP
              ? c->op->p_low_Pa
              : 2.0 * c->op->p_high_Pa - c->op->p_low_Pa;
    want = fabs(c->op->p_high_Pa - far);
    if (fabs(mean_p - far) > 0.0 && want > 0.0)
        chamber_set_load_area(c->ch, A * sqrt(fabs(mean_p - far) / want));
}

/* Between revolutions: the pressure control; while the motion is far
 * from periodic, the two-revolution average of the positions; and the
 * next revolution's first stage at the state reached.
 * Why the average: a piston spinning in its bore and the block turning on
 * its plate carry the journal bearing's half-speed whirl, a weakly damped
 * mode that turns half a turn each revolution and so flips sign from one
 * revolution to the next; the mean of two consecutive end states cancels
 * it, where plain revolutions would take tens to let it die out. */
static int next_revolution(struct cyc *c, double t, char *msg, size_t msz)
{
    double *y = N_VGetArrayPointer(c->y);
    int nv = (int)N_VGetLength(c->y), k, rc;

    control_pressure(c);
    if (c->rev >= 2 && c->rev % 2 == 0 &&
        c->resid > 3.0 * c->nu->periodic_tol) {
        for (k = 0; k < nv; k++) {
            double natural = y[k];

            y[k] = 0.5 * (y[k] + c->y_end[k]);
            c->y_end[k] = natural;
        }
        long nst = 0, nfe = 0;

        /* a restart clears ARKODE's counters: keep them */
        ERKStepGetNumSteps(c->ark, &nst);
        ERKStepGetNumRhsEvals(c->ark, &nfe);
        c->ode_steps += nst;
        c->ode_rhs += nfe;
        if (ERKStepReInit(c->ark, rhs, t, c->y)) {
            snprintf(msg, msz, "ARKODE: cannot restart the positions");
            return SOLVER_ENOMEM;
        }
        c->restarts++;
    } else {
        memcpy(c->y_end, y, (size_t)nv * sizeof(double));
    }
    rc = evaluate_and_cache(c, t, y);
    if (rc)
        snprintf(msg, msz, "%s", c->msg);
    return rc;
}

/* ---- summary ----------------------------------------------------------- */

static void summarize(struct cyc *c, struct cycle_result *res)
{
    struct cycle_summary *s = &res->sum;
    double **v = c->ser[0], dp = c->op->p_high_Pa - c->op->p_low_Pa;
    double w = c->op->omega_rad_s, Vg = kinematics_displacement(&c->kin);
    double M_ideal = Vg * dp / TWO_PI, qmin = INFINITY, qmax = -INFINITY;
    double flowK = 0.0, flowG = 0.0, flowB = 0.0;
    int n = c->n, k;

    s->Q_SK_m3_s = mean(v[CS_Q_SK_ALL], n);
    s->Q_SG_m3_s = mean(v[CS_Q_SG_ALL], n);
    s->Q_SB_m3_s = mean(v[CS_Q_SB], n);
    s->Q_Se_m3_s = s->Q_SK_m3_s + s->Q_SG_m3_s + s->Q_SB_m3_s;
    s->M_SK_Nm = mean(v[CS_M_SK], n);
    s->M_SG_Nm = mean(v[CS_M_SG], n);
    s->M_SB_Nm = mean(v[CS_M_SB], n);
    s->M_S_Nm = s->M_SK_Nm + s->M_SG_Nm + s->M_SB_Nm;
    s->P_S_W = w * s->M_S_Nm + dp * s->Q_Se_m3_s;
    s->Q_ideal_m3_s = Vg * w / TWO_PI;
    s->Q_out_m3_s = mean(v[CS_Q_OUT], n);
    for (k = 0; k < n; k++) {
        qmin = fmin(qmin, v[CS_Q_OUT][k]);
        qmax = fmax(qmax, v[CS_Q_OUT][k]);
        flowK += c->hist[0][H_FLOW_K][k];
        flowG += c->hist[0][H_FLOW_G][k];
        flowB += c->hist[0][H_FLOW_B][k];
    }
    s->ripple = (qmax - qmin) / fabs(s->Q_out_m3_s);
    s->P_dissipated_W = mean(v[CS_P_LOSS], n);
    /* over a periodic revolution every piston does what piston 0 does */
    s->P_leak_W = (c->z * (flowK + flowG) + flowB) / n;
    s->P_squeeze_W =
        (c->z * mean(c->hist[0][H_SQ], n) + mean(c->hist[0][H_SQ_B], n));
    if (c->op->mode == CHAMBER_PUMP) {
        s->eta_v = s->Q_out_m3_s / s->Q_ideal_m3_s;
        s->eta_hm = M_ideal / (M_ideal + s->M_S_Nm);
    } else {
        s->eta_v = s->Q_ideal_m3_s / fabs(s->Q_out_m3_s);
        s->eta_hm = (M_ideal - s->M_S_Nm) / M_ideal;
    }
    s->eta_t = s->eta_v * s->eta_hm;
    s->M_Sx_mean_Nm = mean(v[CS_M_SX], n);
}

/* ---- set-up and tear-down --------------------------------------------- */

/* ARKODE's messages go into the run's message, not to stderr: solver/
 * does no I/O. */
static void ark_err(int code, const char *module, const char *function,
                    char *text, void *user)
{
    struct cyc *c = user;

    if (code == ARK_WARNING || c->failed)
        return;
    snprintf(c->ark_msg, sizeof(c->ark_msg), "%s: %s: %s", module, function,
             text);
}

static void cyc_free(struct cyc *c)
{
    int k, r;

    if (c->ark)
        ERKStepFree(&c->ark);
    if (c->y)
        N_VDestroy(c->y);
    if (c->atol)
        N_VDestroy(c->atol);
    if (c->sctx)
        SUNContext_Free(&c->sctx);
    chamber_destroy(c->ch);
    for (k = 0; c->pis && k < c->np; k++)
        piston_gap_destroy(c->pis[k].gap);
    for (k = 0; c->sli && k < c->np; k++)
        slipper_gap_destroy(c->sli[k].gap);
    free(c->pis);
    free(c->sli);
    block_gap_destroy(c->blk);
    for (r = 0; r < 2; r++) {
        for (k = 0; k < H_COUNT; k++)
            free(c->hist[r][k]);
        for (k = 0; k < CS_COUNT; k++)
            free(c->ser[r][k]);
    }
    free_fields(c->fields, c->n_fields);
    free(c->fields);
    free(c->cache_y);
    free(c->cache_ydot);
    free(c->y_end);
}

static int cyc_init(struct cyc *c, char *msg, size_t msz)
{
    const struct cycle_machine *m = c->m;
    const struct cycle_numerics *nu = c->nu;
    struct chamber_config cc;
    int k, r, nv, off;
    double *y, *atol;

    if (kinematics_init(&c->kin, m->z, m->R_B_m, m->beta_max_rad,
                        c->op->fraction, c->op->omega_rad_s,
                        m->piston.diameter_m, m->V_dead_m3)) {
        snprintf(msg, msz, "kinematics: invalid machine");
        return SOLVER_EINVAL;
    }
    c->z = m->z;
    c->np = nu->full ? m->z : 1;
    c->n = (int)lround(TWO_PI / nu->step_rad);
    c->dt = (TWO_PI / c->n) / c->op->omega_rad_s;
    c->A_K = c->kin.A_K_m2;
    c->beta = c->kin.beta_rad;
    c->tanb = tan(c->beta);
    c->fo = nu->film;
    c->fo.warm_start = 1;
    c->fo.want_unit = 1;
    c->fo.contact_stiffness_Pa_m = m->contact_stiffness_Pa_m;
    motion_options_default(&c->mo);
    c->mo.tol = nu->newton_tol;
    memset(&cc, 0, sizeof(cc));
    cc.kin = c->kin;
    cc.vp = m->vp;
    cc.fluid = *c->fl;
    cc.mode = c->op->mode;
    cc.p_high_Pa = c->op->p_high_Pa;
    cc.p_low_Pa = c->op->p_low_Pa;
    cc.V_hp_m3 = m->V_hp_m3;
    c->ch = chamber_create(&cc);
    c->pis = calloc((size_t)c->np, sizeof(*c->pis));
    c->sli = calloc((size_t)c->np, sizeof(*c->sli));
    if (!c->ch || !c->pis || !c->sli) {
        snprintf(msg, msz,
                 "chamber model: invalid configuration or out "
                 "of memory");
        return SOLVER_ENOMEM;
    }
    for (k = 0; k < c->np; k++) {
        c->pis[k].gap = piston_gap_create(&m->piston, nu->grid_piston[0],
                                          nu->grid_piston[1]);
        c->sli[k].gap = slipper_gap_create(&m->slipper, nu->grid_slipper[0],
                                           nu->grid_slipper[1]);
        if (!c->pis[k].gap || !c->sli[k].gap) {
            snprintf(msg, msz, "piston or slipper gap: cannot create");
            return SOLVER_ENOMEM;
        }
    }
    c->blk = block_gap_create(&m->block, nu->grid_block[0], nu->grid_block[1]);
    if (!c->blk) {
        snprintf(msg, msz, "block gap: cannot create");
        return SOLVER_ENOMEM;
    }
    for (r = 0; r < 2; r++) {
        for (k = 0; k < H_COUNT; k++)
            if (!(c->hist[r][k] = calloc((size_t)c->n, sizeof(double))))
                return SOLVER_ENOMEM;
        for (k = 0; k < CS_COUNT; k++)
            if (!(c->ser[r][k] = calloc((size_t)c->n, sizeof(double))))
                return SOLVER_ENOMEM;
    }
    /* the positions' integrator */
    nv = 7 * c->np + 3;
    if (SUNContext_Create(NULL, &c->sctx))
        return SOLVER_ENOMEM;
    c->y = N_VNew_Serial(nv, c->sctx);
    c->atol = N_VNew_Serial(nv, c->sctx);
    c->cache_y = calloc((size_t)nv, sizeof(double));
    c->cache_ydot = calloc((size_t)nv, sizeof(double));
    c->y_end = calloc((size_t)nv, sizeof(double));
    if (!c->y || !c->atol || !c->cache_y || !c->cache_ydot || !c->y_end)
        return SOLVER_ENOMEM;
    y = N_VGetArrayPointer(c->y);
    atol = N_VGetArrayPointer(c->atol);
    for (k = 0, off = 0; k < c->np; k++, off += 4) {
        for (r = 0; r < 4; r++) {
            y[off + r] = nu->e0_m[r];
            atol[off + r] = nu->film_tol * m->piston.clearance_m;
        }
    }
    for (k = 0; k < c->np; k++, off += 3) {
        for (r = 0; r < 3; r++) {
            y[off + r] = nu->h_slipper0_m;
            atol[off + r] = nu->film_tol * nu->h_slipper0_m;
        }
    }
    for (r = 0; r < 3; r++) {
        y[off + r] = nu->h_block0_m;
        atol[off + r] = nu->film_tol * nu->h_block0_m;
    }
    c->ark = ERKStepCreate(rhs, 0.0, c->y, c->sctx);
    if (!c->ark || ERKStepSetUserData(c->ark, c) ||
        ERKStepSetTableNum(c->ark, ARKODE_HEUN_EULER_2_1_2) ||
        ERKStepSVtolerances(c->ark, 1e-3, c->atol) ||
        ERKStepSetInitStep(c->ark, c->dt) || ERKStepSetMaxStep(c->ark, c->dt) ||
        ERKStepSetMaxNumSteps(c->ark, 20000) ||
        ERKStepSetErrHandlerFn(c->ark, ark_err, c)) {
        snprintf(msg, msz, "ARKODE: cannot set up the position integrator");
        return SOLVER_ENOMEM;
    }
    return SOLVER_OK;
}

/* Leakage out of each chamber: its piston gap, its slipper's orifice, its
 * bore's kidney into the block gap. */
static void set_leakage(struct cyc *c, double phi)
{
    double Q[CHAMBER_MAX];
    int i;

    for (i = 0; i < c->z; i++) {
        double th = phi + TWO_PI * i / c->z, qk, qg;

        if (c->nu->full || i == 0) {
            qk = c->pis[i].solved ? c->pis[i].res.Q_chamber_m3_s : 0.0;
            qg = c->sli[i].solved ? c->sli[i].res.Q_orifice_m3_s : 0.0;
        } else {
            qk = history(c, H_Q_K, th);
            qg = history(c, H_Q_G, th);
        }
        Q[i] = qk + qg + (c->blk_solved ? c->bres.Q_bore_m3_s[i] : 0.0);
    }
    chamber_set_leakage(c->ch, Q);
}

int cycle_run(const struct cycle_machine *m, const struct cycle_operating *op,
              const struct fluid *fl, const struct cycle_numerics *nu,
              cycle_progress_fn progress, void *ctx, struct cycle_result *res,
              char *msg, size_t msz)
{
    struct cyc c;
    double t = 0.0, t_start = now(), *y, step_values[CS_COUNT];
    long steps = 0, nrhs = 0, csteps = 0, dummy;
    int rc, q, i, what = CS_PHI;

    memset(res, 0, sizeof(*res));
    memset(&c, 0, sizeof(c));
    c.resid = c.resid_prev = INFINITY;
    c.m = m;
    c.op = op;
    c.fl = fl;
    c.nu = nu;
    rc = cyc_init(&c, msg, msz);
    if (rc)
        goto out;
    /* each chamber starts at the pressure of the port it is open to */
    for (i = 0; i < c.z; i++) {
        double Ahp, Alp;

        valve_plate_areas(&m->vp, wrap(TWO_PI * i / c.z), &Ahp, &Alp);
        c.p0[i] = c.p1[i] = Ahp > Alp ? op->p_high_Pa : op->p_low_Pa;
    }
    c.php0 = c.php1 = op->p_high_Pa;
    rc = chamber_reset(c.ch, 0.0, c.p0, c.php0);
    if (rc) {
        snprintf(msg, msz, "chamber pressures: %s", chamber_errmsg(c.ch));
        goto out;
    }
    y = N_VGetArrayPointer(c.y);
    /* the state at t = 0 */
    c.rev = 1;
    c.t0 = 0.0;
    rc = evaluate_and_cache(&c, 0.0, y);
    if (rc) {
        snprintf(msg, msz, "%s", c.msg);
        goto out;
    }

    c.speedup = nu->block_speedup > 1.0 ? nu->block_speedup : 1.0;
    for (c.rev = 1;; c.rev++) {
        for (c.k = 0; c.k < c.n; c.k++) {
            double t1 = t + c.dt, tret, t0w;
            struct cycle_progress pg;

            /* 1. chamber pressures over the step */
            c.t0 = t;
            memcpy(c.p0, c.p1, sizeof(c.p0));
            c.php0 = c.php1;
            set_leakage(&c, phi_at(&c, t));
            t0w = now();
            rc = chamber_advance(c.ch, t1, c.p1, &c.php1);
            c.wall[3] += now() - t0w;
            if (rc) {
                snprintf(msg, msz,
                         "chamber pressures, revolution %d, shaft angle "
                         "%.2f deg: %s",
                         c.rev, wrap(phi_at(&c, t)) * 180.0 / M_PI,
                         chamber_errmsg(c.ch));
                goto out;
            }
            /* 2. positions over the step */
            if (ERKStepSetStopTime(c.ark, t1)) {
                rc = SOLVER_EINVAL;
                goto out;
            }
            rc = ERKStepEvolve(c.ark, t1, c.y, &tret, ARK_NORMAL);
            if (rc < 0) {
                if (c.failed)
                    snprintf(msg, msz, "%s", c.msg);
                else
                    snprintf(msg, msz,
                             "position integrator failed at revolution %d, "
                             "shaft angle %.2f deg (ARKODE flag %d: %.200s)",
                             c.rev, wrap(phi_at(&c, t)) * 180.0 / M_PI, rc,
                             c.ark_msg);
                rc = c.failed ? c.failed : SOLVER_ENOCONV;
                goto out;
            }
            t = t1;
            /* 3. every gap at the step's end */
            rc = evaluate_and_cache(&c, t, y);
            if (rc) {
                snprintf(msg, msz, "%s", c.msg);
                goto out;
            }
            rc = record(&c, t, y);
            if (rc) {
                snprintf(msg, msz, "out of memory recording the results");
                goto out;
            }
            for (q = 0; q < CS_COUNT; q++)
                step_values[q] = c.ser[0][q][c.k];
            pg.values = step_values;
            pg.revolution = c.rev;
            pg.phi_deg = 360.0 * (c.k + 1) / c.n;
            pg.fraction = progress_fraction(&c, (c.k + 1.0) / c.n);
            pg.residual = c.resid;
            if (progress && progress(ctx, &pg)) {
                snprintf(msg, msz, "stopped at revolution %d, %.1f deg", c.rev,
                         pg.phi_deg);
                rc = SOLVER_ESTOPPED;
                goto out;
            }
        }
        finish_revolution(&c);
        if (c.speedup == 1.0)
            c.final_revs++;
        if (c.rev > 1) {
            c.resid_prev = c.resid;
            c.resid = periodic_residual(&c, &what);
        }
        if (c.speedup != 1.0 &&
            (c.resid < nu->periodic_tol || c.rev >= nu->revolutions_max / 2)) {
            /* the block's mean film has settled: from here on its true
             * dynamics, and the revolutions that count */
            c.speedup = 1.0;
            c.final_revs = 0;
            c.resid = c.resid_prev = INFINITY;
        } else if (c.speedup == 1.0 && c.final_revs >= nu->revolutions_min &&
                   c.resid < nu->periodic_tol) {
            break;
        }
        if (c.rev >= nu->revolutions_max) {
            snprintf(msg, msz,
                     "the motion did not settle in %d revolutions: the "
                     "gap heights and losses still change by %.3g between "
                     "revolutions, most in %s (tolerance %.3g)",
                     c.rev, c.resid, cycle_series_name(what), nu->periodic_tol);
            rc = SOLVER_ENOCONV;
            goto out;
        }
        /* this revolution becomes the last one */
        for (q = 0; q < CS_COUNT; q++) {
            double *sw = c.ser[1][q];

            c.ser[1][q] = c.ser[0][q];
            c.ser[0][q] = sw;
        }
        for (q = 0; q < H_COUNT; q++) {
            double *sw = c.hist[1][q];

            c.hist[1][q] = c.hist[0][q];
            c.hist[0][q] = sw;
        }
        c.have_prev = 1;
        free_fields(c.fields, c.n_fields);
        c.n_fields = 0;
        rc = next_revolution(&c, t, msg, msz);
        if (rc)
            goto out;
    }
    /* success: sum up, then hand the last revolution over */
    summarize(&c, res);
    res->n = c.n;
    for (q = 0; q < CS_COUNT; q++) {
        res->series[q] = c.ser[0][q];
        c.ser[0][q] = NULL;
    }
    res->fields = c.fields;
    res->n_fields = c.n_fields;
    c.fields = NULL;
    c.n_fields = 0;
    res->sum.periodic_residual = c.resid;
    res->sum.revolutions = c.rev;
    res->sum.steps = c.rev * c.n;
    ERKStepGetNumSteps(c.ark, &steps);
    ERKStepGetNumRhsEvals(c.ark, &nrhs);
    chamber_get_stats(c.ch, &csteps, &dummy, &dummy, &dummy);
    res->sum.ode_steps = c.ode_steps + steps;
    res->sum.ode_rhs = c.ode_rhs + nrhs;
    res->sum.chamber_steps = csteps;
    for (q = 0; q < 3; q++) {
        res->sum.gap_solves[q] = c.solves[q];
        res->sum.newton_iterations[q] = c.newton[q];
    }
    for (q = 0; q < 4; q++)
        res->sum.wall_s[q] = c.wall[q];
    res->sum.wall_total_s = now() - t_start;
    rc = SOLVER_OK;
out:
    cyc_free(&c);
    if (rc)
        cycle_result_free(res);
    return rc;
}

void cycle_result_free(struct cycle_result *res)
{
    int q;

    for (q = 0; q < CS_COUNT; q++)
        free(res->series[q]);
    free_fields(res->fields, res->n_fields);
    free(res->fields);
    memset(res, 0, sizeof(*res));
}
