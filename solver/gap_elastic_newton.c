/*
 * gap_elastic_newton.c: the coupled solve's Newton-Krylov method (its
 * workspace, the residual and its product, the globalised step, the
 * contact set's update) and the coupled unit responses and predicted start
 * that use its Krylov solver (gap_elastic.h for the model, gap_elastic.c
 * for the handle and the order of a solve).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "gap.h"
#include "gap_elastic_int.h"
#include "krylov_vectors.h"

void gap_elastic__newton_destroy(struct gap_elastic_newton *nk)
{
    if (!nk)
        return;
    if (nk->ls)
        SUNLinSolFree(nk->ls);
    if (nk->vb)
        N_VDestroy(nk->vb);
    if (nk->vx)
        N_VDestroy(nk->vx);
    if (nk->ctx)
        SUNContext_Free(&nk->ctx);
    free(nk->b);
    free(nk->x);
    free(nk->wt);
    free(nk->h);
    free(nk->g);
    free(nk->w_try);
    free(nk->v_w);
    free(nk->v_e);
    free(nk->v_n);
    free(nk->dh_e);
    free(nk->dh_n);
    free(nk->dp);
    free(nk->dq);
    free(nk->y_unit);
    free(nk->dxr);
    free(nk);
}

static int newton_product(void *data, N_Vector v, N_Vector z);

struct gap_elastic_newton *gap_elastic__newton_create(struct gap_elastic *e)
{
    struct gap_elastic_newton *nk = calloc(1, sizeof(*nk));
    size_t n = (size_t)e->f->n, nf = (size_t)e->f->nf;

    if (!nk)
        return NULL;
    nk->e = e;
    nk->b = malloc(n * sizeof(double));
    nk->x = malloc(n * sizeof(double));
    nk->wt = malloc(n * sizeof(double));
    nk->h = malloc(n * sizeof(double));
    nk->g = malloc(n * sizeof(double));
    nk->w_try = malloc(n * sizeof(double));
    nk->v_w = malloc(n * sizeof(double));
    nk->v_e = malloc(n * sizeof(double));
    nk->v_n = malloc(nf * sizeof(double));
    nk->dh_e = malloc(n * sizeof(double));
    nk->dh_n = malloc(nf * sizeof(double));
    nk->dp = malloc(n * sizeof(double));
    nk->dq = malloc(n * sizeof(double));
    nk->dxr = malloc((n + 1) * sizeof(double));
    nk->y_unit =
        calloc(n * (size_t)(e->f->n_dof > 0 ? e->f->n_dof : 1), sizeof(double));
    if (!nk->b || !nk->x || !nk->wt || !nk->h || !nk->g || !nk->w_try ||
        !nk->v_w || !nk->v_e || !nk->v_n || !nk->dh_e || !nk->dh_n || !nk->dp ||
        !nk->dq || !nk->y_unit || !nk->dxr || SUNContext_Create(NULL, &nk->ctx))
        goto fail;
    nk->vb = N_VMake_Serial((sunindextype)n, nk->b, nk->ctx);
    nk->vx = N_VMake_Serial((sunindextype)n, nk->x, nk->ctx);
    if (!nk->vb || !nk->vx)
        goto fail;
    /* Classical Gram-Schmidt on fused vector operations (SPGMR clones its
     * basis from vb): a step takes tens of iterations on these few
     * hundred cells, and the modified one's dot product and update a
     * basis vector each were half of an elastic cycle's time (the short
     * reference with its block elastic: 39.9 s, 32.5 s so). SUNDIALS
     * orthogonalises a second time where the first pass lost too much
     * of the vector's norm. The kernels are krylov_vectors.h's: Debian's
     * are not optimised. */
    if (krylov_vectors_use(nk->vb) || krylov_vectors_use(nk->vx))
        goto fail;
    nk->ls =
        SUNLinSol_SPGMR(nk->vb, SUN_PREC_NONE, GAP_ELASTIC_KRYLOV_MAX, nk->ctx);
    if (!nk->ls || SUNLinSol_SPGMRSetGSType(nk->ls, SUN_CLASSICAL_GS) ||
        SUNLinSolSetATimes(nk->ls, nk, newton_product) ||
        SUNLinSolSetZeroGuess(nk->ls, SUNTRUE) || SUNLinSolInitialize(nk->ls))
        goto fail;
    return nk;
