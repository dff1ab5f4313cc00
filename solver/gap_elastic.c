/*
 * gap_elastic.c: a plane gap's film coupled to the elastic deflection of
 * its faces (see gap_elastic.h for the model and the ownership).
 *
 * The film callback of deflection_couple() writes the film heights from
 * the rigid ones kept at the start of the solve and the trial deflection:
 * at the centres as given, at the faces around and across by
 * deflection_faces(), each held at the contact floor; solves the film;
 * and returns the pressure that loads the faces, p_ref + s (p - p_ref),
 * with the pocket's pressure for its annulus.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "gap_elastic.h"

void gap_elastic_options_default(struct gap_elastic_options *o)
{
    memset(o, 0, sizeof(*o));
    o->part.E_Pa = o->counter.E_Pa = 2.1e11;
    o->part.nu = o->counter.nu = 0.3;
    deflection_coupling_default(&o->coupling);
    o->coupling.tol_m = GAP_ELASTIC_TOL_M;
    o->coupling.max_iter = GAP_ELASTIC_MAX_ITER;
}

static double compliance(const struct deflection_body *b)
{
    return isinf(b->E_Pa) ? 0.0 : (1.0 - b->nu * b->nu) / b->E_Pa;
}

void gap_elastic_destroy(struct gap_elastic *e)
{
    if (!e)
        return;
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
        e->matrix = 1;
        if (pocket_radius_m > 0.0) {
            snprintf(msg, cap,
                     "elastic faces: a finite-element matrix has no column "
                     "for the pocket's pressure: use the half-space");
            rc = SOLVER_EINVAL;
            goto fail;
        }
        rc = deflection_load_matrix(e->d, o->matrix, o->matrix_bytes);
        if (rc) {
            snprintf(msg, cap, "%s", deflection_errmsg(e->d));
            goto fail;
        }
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

static int film_cb(void *ctx, const double *h, const double *w, double *p,
                   double *p_extra, char *msg, size_t cap)
{
    struct gap_elastic *e = ctx;
    struct film *f = e->f;
    double floor = e->fo->h_floor_m, pr = e->co.p_ref_Pa;
    int c, rc;

    deflection_faces(e->d, w, e->w_e, e->w_n);
    for (c = 0; c < f->n; c++) {
        e->h_geom[c] = h[c];
        f->h[c] = fmax(h[c], floor);
        f->h_e[c] = fmax(e->h_e_rigid[c] + e->w_e[c], floor);
    }
    for (c = 0; c < f->nf; c++)
        f->h_n[c] = fmax(e->h_n_rigid[c] + e->w_n[c], floor);
    rc = film_solve(f, e->fl, e->fo);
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

int gap_elastic_solve(struct gap_elastic *e, const struct fluid *fl,
                      const struct film_options *fo, double p_ref_Pa, char *msg,
                      size_t cap)
{
    struct film *f = e->f;
    size_t n = (size_t)f->n;
    int rc;

    memcpy(e->h_rigid, f->h, n * sizeof(double));
    memcpy(e->h_e_rigid, f->h_e, n * sizeof(double));
    memcpy(e->h_n_rigid, f->h_n, (size_t)f->nf * sizeof(double));
    e->fl = fl;
    e->fo = fo;
    e->co.p_ref_Pa = p_ref_Pa;
    rc = deflection_couple(e->d, e->h_rigid, e->w_add, film_cb, e, &e->co, e->w,
                           e->p_load, &e->rep);
    if (rc) {
        snprintf(msg, cap, "%s", deflection_errmsg(e->d));
        memcpy(e->w, e->w_good, n * sizeof(double));
        e->co.relax = e->relax0;
        return rc;
    }
    memcpy(e->w_good, e->w, n * sizeof(double));
    e->have_good = 1;
    /* the next solve starts from the relaxation this one needed, twice
     * as bold: a cycle's states follow each other closely */
    e->co.relax = fmin(e->relax0, 2.0 * e->rep.relax);
    return SOLVER_OK;
}
