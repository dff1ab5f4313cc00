/*
 * cycle.c: the cycle driver (see cycle.h for the scheme, cycle_int.h for
 * how its files share the work).
 *
 * The bodies are one array of struct body (body.h): the pistons, the
 * slippers, the block; each step's balance loops over it, setting each
 * body's state from the kinematics and the chamber pressures, its load
 * from cycle_loads.h, and solving its balance with motion_solve().
 * Friction forces in the external loads are those of the body's last gap
 * solve (one evaluation behind), so that the force balance stays an
 * equation in the squeeze velocities alone. The piston spins with the
 * shaft relative to the block (paper sec. 6.1), the slipper with the
 * retainer; the slipper slides at omega R_B sqrt(cos^2 phi + sin^2 phi /
 * cos^2 beta) (its path on the tilted plate is an ellipse).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <arkode/arkode_erkstep.h>

#include "cycle_int.h"
#include "errors.h"
#include "sparse.h"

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
    n->drift_tol = 1e-3;
    n->squeeze_tol = 0.01;
    n->protocol = CYCLE_PROTOCOL_SETTLED;
    n->full = 0;
    n->stepping = CYCLE_STEPPING_FAST;
    n->film_tol = 0.01;
    n->newton_tol = 1e-6;
    n->block_speedup = 10.0;
    n->fields_every_rad = 10.0 * M_PI / 180.0;
    n->h_slipper0_m = 10e-6;
    n->h_block0_m = 2e-6;
}

static double now(void)
{
    struct timespec t;

    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

double cycle__wrap(double a)
{
    a = fmod(a, TWO_PI);
    return a < 0.0 ? a + TWO_PI : a;
}

double cycle__phi(const struct cyc *c, double t)
{
    return c->op->omega_rad_s * t;
}

/* Chamber pressure of bore i (and of the HP port) at time t within the
 * current step, linear between its ends. */
static double step_weight(const struct cyc *c, double t)
{
    double w = (t - c->step.t0) / c->step.dt;

    return w < 0.0 ? 0.0 : (w > 1.0 ? 1.0 : w);
}

static double p_bore(const struct cyc *c, int i, double t)
{
    return c->step.p0[i] + step_weight(c, t) * (c->step.p1[i] - c->step.p0[i]);
}

static double p_hp(const struct cyc *c, double t)
{
    return c->step.php0 + step_weight(c, t) * (c->step.php1 - c->step.php0);
}

/* ---- the bodies' states and loads ---------------------------------------- */

/* What piston i's bore does at shaft angle phi_i: its own piston and
 * slipper where they are simulated, else piston 0's history shifted. */
static void bore(const struct cyc *c, int i, double t, struct cycle_bore *b)
{
    double th = cycle__phi(c, t) + TWO_PI * i / c->z;

    b->p_Pa = p_bore(c, i, t);
    if (c->nu->full || i == 0) {
        const struct body *p = cycle__piston(c, i), *s = cycle__slipper(c, i);

        b->F_T_axial_N = p->solved ? p->res.piston.F_T_axial_N : 0.0;
        b->F_TG_N[0] = s->solved ? s->res.slipper.F_T_x_N : 0.0;
        b->F_TG_N[1] = s->solved ? s->res.slipper.F_T_y_N : 0.0;
    } else {
        b->F_T_axial_N = cycle__history(c, H_FT_AX, th);
        b->F_TG_N[0] = cycle__history(c, H_FTG_X, th);
        b->F_TG_N[1] = cycle__history(c, H_FTG_Y, th);
    }
}

static void set_piston(struct cyc *c, int k, double t, const double *e,
                       double *F)
{
    struct body *b = cycle__piston(c, k);
    struct piston_state *s = &b->st.piston;
    double phi = cycle__phi(c, t) + TWO_PI * k / c->z;
    struct cycle_bore bo;

    bore(c, k, t, &bo);
    memcpy(s->e_m, e, 4 * sizeof(double));
    s->v_axial_m_s = -kinematics_velocity(&c->kin, phi);
    s->omega_rad_s = c->op->omega_rad_s;
    s->p_chamber_Pa = bo.p_Pa;
    s->p_case_Pa = c->op->p_case_Pa;
    s->T_chamber_C = c->op->T_low_C;
    s->T_case_C = c->op->T_case_C;
    cycle_loads_piston(&c->loads, phi, bo.p_Pa, bo.F_T_axial_N, bo.F_TG_N, F);
}

