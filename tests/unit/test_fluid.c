/*
 * test_fluid.c: fluid properties against their defining formulas.
 */
#include <math.h>

#include "solver/fluid.h"
#include "suites.h"
#include "testutil.h"

START_TEST(viscosity_follows_eq10)
{
    /* 200 bar raises mu by exp(0.34); 10 K lowers it by exp(-0.36). */
    double mu = fluid_viscosity(&test_oil_hlp32, 200e5, 62.0);

    ck_assert_double_eq_tol(mu, 0.0167 * exp(0.34 - 0.36), 1e-15);
    ck_assert_double_eq_tol(fluid_viscosity(&test_oil_hlp32, 0.0, 52.0), 0.0167,
                            1e-15);
    /* a film carries no tension: negative pressure counts as zero */
    ck_assert_double_eq(fluid_viscosity(&test_oil_hlp32, -1e5, 52.0),
                        fluid_viscosity(&test_oil_hlp32, 0.0, 52.0));
}
END_TEST

START_TEST(density_consistent_with_bulk_modulus)
{
    struct fluid f = test_oil_hlp32;
    double p, dp = 1e3;

    /* d(rho)/dp = rho / K(p), checked by central differences, for a
     * constant and a pressure-dependent bulk modulus */
    for (int k = 0; k < 2; k++) {
        f.K1 = k ? 11.0 : 0.0;
        for (p = 0.0; p <= 400e5; p += 100e5) {
            double d = (fluid_density(&f, p + dp) - fluid_density(&f, p - dp)) /
                       (2 * dp);
            double want = fluid_density(&f, p) / fluid_bulk_modulus(&f, p);

            ck_assert_double_eq_tol(d / want, 1.0, 1e-7);
        }
    }
    ck_assert_double_eq(fluid_density(&test_oil_hlp32, 0.0), 849.0);
}
END_TEST

START_TEST(one_viscosity_cap)
{
    /* Past alpha_p p = FLUID_PIEZO_CAP the viscosity stays at its value
     * there (5,800 bar here is alpha_p p = 9.9): the same law the reduced
     * pressure of the Reynolds solve transforms, whose slope dq/dp must be
     * mu(0)/mu(p) on both sides of the cap, and whose inverse returns p. */
    const struct fluid *f = &test_oil_hlp32;
    double a = f->alpha_p_1_Pa, p_cap = FLUID_PIEZO_CAP / a, p, dp = 1.0;

    ck_assert_rel(fluid_viscosity(f, 5800e5, 52.0),
                  fluid_viscosity(f, 2.0 * p_cap, 52.0), 1e-15);
    ck_assert_rel(fluid_viscosity(f, 5800e5, 52.0),
                  fluid_viscosity(f, p_cap, 52.0), 1e-14);
    ck_assert_rel(fluid_viscosity(f, p_cap, 52.0),
                  0.0167 * exp(FLUID_PIEZO_CAP), 1e-14);
    for (p = 0.2 * p_cap; p < 3.0 * p_cap; p += 0.37 * p_cap) {
        double q = fluid_reduced_pressure(a, p), d;
        double slope = (fluid_reduced_pressure(a, p + dp) -
                        fluid_reduced_pressure(a, p - dp)) /
                       (2 * dp);

        ck_assert_rel(
            slope, fluid_viscosity(f, 0.0, 52.0) / fluid_viscosity(f, p, 52.0),
            1e-6);
        ck_assert_rel(fluid_pressure_from_reduced(a, q, &d), p, 1e-12);
        ck_assert_rel(d, 1.0 / slope, 1e-6);
    }
}
END_TEST

START_TEST(viscosity_from_the_reduced_pressure)
{
    /* The Reynolds solve's viscosity from its reduced pressure, mu_T dp/dq
     * (no exp()), is fluid_viscosity() at the pressure it returns: below
     * ambient, along the Barus law, at and beyond the cap, at 52 and 90
     * C, and for an oil without piezoviscosity; the cap's literals are
     * those of libm to the last bit but one. */
    struct fluid f = test_oil_hlp32;
    const double q_cap = FLUID_PIEZO_CAP_AQ / f.alpha_p_1_Pa;
    double a = f.alpha_p_1_Pa, q, T;
    int k;

    ck_assert_double_le(fabs(FLUID_PIEZO_CAP_AQ + expm1(-FLUID_PIEZO_CAP)),
                        2e-16);
    ck_assert_double_le(fabs(FLUID_PIEZO_CAP_EXP / exp(FLUID_PIEZO_CAP) - 1.0),
                        3e-16);
    for (k = 0; k < 2; k++) {
        if (k == 1)
            f.alpha_p_1_Pa = a = 0.0;
        for (T = 52.0; T <= 90.0; T += 38.0)
            for (q = -0.3 * q_cap; q < 2.5 * q_cap; q += 0.11 * q_cap) {
                double mu_T = fluid_viscosity(&f, 0.0, T), mu;
                double p =
                    fluid_pressure_viscosity_from_reduced(a, q, mu_T, &mu);

                ck_assert_double_eq(p, fluid_pressure_from_reduced(a, q, NULL));
                ck_assert_rel(mu, fluid_viscosity(&f, p, T), 1e-13);
            }
    }
}
END_TEST

Suite *fluid_suite(void)
{
    Suite *s = suite_create("fluid");
    TCase *tc = tcase_create("properties");

    tcase_add_test(tc, viscosity_follows_eq10);
    tcase_add_test(tc, density_consistent_with_bulk_modulus);
    tcase_add_test(tc, one_viscosity_cap);
    tcase_add_test(tc, viscosity_from_the_reduced_pressure);
    suite_add_tcase(s, tc);
    return s;
}