fail:
    gap_elastic__newton_destroy(nk);
    return NULL;
}

/* ---- Newton ------------------------------------------------------------ */

/* The film at the deflection w (n): solved, the load p_load (with the
 * contact pressure pc, n) and the deflection's image nk->g = K p_load,
 * the change F = g - w into out. Returns the film's or the product's
 * code, the reason in msg. */
static int newton_residual(struct gap_elastic *e, const double *w,
                           const double *pc, double *out, char *msg, size_t cap)
{
    struct gap_elastic_newton *nk = e->nk;
    double pe[DEFLECTION_MAX_EXTRA];
    int n = e->f->n, c, k, rc;

    for (c = 0; c < n; c++) {
        nk->wt[c] = w[c] + (e->w_add ? e->w_add[c] : 0.0);
        nk->h[c] = e->h_rigid[c] + nk->wt[c];
    }
    for (k = 0; k < DEFLECTION_MAX_EXTRA; k++)
        pe[k] = e->co.p_ref_Pa;
    rc = gap_elastic__film_cb(e, nk->h, nk->wt, e->p_load, pe, msg, cap);
    if (rc)
        return rc;
    e->rep.iterations++;
    if (e->ct.cells)
        for (c = 0; c < n; c++)
            e->p_load[c] += pc[c];
    rc = deflection_apply(e->d, e->p_load, pe, e->co.p_ref_Pa, NULL, nk->g);
    if (rc) {
        snprintf(msg, cap, "%s", deflection_errmsg(e->d));
        return rc;
    }
    for (c = 0; c < n; c++)
        out[c] = nk->g[c] - w[c];
    return SOLVER_OK;
}

/* The film's pressure response nk->dp (and *dpl, the pocket's) at its
 * last solve to a deflection change v (n): v moves the faces by its
 * interpolation (deflection_faces()) where the film is above its floor;
 * v's entries on the contact set (pressures) do not move them. */
static int face_response(struct gap_elastic *e, const double *v, double *dpl,
                         double *dq)
{
    struct gap_elastic_newton *nk = e->nk;
    struct film *f = e->f;
    double floor = e->fo->h_floor_m;
    int c;

    if (e->ct.cells) {
        /* the contact set's entries are pressures, its faces held */
        for (c = 0; c < f->n; c++)
            nk->v_w[c] = e->ct.on[c] ? 0.0 : v[c];
        v = nk->v_w;
    }
    deflection_faces(e->d, v, nk->v_e, nk->v_n);
    for (c = 0; c < f->n; c++)
        nk->dh_e[c] = e->h_e_rigid[c] + e->w_e[c] > floor ? nk->v_e[c] : 0.0;
    for (c = 0; c < f->nf; c++)
        nk->dh_n[c] = e->h_n_rigid[c] + e->w_n[c] > floor ? nk->v_n[c] : 0.0;
    return film_height_response(f, e->fo, nk->dh_e, nk->dh_n, nk->dp, dpl, dq);
}

/* z = (I - K S dp/dh) v at the last film solve (S: the load's shares);
 * on the contact set A, where v is the contact pressure's change over
 * -kappa, z = (1 + shift) v_I + shift v_A - K (S dp/dh v_I - kappa v_A). */
static int newton_product(void *data, N_Vector v, N_Vector z)
{
    struct gap_elastic_newton *nk = data;
    struct gap_elastic *e = nk->e;
    struct film *f = e->f;
    const double *vv = N_VGetArrayPointer(v);
    double *zz = N_VGetArrayPointer(z);
    double pe[DEFLECTION_MAX_EXTRA] = {0}, dpl;
    int c;

    if (face_response(e, vv, &dpl, NULL))
        return -1;
    for (c = 0; c < f->n; c++)
        nk->dq[c] = e->share[c] * nk->dp[c];
    if (e->ct.cells)
        for (c = 0; c < f->n; c++)
            if (e->ct.on[c])
                nk->dq[c] -= e->ct.kappa_Pa_m * vv[c];
    if (e->pocket >= 0)
        pe[e->pocket] = dpl;
    if (deflection_apply(e->d, nk->dq, pe, 0.0, NULL, zz))
        return -1;
    for (c = 0; c < f->n; c++)
        zz[c] = (e->ct.on[c] ? nk->shift : 1.0 + nk->shift) * vv[c] - zz[c];
    return 0;
}

