/*
 * cycle_positions.c: the bodies' positions over one output step (cycle.h,
 * numerics.stepping): the fast stepping's one Heun step under ARKODE's
 * error test, and ARKODE's own careful steps, restarted where a
 * right-hand side failed. The driver (cycle.c) calls them a step.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <arkode/arkode_erkstep.h>

#include "cycle_int.h"
#include "errors.h"

/* Whether body ib's balance at the fast step's second stage (the Euler
 * positions y0 + dt f0) is not its balance at Heun's positions y to the
 * Newton tolerance for want of a solve: a load that depends on the
 * positions alone and moves with them faster than a film does (the
 * retainer's stop, 1e8 N/m against the 1e-3 of the error test; the
 * contact of parts at the floor), so the film's share of the balance
 * moves with it. */
static int end_moves(const struct cyc *c, int ib, double dt, const double *y)
{
    const struct cycle_ode *o = &c->ode;
    const struct body *b = c->body[ib];
    double fc[BODY_MAX_DOF], ys[3], Fs[3], Fy[3];
    int k, off = c->off[ib];

    body_contact(b, fc);
    for (k = 0; k < b->n_dof; k++)
        if (fc[k] != 0.0)
            return 1;
    if (b->kind != BODY_SLIPPER)
        return 0;
    for (k = 0; k < 3; k++)
        ys[k] = o->y0[off + k] + dt * o->f0[off + k];
    cycle_loads_retainer(c->m, ys, Fs);
    cycle_loads_retainer(c->m, y + off, Fy);
    for (k = 0; k < 3; k++)
        Fy[k] -= Fs[k];
    return motion_residual(b, Fy, c->F_ext[ib]) > c->mo.tol;
}

/* The fast step's end after its test passed: the bodies whose balance at
 * the second stage is not theirs at y (end_moves()) are solved again
 * there, the others keep the stage's; then the films' temperature fields
 * take their step and the balances join the guesses' history. */
static int fast_end(struct cyc *c, double t1, double dt, double *y)
{
    struct cycle_ode *o = &c->ode;
    size_t nv = (size_t)N_VGetLength(o->y);
    int ib, rc = SOLVER_OK, redo = 0;

    for (ib = 0; ib < c->nbody; ib++) {
        o->frozen[ib] = !end_moves(c, ib, dt, y);
        redo += !o->frozen[ib];
    }
    memcpy(o->slope, o->fs, nv * sizeof(double));
    memcpy(o->cache_ydot, o->fs, nv * sizeof(double));
    if (redo) {
        o->nfrozen = c->nbody - redo;
        c->guess.at = CYCLE_GUESS_END;
        rc = cycle__balance_all(c, t1, y, o->cache_ydot, CYCLE_CONFIRM);
        c->guess.at = CYCLE_GUESS_NONE;
        o->nfrozen = 0;
    } else {
        cycle__guess_commit(c);
    }
    if (rc == SOLVER_OK)
        rc = cycle__temperatures(c, t1);
    if (rc)
        return rc;
    o->cache_ok = 1;
    o->cache_t = t1;
    memcpy(o->cache_y, y, nv * sizeof(double));
    return SOLVER_OK;
}

/* The fast stepping's positions over the output step [t0, t1] (cycle.h):
 * one Heun step of the whole output step from the balance at t0 (the last
 * step's end, cached), its second stage at the Euler positions
 * y0 + dt f0, accepted when the embedded error estimate dt/2 |f_s - f0|
 * is within the tolerances in ARKODE's own norm (root mean square,
 * weights CYCLE_RTOL |y| + atol): ARKODE's test for the same pair,
 * without the shortened steps its controller takes when an estimate
 * comes near the tolerance. The second stage is the step's only
 * balance: solved in full (every prediction confirmed), it is the step's
 * end, recorded, and its slope f_s starts the next step (Heun in PEC
 * form: predict, evaluate, correct, with no second evaluation at the
 * corrected positions). Its positions are those of the step's end within
 * the estimate the test just passed (y1 - ys = dt/2 (f_s - f0)), and a
 * second balance at Heun's positions cost a full solve a body for that
 * difference. Returns 0 (y at t1, the bodies solved at the step's end, the
 * films' temperature fields stepped), 1 when the step does not hold (too
 * large an estimate, a balance that failed) with y back at t0 for the
 * careful step, or a SOLVER_E code with the reason in c->msg. */
