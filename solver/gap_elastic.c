/*
 * gap_elastic.c: a plane gap's film coupled to the elastic deflection of
 * its faces (see gap_elastic.h for the model and the ownership).
 *
 * The film callback of deflection_couple() writes the film heights from
 * the rigid ones kept at the start of the solve and the trial deflection:
 * at the centres as given, at the faces around and across by
 * deflection_faces(), each held at the contact floor; solves the film;
 * and returns the pressure that loads the faces, p_ref + s (p - p_ref),
 * with the pocket's pressure for its annulus. Newton adds the contact
 * pressure to that load and holds w at the floor on the contact set
 * (gap_contact.h): its unknown there is the contact pressure; its
 * Newton-Krylov method is gap_elastic_newton.c's.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "gap.h"
#include "gap_elastic_int.h"

void gap_elastic_options_default(struct gap_elastic_options *o)
{
    memset(o, 0, sizeof(*o));
    o->part.E_Pa = o->counter.E_Pa = 2.1e11;
    o->part.nu = o->counter.nu = 0.3;
    deflection_coupling_default(&o->coupling);
    o->coupling.tol_m = GAP_ELASTIC_TOL_M;
    o->coupling.max_iter = GAP_ELASTIC_MAX_ITER;
    o->fixed_point = 0;
    o->weak_coupling = GAP_ELASTIC_WEAK;
}

static double compliance(const struct deflection_body *b)
{
    return isinf(b->E_Pa) ? 0.0 : (1.0 - b->nu * b->nu) / b->E_Pa;
}

void gap_elastic_destroy(struct gap_elastic *e)
{
    if (!e)
        return;
    gap_elastic__newton_destroy(e->nk);
    gap_contact_free(&e->ct);
    deflection_destroy(e->d);
    free(e->h_rigid);
    free(e->h_e_rigid);
    free(e->h_n_rigid);
    free(e->w);
    free(e->w_good);
    free(e->share);
    free(e->p_load);
    free(e->w_e);
    free(e->w_n);
    free(e->w_add);
    free(e);
}

/* The half-space matrix of the two bodies, with the pocket's annulus. */
static int build_halfspace(struct gap_elastic *e,
                           const struct gap_elastic_options *o,
                           double pocket_radius_m, char *msg, size_t cap)
{
    double E_prime;
    int rc = deflection_composite_modulus(&o->part, &o->counter, &E_prime);

    if (rc) {
        snprintf(msg, cap,
                 "elastic faces: moduli %g and %g Pa, Poisson ratios %g and "
                 "%g: each modulus must be positive (infinite: rigid), each "
                 "ratio in (-1, 0.5], and not both parts rigid",
                 o->part.E_Pa, o->counter.E_Pa, o->part.nu, o->counter.nu);
        return rc;
    }
    e->c_part = compliance(&o->part);
    e->c_counter = compliance(&o->counter);
    rc = deflection_set_halfspace(e->d, E_prime, DEFLECTION_PRODUCT_DFT);
    if (rc == 0 && pocket_radius_m > 0.0) {
        e->pocket = deflection_add_annulus(e->d, 0.0, pocket_radius_m);
        rc = e->pocket < 0 ? e->pocket : 0;
    }
    if (rc)
        snprintf(msg, cap, "elastic faces: %s", deflection_errmsg(e->d));
    return rc;
}

