/*
 * reynolds_response.c: the linear responses of a Reynolds solve, on its
 * own factorisation (reynolds.h): the pressure per unit squeeze velocity
 * of each degree of freedom (the Jacobian of the film force) with the
 * base film_predict() needs, and the pressure's first-order change for a
 * change of the film heights (the Jacobian of an elastic coupling). The
 * notation is reynolds.c's.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "errors.h"
#include "reynolds_int.h"
#include "sparse.h"

/* Right-hand sides of the unit squeeze responses for the final active set:
 * the derivative of the system with respect to each dof velocity. */
static void unit_rhs(struct reynolds *r, const struct film *f,
                     const unsigned char *st, const double *x, int jfo)
{
    int k, c, nu = r->nu;

    for (k = 0; k < r->n_dof; k++) {
        double *bk = r->b + (size_t)nu * (size_t)(k + 1);
        const double *s = f->dhdt_unit + (size_t)k * (size_t)r->n;

        for (c = 0; c < r->n; c++) {
            double A = f->g.area[c / r->ni];

            if (f->region[c] || (!jfo && st[c]))
                bk[c] = 0.0;
            else if (jfo && st[c])
                bk[c] = -A * s[c] * x[c];
            else
                bk[c] = -A * s[c];
        }
        if (r->lumped)
            bk[r->n] = -f->lump.area_m2 * f->lump.dhdt_unit[k];
    }
}

/* The unit responses, in pressure: dp/d(dq_k) = dp/dq * dq/d(dq_k). */
int reynolds__unit_responses(struct reynolds *r, struct film *f,
                             const double *x, const struct film_options *o)
{
    const unsigned char *st = f->cav;
    int jfo = o->cavitation == FILM_CAV_JFO, nu = r->nu, k, c, rc;

    unit_rhs(r, f, st, x, jfo);
    if (sparse_solve(r->s, r->b + nu, r->n_dof)) {
        snprintf(f->errmsg, sizeof(f->errmsg),
                 "KLU solve of the unit responses failed (status %d)",
                 r->s->common.status);
        return SOLVER_ESINGULAR;
    }
    /* the node's row linearised at the solution, not at qL0 */
    for (k = 0; r->dL != 0.0 && k < r->n_dof; k++) {
        double *xk = r->b + (size_t)nu * (size_t)(k + 1);
        double w = r->dL * xk[r->n] / (1.0 + r->dL * r->zL[r->n]);

        for (c = 0; c < nu; c++)
            xk[c] -= w * r->zL[c];
    }
    rc = reynolds__check_finite(f, r->b + nu, nu * r->n_dof);
    if (rc)
        return rc;
    for (k = 0; k < r->n_dof; k++) {
        const double *xk = r->b + (size_t)nu * (size_t)(k + 1);
        double *pk = f->p_unit + (size_t)k * (size_t)r->n;

        for (c = 0; c < r->n; c++) {
            int live =
                !f->region[c] && !st[c] &&
                !(o->cavitation == FILM_CAV_HALF_SOMMERFELD && x[c] < r->qcav);

            pk[c] = live ? reynolds__dp_dq(r->a, x[c]) * xk[c] : 0.0;
        }
        f->p_lump_unit[k] =
            r->lumped ? reynolds__dp_dq(r->a, x[r->n]) * xk[r->n] : 0.0;
    }
    return SOLVER_OK;
}

/* Net outflow of Guembel-cavitated cell c in the system of unit response
 * k (no Couette, known values 0, squeeze of dof k alone). */
static double unit_outflow(const struct reynolds *r, const struct film *f,
                           int c, const double *xk, int k)
{
    double w = f->g.area[c / r->ni] * f->dhdt_unit[(size_t)k * r->n + c];
    struct face fa;
    int d;

    for (d = 0; d < NDIR; d++) {
        reynolds__face_of(r, f, c, d, &fa);
        if (fa.kind == NB_FILM)
            w -= fa.G * xk[fa.nb];
        else if (fa.kind == NB_LUMP)
            w -= fa.G * xk[r->n];
        if (fa.c2 >= 0)
            w += fa.G2 * xk[fa.c2];
    }
    return w;
}

/* Keeps this solve's reduced-pressure solution and unit responses in the
 * film for film_predict(). */
void reynolds__store_base(const struct reynolds *r, struct film *f,
                          const double *x, const struct film_options *o)
{
    int nu = r->nu, k, c;

    memcpy(f->qx, x, (size_t)nu * sizeof(double));
    memcpy(f->qx_unit, x + nu, (size_t)nu * (size_t)r->n_dof * sizeof(double));
    f->alpha_used = r->a;
    f->qcav_used = r->qcav;
    f->cav_used = o->cavitation;
    for (c = 0; c < r->n; c++) {
        f->w0[c] = f->w_scale[c] = 0.0;
        for (k = 0; k < r->n_dof; k++)
            f->w_unit[(size_t)k * r->n + c] = 0.0;
        if (f->region[c] || !f->cav[c] || o->cavitation != FILM_CAV_GUEMBEL)
            continue;
        f->w0[c] = reynolds__net_outflow(r, f, c, x, &f->w_scale[c]);
        for (k = 0; k < r->n_dof; k++)
            f->w_unit[(size_t)k * r->n + c] =
                unit_outflow(r, f, c, x + (size_t)nu * (size_t)(k + 1), k);
    }
}

/* ---- the response to the film heights ---------------------------------- */

/* The face height of cell c in direction dir at the last solve, and its
 * index *k in h_e (E, W) or h_n (N, S); 0 where there is no face. */
