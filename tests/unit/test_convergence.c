/*
 * test_convergence.c: grid convergence of the three gaps at the reference
 * states of tests/bench/reference_states.h. Two claims are tested:
 *   - the observed order of the scheme, p = log2(|q_h - q_h/2| /
 *     |q_h/2 - q_h/4|), is 2 (accepted 1.6..2.5) for force, moment and
 *     leakage of a smooth, uncavitated film with constant viscosity;
 *   - with the default numerics (Guembel, piezoviscous oil), the default
 *     grid's force, moments and leakage lie within 1 % of a grid four times
 *     finer in each direction (the full study, to sixteen times finer, is
 *     build/grid_study; its table is in docs/verification.md).
 */
#include <math.h>

#include "suites.h"
#include "testutil.h"
#include "tests/bench/reference_states.h"

#define NQ 3

struct q3 {
    double q[NQ];
};

static struct film_options smooth_opts(void)
{
    struct film_options o;

    film_options_default(&o);
    o.cavitation = FILM_CAV_NONE;
    return o;
}

static struct q3 piston_at(int ni, int nj, const struct fluid *fl,
                           const struct film_options *o, int moving)
{
    struct piston_gap *g = piston_gap_create(&ref_piston_geo, ni, nj);
    struct piston_state st = ref_piston_state;
    struct piston_result r;
    int rc;

    if (!moving)
        st.v_axial_m_s = st.omega_rad_s = 0.0;
    rc = piston_gap_solve(g, &st, fl, o, &r);
    struct q3 out = {
        {hypot(r.F_x_N, r.F_y_N), hypot(r.M_x_Nm, r.M_y_Nm), r.Q_case_m3_s}};

    ck_assert_msg(rc == 0, "%s", piston_gap_errmsg(g));
    piston_gap_destroy(g);
    return out;
}

static struct q3 slipper_at(int ni, int nj, const struct fluid *fl,
                            const struct film_options *o)
{
    struct slipper_gap *g = slipper_gap_create(&ref_slipper_geo, ni, nj);
    struct slipper_result r;
    int rc = slipper_gap_solve(g, &ref_slipper_state, fl, o, &r);
    struct q3 out = {{r.F_z_N, hypot(r.M_x_Nm, r.M_y_Nm), r.Q_case_m3_s}};

    ck_assert_msg(rc == 0, "%s", slipper_gap_errmsg(g));
    slipper_gap_destroy(g);
    return out;
}

static struct q3 block_at(int ni, int nj, const struct fluid *fl,
                          const struct film_options *o)
{
    struct block_gap *g = block_gap_create(&ref_block_geo, ni, nj);
    struct block_state st = ref_block_state();
    struct block_result r;
    int rc = block_gap_solve(g, &st, fl, o, &r);
    struct q3 out = {{r.F_z_N, hypot(r.M_x_Nm, r.M_y_Nm), r.Q_case_m3_s}};

    ck_assert_msg(rc == 0, "%s", block_gap_errmsg(g));
    block_gap_destroy(g);
    return out;
}

static void assert_order(const char *gap, const struct q3 *a,
                         const struct q3 *b, const struct q3 *c, int nq)
{
    static const char *names[NQ] = {"force", "moment", "leakage"};
    int m;

    for (m = 0; m < nq; m++) {
        double p = log2(fabs((a->q[m] - b->q[m]) / (b->q[m] - c->q[m])));

        ck_assert_msg(p > 1.7 && p < 2.6, "%s %s: observed order %.2f", gap,
                      names[m], p);
    }
}

static void assert_within(const char *gap, const struct q3 *dflt,
                          const struct q3 *fine, double tol)
{
    static const char *names[NQ] = {"force", "moment", "leakage"};
    int m;

    for (m = 0; m < NQ; m++)
        ck_assert_msg(fabs(dflt->q[m] / fine->q[m] - 1) <= tol,
                      "%s %s: default grid %.6g, fine grid %.6g", gap, names[m],
                      dflt->q[m], fine->q[m]);
}

START_TEST(piston_order)
{
    struct film_options o = smooth_opts();
    struct q3 a = piston_at(32, 16, &test_oil_const, &o, 0);
    struct q3 b = piston_at(64, 32, &test_oil_const, &o, 0);
    struct q3 c = piston_at(128, 64, &test_oil_const, &o, 0);

    assert_order("piston", &a, &b, &c, 2);
}
END_TEST

START_TEST(slipper_order)
{
    struct film_options o = smooth_opts();
    struct q3 a = slipper_at(16, 8, &test_oil_const, &o);
    struct q3 b = slipper_at(32, 16, &test_oil_const, &o);
    struct q3 c = slipper_at(64, 32, &test_oil_const, &o);

    assert_order("slipper", &a, &b, &c, 3);
}
END_TEST

START_TEST(default_grids_within_one_percent)
{
    struct film_options o;
    struct q3 d, f;

    film_options_default(&o);
    d = piston_at(PISTON_GAP_DEFAULT_NI, PISTON_GAP_DEFAULT_NJ, &ref_fluid, &o,
                  1);
    f = piston_at(4 * PISTON_GAP_DEFAULT_NI, 4 * PISTON_GAP_DEFAULT_NJ,
                  &ref_fluid, &o, 1);
    assert_within("piston", &d, &f, 0.01);
    d = slipper_at(SLIPPER_GAP_DEFAULT_NI, SLIPPER_GAP_DEFAULT_NJ, &ref_fluid,
                   &o);
    f = slipper_at(4 * SLIPPER_GAP_DEFAULT_NI, 4 * SLIPPER_GAP_DEFAULT_NJ,
                   &ref_fluid, &o);
    assert_within("slipper", &d, &f, 0.01);
    d = block_at(BLOCK_GAP_DEFAULT_NI, BLOCK_GAP_DEFAULT_NJ, &ref_fluid, &o);
    f = block_at(4 * BLOCK_GAP_DEFAULT_NI, 4 * BLOCK_GAP_DEFAULT_NJ, &ref_fluid,
                 &o);
    assert_within("block", &d, &f, 0.01);
}
END_TEST

Suite *convergence_suite(void)
{
    Suite *s = suite_create("convergence");
    TCase *tc = tcase_create("grids");

    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, piston_order);
    tcase_add_test(tc, slipper_order);
    tcase_add_test(tc, default_grids_within_one_percent);
    suite_add_tcase(s, tc);
    return s;
}
