/*
 * test_deflection_couple.c: the film coupled to the deflection of its face
 * (deflection_couple.c, the safeguarded fixed point): a hydrostatic pad on
 * a soft face against a fine-grid reference, and a coupled solve whose
 * film fails or does not settle reporting why.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "solver/deflection.h"
#include "solver/errors.h"
#include "solver/film.h"
#include "suites.h"
#include "testutil.h"

/* ---- the coupled solve: a hydrostatic pad on a soft face --------------- */

/* The slipper's pad: pocket 9 mm fed through an orifice from 220 bar, land
 * to 13 mm, 10 um, constant-viscosity oil, at rest; a bronze face on steel
 * as two half-spaces, E' = 80.8 GPa (1/E' = 0.91/210 GPa + 0.884/110 GPa),
 * so that the film opens by a third to a half. */
#define PAD_RI   0.009
#define PAD_RO   0.013
#define PAD_H0   10e-6
#define PAD_PD   220e5
#define PAD_E    80.8e9
#define PAD_G    (M_PI * pow(1e-3, 4) / (128.0 * 0.0167 * 0.02))
#define PAD_AREA (M_PI * PAD_RI * PAD_RI)

struct pad {
    struct film *f;
    struct deflection *d;
    struct film_options o;
    double *we, *wn;
    int solves;
};

static int pad_film(void *ctx, const double *h, const double *w, double *p,
                    double *p_extra, char *msg, size_t cap)
{
    struct pad *pd = ctx;
    struct film *f = pd->f;
    int k, rc;

    deflection_faces(pd->d, w, pd->we, pd->wn);
    for (k = 0; k < f->n; k++) {
        f->h[k] = h[k];
        f->h_e[k] = PAD_H0 + pd->we[k];
    }
    for (k = 0; k < f->nf; k++)
        f->h_n[k] = PAD_H0 + pd->wn[k];
    rc = film_solve(f, &test_oil_const, &pd->o);
    pd->solves++;
    if (rc) {
        snprintf(msg, cap, "%s", f->errmsg);
        return rc;
    }
    memcpy(p, f->p, (size_t)f->n * sizeof(double));
    p_extra[0] = f->p_lump;
    return 0;
}

static void pad_create(struct pad *pd, int ni, int nj)
{
    struct grid g;

    memset(pd, 0, sizeof(*pd));
    test_polar_grid(&g, ni, nj, PAD_RI, PAD_RO);
    pd->d = deflection_create(&g);
    ck_assert_ptr_nonnull(pd->d);
    ck_assert_int_eq(
        deflection_set_halfspace(pd->d, PAD_E, DEFLECTION_PRODUCT_DFT), 0);
    ck_assert_int_eq(deflection_add_annulus(pd->d, 0.0, PAD_RI), 0);
    pd->f = film_create(&g, 0, 1);
    ck_assert_ptr_nonnull(pd->f);
    pd->we = malloc((size_t)pd->f->n * sizeof(double));
    pd->wn = malloc((size_t)pd->f->nf * sizeof(double));
    ck_assert(pd->we && pd->wn);
    pd->f->lump.G_m3_Pas = PAD_G;
    pd->f->lump.p_src_Pa = PAD_PD;
    pd->f->lump.T_src_C = 52.0;
    pd->f->lump.area_m2 = PAD_AREA;
    pd->f->p_north = 0.0;
    pd->f->T_north = 52.0;
    pd->f->p_south = 0.0;
    pd->f->T_south = 52.0;
    film_reset_state(pd->f, &test_oil_const, 0.0, 52.0);
    film_options_default(&pd->o);
    pd->o.cavitation = FILM_CAV_NONE;
    pd->o.want_unit = 0;
}

static void pad_destroy(struct pad *pd)
{
    film_destroy(pd->f);
    deflection_destroy(pd->d);
    free(pd->we);
    free(pd->wn);
}

