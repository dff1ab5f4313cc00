/*
 * film.c: allocation of a film and the coupled Reynolds / energy /
 * viscosity iteration (see film.h).
 *
 * The pressure part of the viscosity (paper eq. 10) is exact inside the
 * Reynolds solve (reduced pressure): an isothermal film is one solve. A
 * thermal film is a fixed point on the temperature field: solve Reynolds
 * with mu_T(T), solve the energy equation with the resulting flows and
 * dissipation, until the largest relative change of viscosity it causes,
 * k_T |dT|, is below tol. The iteration is accelerated by Anderson mixing
 * (anderson.h): a plain or damped fixed point stalls in a heated film with
 * closed streamlines, where temperature and viscosity feed back strongly.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "anderson.h"
#include "energy.h"
#include "errors.h"
#include "film.h"
#include "reynolds.h"
#include "sparse.h"

void film_options_default(struct film_options *o)
{
    memset(o, 0, sizeof(*o));
    o->cavitation = FILM_CAV_GUEMBEL;
    o->p_cav_Pa = 0.0;
    o->thermal = 0;
    o->walls = FILM_WALLS_ADIABATIC;
    o->wall_T_C = 50.0;
    o->tol = 1e-6;
    o->max_iter = 100;
    o->max_active_set = 200;
    o->want_unit = 1;
    o->h_floor_m = 0.1e-6;
    o->contact_stiffness_Pa_m = 0.0;
    o->warm_start = 0;
}

static double *dalloc(size_t n)
{
    return calloc(n ? n : 1, sizeof(double));
}

struct film *film_create(struct grid *g_take, int n_dof, int south_lumped)
{
    struct film *f = calloc(1, sizeof(*f));
    size_t n, nf, nd;

    if (!f) {
        grid_free(g_take);
        return NULL;
    }
    f->g = *g_take;
    memset(g_take, 0, sizeof(*g_take));
    n = (size_t)f->g.ni * (size_t)f->g.nj;
    nf = (size_t)f->g.ni * (size_t)(f->g.nj + 1);
    nd = (size_t)(n_dof > 0 ? n_dof : 0);
    if (n_dof < 0 || n_dof > FILM_MAX_DOF)
        goto fail;
    f->n = (int)n;
    f->nf = (int)nf;
    f->n_dof = n_dof;
    f->south_lumped = south_lumped;
    f->h = dalloc(n);
    f->h_e = dalloc(n);
    f->h_n = dalloc(nf);
    f->u_e = dalloc(n);
    f->u_n = dalloc(nf);
    f->du_i = dalloc(n);
    f->du_j = dalloc(n);
    f->dhdt = dalloc(n);
    f->dhdt_unit = dalloc(nd * n);
    f->region = calloc(n, 1);
    f->edge_e = dalloc(n);
    f->cav = calloc(n, 1);
    f->cav_used = -1;
    f->p = dalloc(n);
    f->theta = dalloc(n);
    f->T = dalloc(n);
    f->mu = dalloc(n);
    f->p_unit = dalloc(nd * n);
    f->q_e = dalloc(n);
    f->q_n = dalloc(nf);
    f->phi = dalloc(n);
    f->tau_i = dalloc(n);
    f->tau_j = dalloc(n);
    f->qx = dalloc(n + 1);
    f->qx_unit = dalloc(nd * (n + 1));
    f->w0 = dalloc(n);
    f->w_unit = dalloc(nd * n);
    f->w_scale = dalloc(n);
    f->pv = dalloc(n);
    f->uv = dalloc(nd * n);
    if (!f->qx || !f->qx_unit || !f->w0 || !f->w_unit || !f->w_scale ||
        !f->pv || !f->uv)
        goto fail;
    f->Tx = dalloc(n);
    f->Tg = dalloc(n);
    f->accel = anderson_create(n, 5);
    if (!f->Tx || !f->Tg || !f->accel)
        goto fail;
    if (!f->h || !f->h_e || !f->h_n || !f->u_e || !f->u_n || !f->du_i ||
        !f->du_j || !f->dhdt || !f->dhdt_unit || !f->region || !f->edge_e ||
        !f->cav || !f->p || !f->theta || !f->T || !f->mu || !f->p_unit ||
        !f->q_e || !f->q_n || !f->phi || !f->tau_i || !f->tau_j)
        goto fail;
    f->reynolds = reynolds_create(f);
    f->energy = energy_create(f);
    if (!f->reynolds || !f->energy)
        goto fail;
    return f;
fail:
    film_destroy(f);
    return NULL;
}

void film_destroy(struct film *f)
{
    if (!f)
        return;
    reynolds_destroy(f->reynolds);
    energy_destroy(f->energy);
    free(f->h);
    free(f->h_e);
    free(f->h_n);
    free(f->u_e);
    free(f->u_n);
    free(f->du_i);
    free(f->du_j);
    free(f->dhdt);
    free(f->dhdt_unit);
    free(f->region);
    free(f->edge_e);
    free(f->cav);
    free(f->p);
    free(f->theta);
    free(f->T);
    free(f->mu);
    free(f->p_unit);
    free(f->q_e);
    free(f->q_n);
    free(f->phi);
    free(f->tau_i);
    free(f->tau_j);
    free(f->qx);
    free(f->qx_unit);
    free(f->w0);
    free(f->w_unit);
    free(f->w_scale);
    free(f->pv);
    free(f->uv);
    free(f->Tx);
    free(f->Tg);
    anderson_destroy(f->accel);
    grid_free(&f->g);
    free(f);
}

void film_linear_stats(const struct film *f, struct sparse_stats *out)
{
    const struct sparse_stats *st[2];
    int k;

    st[0] = reynolds_stats(f->reynolds);
    st[1] = energy_stats(f->energy);
    for (k = 0; k < 2; k++)
        sparse_stats_add(out, st[k]);
}

void film_reset_state(struct film *f, const struct fluid *fl, double p_Pa,
                      double T_C)
{
    int c;
    double mu = fluid_viscosity(fl, p_Pa, T_C);

    for (c = 0; c < f->n; c++) {
        f->T[c] = T_C;
        f->mu[c] = mu;
        f->p[c] = p_Pa;
        f->theta[c] = 1.0;
        f->cav[c] = 0;
    }
}

/* Every film height a solve will divide by must be positive and finite. */
static int check_heights(struct film *f)
{
    int c, k;

    for (c = 0; c < f->n; c++) {
        if (f->region[c])
            continue;
        if (!(f->h[c] > 0.0) || !isfinite(f->h[c]) || !(f->mu[c] > 0.0)) {
            snprintf(f->errmsg, sizeof(f->errmsg),
                     "film height %.3g m or viscosity %.3g Pa s in cell "
                     "(%d, %d) is not positive",
                     f->h[c], f->mu[c], c % f->g.ni, c / f->g.ni);
            return SOLVER_ECOLLAPSE;
        }
        if (!(f->h_e[c] > 0.0)) {
            snprintf(f->errmsg, sizeof(f->errmsg),
                     "film height %.3g m at the east face of cell (%d, %d) "
                     "is not positive",
                     f->h_e[c], c % f->g.ni, c / f->g.ni);
            return SOLVER_ECOLLAPSE;
        }
    }
    for (k = 0; k < f->nf; k++) {
        if (!(f->h_n[k] > 0.0)) {
            snprintf(f->errmsg, sizeof(f->errmsg),
                     "film height %.3g m at face (%d, %d) across is not "
                     "positive",
                     f->h_n[k], k % f->g.ni, k / f->g.ni);
            return SOLVER_ECOLLAPSE;
        }
    }
    return SOLVER_OK;
}

