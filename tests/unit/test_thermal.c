/*
 * test_thermal.c: the energy equation. Closed forms: the throttling
 * temperature rise of an adiabatic slot, and the wall-cooled Couette film;
 * balances: dissipation = heat carried out + heat to the walls (+ the
 * itemised defect of a non-conservative cavitation model), to round-off;
 * a solve without the energy equation reports the same dissipation.
 */
#include <math.h>

#include "solver/energy.h"
#include "solver/errors.h"
#include "solver/piston_gap.h"
#include "suites.h"
#include "testutil.h"

static const struct piston_geometry ref_piston = {
    .diameter_m = 0.021, .clearance_m = 10e-6, .bushing_length_m = 0.040};

static struct film_options thermal_opts(enum film_cavitation cav)
{
    struct film_options o;

    film_options_default(&o);
    o.cavitation = cav;
    o.thermal = 1;
    o.tol = 1e-9;
    return o;
}

START_TEST(throttling_temperature_rise)
{
    /* An adiabatic concentric slot at rest: all pressure work turns into
     * heat, so the mixed outlet temperature is T_in + dp / (rho cp), 11.8 K
     * for 200 bar, whatever the viscosity does on the way (the discrete
     * dissipation sum G dp^2 equals Q dp exactly): tolerance 1e-9. The
     * oil's viscosity falls with temperature only (alpha_p = 0), so it
     * must fall monotonically along the slot as the film heats. */
    struct fluid fl = test_oil_hlp32;
    struct film_options o = thermal_opts(FILM_CAV_NONE);
    struct piston_gap *g = piston_gap_create(&ref_piston, 16, 32);
    struct piston_state st = {0};
    struct piston_result r;
    const struct film *f;
    double dp = 200e5, Tout = 0.0, Q = 0.0;
    int i, j, ni = 16, nj = 32;

    fl.alpha_p_1_Pa = 0.0;
    st.p_chamber_Pa = dp + 1e5;
    st.p_case_Pa = 1e5;
    st.T_chamber_C = 52.0;
    st.T_case_C = 40.0; /* nothing flows in from the case */
    ck_assert_int_eq(piston_gap_solve(g, &st, &fl, &o, &r), 0);
    f = piston_gap_film(g);
    for (i = 0; i < ni; i++) {
        double q = f->q_n[nj * ni + i];

        Q += q;
        Tout += q * f->T[(nj - 1) * ni + i];
    }
    Tout /= Q;
    ck_assert_abs(Tout, 52.0 + dp / (849.0 * 2000.0), 1e-9);
    for (j = 1; j < nj; j++) {
        ck_assert_double_gt(f->T[j * ni], f->T[(j - 1) * ni]);
        ck_assert_double_lt(f->mu[j * ni], f->mu[(j - 1) * ni]);
    }
    ck_assert_abs(r.s.rep.energy.imbalance_W, 0.0,
                  1e-9 * r.s.rep.energy.dissipated_W);
    piston_gap_destroy(g);
}
END_TEST

START_TEST(wall_cooled_couette_film)
{
    /* A concentric piston spinning between ends at one pressure: no
     * flow in or out, the film's heat goes to the isothermal walls,
     * 12 lambda (T - Tw) / h = mu(T) U^2 / h, i.e.
     * T = Tw + mu0 exp(-k_T (T - T0)) U^2 / (12 lambda), solved here by
     * fixed point. Uniform film: tolerance 1e-7 K. */
    struct fluid fl = test_oil_hlp32;
    struct film_options o = thermal_opts(FILM_CAV_NONE);
    struct piston_gap *g = piston_gap_create(&ref_piston, 16, 8);
    struct piston_state st = {0};
    struct piston_result r;
    double U = 314.159 * 0.0105, T = 52.0, Tw = 60.0;
    int c, k;

    fl.alpha_p_1_Pa = 0.0;
    o.walls = FILM_WALLS_ISOTHERMAL;
    o.wall_T_C = Tw;
    st.omega_rad_s = 314.159;
    st.p_chamber_Pa = st.p_case_Pa = 1e5;
    st.T_chamber_C = st.T_case_C = 52.0;
    ck_assert_int_eq(piston_gap_solve(g, &st, &fl, &o, &r), 0);
    for (k = 0; k < 200; k++)
        T = Tw + fluid_viscosity(&fl, 0.0, T) * U * U / (12 * 0.125);
    for (c = 0; c < piston_gap_film(g)->n; c++)
        ck_assert_abs(piston_gap_film(g)->T[c], T, 1e-7);
    ck_assert_rel(r.s.rep.energy.walls_W, r.s.power_loss_W, 1e-9);
    piston_gap_destroy(g);
}
END_TEST

/* A piston in a busy state: tilted, sliding, spinning, squeezing at
 * 220 bar. With adiabatic walls (all heat leaving with the fluid) a tilt in
 * both planes leaves stagnant zones that only conduction along the film
 * cools, and the coupled iteration cannot settle (the solver says so); the
 * adiabatic cases use the tilt in one plane, the isothermal ones both. */
static struct piston_state busy_piston(int both_planes)
{
    struct piston_state st = {0};

    st.e_m[0] = 7e-6;
    st.e_m[1] = both_planes ? -2e-6 : 0.0;
    st.e_m[2] = -6e-6;
    st.e_m[3] = both_planes ? 4e-6 : 0.0;
    st.de_m_s[0] = 1e-5;
    st.omega_rad_s = 314.159;
    st.v_axial_m_s = -3.0;
    st.p_chamber_Pa = 220e5;
    st.p_case_Pa = 1e5;
    st.T_chamber_C = 52.0;
    st.T_case_C = 45.0;
    return st;
}