/* The reference: the axisymmetric pad solved without the film solver.
 * Radial flow through the land, Q = pi (p_s - 0) / (6 mu J), J = int dr /
 * (r h^3) (midpoint rule on nr rings), the pocket p_s from the orifice
 * G (p_D - p_s) = Q, and p(r) = p_s int_r^Ro dr/(r h^3) / J; the
 * deflection from the same module on nr rings (4 around: the load is
 * axisymmetric), iterated (relaxed by 1/2) to 1e-14 m. Returns p_s, Q, the
 * load and the deflection at the land's inner and outer cell centres
 * (interpolated to the coarse grid's centres by the caller). */
struct pad_ref {
    double p_s, Q, W, *r, *w;
    int nr;
};

static void pad_reference(struct pad_ref *ref, int nr)
{
    struct grid g;
    struct deflection *d;
    double *w, *wn, *p, *cum, mu = test_oil_const.mu0_Pa_s, pe = 0.0;
    int n = 4 * nr, it, j, c;

    test_polar_grid(&g, 4, nr, PAD_RI, PAD_RO);
    d = deflection_create(&g);
    ck_assert_ptr_nonnull(d);
    ck_assert_int_eq(deflection_set_halfspace(d, PAD_E, DEFLECTION_PRODUCT_DFT),
                     0);
    ck_assert_int_eq(deflection_add_annulus(d, 0.0, PAD_RI), 0);
    w = calloc((size_t)n, sizeof(double));
    wn = malloc((size_t)n * sizeof(double));
    p = malloc((size_t)n * sizeof(double));
    cum = malloc((size_t)(nr + 1) * sizeof(double));
    ck_assert(w && wn && p && cum);
    for (it = 0; it < 400; it++) {
        double J, change = 0.0;

        /* cum[j] = int from face j out to Ro of dr / (r h^3) */
        cum[nr] = 0.0;
        for (j = nr - 1; j >= 0; j--) {
            double h = PAD_H0 + w[j * 4];

            cum[j] = cum[j + 1] +
                     (g.s_face[j + 1] - g.s_face[j]) / (g.s_c[j] * h * h * h);
        }
        J = cum[0];
        pe = PAD_G * PAD_PD / (PAD_G + M_PI / (6.0 * mu * J));
        for (j = 0; j < nr; j++) {
            double h = PAD_H0 + w[j * 4];
            double mid = cum[j + 1] + 0.5 * (g.s_face[j + 1] - g.s_face[j]) /
                                          (g.s_c[j] * h * h * h);

            for (c = 0; c < 4; c++)
                p[j * 4 + c] = pe * mid / J;
        }
        ck_assert_int_eq(deflection_apply(d, p, &pe, 0.0, NULL, wn), 0);
        for (c = 0; c < n; c++) {
            change = fmax(change, fabs(wn[c] - w[c]));
            w[c] += 0.5 * (wn[c] - w[c]);
        }
        if (change < 1e-14)
            break;
    }
    ck_assert_int_lt(it, 400);
    ref->p_s = pe;
    ref->Q = M_PI * pe / (6.0 * mu * cum[0]);
    ref->W = pe * PAD_AREA;
    for (c = 0; c < n; c++)
        ref->W += p[c] * g.area[c / 4];
    ref->nr = nr;
    ref->r = malloc((size_t)nr * sizeof(double));
    ref->w = malloc((size_t)nr * sizeof(double));
    ck_assert(ref->r && ref->w);
    for (j = 0; j < nr; j++) {
        ref->r[j] = g.s_c[j];
        ref->w[j] = w[j * 4];
    }
    free(w);
    free(wn);
    free(p);
    free(cum);
    deflection_destroy(d);
    grid_free(&g);
}

/* The reference deflection at radius r (linear between its rings). */
static double pad_ref_w(const struct pad_ref *ref, double r)
{
    int j = 0;

    while (j < ref->nr - 2 && ref->r[j + 1] < r)
        j++;
    return ref->w[j] + (r - ref->r[j]) / (ref->r[j + 1] - ref->r[j]) *
                           (ref->w[j + 1] - ref->w[j]);
}

