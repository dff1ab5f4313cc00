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
 * One generic iteration serves the three bodies through a small table of
 * body operations.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "errors.h"
#include "motion.h"

#define MOTION_MAX_DOF 4

void motion_options_default(struct motion_options *o)
{
    o->tol = 1e-6;
    o->max_iter = 30;
    o->max_halvings = 12;
    o->confirm = 1;
}

/* What the iteration needs of a body. */
struct body {
    int n;
    double unit[MOTION_MAX_DOF]; /* 1 for forces, the length for moments */
    /* solves the gap at squeeze velocities dq; 0 or a SOLVER_E code */
    int (*solve)(struct body *b, const double *dq);
    /* film + contact force and Jacobian of the last solve */
    void (*result)(const struct body *b, double *force, double *jac);
    /* the force of a pressure field (land, pocket) */
    void (*integrate)(const struct body *b, const double *p, double p_lump,
                      double *out);
    /* the contact force of the last solve (it depends on position only) */
    void (*contact)(const struct body *b, double *fc);
    struct film *film;
    void *gap, *state, *res;
    const struct fluid *fl;
    const struct film_options *o;
    double base[MOTION_MAX_DOF]; /* squeeze velocities of the last solve */
};

/* Solves A x = b for n <= 4 by Gaussian elimination with partial pivoting
 * (A and b overwritten). Returns 0, or -1 for a singular A. */
static int dense_solve(int n, double *A, double *b)
{
    int i, j, k;

    for (k = 0; k < n; k++) {
        int piv = k;
        double big = fabs(A[k * n + k]), t;

        for (i = k + 1; i < n; i++)
            if (fabs(A[i * n + k]) > big) {
                big = fabs(A[i * n + k]);
                piv = i;
            }
        if (!(big > 0.0) || !isfinite(big))
            return -1;
        if (piv != k) {
            for (j = 0; j < n; j++) {
                t = A[k * n + j];
                A[k * n + j] = A[piv * n + j];
                A[piv * n + j] = t;
            }
            t = b[k];
            b[k] = b[piv];
            b[piv] = t;
        }
        for (i = k + 1; i < n; i++) {
            double m = A[i * n + k] / A[k * n + k];

            for (j = k; j < n; j++)
                A[i * n + j] -= m * A[k * n + j];
            b[i] -= m * b[k];
        }
    }
    for (i = n - 1; i >= 0; i--) {
        for (j = i + 1; j < n; j++)
            b[i] -= A[i * n + j] * b[j];
        b[i] /= A[i * n + i];
    }
    return 0;
}

/* Largest component of f (moments divided by the body's length) relative
 * to the largest of the load F_ext, plus 1 N. A fixed scale keeps the
 * measure a merit function: with the film force in the scale, a trial
 * whose film force is far too large would look as good as any other. */
static double scaled_norm(const struct body *b, const double *f,
                          const double *F_ext)
{
    double r = 0.0, s = 1.0;
    int i;

    for (i = 0; i < b->n; i++)
        s = fmax(s, fabs(F_ext[i]) / b->unit[i] + 1.0);
    for (i = 0; i < b->n; i++)
        r = fmax(r, fabs(f[i]) / b->unit[i] / s);
    return r;
}

/* A real solve at dq, which becomes the base. */
static int solve_at(struct body *b, const double *dq, struct motion_stats *st)
{
    int rc = b->solve(b, dq);

    st->solves++;
    if (rc == 0)
        memcpy(b->base, dq, (size_t)b->n * sizeof(double));
    return rc;
}

/* Film + contact force and Jacobian at dq: predicted from the base when
 * its cavitation state holds there, else solved. Returns 0 or the gap's
 * error. */
static int evaluate(struct body *b, const double *dq, double *force,
                    double *jac, struct motion_stats *st, int *predicted)
{
    double ddq[MOTION_MAX_DOF], fc[MOTION_MAX_DOF];
    int i, k, same = 1, rc;

    *predicted = 0;
    for (i = 0; i < b->n; i++) {
        ddq[i] = dq[i] - b->base[i];
        same &= ddq[i] == 0.0;
    }
    if (!same && film_predict(b->film, ddq)) {
        double col[MOTION_MAX_DOF];

        b->integrate(b, b->film->pv, b->film->pv_lump, force);
        b->contact(b, fc);
        for (i = 0; i < b->n; i++)
            force[i] += fc[i];
        for (k = 0; k < b->n; k++) {
            b->integrate(b, b->film->uv + (size_t)k * b->film->n,
                         b->film->uv_lump[k], col);
            for (i = 0; i < b->n; i++)
                jac[i * b->n + k] = col[i];
        }
        st->predictions++;
        *predicted = 1;
        return SOLVER_OK;
    }
    if (!same) {
        rc = solve_at(b, dq, st);
        if (rc)
            return rc;
    }
    b->result(b, force, jac);
    return SOLVER_OK;
}