int cycle__fast_positions(struct cyc *c, double t0, double t1)
{
    struct cycle_ode *o = &c->ode;
    size_t nv = (size_t)N_VGetLength(o->y), k;
    double *y = N_VGetArrayPointer(o->y), *atol = N_VGetArrayPointer(o->atol);
    double dt = t1 - t0, e2 = 0.0;
    int rc, ib;

    o->nfrozen = 0;
    if (!o->cache_ok || o->cache_t != t0 ||
        memcmp(y, o->cache_y, nv * sizeof(double)) != 0)
        return 1;
    memcpy(o->y0, y, nv * sizeof(double));
    memcpy(o->f0, o->cache_ydot, nv * sizeof(double));
    for (k = 0; k < nv; k++)
        y[k] = o->y0[k] + dt * o->f0[k];
    c->guess.at = CYCLE_GUESS_STAGE;
    rc = cycle__balance_all(c, t1, y, o->fs, CYCLE_CONFIRM);
    c->guess.at = CYCLE_GUESS_NONE;
    o->rhs++;
    if (rc == SOLVER_ENOMEM)
        return rc;
    for (ib = 0; !rc && ib < c->nbody; ib++) {
        double eb = 0.0;
        size_t k1 = (size_t)(c->off[ib] + c->body[ib]->n_dof);

        for (k = (size_t)c->off[ib]; k < k1; k++) {
            double yk = o->y0[k] + 0.5 * dt * (o->f0[k] + o->fs[k]);
            double e = 0.5 * dt * (o->fs[k] - o->f0[k]) /
                       (CYCLE_RTOL * fabs(yk) + atol[k]);

            y[k] = yk;
            o->slope[k] = 0.5 * (o->f0[k] + o->fs[k]);
            eb += e * e;
        }
        o->frozen[ib] = eb / c->body[ib]->n_dof <= 1.0;
        e2 += eb;
    }
    if (rc || !(sqrt(e2 / (double)nv) <= 1.0)) {
        /* ARKODE takes the step again; the bodies whose own error
         * passed keep the fast step's slope there (their balances at its
         * stages would only be interpolated: the bodies couple through
         * their last solves' results, one evaluation behind) */
        o->nfrozen = 0;
        for (ib = 0; !rc && ib < c->nbody; ib++)
            o->nfrozen += o->frozen[ib];
        if (o->nfrozen) {
            /* ARKODE restarts at t0 with the slopes; after one of its
             * own steps, on the step it last took */
            o->keep_h = !o->stale;
            o->stale = 1;
        }
        memcpy(y, o->y0, nv * sizeof(double));
        return 1;
    }
    o->steps++;
    o->stale = 1;
    return fast_end(c, t1, dt, y);
}

/* The end of an output step the fast stepping gave to ARKODE for the
 * bodies whose own error failed (cycle__fast_positions()): the others
 * moved on the fast step's slope to Heun's positions and keep their
 * balance at its second stage, as a fast step's end does (fast_end()),
 * unless it moves there (end_moves()); the rest are solved at y, and the
 * films' temperature fields take their step. Returns 0 or a SOLVER_E
 * code with the reason in c->msg. */
int cycle__careful_end(struct cyc *c, double t1, const double *y)
{
    struct cycle_ode *o = &c->ode;
    double dt = t1 - c->step.t0;
    int ib, rc;

    o->nfrozen = 0;
    for (ib = 0; ib < c->nbody; ib++) {
        o->frozen[ib] = o->frozen[ib] && !end_moves(c, ib, dt, y);
        o->nfrozen += o->frozen[ib];
    }
    /* ARKODE is done with the Heun slope: the kept bodies start the next
     * step from their stage's, as after a fast step (fast_end()) */
    memcpy(o->slope, o->fs, (size_t)N_VGetLength(o->y) * sizeof(double));
    rc = cycle__evaluate(c, t1, y);
    o->nfrozen = 0;
    return rc;
}

/* A failed right-hand side that a shorter step may avoid. */
static int recoverable(const struct cyc *c)
{
    return c->ode.failed && c->ode.failed != SOLVER_ENOMEM &&
           c->ode.failed != SOLVER_ELIFTOFF;
}

/* The careful positions over [t0, t1]: ARKODE with its error control,
 * restarted at t0 after fast steps, and from where it stopped on a
 * shorter step when a right-hand side failed (CYCLE_RHS_RETRIES times). */
int cycle__careful_positions(struct cyc *c, double t0, double t1, char *msg,
                             size_t msz)
{
    double tret, h0 = 0.0;
    int rc, tries;

    if (c->ode.stale) {
        if (c->ode.keep_h)
            ERKStepGetLastStep(c->ode.ark, &h0);
        c->ode.keep_h = 0;
        rc = cycle__restart(c, t0);
        if (rc) {
            snprintf(msg, msz, "ARKODE: cannot restart the positions");
            return rc;
        }
        c->ode.stale = 0;
        if (h0 > 0.0 && ERKStepSetInitStep(c->ode.ark, h0))
            return SOLVER_ENOMEM;
    }
    if (c->nu->stepping == CYCLE_STEPPING_FAST)
        c->ode.careful++;
    if (ERKStepSetStopTime(c->ode.ark, t1))
        return SOLVER_EINVAL;
    rc = ERKStepEvolve(c->ode.ark, t1, c->ode.y, &tret, ARK_NORMAL);
    if (h0 > 0.0)
        ERKStepSetInitStep(c->ode.ark, c->step.dt);
    for (tries = 0; rc < 0 && tries < CYCLE_RHS_RETRIES && recoverable(c);
         tries++) {
        double h = 0.0;

        /* ERKStep stops at a right-hand side that failed (a balance
         * without a solution at a stage's positions): go on from where it
         * got, on a shorter first step */
        ERKStepGetCurrentStep(c->ode.ark, &h);
        if (!(tret < t1))
            break; /* it failed at t1 itself: no shorter step avoids that */
        if (cycle__restart(c, tret) ||
            ERKStepSetInitStep(c->ode.ark, 0.25 * h) ||
            ERKStepSetStopTime(c->ode.ark, t1))
            return SOLVER_ENOMEM;
        c->ode.failed = 0;
        rc = ERKStepEvolve(c->ode.ark, t1, c->ode.y, &tret, ARK_NORMAL);
        ERKStepSetInitStep(c->ode.ark, c->step.dt);
    }
    if (rc < 0) {
        if (c->ode.failed)
            snprintf(msg, msz, "%s", c->msg);
        else
            snprintf(msg, msz,
                     "position integrator failed at revolution %d, shaft "
                     "angle %.2f deg (ARKODE flag %d: %.200s)",
                     c->rev, cycle__wrap(cycle__phi(c, t0)) * 180.0 / M_PI, rc,
                     c->ode.ark_msg);
        return c->ode.failed ? c->ode.failed : SOLVER_ENOCONV;
    }
    return SOLVER_OK;
}