/* Errors of the coupled solve on ni x nj against the reference: pocket
 * pressure, leakage, load (relative) and deflection (relative to its
 * largest value); the iterations and Q over the rigid pad's Q. */
struct pad_errors {
    double p_s, Q, W, w, Q_gain;
    int iterations;
};

static void pad_coupled(const struct pad_ref *ref, int ni, int nj,
                        const struct deflection_coupling *o,
                        struct pad_errors *e)
{
    struct pad pd;
    struct deflection_coupling_report rep;
    double *hr, *w, *p, W, Q_rigid, pe = 0.0, wmax = 0.0;
    char msg[64];
    int n, c, rc;

    pad_create(&pd, ni, nj);
    n = pd.f->n;
    hr = malloc((size_t)n * sizeof(double));
    w = calloc((size_t)n, sizeof(double));
    p = malloc((size_t)n * sizeof(double));
    ck_assert(hr && w && p);
    for (c = 0; c < n; c++)
        hr[c] = PAD_H0;
    ck_assert_int_eq(pad_film(&pd, hr, w, p, &pe, msg, sizeof(msg)), 0);
    Q_rigid = pd.f->q_north_m3_s;
    rc = deflection_couple(pd.d, hr, NULL, pad_film, &pd, o, w, p, &rep);
    ck_assert_msg(rc == 0, "couple: %s", deflection_errmsg(pd.d));
    ck_assert_double_le(rep.change_m, o->tol_m);
    ck_assert_int_eq(rep.iterations, pd.solves - 1);
    W = pd.f->p_lump * PAD_AREA;
    for (c = 0; c < n; c++)
        W += p[c] * pd.f->g.area[c / ni];
    e->p_s = fabs(pd.f->p_lump / ref->p_s - 1.0);
    e->Q = fabs(pd.f->q_north_m3_s / ref->Q - 1.0);
    e->W = fabs(W / ref->W - 1.0);
    e->Q_gain = pd.f->q_north_m3_s / Q_rigid;
    e->iterations = rep.iterations;
    e->w = 0.0;
    for (c = 0; c < n; c++)
        wmax = fmax(wmax, w[c]);
    for (c = 0; c < n; c++)
        e->w =
            fmax(e->w, fabs(w[c] - pad_ref_w(ref, pd.f->g.s_c[c / ni])) / wmax);
    ck_assert_double_eq(rep.w_max_m, wmax);
    free(hr);
    free(w);
    free(p);
    pad_destroy(&pd);
}

START_TEST(soft_pad_against_fine_reference)
{
    /* The coupled solve through the film solver (finite volumes, the
     * pocket a lumped node) on 16x8 and on the slipper's default grid
     * 32x16, against the axisymmetric reference on 512 rings (its own
     * quadrature and deflection errors ~ (1/512)^2: below 1e-5). The
     * deflection opens the film by 3.0 to 4.7 um and the pad leaks 2.7
     * times what it leaks rigid (must be > 2: the test tells a coupled
     * solve from none). Measured on 32x16: p_s 3e-8, Q 1.0e-5, load
     * 4.9e-5, deflection 1.7e-4 of its largest; bounds 1e-6, 1e-4, 2e-4,
     * 5e-4. Both parts are second order, so the deflection's and the
     * load's error fall by at least 3 from 16x8 to 32x16. Anderson
     * (depth 5) converges to 1e-11 m in at most 8 film solves (4
     * measured); the plain fixed point relaxed by 1/2 reaches the same
     * state in more (21 measured), equal within what the tolerance
     * allows: 1e-11 m of a 10 um film moves Q by 3e-6 (h^3) and the
     * deflection by 2e-6 of its largest; bounds 1e-5. */
    struct pad_ref ref;
    struct deflection_coupling o;
    struct pad_errors coarse, fine, plain;

    pad_reference(&ref, 512);
    deflection_coupling_default(&o);
    pad_coupled(&ref, 16, 8, &o, &coarse);
    pad_coupled(&ref, 32, 16, &o, &fine);
    ck_assert_double_gt(fine.Q_gain, 2.0);
    ck_assert_double_le(fine.p_s, 1e-6);
    ck_assert_double_le(fine.Q, 1e-4);
    ck_assert_double_le(fine.W, 2e-4);
    ck_assert_double_le(fine.w, 5e-4);
    ck_assert_double_ge(coarse.w / fine.w, 3.0);
    ck_assert_double_ge(coarse.W / fine.W, 3.0);
    ck_assert_int_le(fine.iterations, 8);
    o.anderson_depth = 0;
    o.relax = 0.5;
    o.max_iter = 200;
    pad_coupled(&ref, 32, 16, &o, &plain);
    ck_assert_int_gt(plain.iterations, fine.iterations);
    ck_assert_abs(plain.Q, fine.Q, 1e-5);
    ck_assert_abs(plain.w, fine.w, 1e-5);
    free(ref.r);
    free(ref.w);
}
END_TEST