static double face_height(const struct reynolds *r, const struct film *f, int c,
                          int dir, int *k)
{
    const double *h = (dir == DIR_E || dir == DIR_W) ? f->h_e : f->h_n;

    switch (dir) {
    case DIR_E:
        *k = c;
        break;
    case DIR_W:
        *k = r->hr_w[c];
        break;
    case DIR_N:
        *k = c + r->ni;
        break;
    default:
        *k = c;
        break;
    }
    return *k < 0 ? 0.0 : h[*k];
}

/* The rows of the height response (r->hr_a): the change of the balance of
 * pressurised cell c (its residual, as row_pressure() writes it) per unit
 * change of each face height, at the last solve. Each conductance goes
 * with h^3, each Couette flow with h: d/dh = (3 flow + Couette) / h. A
 * cycle asks for several responses of one solve (Newton's Krylov
 * products, the coupled unit responses), so the face walk is done once. */
static void height_rows(struct reynolds *r, const struct film *f,
                        const double *x, int jfo)
{
    const unsigned char *st = f->cav;
    struct face fa;
    int c, d, k;

    for (c = 0; c < r->n; c++) {
        double *a = r->hr_a + (size_t)c * NDIR;

        for (d = 0; d < NDIR; d++) {
            double h = face_height(r, f, c, d, &k), qnb, flow, up = 1.0;

            a[d] = 0.0;
            if (f->region[c] || st[c] || !(h > 0.0))
                continue;
            reynolds__face_of(r, f, c, d, &fa);
            if (fa.kind == NB_FILM)
                qnb = (jfo && st[fa.nb]) ? r->qcav : x[fa.nb];
            else if (fa.kind == NB_LUMP)
                qnb = x[r->n];
            else
                qnb = fa.q_nb;
            flow = fa.G * (x[c] - qnb);
            if (fa.c2 >= 0)
                flow +=
                    fa.G2 * (((jfo && st[fa.c2]) ? r->qcav : x[fa.c2]) - qnb);
            if (fa.Cout < 0.0 && fa.kind == NB_FILM && jfo && st[fa.nb])
                up = x[fa.nb];
            a[d] = (3.0 * flow + fa.Cout * up) / h;
        }
    }
    r->hr_valid = 1;
}

/* The same for the lumped node's row (row_lump()): its faces are the
 * south faces of the first ring. */
static double lump_height_change(const struct reynolds *r, const struct film *f,
                                 const double *x, int jfo, const double *dh_n)
{
    const unsigned char *st = f->cav;
    double dR = 0.0;
    int i;

    for (i = 0; i < r->ni; i++) {
        double rel, qi, up = 1.0;

        if (f->region[i] || !(f->h_n[i] > 0.0))
            continue;
        rel = dh_n[i] / f->h_n[i];
        qi = (jfo && st[i]) ? r->qcav : x[i];
        if (r->Cn[i] < 0.0 && jfo && st[i])
            up = x[i];
        dR += rel * (3.0 * r->Gn[i] * (x[r->n] - qi) + r->Cn[i] * up);
    }
    return dR;
}

int reynolds_unit_responses(struct reynolds *r, struct film *f,
                            const struct film_options *o)
{
    int rc;

    if (r->n_dof <= 0)
        return SOLVER_OK;
    /* the solution ahead of the unit right-hand sides, as the solve has
     * it (in reynolds_solve() it is there already) */
    memcpy(r->b, r->x_last, (size_t)r->nu * sizeof(double));
    rc = reynolds__unit_responses(r, f, r->b, o);
    if (rc)
        return rc;
    reynolds__store_base(r, f, r->b, o);
    return SOLVER_OK;
}

int reynolds_height_response(struct reynolds *r, struct film *f,
                             const struct film_options *o, const double *dh_e,
                             const double *dh_n, double *dp, double *dp_lump,
                             double *dq)
{
    const unsigned char *st = f->cav;
    const double *x = r->x_last;
    int jfo = o->cavitation == FILM_CAV_JFO, nu = r->nu, c, rc;
    double *dx = r->dx;

    if (!r->hr_valid)
        height_rows(r, f, x, jfo);
    /* fixed and cavitated cells have zero rows: no pressure unknown moves */
    for (c = 0; c < r->n; c++) {
        const double *a = r->hr_a + (size_t)c * NDIR;
        int w = r->hr_w[c];

        dx[c] = -(a[DIR_E] * dh_e[c] + (w >= 0 ? a[DIR_W] * dh_e[w] : 0.0) +
                  a[DIR_N] * dh_n[c + r->ni] + a[DIR_S] * dh_n[c]);
    }
    if (r->lumped)
        dx[r->n] = -lump_height_change(r, f, x, jfo, dh_n);
    if (sparse_solve(r->s, dx, 1)) {
        snprintf(f->errmsg, sizeof(f->errmsg),
                 "KLU solve of the height response failed (status %d)",
                 r->s->common.status);
        return SOLVER_ESINGULAR;
    }
    /* the node's row linearised at the solution, as for the unit
     * responses */
    if (r->dL != 0.0) {
        double w = r->dL * dx[r->n] / (1.0 + r->dL * r->zL[r->n]);

        for (c = 0; c < nu; c++)
            dx[c] -= w * r->zL[c];
    }
    rc = reynolds__check_finite(f, dx, nu);
    if (rc)
        return rc;
    for (c = 0; c < r->n; c++) {
        int live =
            !f->region[c] && !st[c] &&
            !(o->cavitation == FILM_CAV_HALF_SOMMERFELD && x[c] < r->qcav);

        dp[c] = live ? reynolds__dp_dq(r->a, x[c]) * dx[c] : 0.0;
    }
    *dp_lump = r->lumped ? reynolds__dp_dq(r->a, x[r->n]) * dx[r->n] : 0.0;
    if (dq)
        memcpy(dq, dx, (size_t)nu * sizeof(double));
    return SOLVER_OK;
}