int gap_elastic_create(struct gap_elastic **out, struct film *f, double *h_geom,
                       const struct gap_elastic_options *o,
                       double pocket_radius_m, char *msg, size_t cap)
{
    struct gap_elastic *e = calloc(1, sizeof(*e));
    size_t n = (size_t)f->n, nf = (size_t)f->nf, c;
    int rc = SOLVER_ENOMEM;

    *out = NULL;
    if (cap)
        msg[0] = '\0';
    if (!e)
        goto fail;
    e->f = f;
    e->h_geom = h_geom;
    e->pocket = -1;
    e->co = o->coupling;
    e->relax0 = o->coupling.relax;
    e->fixed_point = o->fixed_point;
    e->weak = o->weak_coupling;
    e->unit_ratio = INFINITY;
    e->d = deflection_create(&f->g);
    e->h_rigid = malloc(n * sizeof(double));
    e->h_e_rigid = malloc(n * sizeof(double));
    e->h_n_rigid = malloc(nf * sizeof(double));
    e->w = calloc(n, sizeof(double));
    e->w_good = calloc(n, sizeof(double));
    e->share = malloc(n * sizeof(double));
    e->p_load = malloc(n * sizeof(double));
    e->w_e = malloc(n * sizeof(double));
    e->w_n = malloc(nf * sizeof(double));
    if (!e->d || !e->h_rigid || !e->h_e_rigid || !e->h_n_rigid || !e->w ||
        !e->w_good || !e->share || !e->p_load || !e->w_e || !e->w_n)
        goto fail;
    for (c = 0; c < n; c++)
        e->share[c] = 1.0;
    if (o->matrix) {
        int want = pocket_radius_m > 0.0, m;

        e->matrix = 1;
        rc = deflection_load_matrix(e->d, o->matrix, o->matrix_bytes);
        if (rc) {
            snprintf(msg, cap, "%s", deflection_errmsg(e->d));
            goto fail;
        }
        /* the slipper's pocket is its one extra load (film.h: the lumped
         * node), and the block has none */
        m = deflection_extra_loads(e->d);
        if (m != want) {
            snprintf(msg, cap,
                     "influence matrix: %d extra loads (the uint32 at byte "
                     "20), this gap has %d%s",
                     m, want,
                     want ? ": the pocket's column, the deflection of every "
                            "cell per Pa on the pocket"
                          : "");
            rc = SOLVER_EINVAL;
            goto fail;
        }
        e->pocket = want ? 0 : -1;
    } else {
        rc = build_halfspace(e, o, pocket_radius_m, msg, cap);
        if (rc)
            goto fail;
    }
    /* the part floats: its position takes the deflection's mean plane */
    rc = deflection_set_floating(e->d, 1);
    if (rc) {
        snprintf(msg, cap, "%s", deflection_errmsg(e->d));
        goto fail;
    }
    e->nk = gap_elastic__newton_create(e);
    if (!e->nk || gap_contact_init(&e->ct, f->n, e->d)) {
        rc = SOLVER_ENOMEM;
        goto fail;
    }
    *out = e;
    return SOLVER_OK;
fail:
    if (rc == SOLVER_ENOMEM && cap && !msg[0])
        snprintf(msg, cap, "out of memory building the elastic faces");
    gap_elastic_destroy(e);
    return rc;
}

void gap_elastic_set_share(struct gap_elastic *e, int c, int faces)
{
    double total = e->c_part + e->c_counter, s = 0.0;

    if (e->matrix || !(total > 0.0)) {
        e->share[c] = 1.0;
        return;
    }
    if (faces & GAP_ELASTIC_PART)
        s += e->c_part;
    if (faces & GAP_ELASTIC_COUNTER)
        s += e->c_counter;
    e->share[c] = s / total;
}

int gap_elastic__film_cb(void *ctx, const double *h, const double *w, double *p,
                         double *p_extra, char *msg, size_t cap)
{
    struct gap_elastic *e = ctx;
    struct film *f = e->f;
    double floor = e->fo->h_floor_m, pr = e->co.p_ref_Pa;
    int c, rc;

    deflection_faces(e->d, w, e->w_e, e->w_n);
    for (c = 0; c < f->n; c++) {
        e->h_geom[c] = h[c];
        f->h[c] = h[c];
        f->h_e[c] = e->h_e_rigid[c] + e->w_e[c];
    }
    for (c = 0; c < f->nf; c++)
        f->h_n[c] = e->h_n_rigid[c] + e->w_n[c];
    gap_floor_heights(f, floor);
    rc = film_solve(f, e->fl, &e->fo_film);
    if (rc) {
        snprintf(msg, cap, "%s", f->errmsg);
        return rc;
    }
    for (c = 0; c < f->n; c++)
        p[c] = pr + e->share[c] * (f->p[c] - pr);
    if (e->pocket >= 0)
        p_extra[e->pocket] = f->p_lump;
    return SOLVER_OK;
}

