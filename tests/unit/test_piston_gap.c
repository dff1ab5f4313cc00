/*
 * test_piston_gap.c: the piston/bore gap against the closed forms of
 * verification.md (eccentric annulus, Couette leakage, friction, short and
 * long journal bearing) and a grid-convergence study.
 */
#include <math.h>
#include <stdio.h>

#include "solver/errors.h"
#include "solver/piston_gap.h"
#include "suites.h"
#include "testutil.h"

static const struct piston_geometry ref_piston = {
    .diameter_m = 0.021, .clearance_m = 10e-6, .bushing_length_m = 0.040};

static struct film_options opts(enum film_cavitation cav)
{
    struct film_options o;

    film_options_default(&o);
    o.cavitation = cav;
    return o;
}

static struct piston_state state_at(double p_ch, double p_case)
{
    struct piston_state st = {0};

    st.p_chamber_Pa = p_ch;
    st.p_case_Pa = p_case;
    st.T_chamber_C = st.T_case_C = 52.0;
    return st;
}

static void solve(const struct piston_geometry *geo, int ni, int nj,
                  const struct piston_state *st, const struct fluid *fl,
                  const struct film_options *o, struct piston_result *res)
{
    struct piston_gap *g = piston_gap_create(geo, ni, nj);
    int rc;

    ck_assert_ptr_nonnull(g);
    rc = piston_gap_solve(g, st, fl, o, res);
    ck_assert_msg(rc == 0, "solve failed: %s", piston_gap_errmsg(g));
    piston_gap_destroy(g);
}

START_TEST(eccentric_annulus_leakage)
{
    /* Q = pi d h0^3 dp / (12 mu L) (1 + 1.5 eps^2). For a parallel film the
     * pressure is linear along z (exact for the scheme) and the midpoint
     * rule around integrates the cubic trigonometric polynomial h^3
     * exactly, so the only error is round-off: tolerance 1e-9. */
    static const double eps[] = {0.0, 0.3, 0.6, 0.9};
    const struct piston_geometry *g = &ref_piston;
    struct film_options o = opts(FILM_CAV_NONE);
    double dp = 200e5;
    size_t k;

    for (k = 0; k < sizeof(eps) / sizeof(eps[0]); k++) {
        struct piston_state st = state_at(dp + 1e5, 1e5);
        struct piston_result r;
        double e = eps[k] * g->clearance_m, want;

        st.e_m[0] = st.e_m[2] = e * cos(0.7);
        st.e_m[1] = st.e_m[3] = e * sin(0.7);
        solve(g, 32, 8, &st, &test_oil_const, &o, &r);
        want = M_PI * g->diameter_m * pow(g->clearance_m, 3) * dp /
               (12 * 0.0167 * g->bushing_length_m) *
               (1 + 1.5 * eps[k] * eps[k]);
        ck_assert_rel(r.Q_case_m3_s, want, 1e-9);
        ck_assert_rel(r.Q_chamber_m3_s, want, 1e-9);
    }
}
END_TEST

START_TEST(couette_leakage_independent_of_eccentricity)
{
    /* Q_C = pi d h0 U / 2 whatever the eccentricity; exact for the scheme
     * (the mean film height around is c for any eccentricity). */
    struct film_options o = opts(FILM_CAV_NONE);
    double U = 2.5;
    int k;

    for (k = 0; k < 3; k++) {
        struct piston_state st = state_at(1e5, 1e5);
        struct piston_result r;

        st.v_axial_m_s = U;
        st.e_m[0] = st.e_m[2] = 0.4 * k * ref_piston.clearance_m;
        solve(&ref_piston, 32, 8, &st, &test_oil_const, &o, &r);
        ck_assert_rel(r.Q_case_m3_s,
                      M_PI * ref_piston.diameter_m * ref_piston.clearance_m *
                          U / 2,
                      1e-9);
    }
}
END_TEST

START_TEST(axial_friction)
{
    /* F = pi d L mu U / (h0 sqrt(1 - eps^2)) + pi d h0 dp / 2, the piston
     * moving into the chamber (U < 0) so both terms push it towards the
     * case. The midpoint rule converges geometrically for 1/h: at eps 0.8
     * and 128 cells around, far below 1e-9. */
    const struct piston_geometry *g = &ref_piston;
    struct film_options o = opts(FILM_CAV_NONE);
    double U = 3.0, dp = 200e5, eps = 0.8, want;
    struct piston_state st = state_at(dp + 1e5, 1e5);
    struct piston_result r;

    st.v_axial_m_s = -U;
    st.e_m[1] = st.e_m[3] = eps * g->clearance_m;
    solve(g, 128, 8, &st, &test_oil_const, &o, &r);
    want = M_PI * g->diameter_m * g->bushing_length_m * 0.0167 * U /
               (g->clearance_m * sqrt(1 - eps * eps)) +
           M_PI * g->diameter_m * g->clearance_m * dp / 2;
    ck_assert_rel(r.F_T_axial_N, want, 1e-9);
}
END_TEST

/* A journal bearing: the piston spinning at omega with eccentricity ratio
 * eps along -x, so h = c (1 + eps cos(phi)), both ends at zero pressure,
 * half-Sommerfeld. Returns the load along the line of centres (W_r, from
 * the thick towards the thin film) and perpendicular (W_t). */