static void set_slipper(struct cyc *c, int k, double t, const double *h,
                        double *F)
{
    struct body *b = cycle__slipper(c, k);
    struct slipper_state *s = &b->st.slipper;
    double phi = cycle__phi(c, t) + TWO_PI * k / c->z;
    double w = c->op->omega_rad_s, cb = cos(c->kin.beta_rad);
    struct cycle_bore bo;

    bore(c, k, t, &bo);
    memcpy(s->h_m, h, 3 * sizeof(double));
    s->u_m_s[0] = w * c->m->R_B_m *
                  sqrt(cos(phi) * cos(phi) + sin(phi) * sin(phi) / (cb * cb));
    s->u_m_s[1] = 0.0;
    s->omega_rad_s = w;
    s->p_chamber_Pa = bo.p_Pa;
    s->p_case_Pa = c->op->p_case_Pa;
    s->T_chamber_C = c->op->T_low_C;
    s->T_case_C = c->op->T_case_C;
    cycle_loads_slipper(&c->loads, phi, bo.p_Pa, bo.F_T_axial_N, bo.F_TG_N, h,
                        F);
}

/* The kidney area the block's load subtracts from the bores' floors: the
 * gap's own on its grid once solved, the valve plate's before. */
static double kidney_area(const struct cyc *c)
{
    const struct body *b = cycle__block(c);
    const double *r = c->m->block.r_seal_m;

    if (b->solved)
        return b->res.block.kidney_area_m2;
    return c->m->vp.kidney_rad / 2.0 * (r[2] * r[2] - r[1] * r[1]);
}

static void set_block(struct cyc *c, double t, const double *h, double *F)
{
    struct block_state *s = &cycle__block(c)->st.block;
    struct cycle_bore bores[CHAMBER_MAX];
    int i;

    memcpy(s->h_m, h, 3 * sizeof(double));
    s->omega_rad_s = c->op->omega_rad_s;
    s->phi_deg = cycle__wrap(cycle__phi(c, t)) * 180.0 / M_PI;
    for (i = 0; i < c->z; i++) {
        bore(c, i, t, &bores[i]);
        s->p_bore_Pa[i] = bores[i].p_Pa;
        s->T_bore_C[i] = c->op->T_low_C;
    }
    s->p_high_Pa = p_hp(c, t);
    s->p_low_Pa = c->op->p_low_Pa;
    s->p_case_Pa = c->op->p_case_Pa;
    s->T_high_C = c->op->T_high_C;
    s->T_low_C = c->op->T_low_C;
    s->T_case_C = c->op->T_case_C;
    cycle_loads_block(&c->loads, cycle__phi(c, t), bores, kidney_area(c), F);
}

/* The state and load of body ib at (t, its positions q). */
static void set_body(struct cyc *c, int ib, double t, const double *q,
                     double *F)
{
    if (ib < c->np)
        set_piston(c, ib, t, q, F);
    else if (ib < 2 * c->np)
        set_slipper(c, ib - c->np, t, q, F);
    else
        set_block(c, t, q, F);
}

/* "piston 3", "slipper 0", "block": who failed, for the messages. */
static void body_label(const struct cyc *c, int ib, char *out, size_t osz)
{
    const struct body *b = c->body[ib];

    if (b->kind == BODY_BLOCK)
        snprintf(out, osz, "block");
    else
        snprintf(out, osz, "%s %d", body_kind_name(b->kind),
                 b->kind == BODY_PISTON ? ib : ib - c->np);
}

/* A film crushed beyond what the contact model describes: the parts
 * overlap by depth_m below the contact floor. */
static int collapsed(struct cyc *c, int ib, double phi, double depth_m)
{
    char who[32];

    body_label(c, ib, who, sizeof(who));
    snprintf(c->msg, sizeof(c->msg),
             "%s, revolution %d, shaft angle %.2f deg: the film collapsed: "
             "the parts overlap by %.3g um, beyond the contact model's "
             "%.3g um",
             who, c->rev, cycle__wrap(phi) * 180.0 / M_PI, depth_m * 1e6,
             CYCLE_COLLAPSE_M * 1e6);
    return SOLVER_ECOLLAPSE;
}

/* The deepest overlap below the contact floor that body ib's positions q
 * give at its film's cell centres (where the film and its contact model
 * live), from the geometry alone, before any solve: the piston's
 * eccentricity beyond its clearance at its first and last rings of
 * cells; a plane body's lowest point (the plane through h1..h3 on the
 * points' circle R, down its slope to its last ring of cells). */
static double overlap(const struct cyc *c, int ib, const double *q)
{
    const struct cycle_machine *m = c->m;
    const struct body *b = c->body[ib];
    const struct grid *g = &body_film(b)->g;
    double floor = c->fo.h_floor_m, R, R_out = g->s_c[g->nj - 1], gx, gy;

    if (b->kind == BODY_PISTON) {
        double L = m->piston.bushing_length_m, e = 0.0;
        int end;

        for (end = 0; end < 2; end++) {
            double w = (end ? R_out : g->s_c[0]) / L;

            e = fmax(e,
                     hypot(q[0] + w * (q[2] - q[0]), q[1] + w * (q[3] - q[1])));
        }
        return e - m->piston.clearance_m + floor;
    }
    R = b->kind == BODY_SLIPPER ? m->slipper.outer_radius_m
                                : m->block.r_seal_m[3];
    /* h = mean + (gx x + gy y): the points at 90, 210, 330 deg (gap.h) */
    gx = 2.0 / (3.0 * R) * (0.86602540378443865 * (q[2] - q[1]));
    gy = 2.0 / (3.0 * R) * (q[0] - 0.5 * (q[1] + q[2]));
    return floor - ((q[0] + q[1] + q[2]) / 3.0 - R_out * hypot(gx, gy));
}