int gap_elastic_set_added(struct gap_elastic *e, const double *w_add_m)
{
    size_t n = (size_t)e->f->n;

    if (!w_add_m) {
        free(e->w_add);
        e->w_add = NULL;
        return SOLVER_OK;
    }
    if (!e->w_add) {
        e->w_add = malloc(n * sizeof(double));
        if (!e->w_add)
            return SOLVER_ENOMEM;
    }
    memcpy(e->w_add, w_add_m, n * sizeof(double));
    return SOLVER_OK;
}

double gap_elastic_contact_pressure(const struct gap_elastic *e,
                                    const double *h_geom, int c,
                                    const struct film_options *o)
{
    return e && e->ct.solved ? e->ct.p_Pa[c]
                             : gap_contact_pressure(h_geom, c, o);
}

void gap_elastic_summarize(const struct gap_elastic *e,
                           const struct film_options *o, struct gap_summary *s)
{
    const struct film *f = e->f;
    int c;

    s->deflection_iterations = e->rep.iterations;
    s->deflection_change_m = e->rep.change_m;
    s->w_min_m = e->rep.w_min_m;
    s->w_max_m = e->rep.w_max_m;
    s->contact_changes = e->ct.changes;
    if (!e->ct.solved)
        return;
    s->contact_cells = e->ct.cells;
    s->contact_area_m2 = s->contact_depth_m = 0.0;
    for (c = 0; c < f->n && e->ct.cells; c++) {
        if (!e->ct.on[c])
            continue;
        s->contact_area_m2 += f->g.area[c / f->g.ni];
        s->contact_depth_m =
            fmax(s->contact_depth_m,
                 gap_contact_held(e->h_rigid, e->w_add, o->h_floor_m, c));
    }
}

/* The safeguarded fixed point (deflection_couple()) from e->w in at most
 * max_iter film solves, its report into *rep; the reason of a failure in
 * msg. The next solve starts from twice the relaxation this one needed
 * (a cycle's states follow each other closely), a failed one from the
 * options'. */
static int fixed_point_solve(struct gap_elastic *e, int max_iter,
                             struct deflection_coupling_report *rep, char *msg,
                             size_t cap)
{
    struct deflection_coupling co = e->co;
    int rc;

    co.max_iter = max_iter;
    rc = deflection_couple(e->d, e->h_rigid, e->w_add, gap_elastic__film_cb, e,
                           &co, e->w, e->p_load, rep);
    if (rc) {
        snprintf(msg, cap, "%s", deflection_errmsg(e->d));
        e->co.relax = e->relax0;
        return rc;
    }
    e->co.relax = fmin(e->relax0, 2.0 * rep->relax);
    return SOLVER_OK;
}

/* Where Newton stalls (a film's curvature folds its steps back: the
 * slipper on its rim, a few tenths of a um), the safeguarded fixed point
 * takes over from Newton's last point with the film solves left: its
 * small relaxed steps follow such a film where Newton's cannot. */
static int fixed_point_fallback(struct gap_elastic *e, char *msg, size_t cap)
{
    struct gap_elastic_newton *nk = e->nk;
    struct deflection_coupling_report rep;
    int used = e->rep.iterations, rc;

    rc = fixed_point_solve(e, e->co.max_iter - used, &rep, msg, cap);
    e->fallbacks++;
    e->rep.iterations = used + rep.iterations;
    e->rep.change_m = rep.change_m;
    if (rc == SOLVER_ENOCONV)
        snprintf(msg, cap,
                 "film and deflection did not converge in %d film solves: "
                 "Newton stalled at %.3g m (the film %.3g..%.3g m, its "
                 "pressure up to %.3g Pa at cell (%d, %d), %d cells at the "
                 "floor), the fixed point after it at %.3g m (tolerance "
                 "%.3g m)",
                 e->rep.iterations, nk->stall_m, nk->stall_lo, nk->stall_hi,
                 nk->stall_p, nk->stall_cell % e->f->g.ni,
                 nk->stall_cell / e->f->g.ni, nk->stall_floored, rep.change_m,
                 e->co.tol_m);
    else if (rc)
        snprintf(msg, cap, "after Newton stalled at %.3g m: %.200s",
                 nk->stall_m, deflection_errmsg(e->d));
    return rc;
}

/* The coupled solve from e->w: the fixed point, or Newton with the
 * contact and, where it stalls with no cell in contact, the fixed point;
 * the deflection's range into e->rep. */