/* The film cell (of no region) with the highest pressure of the film's
 * last solve, that pressure into *p_Pa: where a failed coupling reports
 * it, a pressure of GPa tells a film on the part's rim (docs/validation.md,
 * "What stops it: the piezoviscous film on the rim"). */
static int film_peak(const struct film *f, double *p_Pa)
{
    int c, at = 0;

    *p_Pa = -INFINITY;
    for (c = 0; c < f->n; c++)
        if (!f->region[c] && f->p[c] > *p_Pa) {
            *p_Pa = f->p[c];
            at = c;
        }
    return at;
}

static double norm_l2(const double *x, int n)
{
    double s = 0.0;
    int c;

    for (c = 0; c < n; c++)
        s += x[c] * x[c];
    return sqrt(s);
}

static double norm_max(const double *x, int n)
{
    double m = 0.0;
    int c;

    for (c = 0; c < n; c++) /* not fmax(): a libm call a cell */
        if (fabs(x[c]) > m)
            m = fabs(x[c]);
    return m;
}

/* The largest fraction of the step dw from w that closes no film
 * (h = h_rigid + w + w_add at the centres) by more than half: a film far
 * thinner than the step sees pressures that throw the next deflection
 * out of all proportion. A face already at the contact floor is free:
 * the film there is held at the floor whatever it does; a cell of the
 * contact set does not move, and one that the step takes through the
 * floor joins it there (gap_contact_trial()). */
static double step_room(const struct gap_elastic *e, const double *dw)
{
    const struct gap_elastic_newton *nk = e->nk;
    double lambda = 1.0, floor = e->fo->h_floor_m;
    int c;

    for (c = 0; c < e->f->n; c++) {
        double room = 0.5 * nk->h[c];

        if (nk->h[c] <= floor || e->ct.on[c] ||
            (!e->fixed_point && !e->f->region[c] && nk->h[c] + dw[c] < floor))
            continue;

        if (dw[c] < 0.0 && -dw[c] > room)
            lambda = fmin(lambda, room / -dw[c]);
    }
    return lambda;
}

/* The trial w + lambda dw into nk->w_try, dw = nk->x off the contact set,
 * projected onto the floor, and on it the trial contact pressure
 * (gap_contact_trial()). */
static void trial(struct gap_elastic *e, double lambda)
{
    struct gap_elastic_newton *nk = e->nk;

    gap_contact_trial(&e->ct, lambda, nk->x, e->w, e->h_rigid, e->w_add,
                      e->f->region, e->fo->h_floor_m, nk->w_try);
}

/* Takes the trial: w, the contact pressure and F (nk->b) become its. */
static void accept(struct gap_elastic *e)
{
    struct gap_elastic_newton *nk = e->nk;
    size_t n = (size_t)e->f->n;

    memcpy(e->w, nk->w_try, n * sizeof(double));
    gap_contact_accept(&e->ct);
    memcpy(nk->b, nk->g, n * sizeof(double));
}

/* The Krylov solve of a step: ((1 + shift) I - K S dp/dh) dw = F into
 * nk->x. Returns 0 or SOLVER_ENOCONV with the reason in msg. */
static int newton_direction(struct gap_elastic *e, double shift, double norm0,
                            char *msg, size_t cap)
{
    struct gap_elastic_newton *nk = e->nk;
    int rc;

    nk->shift = shift;
    rc = SUNLinSolSolve(nk->ls, NULL, nk->vx, nk->vb, GAP_ELASTIC_ETA * norm0);
    e->linear_iterations += SUNLinSolNumIters(nk->ls);
    if (rc < 0 || rc == SUNLS_CONV_FAIL) {
        snprintf(msg, cap,
                 "the Newton step of film and deflection failed in its "
                 "Krylov solve (SPGMR status %d)",
                 rc);
        return SOLVER_ENOCONV;
    }
    return SOLVER_OK;
}