/* A plane body (slipper, block) whose film has grown past
 * CYCLE_LIFTOFF_M: SOLVER_ELIFTOFF with where, how far and under which
 * load; else 0. */
static int lifted_off(struct cyc *c, int ib, double phi, const double *q)
{
    const struct body *b = c->body[ib];
    const double *F = c->F_ext[ib];
    char who[32];

    if (b->kind == BODY_PISTON ||
        !(q[0] > CYCLE_LIFTOFF_M || q[1] > CYCLE_LIFTOFF_M ||
          q[2] > CYCLE_LIFTOFF_M))
        return SOLVER_OK;
    body_label(c, ib, who, sizeof(who));
    snprintf(c->msg, sizeof(c->msg),
             "%s, revolution %d, shaft angle %.2f deg: lifted off its film: "
             "film heights %.3g, %.3g, %.3g um, beyond %.3g um, under a "
             "load of %.4g N and moments %.4g, %.4g N m (%s)",
             who, c->rev, cycle__wrap(phi) * 180.0 / M_PI, q[0] * 1e6,
             q[1] * 1e6, q[2] * 1e6, CYCLE_LIFTOFF_M * 1e6, F[0], F[1], F[2],
             b->kind == BODY_BLOCK
                 ? "a moment the film can balance only with a tilt whose "
                   "hydrodynamic lift exceeds the press-on force: see "
                   "machine.block.spline_position_m"
                 : "a load that pulls the slipper off: see "
                   "machine.slipper.retainer_play_m");
    return SOLVER_ELIFTOFF;
}

/* Body ib's own shaft angle at the machine's phi: piston and slipper k
 * are k pitches on. */
static double body_phase(const struct cyc *c, int ib, double phi)
{
    return phi + (c->body[ib]->kind == BODY_BLOCK
                      ? 0.0
                      : TWO_PI * (ib % c->np) / c->z);
}

/* Where plane body ib at positions q (NULL: not known) has tilted onto
 * its rim, its lowest film below a tenth of its mean: that, with the
 * film at its three points, into out (else ""). The elastic half-space
 * slipper does so when its faces are too soft for the dished land's
 * wedge (docs/validation.md, "How stiff the slipper has to be"), the
 * first thing an engineer who turns deformation on meets: the message
 * names it rather than leaving it to the coupled solve's numbers. */
static void tilt_note(const struct cyc *c, int ib, const double *q, char *out,
                      size_t osz)
{
    const struct body *b = c->body[ib];
    double mean, lowest;

    out[0] = '\0';
    if (!q || b->kind == BODY_PISTON)
        return;
    mean = (q[0] + q[1] + q[2]) / 3.0;
    lowest = c->fo.h_floor_m - overlap(c, ib, q);
    if (!(lowest < 0.1 * mean))
        return;
    snprintf(out, osz,
             "tilted onto its rim, its plane %.3g, %.3g, %.3g um above its "
             "plate at its three points%s: ",
             q[0] * 1e6, q[1] * 1e6, q[2] * 1e6,
             b->kind == BODY_SLIPPER &&
                     (c->m->elastic & CYCLE_ELASTIC_SLIPPER) &&
                     !c->m->slipper_elastic.matrix
                 ? " (an elastic half-space slipper too soft for its load "
                   "tips so: docs/validation.md, \"How stiff the slipper "
                   "has to be\"; a finite-element matrix of the real part "
                   "goes in machine.deformation.slipper_matrix_sha256, and "
                   "machine.deformation.gaps \"block\" leaves it rigid)"
                 : "");
}

/* Why body ib failed at its angle ph (at positions q, NULL if not known)
 * into c->msg; returns rc. */
static int body_failed(struct cyc *c, int ib, double ph, const double *q,
                       const char *why, int rc)
{
    char who[32], tilt[384];

    body_label(c, ib, who, sizeof(who));
    tilt_note(c, ib, q, tilt, sizeof(tilt));
    snprintf(c->msg, sizeof(c->msg),
             "%s, revolution %d, shaft angle %.2f deg: %s%.400s", who, c->rev,
             cycle__wrap(ph) * 180.0 / M_PI, tilt, why);
    return rc;
}

