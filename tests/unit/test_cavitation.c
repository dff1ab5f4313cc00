/*
 * test_cavitation.c: the cavitation models. JFO (Elrod-Adams) must
 * conserve mass to round-off and keep 0 <= theta <= 1 with p = p_cav where
 * theta < 1; Guembel must report the mass it does not conserve; a film with
 * no supply has no unique JFO state and must fail, not invent one.
 */
#include <math.h>
#include <string.h>

#include "solver/errors.h"
#include "solver/piston_gap.h"
#include "solver/slipper_gap.h"
#include "suites.h"
#include "testutil.h"

static const struct piston_geometry ref_piston = {
    .diameter_m = 0.021, .clearance_m = 10e-6, .bushing_length_m = 0.040};

/* A tilted, spinning piston fed by a pressure difference: a real supply. */
static struct piston_state fed_piston(void)
{
    struct piston_state st = {0};

    st.e_m[0] = 6e-6;
    st.e_m[1] = 2e-6;
    st.e_m[2] = -5e-6;
    st.e_m[3] = 3e-6;
    st.omega_rad_s = 314.159;
    st.v_axial_m_s = 1.5;
    st.p_chamber_Pa = 20e5;
    st.p_case_Pa = 1e5;
    st.T_chamber_C = st.T_case_C = 52.0;
    return st;
}

static int solve_piston(const struct piston_state *st, enum film_cavitation cav,
                        struct piston_result *r, struct piston_gap **keep)
{
    struct piston_gap *g = piston_gap_create(&ref_piston, 96, 32);
    struct film_options o;
    int rc;

    ck_assert_ptr_nonnull(g);
    film_options_default(&o);
    o.cavitation = cav;
    rc = piston_gap_solve(g, st, &test_oil_const, &o, r);
    if (keep)
        *keep = g;
    else
        piston_gap_destroy(g);
    return rc;
}

START_TEST(jfo_conserves_mass)
{
    struct piston_state st = fed_piston();
    struct piston_result r;
    struct piston_gap *g;
    const struct film *f;
    const struct film_mass_balance *m;
    int c, cav = 0;

    ck_assert_int_eq(solve_piston(&st, FILM_CAV_JFO, &r, &g), 0);
    f = piston_gap_film(g);
    m = &r.s.rep.mass;
    ck_assert_int_gt(r.s.rep.cavitated_cells, 10);
    ck_assert_msg(fabs(m->imbalance_m3_s) <= 1e-10 * m->out_m3_s,
                  "imbalance %.3g of outflow %.3g", m->imbalance_m3_s,
                  m->out_m3_s);
    for (c = 0; c < f->n; c++) {
        ck_assert_double_ge(f->theta[c], -1e-12);
        ck_assert_double_le(f->theta[c], 1.0 + 1e-9);
        ck_assert_double_ge(f->p[c], -1e-6);
        if (f->theta[c] < 1.0 - 1e-9) {
            ck_assert_double_eq(f->p[c], 0.0);
            cav++;
        }
    }
    ck_assert_int_gt(cav, 0);
    piston_gap_destroy(g);
}
END_TEST

START_TEST(guembel_reports_its_imbalance)
{
    /* Clipping creates mass where it clips: the balance shows it, and it
     * is the sum of what the boundaries and the squeeze do not account
     * for. Without cavitation the same bookkeeping closes to round-off. */
    struct piston_state st = fed_piston();
    struct piston_result r, rn;
    const struct film_mass_balance *m = &r.s.rep.mass;

    ck_assert_int_eq(solve_piston(&st, FILM_CAV_GUEMBEL, &r, NULL), 0);
    ck_assert_int_gt(r.s.rep.cavitated_cells, 10);
    ck_assert_double_gt(fabs(m->imbalance_m3_s), 1e-4 * m->out_m3_s);
    ck_assert_abs(m->imbalance_m3_s, m->in_m3_s - m->out_m3_s - m->dVdt_m3_s,
                  1e-15);
    ck_assert_int_eq(solve_piston(&st, FILM_CAV_NONE, &rn, NULL), 0);
    ck_assert_double_le(fabs(rn.s.rep.mass.imbalance_m3_s),
                        1e-10 * rn.s.rep.mass.out_m3_s);
}
END_TEST

