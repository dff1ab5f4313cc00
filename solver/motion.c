/*
 * motion.c: damped Newton on the squeeze velocities of one body (see
 * motion.h). One generic iteration serves the three bodies through a
 * small evaluation callback that solves the body's gap at given squeeze
 * velocities and returns the film + contact force and its Jacobian.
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
}

/* Solves the body's gap at squeeze velocities dq: force[n] (film plus
 * contact) and jac[n][n] (row-major). Returns 0 or a SOLVER_E code, its
 * reason in the gap's message. */
typedef int (*motion_eval_fn)(void *ctx, const double *dq, double *force,
                              double *jac);

/* Is the film's peak pressure beyond the range where the viscosity follows
 * the Barus law (fluid.h)? Such a trial is treated as one whose film has
 * no solution: rigid surfaces under the pure law would need an unbounded
 * pressure there, and elastic deformation is not modelled. */
static int beyond_barus(const struct fluid *fl, const struct gap_summary *s)
{
    return fl->alpha_p_1_Pa > 0.0 &&
           fl->alpha_p_1_Pa * s->p_max_Pa >= FLUID_PIEZO_CAP;
}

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
static double scaled_norm(int n, const double *f, const double *F_ext,
                          const double *unit)
{
    double r = 0.0, s = 1.0;
    int i;

    for (i = 0; i < n; i++)
        s = fmax(s, fabs(F_ext[i]) / unit[i] + 1.0);
    for (i = 0; i < n; i++)
        r = fmax(r, fabs(f[i]) / unit[i] / s);
    return r;
}