static int newton(struct body *b, const double *F_ext, double *dq,
                  const struct motion_options *mo, struct motion_stats *st,
                  char *msg, size_t msz)
{
    double force[MOTION_MAX_DOF], jac[MOTION_MAX_DOF * MOTION_MAX_DOF];
    double f[MOTION_MAX_DOF], step[MOTION_MAX_DOF], trial[MOTION_MAX_DOF];
    double norm = INFINITY, tnorm = INFINITY;
    int n = b->n, i, it, rc, j0, predicted = 0;

    memset(st, 0, sizeof(*st));
    rc = solve_at(b, dq, st);
    if (rc == 0)
        rc = evaluate(b, dq, force, jac, st, &predicted);
    /* a first guess (the last step's velocities) whose film has no
     * solution here: start closer to rest */
    for (j0 = 0; rc && rc != SOLVER_ENOMEM && j0 < 4; j0++) {
        for (i = 0; i < n; i++)
            dq[i] = j0 < 3 ? 0.25 * dq[i] : 0.0;
        rc = solve_at(b, dq, st);
        if (rc == 0)
            rc = evaluate(b, dq, force, jac, st, &predicted);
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
                at_base &= dq[i] == b->base[i];
            if (at_base || !mo->confirm)
                break;
            /* converged on a prediction: confirm by a real solve */
            rc = solve_at(b, dq, st);
            if (rc == 0)
                rc = evaluate(b, dq, force, jac, st, &predicted);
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
        if (dense_solve(n, jac, step)) {
            snprintf(msg, msz,
                     "force balance: the film's Jacobian is singular "
                     "(iteration %d)",
                     it + 1);
            return SOLVER_ESINGULAR;
        }
        for (j = 0; j <= mo->max_halvings; j++, lambda *= 0.5) {
            for (i = 0; i < n; i++)
                trial[i] = dq[i] + lambda * step[i];
            rc = evaluate(b, trial, force, jac, st, &predicted);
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

/* ---- the three bodies -------------------------------------------------- */

static int piston_solve(struct body *b, const double *dq)
{
    struct piston_state *st = b->state;

    memcpy(st->de_m_s, dq, 4 * sizeof(double));
    return piston_gap_solve(b->gap, st, b->fl, b->o, b->res);
}

static void piston_result(const struct body *b, double *force, double *jac)
{
    const struct piston_result *r = b->res;
    int i, k;

    force[0] = r->F_x_N + r->Fc_x_N;
    force[1] = r->F_y_N + r->Fc_y_N;
    force[2] = r->M_x_Nm + r->Mc_x_Nm;
    force[3] = r->M_y_Nm + r->Mc_y_Nm;
    for (i = 0; i < 4; i++)
        for (k = 0; k < 4; k++)
            jac[i * 4 + k] = r->jac[i][k];
}

static void piston_integrate(const struct body *b, const double *p,
                             double p_lump, double *out)
{
    (void)p_lump;
    piston_gap_integrate(b->gap, p, out);
}

static void piston_contact(const struct body *b, double *fc)
{
    const struct piston_result *r = b->res;

    fc[0] = r->Fc_x_N;
    fc[1] = r->Fc_y_N;
    fc[2] = r->Mc_x_Nm;
    fc[3] = r->Mc_y_Nm;
}

int motion_piston(struct piston_gap *g, struct piston_state *st,
                  const double F_ext[4], const struct fluid *fl,
                  const struct film_options *o, const struct motion_options *mo,
                  struct piston_result *res, struct motion_stats *stats,
                  char *msg, size_t msz)
{
    const struct grid *gr = &piston_gap_film(g)->g;
    double L = gr->s_face[gr->nj], dq[4];
    struct body b = {4,
                     {1.0, 1.0, L, L},
                     piston_solve,
                     piston_result,
                     piston_integrate,
                     piston_contact,
                     piston_gap_film_mut(g),
                     g,
                     st,
                     res,
                     fl,
                     o,
                     {0}};
    int rc;

    memcpy(dq, st->de_m_s, sizeof(dq));
    rc = newton(&b, F_ext, dq, mo, stats, msg, msz);
    memcpy(st->de_m_s, dq, sizeof(dq));
    if (rc && stats->gap_failed)
        snprintf(msg, msz, "%s", piston_gap_errmsg(g));
    return rc;
}

static int slipper_solve(struct body *b, const double *dq)
{
    struct slipper_state *st = b->state;

    memcpy(st->dh_m_s, dq, 3 * sizeof(double));
    return slipper_gap_solve(b->gap, st, b->fl, b->o, b->res);
}

static void slipper_result(const struct body *b, double *force, double *jac)
{
    const struct slipper_result *r = b->res;
    int i, k;

    force[0] = r->F_z_N + r->Fc_z_N;
    force[1] = r->M_x_Nm + r->Mc_x_Nm;
    force[2] = r->M_y_Nm + r->Mc_y_Nm;
    for (i = 0; i < 3; i++)
        for (k = 0; k < 3; k++)
            jac[i * 3 + k] = r->jac[i][k];
}

static void slipper_integrate(const struct body *b, const double *p,
                              double p_lump, double *out)
{
    slipper_gap_integrate(b->gap, p, p_lump, out);
}

static void slipper_contact(const struct body *b, double *fc)
{
    const struct slipper_result *r = b->res;

    fc[0] = r->Fc_z_N;
    fc[1] = r->Mc_x_Nm;
    fc[2] = r->Mc_y_Nm;
}

int motion_slipper(struct slipper_gap *g, struct slipper_state *st,
                   const double F_ext[3], const struct fluid *fl,
                   const struct film_options *o,
                   const struct motion_options *mo, struct slipper_result *res,
                   struct motion_stats *stats, char *msg, size_t msz)
{
    const struct grid *gr = &slipper_gap_film(g)->g;
    double L = gr->s_face[gr->nj], dq[3];
    struct body b = {3,
                     {1.0, L, L},
                     slipper_solve,
                     slipper_result,
                     slipper_integrate,
                     slipper_contact,
                     slipper_gap_film_mut(g),
                     g,
                     st,
                     res,
                     fl,
                     o,
                     {0}};
    int rc;

    memcpy(dq, st->dh_m_s, sizeof(dq));
    rc = newton(&b, F_ext, dq, mo, stats, msg, msz);
    memcpy(st->dh_m_s, dq, sizeof(dq));
    if (rc && stats->gap_failed)
        snprintf(msg, msz, "%s", slipper_gap_errmsg(g));
    return rc;
}

static int block_solve(struct body *b, const double *dq)
{
    struct block_state *st = b->state;

    memcpy(st->dh_m_s, dq, 3 * sizeof(double));
    return block_gap_solve(b->gap, st, b->fl, b->o, b->res);
}

static void block_result(const struct body *b, double *force, double *jac)
{
    const struct block_result *r = b->res;
    int i, k;

    force[0] = r->F_z_N + r->Fc_z_N;
    force[1] = r->M_x_Nm + r->Mc_x_Nm;
    force[2] = r->M_y_Nm + r->Mc_y_Nm;
    for (i = 0; i < 3; i++)
        for (k = 0; k < 3; k++)
            jac[i * 3 + k] = r->jac[i][k];
}

static void block_integrate(const struct body *b, const double *p,
                            double p_lump, double *out)
{
    (void)p_lump;
    block_gap_integrate(b->gap, p, out);
}

static void block_contact(const struct body *b, double *fc)
{
    const struct block_result *r = b->res;

    fc[0] = r->Fc_z_N;
    fc[1] = r->Mc_x_Nm;
    fc[2] = r->Mc_y_Nm;
}

int motion_block(struct block_gap *g, struct block_state *st,
                 const double F_ext[3], const struct fluid *fl,
                 const struct film_options *o, const struct motion_options *mo,
                 struct block_result *res, struct motion_stats *stats,
                 char *msg, size_t msz)
{
    const struct grid *gr = &block_gap_film(g)->g;
    double L = gr->s_face[gr->nj], dq[3];
    struct body b = {3,
                     {1.0, L, L},
                     block_solve,
                     block_result,
                     block_integrate,
                     block_contact,
                     block_gap_film_mut(g),
                     g,
                     st,
                     res,
                     fl,
                     o,
                     {0}};
    int rc;

    memcpy(dq, st->dh_m_s, sizeof(dq));
    rc = newton(&b, F_ext, dq, mo, stats, msg, msz);
    memcpy(st->dh_m_s, dq, sizeof(dq));
    if (rc && stats->gap_failed)
        snprintf(msg, msz, "%s", block_gap_errmsg(g));
    return rc;
}