START_TEST(guembel_is_complementary)
{
    /* The converged Swift-Stieber state: p >= 0 everywhere, and the
     * cavitated cells would lose fluid (net outflow >= 0), so no pressure
     * could build there. Its load exceeds the half-Sommerfeld one, which
     * ignores the subambient flow the clipped cells would draw. */
    struct piston_state st = fed_piston();
    struct piston_result rg, rh;
    struct piston_gap *g;
    const struct film *f;
    int c;

    st.p_chamber_Pa = st.p_case_Pa = 0.0;
    st.v_axial_m_s = 0.0;
    ck_assert_int_eq(solve_piston(&st, FILM_CAV_GUEMBEL, &rg, &g), 0);
    f = piston_gap_film(g);
    for (c = 0; c < f->n; c++)
        ck_assert_double_ge(f->p[c], 0.0);
    ck_assert_int_eq(solve_piston(&st, FILM_CAV_HALF_SOMMERFELD, &rh, NULL), 0);
    ck_assert_double_gt(hypot(rg.F_x_N, rg.F_y_N), hypot(rh.F_x_N, rh.F_y_N));
    piston_gap_destroy(g);
}
END_TEST

START_TEST(jfo_without_supply_fails)
{
    /* verification.md's trap: a spinning piston with both ends at the same
     * ambient pressure has no unique Elrod-Adams steady state. The solver
     * must say so instead of returning a film. */
    struct piston_state st = fed_piston();
    struct piston_result r;
    struct piston_gap *g;
    int rc;

    st.p_chamber_Pa = st.p_case_Pa = 0.0;
    st.v_axial_m_s = 0.0;
    st.e_m[0] = st.e_m[2] = 6e-6;
    st.e_m[1] = st.e_m[3] = 0.0;
    rc = solve_piston(&st, FILM_CAV_JFO, &r, &g);
    ck_assert_msg(rc == SOLVER_EILLPOSED, "rc %d: %s", rc,
                  piston_gap_errmsg(g));
    ck_assert_ptr_nonnull(strstr(piston_gap_errmsg(g), "no supply"));
    piston_gap_destroy(g);
}
END_TEST

START_TEST(slipper_jfo_conserves_mass)
{
    /* A tilted slipper sliding fast at low pocket pressure cavitates in
     * its divergent part; JFO closes the balance of film + pocket +
     * orifice to round-off. */
    struct slipper_geometry geo = {0.009, 0.013, 1.0e-3, 0.08};
    struct slipper_gap *g = slipper_gap_create(&geo, 48, 16);
    struct slipper_state st = {0};
    struct slipper_result r;
    struct film_options o;
    const struct film_mass_balance *m = &r.s.rep.mass;

    st.h_m[0] = 9e-6;
    st.h_m[1] = 14e-6;
    st.h_m[2] = 4e-6;
    st.u_m_s[0] = 12.0;
    st.p_chamber_Pa = 2e5;
    st.p_case_Pa = 1e5;
    st.T_chamber_C = st.T_case_C = 52.0;
    film_options_default(&o);
    o.cavitation = FILM_CAV_JFO;
    ck_assert_int_eq(slipper_gap_solve(g, &st, &test_oil_const, &o, &r), 0);
    ck_assert_int_gt(r.s.rep.cavitated_cells, 0);
    ck_assert_msg(fabs(m->imbalance_m3_s) <= 1e-10 * m->out_m3_s,
                  "imbalance %.3g of outflow %.3g", m->imbalance_m3_s,
                  m->out_m3_s);
    slipper_gap_destroy(g);
}
END_TEST

Suite *cavitation_suite(void)
{
    Suite *s = suite_create("cavitation");
    TCase *tc = tcase_create("models");

    tcase_add_test(tc, jfo_conserves_mass);
    tcase_add_test(tc, guembel_reports_its_imbalance);
    tcase_add_test(tc, guembel_is_complementary);
    tcase_add_test(tc, jfo_without_supply_fails);
    tcase_add_test(tc, slipper_jfo_conserves_mass);
    suite_add_tcase(s, tc);
    return s;
}