int cycle__temperatures(struct cyc *c, double t)
{
    double phi = cycle__phi(c, t), t0;
    int ib, rc;

    if (!c->fo.thermal)
        return SOLVER_OK;
    for (ib = 0; ib < c->nbody; ib++) {
        struct body *b = c->body[ib];

        t0 = now();
        rc = film_update_temperature(body_film_mut(b), c->fl, &c->fo);
        c->cost.wall[b->kind] += now() - t0;
        if (rc)
            return body_failed(c, ib, body_phase(c, ib, phi), NULL,
                               body_film(b)->errmsg, rc);
    }
    return SOLVER_OK;
}

/* Solves every body's force balance at time t and positions y, writing
 * the squeeze velocities into ydot; what (cycle_int.h) says what more.
 * Without CYCLE_CONFIRM (ARKODE's stages) a predicted balance is not
 * confirmed: the stages need only the squeeze velocities. With it the
 * balance is one whose results are recorded: every film solved at the
 * solution. With CYCLE_TEMPERATURE too (a careful step's end), each solve
 * is coupled to the energy equation (careful), or the films' fields
 * take their one step after it (fast, cycle.h); the fast step's balance
 * is confirmed and its fields step only once the step is accepted
 * (cycle__temperatures()). Every balance of a step is at the temperature
 * field of the step's start. Returns 0 or a SOLVER_E code with the
 * reason in c->msg. */
int cycle__balance_all(struct cyc *c, double t, const double *y, double *ydot,
                       int what)
{
    struct motion_options mo = c->mo;
    struct film_options fo = c->fo;
    struct motion_stats ms;
    double phi = cycle__phi(c, t), t0, dmean, dq0[BODY_MAX_DOF];
    char why[448]; /* a gap's reason (slipper_gap.c, block_gap.c) */
    int ib, k, rc, ob, guessed, full = (what & CYCLE_CONFIRM) != 0;

    mo.confirm = full;
    if (!(what & CYCLE_TEMPERATURE) || c->nu->stepping == CYCLE_STEPPING_FAST)
        fo.thermal = 0;
    for (ib = 0; ib < c->nbody; ib++) {
        struct body *b = c->body[ib];
        const double *q = y + c->off[ib];
        double *F = c->F_ext[ib];
        double ph = body_phase(c, ib, phi);

        if (c->ode.nfrozen && c->ode.frozen[ib]) {
            memcpy(ydot + c->off[ib], c->ode.slope + c->off[ib],
                   (size_t)b->n_dof * sizeof(double));
            continue;
        }

        set_body(c, ib, t, q, F);
        rc = lifted_off(c, ib, ph, q);
        if (rc)
            return rc;
        if (overlap(c, ib, q) > CYCLE_COLLAPSE_M)
            return collapsed(c, ib, ph, overlap(c, ib, q));
        memcpy(dq0, body_velocity(b), (size_t)b->n_dof * sizeof(double));
        guessed = cycle__guess(c, ib, body_velocity(b));
        t0 = now();
        rc = motion_solve(b, F, c->fl, &fo, &mo, &ms, why, sizeof(why));
        c->cost.solves[b->kind] += ms.solves;
        c->cost.newton[b->kind] += ms.iterations;
        if (rc && rc != SOLVER_ENOMEM && guessed) {
            /* a guess that led the Newton astray: once more from the last
             * solved velocities, as without guesses */
            memcpy(body_velocity(b), dq0, (size_t)b->n_dof * sizeof(double));
            rc = motion_solve(b, F, c->fl, &fo, &mo, &ms, why, sizeof(why));
            c->cost.solves[b->kind] += ms.solves;
            c->cost.newton[b->kind] += ms.iterations;
        }
        c->cost.wall[b->kind] += now() - t0;
        if (rc)
            return body_failed(c, ib, ph, q, why, rc);
        if (full && body_summary(b)->contact_depth_m > CYCLE_COLLAPSE_M)
            return collapsed(c, ib, ph, body_summary(b)->contact_depth_m);
        memcpy(ydot + c->off[ib], body_velocity(b),
               (size_t)b->n_dof * sizeof(double));
        cycle__guess_solved(c, ib);
    }
    cycle__guess_done(c, full);
    if ((what & CYCLE_TEMPERATURE) && !fo.thermal) {
        rc = cycle__temperatures(c, t);
        if (rc)
            return rc;
    }
    /* the settling speed-up acts on the block's mean film alone: the tilt
     * follows the kidneys z times a revolution and settles on its own */
    ob = c->off[2 * c->np];
    if (c->ode.nfrozen && c->ode.frozen[2 * c->np])
        return SOLVER_OK; /* its slope has the speed-up */
    dmean = (ydot[ob] + ydot[ob + 1] + ydot[ob + 2]) / 3.0;
    for (k = 0; k < 3; k++)
        ydot[ob + k] += (c->set.speedup - 1.0) * dmean;
    return SOLVER_OK;
}