int film_solve(struct film *f, const struct fluid *fl,
               const struct film_options *o)
{
    int rc, it, c;
    double change = INFINITY;

    memset(&f->rep, 0, sizeof(f->rep));
    f->errmsg[0] = '\0';
    rc = check_heights(f);
    if (rc)
        return rc;
    if (o->thermal)
        anderson_reset(f->accel);
    for (it = 1; it <= o->max_iter; it++) {
        f->rep.iterations = it;
        rc = reynolds_solve(f->reynolds, f, fl, o);
        if (rc)
            return rc;
        if (!o->thermal)
            break;
        memcpy(f->Tx, f->T, (size_t)f->n * sizeof(double));
        rc = energy_solve(f->energy, f, fl, o);
        if (rc)
            return rc;
        /* the fixed point on T: mu_T(T) is all that couples back */
        change = 0.0;
        for (c = 0; c < f->n; c++) {
            f->Tg[c] = f->T[c];
            if (!f->region[c])
                change = fmax(change, fl->k_T_1_K * fabs(f->T[c] - f->Tx[c]));
        }
        f->rep.mu_change = change;
        if (change < o->tol) {
            for (c = 0; c < f->n; c++)
                if (!f->region[c])
                    f->mu[c] = fluid_viscosity(fl, f->p[c], f->T[c]);
            break;
        }
        anderson_step(f->accel, f->Tx, f->Tg);
        memcpy(f->T, f->Tx, (size_t)f->n * sizeof(double));
    }
    if (o->thermal && !(change < o->tol)) {
        snprintf(f->errmsg, sizeof(f->errmsg),
                 "temperature and viscosity did not converge in %d coupled "
                 "iterations (last relative change of viscosity %.3g, "
                 "tolerance %.3g)%s",
                 o->max_iter, change, o->tol,
                 o->walls == FILM_WALLS_ADIABATIC
                     ? "; with adiabatic walls only conduction along the "
                       "film cools its stagnant zones: try isothermal walls"
                     : "");
        return SOLVER_ENOCONV;
    }
    if (!o->thermal)
        energy_dissipation(f);
    return SOLVER_OK;
}

