/*
 * deflection_couple.c: the film solve coupled to the deflection of its
 * faces by the safeguarded fixed point (deflection.h: deflection_couple();
 * the gaps' Newton-Krylov coupling, which falls back to it, is
 * gap_elastic_newton.c). It needs of the influence matrix only its product and
 * its size (deflection_int.h).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "anderson.h"
#include "deflection.h"
#include "deflection_int.h"
#include "errors.h"

/* Shortens the step from w0 to w (n values) so that no film height h0
 * (that of w0) closes by more than half in one step: a film far thinner
 * than the step sees pressures (hydrodynamic, piezoviscous) that throw
 * the next deflection out of all proportion. */
static void cap_step(const double *h0, const double *w0, double *w, size_t n)
{
    double lambda = 1.0;
    size_t c;

    for (c = 0; c < n; c++) {
        double dw = w[c] - w0[c], room = 0.5 * fmax(h0[c], 0.0);

        if (dw < 0.0 && -dw > room)
            lambda = fmin(lambda, room / -dw);
    }
    if (lambda < 1.0)
        for (c = 0; c < n; c++)
            w[c] = w0[c] + lambda * (w[c] - w0[c]);
}

void deflection_coupling_default(struct deflection_coupling *o)
{
    o->tol_m = 1e-11;
    o->max_iter = 60;
    o->relax = 1.0;
    o->anderson_depth = 5;
    o->p_ref_Pa = 0.0;
}

int deflection_couple(struct deflection *d, const double *h_rigid_m,
                      const double *w_add_m, deflection_film_fn film, void *ctx,
                      const struct deflection_coupling *o, double *w_m,
                      double *p_Pa, struct deflection_coupling_report *rep)
{
    size_t n = (size_t)deflection__cells(d);
    double *wt = malloc(n * sizeof(double)), *h = malloc(n * sizeof(double));
    double *g = malloc(n * sizeof(double)), *gr = malloc(n * sizeof(double));
    double *wp = malloc(n * sizeof(double));
    double pe[DEFLECTION_MAX_EXTRA], relax = o->relax, last = INFINITY;
    struct anderson *acc = NULL;
    char msg[192];
    int rc = SOLVER_OK, it, k, worse = 0, backtracks = 0, have_prev = 0;
    size_t c;

    deflection__fail(d, SOLVER_OK, "%s", ""); /* no message yet */
    memset(rep, 0, sizeof(*rep));
    if (!wt || !h || !g || !gr || !wp) {
        rc =
            deflection__fail(d, SOLVER_ENOMEM, "coupled solve of %zu cells", n);
        goto out;
    }
    if (!deflection__has_matrix(d)) {
        rc = deflection__fail(d, SOLVER_EINVAL,
                              "coupled solve: no influence matrix");
        goto out;
    }
    if (!(o->tol_m > 0.0) || o->max_iter < 1 || !(o->relax > 0.0) ||
        !(o->relax <= 1.0) || o->anderson_depth < 0 ||
        o->anderson_depth > ANDERSON_MAX_DEPTH || !isfinite(o->p_ref_Pa)) {
        rc = deflection__fail(
            d, SOLVER_EINVAL,
            "coupled solve: options tol %g m, %d iterations, relax %g, "
            "Anderson depth %d, p_ref %g Pa",
            o->tol_m, o->max_iter, o->relax, o->anderson_depth, o->p_ref_Pa);
        goto out;
    }
    if (o->anderson_depth > 0) {
        acc = anderson_create(n, o->anderson_depth);
        if (!acc) {
            rc = deflection__fail(d, SOLVER_ENOMEM,
                                  "Anderson history of %zu cells", n);
            goto out;
        }
    }
    for (it = 1; it <= o->max_iter; it++) {
        double change = 0.0, lo = INFINITY, hi = -INFINITY;

        for (c = 0; c < n; c++) {
            wt[c] = w_m[c] + (w_add_m ? w_add_m[c] : 0.0);
            h[c] = h_rigid_m[c] + wt[c];
            lo = fmin(lo, wt[c]);
            hi = fmax(hi, wt[c]);
        }
        rep->iterations = it;
        rep->w_min_m = lo;
        rep->w_max_m = hi;
        for (k = 0; k < DEFLECTION_MAX_EXTRA; k++)
            pe[k] = o->p_ref_Pa;
        msg[0] = '\0';
        rc = film(ctx, h, wt, p_Pa, pe, msg, sizeof(msg));
        if (rc && rc != SOLVER_ENOMEM && have_prev &&
            backtracks < DEFLECTION_MAX_BACKTRACKS && it < o->max_iter) {
            /* the step went too far for the film: halfway back to the
             * last deflection it solved, more relaxed, history dropped */
            for (c = 0; c < n; c++)
                w_m[c] = wp[c] + 0.5 * (w_m[c] - wp[c]);
            relax = fmax(0.5 * relax, DEFLECTION_RELAX_MIN);
            if (acc)
                anderson_reset(acc);
            backtracks++;
            continue;
        }
        if (rc) {
            deflection__fail(d, rc, "film solve at coupled iteration %d: %s",
                             it, msg[0] ? msg : solver_strerror(rc));
            goto out;
        }
        memcpy(wp, w_m, n * sizeof(double));
        have_prev = 1;
        rc = deflection_apply(d, p_Pa, pe, o->p_ref_Pa, NULL, g);
        if (rc)
            goto out;
        for (c = 0; c < n; c++)
            change = fmax(change, fabs(g[c] - w_m[c]));
        rep->change_m = change;
        if (change <= o->tol_m)
            goto out;
        if (it == o->max_iter)
            break;
        /* a change that grows twice running: the map is too stiff for
         * the step (a hydrodynamic film on a soft face): relax more and
         * start the history afresh */
        worse = change > last ? worse + 1 : 0;
        last = change;
        if (worse >= 2) {
            relax = fmax(0.5 * relax, DEFLECTION_RELAX_MIN);
            if (acc)
                anderson_reset(acc);
            worse = 0;
        }
        for (c = 0; c < n; c++)
            gr[c] = w_m[c] + relax * (g[c] - w_m[c]);
        if (acc)
            anderson_step(acc, w_m, gr);
        else
            memcpy(w_m, gr, n * sizeof(double));
        cap_step(h, wp, w_m, n);
    }
    rc = deflection__fail(
        d, SOLVER_ENOCONV,
        "film and deflection did not converge in %d film solves: the "
        "deflection still changes by %.3g m (tolerance %.3g m)",
        rep->iterations, rep->change_m, o->tol_m);
out:
    rep->relax = relax;
    anderson_destroy(acc);
    free(wp);
    free(wt);
    free(h);
    free(g);
    free(gr);
    return rc;
}