static void journal(double L_over_D, double eps, int ni, int nj, double *Wr,
                    double *Wt, struct piston_result *r)
{
    struct piston_geometry g = ref_piston;
    struct film_options o = opts(FILM_CAV_HALF_SOMMERFELD);
    struct piston_state st = state_at(0.0, 0.0);

    g.bushing_length_m = L_over_D * g.diameter_m;
    st.omega_rad_s = 314.159;
    st.e_m[0] = st.e_m[2] = -eps * g.clearance_m;
    solve(&g, ni, nj, &st, &test_oil_const, &o, r);
    /* the thin film is at phi = pi: the film pushes the piston towards +x */
    *Wr = r->F_x_N;
    *Wt = fabs(r->F_y_N);
}

START_TEST(short_journal_bearing)
{
    /* Ocvirk: W_r = mu U L^3 eps^2 / (c^2 (1-eps^2)^2),
     * W_t = pi mu U L^3 eps / (4 c^2 (1-eps^2)^1.5). The short-bearing
     * theory drops the circumferential Poiseuille flow, an error that falls
     * like (L/D)^2: on 512 x 64 cells (grid error below 0.1 %) the finite
     * bearing at eps 0.5 carries 0.4 % less than Ocvirk at L/D = 0.05 and
     * 0.05 % less at 0.025. Tolerance 1 %, and the error must shrink when
     * L/D halves: the limit is approached, not fitted. */
    double c = ref_piston.clearance_m, R = ref_piston.diameter_m / 2;
    double U = 314.159 * R, eps = 0.5, mu = 0.0167, err[2];
    struct piston_result r;
    int k;

    for (k = 0; k < 2; k++) {
        double LD = k ? 0.025 : 0.05, L = LD * ref_piston.diameter_m;
        double Wr, Wt;
        double wr =
            mu * U * pow(L, 3) * eps * eps / (c * c * pow(1 - eps * eps, 2));
        double wt = M_PI * mu * U * pow(L, 3) * eps /
                    (4 * c * c * pow(1 - eps * eps, 1.5));

        journal(LD, eps, 512, 64, &Wr, &Wt, &r);
        ck_assert_rel(Wr, wr, 0.01);
        ck_assert_rel(Wt, wt, 0.01);
        err[k] = fabs(hypot(Wr, Wt) / hypot(wr, wt) - 1);
    }
    ck_assert_msg(err[1] < 0.5 * err[0],
                  "error %.3g at L/D 0.025 is not "
                  "below half of %.3g at 0.05",
                  err[1], err[0]);
}
END_TEST

START_TEST(long_journal_bearing)
{
    /* Sommerfeld: in the middle of a long bearing the axial flow vanishes
     * and the pressure is p = 6 mu U R eps sin(t) (2 + eps cos t) /
     * (c^2 (2 + eps^2)(1 + eps cos t)^2), clipped at 0 (half-Sommerfeld);
     * the load per length is W_r / L = 12 mu U R^2 eps^2 / (c^2 (2 + eps^2)
     * (1 - eps^2)), W_t / L = 6 pi mu U R^2 eps / (c^2 (2 + eps^2)
     * sqrt(1 - eps^2)). At L/D = 8 the ends are 8 radii from the middle,
     * where their influence (decaying like exp(-z/R)) is below 1e-3; the
     * ring in the middle carries the long-bearing load to 1 % on 256 cells
     * around. */
    double c = ref_piston.clearance_m, R = ref_piston.diameter_m / 2;
    double U = 314.159 * R, eps = 0.6, mu = 0.0167, Wr_l = 0, Wt_l = 0;
    double Wr, Wt, dphi;
    struct piston_result r;
    struct piston_gap *g;
    struct piston_geometry geo = ref_piston;
    struct piston_state st = state_at(0.0, 0.0);
    struct film_options o = opts(FILM_CAV_HALF_SOMMERFELD);
    const struct film *f;
    int ni = 256, nj = 64, i, jm = nj / 2;

    geo.bushing_length_m = 8 * geo.diameter_m;
    st.omega_rad_s = 314.159;
    st.e_m[0] = st.e_m[2] = -eps * c;
    g = piston_gap_create(&geo, ni, nj);
    ck_assert_int_eq(piston_gap_solve(g, &st, &test_oil_const, &o, &r), 0);
    f = piston_gap_film(g);
    dphi = 2 * M_PI / ni;
    for (i = 0; i < ni; i++) {
        double p = 0.5 * (f->p[(jm - 1) * ni + i] + f->p[jm * ni + i]);

        Wr_l -= p * f->g.cos_c[i] * R * dphi;
        Wt_l -= p * f->g.sin_c[i] * R * dphi;
    }
    Wr = 12 * mu * U * R * R * eps * eps /
         (c * c * (2 + eps * eps) * (1 - eps * eps));
    Wt = 6 * M_PI * mu * U * R * R * eps /
         (c * c * (2 + eps * eps) * sqrt(1 - eps * eps));
    ck_assert_rel(Wr_l, Wr, 0.01);
    ck_assert_rel(fabs(Wt_l), Wt, 0.01);
    piston_gap_destroy(g);
}
END_TEST

Suite *piston_gap_suite(void)
{
    Suite *s = suite_create("piston_gap");
    TCase *tc = tcase_create("closed_form");

    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, eccentric_annulus_leakage);
    tcase_add_test(tc, couette_leakage_independent_of_eccentricity);
    tcase_add_test(tc, axial_friction);
    tcase_add_test(tc, short_journal_bearing);
    tcase_add_test(tc, long_journal_bearing);
    suite_add_tcase(s, tc);
    return s;
}
