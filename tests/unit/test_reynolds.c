/*
 * test_reynolds.c: the film kernel (grid + Reynolds + KLU) on problems with
 * closed-form answers, before any gap geometry is involved.
 */
#include <math.h>
#include <stdlib.h>

#include "solver/errors.h"
#include "solver/film.h"
#include "suites.h"

static const struct fluid oil = {.rho0_kg_m3 = 849.0,
                                 .mu0_Pa_s = 0.0167,
                                 .K0_Pa = 1.7e9,
                                 .cp_J_kgK = 2000.0,
                                 .lambda_W_mK = 0.125,
                                 .T0_C = 50.0};

/* A polar film between r0 and r1, parallel at height h, at rest. */
static struct film *polar_film(int ni, int nj, double r0, double r1, double h,
                               int n_dof)
{
    struct grid g;
    double *r = malloc((size_t)(nj + 1) * sizeof(double));
    struct film *f;
    int k;

    grid_faces_uniform(r, nj, r0, r1);
    ck_assert_int_eq(grid_init_polar(&g, ni, nj, r), 0);
    free(r);
    f = film_create(&g, n_dof, 0);
    ck_assert_ptr_nonnull(f);
    for (k = 0; k < f->n; k++)
        f->h[k] = f->h_e[k] = h;
    for (k = 0; k < f->nf; k++)
        f->h_n[k] = h;
    film_reset_state(f, &oil, 0.0, oil.T0_C);
    return f;
}

START_TEST(annular_pad_pressure_and_flow)
{
    /* p(r) = ps ln(Ro/r)/ln(Ro/Ri), Q = pi h^3 ps / (6 mu ln(Ro/Ri)).
     * Second-order scheme on 32 radial cells: a relative error of order
     * (dr/R)^2 ~ 1e-4; 1e-3 leaves room for the ln profile's curvature. */
    double Ri = 0.009, Ro = 0.013, h = 10e-6, ps = 200e5, L = log(Ro / Ri);
    struct film *f = polar_film(16, 32, Ri, Ro, h, 0);
    struct film_options o;
    int j;

    film_options_default(&o);
    o.cavitation = FILM_CAV_NONE;
    f->p_south = ps;
    f->p_north = 0.0;
    ck_assert_int_eq(film_solve(f, &oil, &o), 0);
    for (j = 0; j < f->g.nj; j++) {
        double r = f->g.s_c[j], want = ps * log(Ro / r) / L;

        ck_assert_double_le(fabs(f->p[j * 16 + 3] - want), 1e-3 * ps);
    }
    double Q = M_PI * h * h * h * ps / (6 * oil.mu0_Pa_s * L);
    ck_assert_double_le(fabs(f->q_north_m3_s / Q - 1.0), 1e-3);
    ck_assert_double_le(fabs(f->q_south_m3_s / Q + 1.0), 1e-3);
    ck_assert_double_le(fabs(f->rep.mass.imbalance_m3_s), 1e-12 * Q);
    film_destroy(f);
}
END_TEST

START_TEST(piezoviscous_pad_is_exact)
{
    /* With mu = mu0 exp(alpha p) the radial pad flow is that of the reduced
     * pressure q = (1 - exp(-alpha p)) / alpha at constant mu0:
     * Q = pi h^3 q_s / (6 mu0 ln(Ro/Ri)), p(r) from q_s ln(Ro/r)/ln(Ro/Ri).
     * At 400 bar and alpha 1.7e-8 the flow is 28 % below the constant
     * viscosity one; the scheme is second order in q: 1e-3 on 32 cells,
     * in one solve, with no viscosity iteration. */
    double Ri = 0.009, Ro = 0.013, h = 10e-6, ps = 400e5, L = log(Ro / Ri);
    double a = 1.7e-8, qs = -expm1(-a * ps) / a;
    struct fluid fl = oil;
    struct film *f = polar_film(16, 32, Ri, Ro, h, 0);
    struct film_options o;
    int j;

    fl.alpha_p_1_Pa = a;
    film_options_default(&o);
    o.cavitation = FILM_CAV_NONE;
    f->p_south = ps;
    f->p_north = 0.0;
    ck_assert_int_eq(film_solve(f, &fl, &o), 0);
    ck_assert_int_eq(f->rep.iterations, 1);
    for (j = 0; j < f->g.nj; j++) {
        double q = qs * log(Ro / f->g.s_c[j]) / L, want = -log1p(-a * q) / a;

        ck_assert_double_le(fabs(f->p[j * 16 + 3] - want), 1e-3 * ps);
    }
    double Q = M_PI * h * h * h * qs / (6 * oil.mu0_Pa_s * L);
    ck_assert_double_le(fabs(f->q_north_m3_s / Q - 1.0), 1e-3);
    ck_assert_double_le(
        fabs(Q / (M_PI * h * h * h * ps / (6 * oil.mu0_Pa_s * L)) - 0.722),
        0.01);
    film_destroy(f);
}
END_TEST

START_TEST(disc_squeeze)
{
    /* Disc of radius R approaching at V: W = 3 pi mu V R^4 / (2 h^3).
     * The disc's centre is a cell face of zero length, so no special case;
     * 48 radial cells give about 1e-4, tolerance 2e-3. The unit response
     * must give the same load per unit velocity. */
    double R = 0.01, h = 20e-6, V = 1e-3, W = 0.0, Wu = 0.0;
    struct film *f = polar_film(12, 48, 0.0, R, h, 1);
    struct film_options o;
    int c;

    film_options_default(&o);
    o.cavitation = FILM_CAV_NONE;
    for (c = 0; c < f->n; c++) {
        f->dhdt[c] = -V;
        f->dhdt_unit[c] = -1.0;
    }
    ck_assert_int_eq(film_solve(f, &oil, &o), 0);
    for (c = 0; c < f->n; c++) {
        W += f->p[c] * f->g.area[c / 12];
        Wu += f->p_unit[c] * f->g.area[c / 12];
    }
    double want = 3 * M_PI * oil.mu0_Pa_s * V * pow(R, 4) / (2 * pow(h, 3));
    ck_assert_double_le(fabs(W / want - 1.0), 2e-3);
    ck_assert_double_le(fabs(Wu * V / want - 1.0), 2e-3);
    film_destroy(f);
}
END_TEST

Suite *reynolds_suite(void)
{
    Suite *s = suite_create("reynolds");
    TCase *tc = tcase_create("kernel");

    tcase_add_test(tc, annular_pad_pressure_and_flow);
    tcase_add_test(tc, disc_squeeze);
    tcase_add_test(tc, piezoviscous_pad_is_exact);
    suite_add_tcase(s, tc);
    return s;
}