/* A film that fails from its second solve on, as a collapsing film
 * would. */
static int failing_film(void *ctx, const double *h, const double *w, double *p,
                        double *p_extra, char *msg, size_t cap)
{
    struct pad *pd = ctx;
    int rc = pad_film(ctx, h, w, p, p_extra, msg, cap);

    if (rc == 0 && pd->solves >= 2) {
        snprintf(msg, cap, "film height -1e-07 m at cell 3");
        return SOLVER_ECOLLAPSE;
    }
    return rc;
}

START_TEST(coupled_solve_reports_failures)
{
    /* Not converged in the iterations allowed: SOLVER_ENOCONV with the
     * count and the change; the film's failure: after the backtracks
     * towards the last deflection it solved (each an iteration), its
     * code and message, with the iteration; bad options: SOLVER_EINVAL.
     * The report is filled in each case. */
    struct pad pd;
    struct deflection_coupling o;
    struct deflection_coupling_report rep;
    double hr[16 * 8], w[16 * 8] = {0}, p[16 * 8];
    int c;

    pad_create(&pd, 16, 8);
    for (c = 0; c < 16 * 8; c++)
        hr[c] = PAD_H0;
    deflection_coupling_default(&o);
    o.max_iter = 2;
    ck_assert_int_eq(
        deflection_couple(pd.d, hr, NULL, pad_film, &pd, &o, w, p, &rep),
        SOLVER_ENOCONV);
    ck_assert_int_eq(rep.iterations, 2);
    ck_assert_double_gt(rep.change_m, o.tol_m);
    ck_assert_ptr_nonnull(
        strstr(deflection_errmsg(pd.d), "did not converge in 2 film solves"));
    deflection_coupling_default(&o);
    memset(w, 0, sizeof(w));
    pd.solves = 0;
    ck_assert_int_eq(
        deflection_couple(pd.d, hr, NULL, failing_film, &pd, &o, w, p, &rep),
        SOLVER_ECOLLAPSE);
    ck_assert_int_eq(rep.iterations, 2 + DEFLECTION_MAX_BACKTRACKS);
    ck_assert_int_eq(pd.solves, 2 + DEFLECTION_MAX_BACKTRACKS);
    ck_assert_double_lt(rep.relax, 1.0);
    ck_assert_str_eq(deflection_errmsg(pd.d),
                     "film solve at coupled iteration 8: film height -1e-07 "
                     "m at cell 3");
    o.relax = 1.5;
    ck_assert_int_eq(
        deflection_couple(pd.d, hr, NULL, pad_film, &pd, &o, w, p, &rep),
        SOLVER_EINVAL);
    pad_destroy(&pd);
}
END_TEST

Suite *deflection_couple_suite(void)
{
    Suite *s = suite_create("deflection_couple");
    TCase *tc = tcase_create("pad");

    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, soft_pad_against_fine_reference);
    tcase_add_test(tc, coupled_solve_reports_failures);
    suite_add_tcase(s, tc);
    return s;
}