/* Tries w + lambda dw for lambda = room, room/2, ... (GAP_ELASTIC_HALVINGS
 * times): returns 1 when one reduces |F|_2 below (1 - 1e-4 lambda) norm0
 * (the film then holds its solve, nk->g its change), 0 when none does,
 * or a negative code (out of memory, the film solve budget spent with
 * the last trial's film failing). */
static int line_search(struct gap_elastic *e, double norm0, char *msg,
                       size_t cap)
{
    struct gap_elastic_newton *nk = e->nk;
    int n = e->f->n, k, rc = 0;
    double lambda = step_room(e, nk->x);

    for (k = 0; k <= GAP_ELASTIC_HALVINGS; k++, lambda *= 0.5) {
        if (e->rep.iterations >= e->co.max_iter)
            return rc ? rc : 0;
        trial(e, lambda);
        rc = newton_residual(e, nk->w_try, e->ct.p_try, nk->g, msg, cap);
        if (rc == SOLVER_ENOMEM)
            return rc;
        if (rc == 0 && norm_l2(nk->g, n) < (1.0 - 1e-4 * lambda) * norm0)
            return 1;
    }
    return rc ? rc : 0;
}

/* The plain fixed point w += F while it contracts by GAP_ELASTIC_FP_RATIO
 * a step: a weakly coupled face (a cycle's next state, a stiff part)
 * converges so in a film solve or two, without the Krylov products of a
 * Newton step. The first step that does not contract hands over to
 * Newton from the better of its two ends (the film solved again at the
 * start if that is the start); if it was the solve's first, the next
 * GAP_ELASTIC_FP_SKIP solves skip these steps. On entry nk->b holds F at
 * e->w and the film its solve; so on return. */
static int fixed_point_steps(struct gap_elastic *e, double *change, char *msg,
                             size_t cap)
{
    struct gap_elastic_newton *nk = e->nk;
    int n = e->f->n, rc, first = 1;

    while (*change > e->co.tol_m && e->rep.iterations < e->co.max_iter) {
        double lambda, trial_change;
        int contracts;

        memcpy(nk->x, nk->b, (size_t)n * sizeof(double));
        lambda = step_room(e, nk->x);
        trial(e, lambda);
        rc = newton_residual(e, nk->w_try, e->ct.p_try, nk->g, msg, cap);
        if (rc == SOLVER_ENOMEM)
            return rc;
        trial_change = rc ? INFINITY : norm_max(nk->g, n);
        contracts = trial_change <= GAP_ELASTIC_FP_RATIO * *change;
        if (!contracts && first)
            e->fp_skip = GAP_ELASTIC_FP_SKIP;
        first = 0;
        if (rc == 0 && (contracts || norm_l2(nk->g, n) < norm_l2(nk->b, n))) {
            accept(e);
            *change = trial_change;
            if (contracts)
                continue;
            return SOLVER_OK;
        }
        /* back to the start for Newton's Jacobian there */
        return newton_residual(e, e->w, e->ct.p_Pa, nk->b, msg, cap);
    }
    return SOLVER_OK;
}

/* The contact set's update at e->w (gap_contact_update()): where a cell
 * entered or left it, F (nk->b) and *change again at the new point, one
 * film solve. Returns 1 (moved), 0 (not) or the residual's code. */
static int contact_update(struct gap_elastic *e, double *change, char *msg,
                          size_t cap)
{
    struct gap_elastic_newton *nk = e->nk;
    int rc;

    if (!gap_contact_update(&e->ct, e->h_rigid, e->w_add, e->f->region,
                            e->fo->h_floor_m, e->co.tol_m, e->w))
        return 0;
    rc = newton_residual(e, e->w, e->ct.p_Pa, nk->b, msg, cap);
    if (rc)
        return rc;
    *change = norm_max(nk->b, e->f->n);
    return 1;
}