/* ARKODE's right-hand side: > 0 asks for a smaller step (a gap that
 * failed may recover closer to the last good state). */
static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user)
{
    struct cyc *c = user;
    struct cycle_ode *o = &c->ode;
    size_t nv = (size_t)N_VGetLength(y);
    double *yv = N_VGetArrayPointer(y), *dv = N_VGetArrayPointer(ydot);
    int rc;

    if (o->cache_ok && t == o->cache_t &&
        memcmp(yv, o->cache_y, nv * sizeof(double)) == 0) {
        int ib;

        memcpy(dv, o->cache_ydot, nv * sizeof(double));
        for (ib = 0; o->nfrozen && ib < c->nbody; ib++)
            if (o->frozen[ib])
                memcpy(dv + c->off[ib], o->slope + c->off[ib],
                       (size_t)c->body[ib]->n_dof * sizeof(double));
        return 0;
    }
    rc = cycle__balance_all(c, t, yv, dv, 0);
    o->cache_ok = 0;
    if (rc) {
        /* a failed gap may recover on a shorter step; a lift-off or the
         * memory will not */
        o->failed = rc;
        return rc == SOLVER_ENOMEM || rc == SOLVER_ELIFTOFF ? -1 : 1;
    }
    o->failed = 0;
    return 0;
}

int cycle__evaluate(struct cyc *c, double t, const double *y)
{
    struct cycle_ode *o = &c->ode;
    size_t nv = (size_t)N_VGetLength(o->y);
    int rc = cycle__balance_all(c, t, y, o->cache_ydot, CYCLE_END);

    o->cache_ok = rc == 0;
    if (!rc) {
        o->cache_t = t;
        memcpy(o->cache_y, y, nv * sizeof(double));
    }
    return rc;
}

int cycle__restart(struct cyc *c, double t)
{
    struct cycle_ode *o = &c->ode;
    long nst = 0, nfe = 0;

    /* a restart clears ARKODE's counters: keep them */
    ERKStepGetNumSteps(o->ark, &nst);
    ERKStepGetNumRhsEvals(o->ark, &nfe);
    o->steps += nst;
    o->rhs += nfe;
    return ERKStepReInit(o->ark, rhs, t, o->y) ? SOLVER_ENOMEM : SOLVER_OK;
}

/* ---- set-up and tear-down ------------------------------------------------ */

/* ARKODE's messages go into the run's message, not to stderr: solver/
 * does no I/O. */
static void ark_err(int code, const char *module, const char *function,
                    char *text, void *user)
{
    struct cyc *c = user;

    if (code == ARK_WARNING || c->ode.failed)
        return;
    snprintf(c->ode.ark_msg, sizeof(c->ode.ark_msg), "%s: %s: %s", module,
             function, text);
}

static void cyc_free(struct cyc *c)
{
    struct cycle_ode *o = &c->ode;
    int k;

    if (o->ark)
        ERKStepFree(&o->ark);
    if (o->y)
        N_VDestroy(o->y);
    if (o->atol)
        N_VDestroy(o->atol);
    if (o->sctx)
        SUNContext_Free(&o->sctx);
    free(o->cache_y);
    free(o->cache_ydot);
    free(o->y0);
    free(o->f0);
    free(o->fs);
    free(o->slope);
    free(o->frozen);
    cycle__guess_free(c);
    chamber_destroy(c->ch);
    for (k = 0; c->body && k < c->nbody; k++)
        body_destroy(c->body[k]);
    free(c->body);
    free(c->off);
    free(c->F_ext);
    cycle__record_free(c);
    free(c->set.y_end);
}

static int create_bodies(struct cyc *c, char *msg, size_t msz)
{
    const struct cycle_machine *m = c->m;
    const struct cycle_numerics *nu = c->nu;
    union body_geometry geo;
    int k, off = 0;

    c->nbody = 2 * c->np + 1;
    c->body = calloc((size_t)c->nbody, sizeof(*c->body));
    c->off = calloc((size_t)c->nbody, sizeof(*c->off));
    c->F_ext = calloc((size_t)c->nbody, sizeof(*c->F_ext));
    if (!c->body || !c->off || !c->F_ext)
        return SOLVER_ENOMEM;
    for (k = 0; k < c->nbody; k++) {
        if (k < c->np) {
            geo.piston = m->piston;
            c->body[k] = body_create(BODY_PISTON, &geo, nu->grid_piston[0],
                                     nu->grid_piston[1]);
        } else if (k < 2 * c->np) {
            geo.slipper = m->slipper;
            c->body[k] = body_create(BODY_SLIPPER, &geo, nu->grid_slipper[0],
                                     nu->grid_slipper[1]);
        } else {
            geo.block = m->block;
            c->body[k] = body_create(BODY_BLOCK, &geo, nu->grid_block[0],
                                     nu->grid_block[1]);
        }
        if (!c->body[k]) {
            snprintf(msg, msz, "%s gap: cannot create",
                     k < c->np       ? "piston"
                     : k < 2 * c->np ? "slipper"
                                     : "block");
            return SOLVER_ENOMEM;
        }
        if (k >= c->np &&
            (m->elastic &
             (k < 2 * c->np ? CYCLE_ELASTIC_SLIPPER : CYCLE_ELASTIC_BLOCK))) {
            int rc =
                body_set_elastic(c->body[k], k < 2 * c->np ? &m->slipper_elastic
                                                           : &m->block_elastic);

            if (rc) {
                snprintf(msg, msz, "%s gap: %s",
                         body_kind_name(c->body[k]->kind),
                         body_errmsg(c->body[k]));
                return rc;
            }
        }
        c->off[k] = off;
        off += c->body[k]->n_dof;
    }
    return SOLVER_OK;
}