int film_update_temperature(struct film *f, const struct fluid *fl,
                            const struct film_options *o)
{
    int rc = energy_solve(f->energy, f, fl, o), c;

    if (rc)
        return rc;
    for (c = 0; c < f->n; c++)
        if (!f->region[c])
            f->mu[c] = fluid_viscosity(fl, f->p[c], f->T[c]);
    return SOLVER_OK;
}

int film_unit_responses(struct film *f, const struct film_options *o)
{
    return reynolds_unit_responses(f->reynolds, f, o);
}

int film_height_response(struct film *f, const struct film_options *o,
                         const double *dh_e, const double *dh_n, double *dp,
                         double *dp_lump, double *dq)
{
    return reynolds_height_response(f->reynolds, f, o, dh_e, dh_n, dp, dp_lump,
                                    dq);
}

/* p(q) of the last solve's law (fluid.h's reduced pressure). */
static double predict_p(double a, double q, double *dpdq)
{
    return fluid_pressure_from_reduced(a, q, dpdq);
}

int film_predict(struct film *f, const double *ddq)
{
    int n = f->n, nd = f->n_dof, nu = n + (f->south_lumped ? 1 : 0);
    int c, k, moved = 0;
    double a = f->alpha_used, qtol = 0.0, pcav;

    for (k = 0; k < nd; k++)
        moved |= ddq[k] != 0.0;
    if (f->cav_used < 0 || (f->cav_used == FILM_CAV_JFO && moved))
        return 0;
    for (c = 0; c < nu; c++)
        if (fabs(f->qx[c]) > qtol) /* not fmax(): a libm call a cell */
            qtol = fabs(f->qx[c]);
    qtol = 1e-10 * (qtol + fabs(f->qcav_used) + 1.0);
    pcav = predict_p(a, f->qcav_used, &(double){0.0});
    for (c = 0; c < n; c++) {
        double q = f->qx[c], d;

        if (f->region[c]) {
            f->pv[c] = f->p[c];
            for (k = 0; k < nd; k++)
                f->uv[(size_t)k * n + c] = 0.0;
            continue;
        }
        if (f->cav[c]) {
            double w = f->w0[c];

            for (k = 0; k < nd; k++)
                w += ddq[k] * f->w_unit[(size_t)k * n + c];
            if (f->cav_used == FILM_CAV_GUEMBEL && w < -1e-10 * f->w_scale[c])
                return 0;
            f->pv[c] = pcav;
            for (k = 0; k < nd; k++)
                f->uv[(size_t)k * n + c] = 0.0;
            continue;
        }
        for (k = 0; k < nd; k++)
            q += ddq[k] * f->qx_unit[(size_t)k * nu + c];
        if (q < f->qcav_used - qtol &&
            (f->cav_used == FILM_CAV_GUEMBEL || f->cav_used == FILM_CAV_JFO))
            return 0;
        if (f->cav_used == FILM_CAV_HALF_SOMMERFELD && q < f->qcav_used) {
            f->pv[c] = pcav;
            for (k = 0; k < nd; k++)
                f->uv[(size_t)k * n + c] = 0.0;
            continue;
        }
        f->pv[c] = predict_p(a, q, &d);
        for (k = 0; k < nd; k++)
            f->uv[(size_t)k * n + c] = d * f->qx_unit[(size_t)k * nu + c];
    }
    f->pv_lump = 0.0;
    if (f->south_lumped) {
        double q = f->qx[n], d;

        for (k = 0; k < nd; k++)
            q += ddq[k] * f->qx_unit[(size_t)k * nu + n];
        f->pv_lump = predict_p(a, q, &d);
        for (k = 0; k < nd; k++)
            f->uv_lump[k] = d * f->qx_unit[(size_t)k * nu + n];
    }
    return 1;
}