START_TEST(energy_balance_closes)
{
    /* dissipation = enthalpy out - in + stored + walls + defect, for each
     * cavitation model and both wall conditions, to 1e-6 of the
     * dissipation at a coupling tolerance of 1e-7; the defect is zero for
     * JFO and none, and what Guembel does not conserve for Guembel. */
    static const enum film_cavitation cavs[] = {FILM_CAV_NONE, FILM_CAV_GUEMBEL,
                                                FILM_CAV_JFO};
    size_t k;
    int walls;

    for (walls = 0; walls < 2; walls++) {
        struct piston_state st = busy_piston(walls);

        for (k = 0; k < 3; k++) {
            struct film_options o = thermal_opts(cavs[k]);
            struct piston_gap *g = piston_gap_create(&ref_piston, 64, 32);
            struct piston_result r;
            const struct film_energy_balance *e = &r.s.rep.energy;
            int rc;

            o.walls = walls ? FILM_WALLS_ISOTHERMAL : FILM_WALLS_ADIABATIC;
            o.wall_T_C = 55.0;
            o.tol = 1e-7;
            rc = piston_gap_solve(g, &st, &test_oil_hlp32, &o, &r);
            ck_assert_msg(rc == 0, "%s", piston_gap_errmsg(g));
            /* the Couette heating is linearised in T inside the energy
             * solve; the last temperature step (~ tol / k_T) leaves that
             * much of the balance open */
            ck_assert_abs(e->imbalance_W, 0.0, 1e-6 * e->dissipated_W);
            if (cavs[k] != FILM_CAV_GUEMBEL)
                ck_assert_abs(e->defect_W, 0.0, 1e-8 * e->dissipated_W);
            ck_assert_double_gt(e->dissipated_W, 10.0);
            ck_assert_double_gt(r.s.T_max_C, 52.0);
            piston_gap_destroy(g);
        }
    }
}
END_TEST

START_TEST(heated_film_thins_its_viscosity)
{
    /* The thermal solve of the busy piston lowers the viscosity below the
     * isothermal value where it heats, and so lowers the friction. */
    struct piston_state st = busy_piston(0);
    struct film_options ot = thermal_opts(FILM_CAV_GUEMBEL);
    struct film_options oi = ot;
    struct piston_gap *g = piston_gap_create(&ref_piston, 64, 32);
    struct piston_result rt, ri;
    const struct film *f;
    int c, hotter = 0;

    oi.thermal = 0;
    ck_assert_int_eq(piston_gap_solve(g, &st, &test_oil_hlp32, &oi, &ri), 0);
    ck_assert_int_eq(piston_gap_solve(g, &st, &test_oil_hlp32, &ot, &rt), 0);
    f = piston_gap_film(g);
    for (c = 0; c < f->n; c++) {
        double mu_iso = fluid_viscosity(&test_oil_hlp32, f->p[c], 52.0);

        if (f->T[c] > 53.0) {
            ck_assert_double_lt(f->mu[c], mu_iso);
            hotter++;
        }
    }
    ck_assert_int_gt(hotter, f->n / 4);
    ck_assert_double_lt(fabs(rt.F_T_axial_N), fabs(ri.F_T_axial_N));
    piston_gap_destroy(g);
}
END_TEST

START_TEST(an_isothermal_solve_reports_its_dissipation)
{
    /* Without the energy equation a solve reports the dissipation alone
     * (energy_dissipation()): the value the whole balance computes from
     * the same fields, the other terms zero. A tilted, sliding, spinning
     * piston with cavitation. */
    struct film_options o;
    struct piston_gap *g = piston_gap_create(&ref_piston, 32, 16);
    struct piston_state st = {0};
    struct piston_result r;
    struct film *f;
    double diss;

    film_options_default(&o);
    st.e_m[0] = 3e-6;
    st.e_m[3] = -2e-6;
    st.v_axial_m_s = -2.0;
    st.omega_rad_s = 314.0;
    st.p_chamber_Pa = 220e5;
    st.p_case_Pa = 1e5;
    st.T_chamber_C = st.T_case_C = 52.0;
    ck_assert_int_eq(piston_gap_solve(g, &st, &test_oil_hlp32, &o, &r), 0);
    f = piston_gap_film_mut(g);
    diss = f->rep.energy.dissipated_W;
    ck_assert_double_gt(diss, 1.0);
    ck_assert_double_eq(f->rep.energy.convected_W, 0.0);
    ck_assert_double_eq(f->rep.energy.walls_W, 0.0);
    ck_assert_double_eq(r.s.power_loss_W, diss);
    energy_balance(f, &test_oil_hlp32, &o);
    ck_assert_rel(f->rep.energy.dissipated_W, diss, 1e-14);
    piston_gap_destroy(g);
}
END_TEST

Suite *thermal_suite(void)
{
    Suite *s = suite_create("thermal");
    TCase *tc = tcase_create("energy");

    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, throttling_temperature_rise);
    tcase_add_test(tc, wall_cooled_couette_film);
    tcase_add_test(tc, energy_balance_closes);
    tcase_add_test(tc, heated_film_thins_its_viscosity);
    tcase_add_test(tc, an_isothermal_solve_reports_its_dissipation);
    suite_add_tcase(s, tc);
    return s;
}