/* ARKODE's error weights: 1 / (CYCLE_RTOL |y| + atol), as its
 * SVtolerances; while bodies are frozen (cycle__fast_positions()) those of the
 * others are scaled so that its root mean square over every component is
 * theirs over their own, the test the frozen ones passed. */
static int weights(N_Vector y, N_Vector ewt, void *user)
{
    struct cyc *c = user;
    const struct cycle_ode *o = &c->ode;
    const double *yv = N_VGetArrayPointer(y);
    const double *atol = N_VGetArrayPointer(o->atol);
    double *w = N_VGetArrayPointer(ewt), f = 1.0;
    int ib, k, nv = (int)N_VGetLength(y), live = 0;

    for (ib = 0; o->nfrozen && ib < c->nbody; ib++)
        live += o->frozen[ib] ? 0 : c->body[ib]->n_dof;
    if (o->nfrozen && live > 0)
        f = sqrt((double)nv / live);
    for (k = 0; k < nv; k++)
        w[k] = f / (CYCLE_RTOL * fabs(yv[k]) + atol[k]);
    return 0;
}

/* The positions' integrator, from the initial films. */
static int create_ode(struct cyc *c, char *msg, size_t msz)
{
    const struct cycle_numerics *nu = c->nu;
    struct cycle_ode *o = &c->ode;
    int ib, r, nv = c->off[c->nbody - 1] + cycle__block(c)->n_dof;
    double *y, *atol;

    if (SUNContext_Create(NULL, &o->sctx))
        return SOLVER_ENOMEM;
    o->y = N_VNew_Serial(nv, o->sctx);
    o->atol = N_VNew_Serial(nv, o->sctx);
    o->cache_y = calloc((size_t)nv, sizeof(double));
    o->cache_ydot = calloc((size_t)nv, sizeof(double));
    o->y0 = calloc((size_t)nv, sizeof(double));
    o->f0 = calloc((size_t)nv, sizeof(double));
    o->fs = calloc((size_t)nv, sizeof(double));
    o->slope = calloc((size_t)nv, sizeof(double));
    o->frozen = calloc((size_t)c->nbody, 1);
    c->set.y_end = calloc((size_t)nv, sizeof(double));
    if (!o->y || !o->atol || !o->cache_y || !o->cache_ydot || !o->y0 ||
        !o->f0 || !o->fs || !o->slope || !o->frozen || !c->set.y_end)
        return SOLVER_ENOMEM;
    y = N_VGetArrayPointer(o->y);
    atol = N_VGetArrayPointer(o->atol);
    for (ib = 0; ib < c->nbody; ib++) {
        enum body_kind kind = c->body[ib]->kind;

        for (r = 0; r < c->body[ib]->n_dof; r++) {
            double *yr = &y[c->off[ib] + r], *ar = &atol[c->off[ib] + r];

            if (kind == BODY_PISTON) {
                *yr = nu->e0_m[r];
                *ar = nu->film_tol * c->m->piston.clearance_m;
            } else {
                *yr = kind == BODY_SLIPPER ? nu->h_slipper0_m : nu->h_block0_m;
                *ar = nu->film_tol * *yr;
            }
        }
    }
    o->ark = ERKStepCreate(rhs, 0.0, o->y, o->sctx);
    if (!o->ark || ERKStepSetUserData(o->ark, c) ||
        ERKStepSetTableNum(o->ark, ARKODE_HEUN_EULER_2_1_2) ||
        ERKStepWFtolerances(o->ark, weights) ||
        ERKStepSetInitStep(o->ark, c->step.dt) ||
        ERKStepSetMaxStep(o->ark, c->step.dt) ||
        ERKStepSetMaxNumSteps(o->ark, 20000) ||
        ERKStepSetErrHandlerFn(o->ark, ark_err, c)) {
        snprintf(msg, msz, "ARKODE: cannot set up the position integrator");
        return SOLVER_ENOMEM;
    }
    return SOLVER_OK;
}