static int couple(struct gap_elastic *e, char *msg, size_t cap)
{
    int n = e->f->n, c, rc;

    e->ct.solved = !e->fixed_point;
    if (e->fixed_point)
        return fixed_point_solve(e, e->co.max_iter, &e->rep, msg, cap);
    memset(&e->rep, 0, sizeof(e->rep));
    e->rep.relax = 1.0;
    rc = gap_elastic__newton_solve(e, msg, cap);
    if (rc == SOLVER_ENOCONV && e->rep.iterations < e->co.max_iter &&
        !e->ct.cells) {
        e->ct.solved = 0;
        rc = fixed_point_fallback(e, msg, cap);
    }
    e->rep.w_min_m = INFINITY;
    e->rep.w_max_m = -INFINITY;
    for (c = 0; c < n; c++) {
        double wt = e->w[c] + (e->w_add ? e->w_add[c] : 0.0);

        e->rep.w_min_m = fmin(e->rep.w_min_m, wt);
        e->rep.w_max_m = fmax(e->rep.w_max_m, wt);
    }
    return rc;
}

int gap_elastic_solve(struct gap_elastic *e, const struct fluid *fl,
                      const struct film_options *fo, double p_ref_Pa,
                      const double *dq, char *msg, size_t cap)
{
    struct film *f = e->f;
    size_t n = (size_t)f->n;
    int rc, moved;

    memcpy(e->h_rigid, f->h, n * sizeof(double));
    memcpy(e->h_e_rigid, f->h_e, n * sizeof(double));
    memcpy(e->h_n_rigid, f->h_n, (size_t)f->nf * sizeof(double));
    e->fl = fl;
    e->fo = fo;
    e->fo_film = *fo;
    e->fo_film.want_unit = 0;
    e->co.p_ref_Pa = p_ref_Pa;
    e->newton_steps = e->linear_iterations = 0;
    e->ct.changes = 0;
    gap_contact_hold(&e->ct, e->h_rigid, e->w_add, fo->h_floor_m, e->w);
    moved = gap_elastic__predict(e, dq);
    rc = couple(e, msg, cap);
    if (rc && rc != SOLVER_ENOMEM && moved) {
        /* the predicted start led the coupling astray (a squeeze far
         * from the last one's: the prediction is first order): once more
         * from the last converged deflection, its film solves counted */
        int spent = e->rep.iterations;

        memcpy(e->w, e->w_good, n * sizeof(double));
        gap_contact_restore(&e->ct);
        gap_contact_hold(&e->ct, e->h_rigid, e->w_add, fo->h_floor_m, e->w);
        rc = couple(e, msg, cap);
        e->rep.iterations += spent;
    }
    /* the unit responses of the coupled film, and with them the base of
     * film_predict(): its predictions are then first order in the
     * squeeze (the faces bend with it), no longer exact, and the motion
     * solver confirms the iterate it converges to by a real solve */
    if (rc == 0 && fo->want_unit && f->n_dof > 0) {
        /* weakly coupled (GAP_ELASTIC_WEAK): the rigid faces' responses
         * stand until the correction is measured again */
        int weak = e->unit_ratio < e->weak && !e->ct.cells &&
                   ++e->unit_since < GAP_ELASTIC_WEAK_REFRESH;

        /* the rigid faces' responses of the last film solve alone: the
         * coupled solve's other film solves are made without them (the
         * block's three right-hand sides on each of 3.5 film solves a
         * coupled solve of the reference's, where one set is used) */
        rc = film_unit_responses(f, fo);
        if (rc) {
            snprintf(msg, cap, "%s", f->errmsg);
        } else if (!weak) {
            rc = gap_elastic__unit_responses(e, msg, cap);
            e->unit_since = 0;
            if (rc)
                e->unit_ratio = INFINITY;
        }
    }
    if (rc) {
        f->cav_used = -1;
        memcpy(e->w, e->w_good, n * sizeof(double));
        gap_contact_restore(&e->ct);
        return rc;
    }
    memcpy(e->w_good, e->w, n * sizeof(double));
    gap_contact_save(&e->ct);
    e->have_good = 1;
    if (dq)
        memcpy(e->dq_good, dq, (size_t)f->n_dof * sizeof(double));
    return SOLVER_OK;
}
