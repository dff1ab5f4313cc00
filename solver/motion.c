/*
 * motion.c: damped Newton on the squeeze velocities of one body (see
 * motion.h).
 *
 * Every iterate needs the film force at trial squeeze velocities dq. A
 * real gap solve gives it, and with it a base: for the cavitation state and
 * temperature of that solve the film's reduced pressure is exactly linear
 * in dq (film_predict()), so the force and its Jacobian at any other dq
 * follow from the base without a new solve, for as long as the cavitation
 * state holds there. Only when it does not is the gap solved again. A
 * converged dq that was only predicted is confirmed by a real solve when
 * asked (the result's flows and friction are then those of the solution).
 * One iteration serves the three bodies through body.h.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dense.h"
#include "errors.h"
#include "motion.h"

#define MOTION_MAX_DOF BODY_MAX_DOF

void motion_options_default(struct motion_options *o)
{
    o->tol = 1e-6;
    o->max_iter = 30;
    o->max_halvings = 12;
    o->confirm = 1;
}

/* The iteration's view of a body: the body, what it is solved with, and
 * the squeeze velocities of its last real solve (the base of
 * film_predict()). */
struct iter {
    struct body *b;
    const struct fluid *fl;
    const struct film_options *o;
    double base[MOTION_MAX_DOF];
};

/* Largest component of f (moments divided by the body's length) relative
 * to the largest of the load F_ext, plus 1 N. A fixed scale keeps the
 * measure a merit function: with the film force in the scale, a trial
 * whose film force is far too large would look as good as any other. */
static double scaled_norm(const struct body *b, const double *f,
                          const double *F_ext)
{
    double r = 0.0, s = 1.0;
    int i;

    for (i = 0; i < b->n_dof; i++)
        s = fmax(s, fabs(F_ext[i]) / b->unit[i] + 1.0);
    for (i = 0; i < b->n_dof; i++)
        r = fmax(r, fabs(f[i]) / b->unit[i] / s);
    return r;
}

double motion_residual(const struct body *b, const double *f,
                       const double *F_ext)
{
    return scaled_norm(b, f, F_ext);
}

/* A real solve at dq, which becomes the base; confirm: one that confirms
 * a prediction from the base, without the unit responses
 * (body_confirm()), so the new base has nothing to predict from until the
 * next real solve. */
static int solve_at(struct iter *it, const double *dq, int confirm,
                    struct motion_stats *st)
{
    struct body *b = it->b;
    int rc;

    memcpy(body_velocity(b), dq, (size_t)b->n_dof * sizeof(double));
    rc =
        confirm ? body_confirm(b, it->fl, it->o) : body_solve(b, it->fl, it->o);
    st->solves++;
    if (rc == 0)
        memcpy(it->base, dq, (size_t)b->n_dof * sizeof(double));
    return rc;
}

/* Film + contact force and Jacobian at dq: predicted from the base when
 * its cavitation state holds there, else solved. Returns 0 or the gap's
 * error. */
static int evaluate(struct iter *it, const double *dq, double *force,
                    double *jac, struct motion_stats *st, int *predicted)
{
    struct body *b = it->b;
    struct film *f = body_film_mut(b);
    double ddq[MOTION_MAX_DOF], fc[MOTION_MAX_DOF];
    int i, k, same = 1, rc, n = b->n_dof;

    *predicted = 0;
    for (i = 0; i < n; i++) {
        ddq[i] = dq[i] - it->base[i];
        same &= ddq[i] == 0.0;
    }
    if (!same && film_predict(f, ddq)) {
        double col[MOTION_MAX_DOF];

        body_integrate(b, f->pv, f->pv_lump, force);
        body_contact(b, fc);
        for (i = 0; i < n; i++)
            force[i] += fc[i];
        for (k = 0; k < n; k++) {
            body_integrate(b, f->uv + (size_t)k * f->n, f->uv_lump[k], col);
            for (i = 0; i < n; i++)
                jac[i * n + k] = col[i];
        }
        st->predictions++;
        *predicted = 1;
        return SOLVER_OK;
    }
    if (!same) {
        rc = solve_at(it, dq, 0, st);
        if (rc)
            return rc;
    }
    body_force(b, force, jac);
    return SOLVER_OK;
}