static int cyc_init(struct cyc *c, char *msg, size_t msz)
{
    const struct cycle_machine *m = c->m;
    const struct cycle_numerics *nu = c->nu;
    struct chamber_config cc;
    int rc;

    if (kinematics_init(&c->kin, m->z, m->R_B_m, m->beta_max_rad,
                        c->op->fraction, c->op->omega_rad_s,
                        m->piston.diameter_m, m->V_dead_m3)) {
        snprintf(msg, msz, "kinematics: invalid machine");
        return SOLVER_EINVAL;
    }
    c->loads.m = m;
    c->loads.kin = &c->kin;
    c->loads.omega_rad_s = c->op->omega_rad_s;
    c->loads.p_case_Pa = c->op->p_case_Pa;
    c->z = m->z;
    c->np = nu->full ? m->z : 1;
    c->n = (int)lround(TWO_PI / nu->step_rad);
    c->step.dt = (TWO_PI / c->n) / c->op->omega_rad_s;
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
    if (!c->ch) {
        snprintf(msg, msz,
                 "chamber model: invalid configuration or out of memory");
        return SOLVER_ENOMEM;
    }
    rc = create_bodies(c, msg, msz);
    if (rc == SOLVER_OK)
        rc = cycle__record_init(c);
    if (rc == SOLVER_OK)
        rc = create_ode(c, msg, msz);
    if (rc == SOLVER_OK)
        rc = cycle__guess_init(c);
    if (rc == SOLVER_ENOMEM && !msg[0])
        snprintf(msg, msz, "out of memory setting up the cycle");
    cycle__settle_init(c);
    return rc;
}

/* Leakage out of each chamber: its piston gap, its slipper's orifice, its
 * bore's kidney into the block gap. */
static void set_leakage(struct cyc *c, double phi)
{
    const struct body *blk = cycle__block(c);
    double Q[CHAMBER_MAX];
    int i;

    for (i = 0; i < c->z; i++) {
        double th = phi + TWO_PI * i / c->z, qk, qg;

        if (c->nu->full || i == 0) {
            const struct body *p = cycle__piston(c, i);
            const struct body *s = cycle__slipper(c, i);

            qk = p->solved ? p->res.piston.Q_chamber_m3_s : 0.0;
            qg = s->solved ? s->res.slipper.Q_orifice_m3_s : 0.0;
        } else {
            qk = cycle__history(c, H_Q_K, th);
            qg = cycle__history(c, H_Q_G, th);
        }
        Q[i] = qk + qg + (blk->solved ? blk->res.block.Q_bore_m3_s[i] : 0.0);
    }
    chamber_set_leakage(c->ch, Q);
}

/* One output step from t: chamber pressures, positions, the gaps at its
 * end (the fast step's own balance, or one after a careful step), the
 * record. */
static int step(struct cyc *c, double *t, char *msg, size_t msz)
{
    struct cycle_step *s = &c->step;
    double t1 = *t + s->dt, t0w, *y = N_VGetArrayPointer(c->ode.y);
    int rc, ended;

    /* 1. chamber pressures over the step */
    s->t0 = *t;
    memcpy(s->p0, s->p1, sizeof(s->p0));
    s->php0 = s->php1;
    set_leakage(c, cycle__phi(c, *t));
    t0w = now();
    rc = chamber_advance(c->ch, t1, s->p1, &s->php1);
    c->cost.wall[3] += now() - t0w;
    if (rc) {
        snprintf(msg, msz,
                 "chamber pressures, revolution %d, shaft angle %.2f deg: %s",
                 c->rev, cycle__wrap(cycle__phi(c, *t)) * 180.0 / M_PI,
                 chamber_errmsg(c->ch));
        return rc;
    }
    /* 2. positions over the step; 3. every gap at its end: the fast
     * step's balance, or one after the careful step */
    rc = c->nu->stepping == CYCLE_STEPPING_FAST
             ? cycle__fast_positions(c, *t, t1)
             : 1;
    ended = rc == 0;
    if (rc == 1)
        rc = cycle__careful_positions(c, *t, t1, msg, msz);
    else if (rc)
        snprintf(msg, msz, "%s", c->msg);
    if (rc) {
        c->ode.nfrozen = 0;
        return rc;
    }
    *t = t1;
    if (!ended) {
        if (c->nu->stepping == CYCLE_STEPPING_FAST)
            c->guess.at = CYCLE_GUESS_END;
        rc = c->ode.nfrozen ? cycle__careful_end(c, *t, y)
                            : cycle__evaluate(c, *t, y);
        c->guess.at = CYCLE_GUESS_NONE;
        if (rc) {
            snprintf(msg, msz, "%s", c->msg);
            return rc;
        }
    }
    rc = cycle__record_step(c, *t, y);
    if (rc)
        snprintf(msg, msz, "out of memory recording the results");
    else
        cycle__settle_sample(c);
    return rc;
}