int gap_elastic__newton_solve(struct gap_elastic *e, char *msg, size_t cap)
{
    struct gap_elastic_newton *nk = e->nk;
    int n = e->f->n, rc, at;
    double change, peak;

    rc = newton_residual(e, e->w, e->ct.p_Pa, nk->b, msg, cap);
    if (rc)
        return rc;
    change = norm_max(nk->b, n);
    if (e->fp_skip > 0)
        e->fp_skip--;
    else if ((rc = fixed_point_steps(e, &change, msg, cap)))
        return rc;
    for (;;) {
        double norm0, shift = 0.0;
        int found = 0;

        /* a semi-smooth Newton: the contact set follows each step */
        rc = contact_update(e, &change, msg, cap);
        if (rc < 0)
            return rc;
        norm0 = norm_l2(nk->b, n);
        e->rep.change_m = change;
        if (change <= e->co.tol_m && !rc)
            return SOLVER_OK;
        if (e->rep.iterations >= e->co.max_iter)
            break;
        if (change <= e->co.tol_m)
            continue; /* the set again at the new point */
        e->newton_steps++;
        /* Newton's step, then, where it does not reduce the change (a
         * nearly singular coupling: the step runs far along a mode the
         * film's curvature bends away), the shifted ones, on their way
         * to the relaxed fixed point's direction F / (1 + shift) */
        while (!found && shift <= GAP_ELASTIC_MAX_SHIFT) {
            rc = newton_direction(e, shift, norm0, msg, cap);
            if (rc)
                return rc;
            found = line_search(e, norm0, msg, cap);
            if (found < 0)
                return found;
            shift = shift > 0.0 ? 10.0 * shift : GAP_ELASTIC_MIN_SHIFT;
        }
        if (!found) {
            if (e->rep.iterations >= e->co.max_iter)
                break;
            int c;

            nk->stall_m = change;
            nk->stall_lo = INFINITY;
            nk->stall_hi = -INFINITY;
            nk->stall_floored = 0;
            for (c = 0; c < n; c++) {
                nk->stall_lo = fmin(nk->stall_lo, nk->h[c]);
                nk->stall_hi = fmax(nk->stall_hi, nk->h[c]);
                nk->stall_floored +=
                    !e->f->region[c] && nk->h[c] < e->fo->h_floor_m;
            }
            nk->stall_cell = film_peak(e->f, &nk->stall_p);
            snprintf(msg, cap,
                     "film and deflection: Newton stalls at a change of "
                     "%.3g m after %d film solves (the film %.3g..%.3g m, "
                     "its pressure up to %.3g Pa at cell (%d, %d), %d cells "
                     "at the floor, %d in contact)",
                     change, e->rep.iterations, nk->stall_lo, nk->stall_hi,
                     nk->stall_p, nk->stall_cell % e->f->g.ni,
                     nk->stall_cell / e->f->g.ni, nk->stall_floored,
                     e->ct.cells);
            return SOLVER_ENOCONV;
        }
        change = norm_max(nk->g, n);
        accept(e);
        /* the film now holds the solve at w: the next step's Jacobian */
    }
    at = film_peak(e->f, &peak);
    snprintf(msg, cap,
             "film and deflection did not converge in %d film solves: the "
             "deflection still changes by %.3g m (tolerance %.3g m; the "
             "film's pressure up to %.3g Pa at cell (%d, %d))",
             e->rep.iterations, change, e->co.tol_m, peak, at % e->f->g.ni,
             at / e->f->g.ni);
    return SOLVER_ENOCONV;
}

/* The unit squeeze responses of the coupled film: a squeeze velocity
 * moves the pressure by p_k at fixed faces (the film's f->p_unit), which
 * bends them by y with (I - K dp/dh) y = K p_k, which moves the pressure
 * by dp/dh y more. Each is one Krylov solve; p_unit and p_lump_unit are
 * corrected in place, so the gap's force Jacobian is the coupled one. On
 * the contact set the faces are held (y = 0) and the unknown is the
 * contact pressure's change, -kappa x: added to p_unit there, the force
 * Jacobian is that of the film and the contact together, at the fixed
 * set (a squeeze's film pressure on a held face is the contact's to
 * carry, not the body's to damp). */