static int newton(int n, motion_eval_fn eval, void *ctx, const double *F_ext,
                  const double *unit, double *dq,
                  const struct motion_options *mo, struct motion_stats *st,
                  char *msg, size_t msz)
{
    double force[MOTION_MAX_DOF], jac[MOTION_MAX_DOF * MOTION_MAX_DOF];
    double f[MOTION_MAX_DOF], step[MOTION_MAX_DOF], trial[MOTION_MAX_DOF];
    double norm;
    int i, it, rc, j0;

    memset(st, 0, sizeof(*st));
    rc = eval(ctx, dq, force, jac);
    st->solves++;
    /* a first guess (the last step's velocities) whose film has no
     * solution here: start closer to rest */
    for (j0 = 0; rc && rc != SOLVER_ENOMEM && j0 < 4; j0++) {
        for (i = 0; i < n; i++)
            dq[i] = j0 < 3 ? 0.25 * dq[i] : 0.0;
        rc = eval(ctx, dq, force, jac);
        st->solves++;
    }
    if (rc) {
        st->gap_failed = 1;
        return rc;
    }
    for (i = 0; i < n; i++)
        f[i] = force[i] + F_ext[i];
    norm = scaled_norm(n, f, F_ext, unit);
    for (it = 0; it < mo->max_iter && norm > mo->tol; it++) {
        double lambda = 1.0, tnorm = INFINITY;
        int j;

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
            rc = eval(ctx, trial, force, jac);
            st->solves++;
            if (rc == SOLVER_ENOMEM) {
                st->gap_failed = 1;
                return rc;
            }
            if (rc == 0) {
                for (i = 0; i < n; i++)
                    f[i] = force[i] + F_ext[i];
                tnorm = scaled_norm(n, f, F_ext, unit);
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
    return SOLVER_OK;
}

/* ---- the three bodies -------------------------------------------------- */

struct piston_ctx {
    struct piston_gap *g;
    struct piston_state *st;
    const struct fluid *fl;
    const struct film_options *o;
    struct piston_result *res;
};

static int piston_eval(void *ctx, const double *dq, double *force, double *jac)
{
    struct piston_ctx *c = ctx;
    const struct piston_result *r = c->res;
    int i, k, rc;

    memcpy(c->st->de_m_s, dq, 4 * sizeof(double));
    rc = piston_gap_solve(c->g, c->st, c->fl, c->o, c->res);
    if (rc)
        return rc;
    if (beyond_barus(c->fl, &c->res->s))
        return SOLVER_ENOCONV;
    force[0] = r->F_x_N + r->Fc_x_N;
    force[1] = r->F_y_N + r->Fc_y_N;
    force[2] = r->M_x_Nm + r->Mc_x_Nm;
    force[3] = r->M_y_Nm + r->Mc_y_Nm;
    for (i = 0; i < 4; i++)
        for (k = 0; k < 4; k++)
            jac[i * 4 + k] = r->jac[i][k];
    return SOLVER_OK;
}

int motion_piston(struct piston_gap *g, struct piston_state *st,
                  const double F_ext[4], const struct fluid *fl,
                  const struct film_options *o, const struct motion_options *mo,
                  struct piston_result *res, struct motion_stats *stats,
                  char *msg, size_t msz)
{
    struct piston_ctx c = {g, st, fl, o, res};
    const struct grid *gr = &piston_gap_film(g)->g;
    double dq[4], L = gr->s_face[gr->nj], unit[4] = {1.0, 1.0, L, L};
    int rc;

    memcpy(dq, st->de_m_s, sizeof(dq));
    rc = newton(4, piston_eval, &c, F_ext, unit, dq, mo, stats, msg, msz);
    if (rc && stats->gap_failed)
        snprintf(msg, msz, "%s", piston_gap_errmsg(g));
    return rc;
}

struct slipper_ctx {
    struct slipper_gap *g;
    struct slipper_state *st;
    const struct fluid *fl;
    const struct film_options *o;
    struct slipper_result *res;
};

static int slipper_eval(void *ctx, const double *dq, double *force, double *jac)
{
    struct slipper_ctx *c = ctx;
    const struct slipper_result *r = c->res;
    int i, k, rc;

    memcpy(c->st->dh_m_s, dq, 3 * sizeof(double));
    rc = slipper_gap_solve(c->g, c->st, c->fl, c->o, c->res);
    if (rc)
        return rc;
    if (beyond_barus(c->fl, &c->res->s))
        return SOLVER_ENOCONV;
    force[0] = r->F_z_N + r->Fc_z_N;
    force[1] = r->M_x_Nm + r->Mc_x_Nm;
    force[2] = r->M_y_Nm + r->Mc_y_Nm;
    for (i = 0; i < 3; i++)
        for (k = 0; k < 3; k++)
            jac[i * 3 + k] = r->jac[i][k];
    return SOLVER_OK;
}

int motion_slipper(struct slipper_gap *g, struct slipper_state *st,
                   const double F_ext[3], const struct fluid *fl,
                   const struct film_options *o,
                   const struct motion_options *mo, struct slipper_result *res,
                   struct motion_stats *stats, char *msg, size_t msz)
{
    struct slipper_ctx c = {g, st, fl, o, res};
    const struct grid *gr = &slipper_gap_film(g)->g;
    double dq[3], L = gr->s_face[gr->nj], unit[3] = {1.0, L, L};
    int rc;

    memcpy(dq, st->dh_m_s, sizeof(dq));
    rc = newton(3, slipper_eval, &c, F_ext, unit, dq, mo, stats, msg, msz);
    if (rc && stats->gap_failed)
        snprintf(msg, msz, "%s", slipper_gap_errmsg(g));
    return rc;
}

struct block_ctx {
    struct block_gap *g;
    struct block_state *st;
    const struct fluid *fl;
    const struct film_options *o;
    struct block_result *res;
};

static int block_eval(void *ctx, const double *dq, double *force, double *jac)
{
    struct block_ctx *c = ctx;
    const struct block_result *r = c->res;
    int i, k, rc;

    memcpy(c->st->dh_m_s, dq, 3 * sizeof(double));
    rc = block_gap_solve(c->g, c->st, c->fl, c->o, c->res);
    if (rc)
        return rc;
    if (beyond_barus(c->fl, &c->res->s))
        return SOLVER_ENOCONV;
    force[0] = r->F_z_N + r->Fc_z_N;
    force[1] = r->M_x_Nm + r->Mc_x_Nm;
    force[2] = r->M_y_Nm + r->Mc_y_Nm;
    for (i = 0; i < 3; i++)
        for (k = 0; k < 3; k++)
            jac[i * 3 + k] = r->jac[i][k];
    return SOLVER_OK;
}

int motion_block(struct block_gap *g, struct block_state *st,
                 const double F_ext[3], const struct fluid *fl,
                 const struct film_options *o, const struct motion_options *mo,
                 struct block_result *res, struct motion_stats *stats,
                 char *msg, size_t msz)
{
    struct block_ctx c = {g, st, fl, o, res};
    const struct grid *gr = &block_gap_film(g)->g;
    double dq[3], L = gr->s_face[gr->nj], unit[3] = {1.0, L, L};
    int rc;

    memcpy(dq, st->dh_m_s, sizeof(dq));
    rc = newton(3, block_eval, &c, F_ext, unit, dq, mo, stats, msg, msz);
    if (rc && stats->gap_failed)
        snprintf(msg, msz, "%s", block_gap_errmsg(g));
    return rc;
}