/* Each chamber starts at the pressure of the port it is open to; the
 * bodies are solved at t = 0. */
static int start(struct cyc *c, char *msg, size_t msz)
{
    int i, rc;

    for (i = 0; i < c->z; i++) {
        double Ahp, Alp;

        valve_plate_areas(&c->m->vp, cycle__wrap(TWO_PI * i / c->z), &Ahp,
                          &Alp);
        c->step.p0[i] = c->step.p1[i] =
            Ahp > Alp ? c->op->p_high_Pa : c->op->p_low_Pa;
    }
    c->step.php0 = c->step.php1 = c->op->p_high_Pa;
    rc = chamber_reset(c->ch, 0.0, c->step.p0, c->step.php0);
    if (rc) {
        snprintf(msg, msz, "chamber pressures: %s", chamber_errmsg(c->ch));
        return rc;
    }
    c->rev = 1;
    c->step.t0 = 0.0;
    rc = cycle__evaluate(c, 0.0, N_VGetArrayPointer(c->ode.y));
    if (rc)
        snprintf(msg, msz, "%s", c->msg);
    return rc;
}

/* The cost counters into the summary. */
static void report_cost(struct cyc *c, struct cycle_summary *s)
{
    long steps = 0, nrhs = 0, csteps = 0, dummy;
    int q;

    ERKStepGetNumSteps(c->ode.ark, &steps);
    ERKStepGetNumRhsEvals(c->ode.ark, &nrhs);
    chamber_get_stats(c->ch, &csteps, &dummy, &dummy, &dummy);
    s->ode_steps = c->ode.steps + steps;
    s->ode_rhs = c->ode.rhs + nrhs;
    s->careful_steps = c->ode.careful;
    s->chamber_steps = csteps;
    for (q = 0; q < 3; q++) {
        s->gap_solves[q] = c->cost.solves[q];
        s->newton_iterations[q] = c->cost.newton[q];
        s->deflection_solves[q] = 0;
    }
    for (q = 0; q < c->nbody; q++)
        s->deflection_solves[c->body[q]->kind] += c->body[q]->film_solves;
    for (q = 0; q < 4; q++)
        s->wall_s[q] = c->cost.wall[q];
    memset(s->linear, 0, sizeof(s->linear));
    for (q = 0; q < c->nbody; q++)
        film_linear_stats(body_film(c->body[q]), &s->linear[c->body[q]->kind]);
}

int cycle_run(const struct cycle_machine *m, const struct cycle_operating *op,
              const struct fluid *fl, const struct cycle_numerics *nu,
              cycle_progress_fn progress, void *ctx, struct cycle_result *res,
              char *msg, size_t msz)
{
    struct cyc c;
    double t = 0.0, t_start = now(), step_values[CS_COUNT];
    int rc, q;

    memset(res, 0, sizeof(*res));
    memset(&c, 0, sizeof(c));
    if (msz)
        msg[0] = '\0';
    c.m = m;
    c.op = op;
    c.fl = fl;
    c.nu = nu;
    rc = cyc_init(&c, msg, msz);
    if (rc == SOLVER_OK)
        rc = start(&c, msg, msz);
    for (c.rev = 1; rc == SOLVER_OK; c.rev++) {
        for (c.k = 0; c.k < c.n; c.k++) {
            struct cycle_progress pg;

            rc = step(&c, &t, msg, msz);
            if (rc)
                goto out;
            for (q = 0; q < CS_COUNT; q++)
                step_values[q] = c.rec.ser[0][q][c.k];
            pg.values = step_values;
            pg.revolution = c.rev;
            pg.phi_deg = 360.0 * (c.k + 1) / c.n;
            pg.fraction = cycle__settle_progress(&c, (c.k + 1.0) / c.n);
            pg.residual = c.set.resid;
            if (progress && progress(ctx, &pg)) {
                snprintf(msg, msz, "stopped at revolution %d, %.1f deg", c.rev,
                         pg.phi_deg);
                rc = SOLVER_ESTOPPED;
                goto out;
            }
        }
        cycle__record_finish(&c);
        rc = cycle__settle_revolution(&c, msg, msz);
        if (rc == 1)
            break;
        if (rc)
            goto out;
        cycle__record_rotate(&c);
        rc = cycle__settle_next(&c, t, msg, msz);
    }
    if (rc < 0)
        goto out;
    /* success: sum up, then hand the last revolution over */
    cycle__summarize(&c, res);
    cycle__record_take(&c, res);
    res->sum.periodic_residual = c.set.resid;
    res->sum.revolutions = c.rev;
    res->sum.steps = c.rev * c.n;
    report_cost(&c, &res->sum);
    res->sum.wall_total_s = now() - t_start;
    rc = SOLVER_OK;
out:
    cyc_free(&c);
    if (rc)
        cycle_result_free(res);
    return rc;
}