static int newton(struct iter *itr, const double *F_ext, double *dq,
                  const struct motion_options *mo, struct motion_stats *st,
                  char *msg, size_t msz)
{
    const struct body *b = itr->b;
    double force[MOTION_MAX_DOF], jac[MOTION_MAX_DOF * MOTION_MAX_DOF];
    int piv[MOTION_MAX_DOF];
    double f[MOTION_MAX_DOF], step[MOTION_MAX_DOF], trial[MOTION_MAX_DOF];
    double norm = INFINITY, tnorm = INFINITY;
    int n = b->n_dof, i, it, rc, j0, predicted = 0, rebased = 0;

    memset(st, 0, sizeof(*st));
    rc = solve_at(itr, dq, 0, st);
    if (rc == 0)
        rc = evaluate(itr, dq, force, jac, st, &predicted);
    /* a first guess (the last step's velocities) whose film has no
     * solution here: start closer to rest */
    for (j0 = 0; rc && rc != SOLVER_ENOMEM && j0 < 4; j0++) {
        for (i = 0; i < n; i++)
            dq[i] = j0 < 3 ? 0.25 * dq[i] : 0.0;
        rc = solve_at(itr, dq, 0, st);
        if (rc == 0)
            rc = evaluate(itr, dq, force, jac, st, &predicted);
    }
    if (rc) {
        st->gap_failed = 1;
        return rc;
    }
    for (i = 0; i < n; i++)
        f[i] = force[i] + F_ext[i];
    norm = scaled_norm(b, f, F_ext);
    for (it = 0; it < mo->max_iter; it++) {
        double lambda = 1.0;
        int j;

        if (norm <= mo->tol) {
            int at_base = 1;

            for (i = 0; i < n; i++)
                at_base &= dq[i] == itr->base[i];
            if (at_base || !mo->confirm)
                break;
            /* converged on a prediction: confirm by a real solve */
            rc = solve_at(itr, dq, 1, st);
            if (rc == 0)
                rc = evaluate(itr, dq, force, jac, st, &predicted);
            if (rc) {
                st->gap_failed = 1;
                return rc;
            }
            for (i = 0; i < n; i++)
                f[i] = force[i] + F_ext[i];
            norm = scaled_norm(b, f, F_ext);
            if (norm <= mo->tol)
                break;
        }
        for (i = 0; i < n; i++)
            step[i] = -f[i];
        if (dense_lu(n, n, jac, piv, 0.0)) {
            snprintf(msg, msz,
                     "force balance: the film's Jacobian is singular "
                     "(iteration %d)",
                     it + 1);
            return SOLVER_ESINGULAR;
        }
        dense_lu_solve(n, n, jac, piv, step);
        for (j = 0; j <= mo->max_halvings; j++, lambda *= 0.5) {
            for (i = 0; i < n; i++)
                trial[i] = dq[i] + lambda * step[i];
            rc = evaluate(itr, trial, force, jac, st, &predicted);
            if (rc == SOLVER_ENOMEM) {
                st->gap_failed = 1;
                return rc;
            }
            if (rc == 0) {
                for (i = 0; i < n; i++)
                    f[i] = force[i] + F_ext[i];
                tnorm = scaled_norm(b, f, F_ext);
                if (tnorm < norm || tnorm <= mo->tol)
                    break;
            }
            /* a worse trial, or one whose film has no solution (a squeeze
             * so fast that the piezoviscous film runs away): go back
             * towards the last good point (eq. 30) */
            st->halvings++;
        }
        if (rc == 0 && !(tnorm < norm) && tnorm > mo->tol && rebased < 2) {
            int at_base = 1;

            /* No trial along the step is better: the point or its
             * Jacobian may be a prediction whose cavitation state is
             * about to change. Solve the gap at the point itself and go
             * on from there; if that stalls too, start once more from
             * rest (the last step's velocities may have led the iteration
             * into a valley of a cavitating film). */
            for (i = 0; i < n; i++)
                at_base &= dq[i] == itr->base[i];
            if (at_base || rebased == 1) {
                for (i = 0; i < n; i++)
                    dq[i] = 0.0;
                rebased = 2;
            } else {
                rebased = 1;
            }
            rc = solve_at(itr, dq, 0, st);
            if (rc == 0)
                rc = evaluate(itr, dq, force, jac, st, &predicted);
            if (rc) {
                st->gap_failed = 1;
                return rc;
            }
            for (i = 0; i < n; i++)
                f[i] = force[i] + F_ext[i];
            norm = scaled_norm(b, f, F_ext);
            st->iterations++;
            continue;
        }
        if (rc || (!(tnorm < norm) && tnorm > mo->tol)) {
            if (rc) {
                st->gap_failed = 1;
                return rc;
            }
            snprintf(msg, msz,
                     "force balance: Newton stalled at residual %.3g "
                     "(iteration %d, %d halvings)",
                     norm, it + 1, mo->max_halvings);
            return SOLVER_ENOCONV;
        }
        memcpy(dq, trial, (size_t)n * sizeof(double));
        norm = tnorm;
        rebased = 0;
        st->iterations++;
    }
    st->residual = norm;
    if (norm > mo->tol) {
        snprintf(msg, msz,
                 "force balance did not converge in %d Newton iterations "
                 "(residual %.3g, tolerance %.3g)",
                 mo->max_iter, norm, mo->tol);
        return SOLVER_ENOCONV;
    }
    /* without confirmation the result is the last real solve's; the
     * caller wants the squeeze velocities */
    return SOLVER_OK;
}

int motion_solve(struct body *b, const double *F_ext, const struct fluid *fl,
                 const struct film_options *o, const struct motion_options *mo,
                 struct motion_stats *stats, char *msg, size_t msz)
{
    struct iter it = {b, fl, o, {0}};
    double dq[MOTION_MAX_DOF];
    int rc;

    memcpy(dq, body_velocity(b), (size_t)b->n_dof * sizeof(double));
    rc = newton(&it, F_ext, dq, mo, stats, msg, msz);
    memcpy(body_velocity(b), dq, (size_t)b->n_dof * sizeof(double));
    if (rc && stats->gap_failed)
        snprintf(msg, msz, "%s", body_errmsg(b));
    return rc;
}