int gap_elastic__unit_responses(struct gap_elastic *e, char *msg, size_t cap)
{
    struct gap_elastic_newton *nk = e->nk;
    struct film *f = e->f;
    int n = f->n, nu = n + (f->south_lumped ? 1 : 0), k, c, rc;

    e->unit_ratio = 0.0;
    e->unit_exact++;
    for (k = 0; k < f->n_dof; k++) {
        double *pk = f->p_unit + (size_t)k * (size_t)n;
        double pe[DEFLECTION_MAX_EXTRA] = {0}, norm, dpl;

        for (c = 0; c < n; c++)
            nk->dq[c] = e->share[c] * pk[c];
        if (e->pocket >= 0)
            pe[e->pocket] = f->p_lump_unit[k];
        rc = deflection_apply(e->d, nk->dq, pe, 0.0, NULL, nk->b);
        if (rc) {
            snprintf(msg, cap, "%s", deflection_errmsg(e->d));
            return rc;
        }
        norm = sqrt(N_VDotProd(nk->vb, nk->vb));
        if (norm == 0.0)
            continue;
        /* from the last solve's bending, near this one's in a cycle */
        nk->shift = 0.0;
        memcpy(nk->x, nk->y_unit + (size_t)k * (size_t)n,
               (size_t)n * sizeof(double));
        SUNLinSolSetZeroGuess(nk->ls, SUNFALSE);
        rc = SUNLinSolSolve(nk->ls, NULL, nk->vx, nk->vb,
                            GAP_ELASTIC_ETA * norm);
        SUNLinSolSetZeroGuess(nk->ls, SUNTRUE);
        e->linear_iterations += SUNLinSolNumIters(nk->ls);
        if (rc < 0 || rc == SUNLS_CONV_FAIL) {
            snprintf(msg, cap,
                     "the coupled unit response %d of film and deflection "
                     "failed in its Krylov solve (SPGMR status %d)",
                     k, rc);
            memset(nk->y_unit, 0,
                   (size_t)n * (size_t)f->n_dof * sizeof(double));
            return SOLVER_ENOCONV;
        }
        memcpy(nk->y_unit + (size_t)k * (size_t)n, nk->x,
               (size_t)n * sizeof(double));
        rc = face_response(e, nk->x, &dpl, nk->dxr);
        if (rc) {
            snprintf(msg, cap, "%s", f->errmsg);
            return rc;
        }
        e->unit_ratio =
            fmax(e->unit_ratio, norm_l2(nk->dp, n) / norm_l2(pk, n));
        for (c = 0; c < n; c++)
            pk[c] +=
                nk->dp[c] - (e->ct.on[c] ? e->ct.kappa_Pa_m * nk->x[c] : 0.0);
        f->p_lump_unit[k] += dpl;
        /* and film_predict()'s base, in the reduced pressure */
        for (c = 0; c < nu; c++)
            f->qx_unit[(size_t)k * (size_t)nu + (size_t)c] += nk->dxr[c];
    }
    return SOLVER_OK;
}

/* Moves e->w, the last converged deflection, by what the bending per
 * unit squeeze of the last unit responses (nk->y_unit) predicts for the
 * squeeze velocities dq: first order in the squeeze, exact in none of the
 * position, so a start, not a result; shortened like a Newton step so
 * that no film closes by more than half. On the contact set it moves the
 * contact pressure instead, the faces held. */
int gap_elastic__predict(struct gap_elastic *e, const double *dq)
{
    struct gap_elastic_newton *nk = e->nk;
    int n = e->f->n, c, k;
    double lambda;

    if (!dq || !e->have_good)
        return 0;
    for (c = 0; c < n; c++) {
        nk->x[c] = 0.0;
        for (k = 0; k < e->f->n_dof; k++)
            nk->x[c] += nk->y_unit[(size_t)k * (size_t)n + (size_t)c] *
                        (dq[k] - e->dq_good[k]);
        nk->h[c] = e->h_rigid[c] + e->w[c] + (e->w_add ? e->w_add[c] : 0.0);
    }
    lambda = step_room(e, nk->x);
    for (c = 0; c < n; c++)
        if (e->ct.on[c])
            e->ct.p_Pa[c] -= lambda * e->ct.kappa_Pa_m * nk->x[c];
        else
            e->w[c] += lambda * nk->x[c];
    return norm_max(nk->x, n) > 0.0;
}
