/*
 * test_kinematics.c: swash plate kinematics against verification.md (the
 * kinematics and the swash plate moment sections): displacement of the
 * reference pump, stroke, velocity, acceleration and volume consistent by
 * finite differences, mean and non-uniformity of the ideal flow, and the
 * sawtooth of the ideal swash plate moment.
 */
#include <math.h>

#include "solver/errors.h"
#include "solver/kinematics.h"
#include "suites.h"
#include "testutil.h"

#define DEG (M_PI / 180.0)

/* The reference pump (reference-75cc.md): z = 9, d_K = 21 mm,
 * R_B = 39.35 mm, 17 deg, 3000 rpm, 3 cm^3 dead volume. */
static struct kinematics reference(int z)
{
    struct kinematics k;

    ck_assert_int_eq(kinematics_init(&k, z, 39.35e-3, 17.0 * DEG, 1.0,
                                     3000.0 * 2.0 * M_PI / 60.0, 21e-3, 3e-6),
                     0);
    return k;
}

START_TEST(displacement_of_the_reference_pump)
{
    struct kinematics k = reference(9), half;

    /* 75 cm^3 (the pitch radius was derived from it, to 0.1 %) */
    ck_assert_rel(kinematics_displacement(&k), 75e-6, 1e-3);
    ck_assert_rel(k.A_K_m2, M_PI * 21e-3 * 21e-3 / 4.0, 1e-15);
    /* the stroke is the volume swept: V(0) - V(pi) = A_K s(pi) */
    ck_assert_rel(kinematics_volume(&k, 0.0) - kinematics_volume(&k, M_PI),
                  k.A_K_m2 * kinematics_stroke(&k, M_PI), 1e-12);
    ck_assert_rel(kinematics_volume(&k, M_PI), 3e-6, 1e-15);
    /* the displacement fraction scales tan(beta), so V_g, linearly */
    ck_assert_int_eq(kinematics_init(&half, 9, 39.35e-3, 17.0 * DEG, 0.5,
                                     k.omega_rad_s, 21e-3, 3e-6),
                     0);
    ck_assert_rel(kinematics_displacement(&half),
                  0.5 * kinematics_displacement(&k), 1e-14);
}
END_TEST

START_TEST(init_rejects_invalid_input)
{
    struct kinematics k = reference(9), before = k;

    ck_assert_int_eq(kinematics_init(&k, 0, 0.04, 0.3, 1.0, 314.0, 0.02, 3e-6),
                     SOLVER_EINVAL);
    ck_assert_int_eq(kinematics_init(&k, 9, 0.04, 0.3, 1.5, 314.0, 0.02, 3e-6),
                     SOLVER_EINVAL);
    ck_assert_int_eq(
        kinematics_init(&k, 9, 0.04, M_PI / 2, 1.0, 314.0, 0.02, 3e-6),
        SOLVER_EINVAL);
    ck_assert_int_eq(kinematics_init(&k, 9, 0.04, 0.3, 1.0, 314.0, 0.02, 0.0),
                     SOLVER_EINVAL);
    ck_assert_int_eq(kinematics_init(&k, 9, 0.04, 0.3, 1.0, NAN, 0.02, 3e-6),
                     SOLVER_EINVAL);
    ck_assert_mem_eq(&k, &before, sizeof(k));
}
END_TEST

START_TEST(derivatives_consistent_by_finite_differences)
{
    struct kinematics k = reference(9);
    double w = k.omega_rad_s, H = k.R_B_m * tan(k.beta_rad);
    double h = 1e-4, phi;

    /* central differences in phi (d/dt = omega d/dphi) have a relative
     * truncation error h^2/6 = 1.7e-9 of the amplitude; 1e-7 of it leaves
     * room for the rounding of s(phi +- h) (1e-16 / h) */
    for (phi = -1.0; phi < 7.5; phi += 0.37) {
        double ds =
            (kinematics_stroke(&k, phi + h) - kinematics_stroke(&k, phi - h)) /
            (2 * h) * w;
        double dv = (kinematics_velocity(&k, phi + h) -
                     kinematics_velocity(&k, phi - h)) /
                    (2 * h) * w;
        double dV =
            (kinematics_volume(&k, phi + h) - kinematics_volume(&k, phi - h)) /
            (2 * h) * w;

        ck_assert_abs(kinematics_velocity(&k, phi), ds, 1e-7 * w * H);
        ck_assert_abs(kinematics_acceleration(&k, phi), dv, 1e-7 * w * w * H);
        ck_assert_abs(kinematics_dvolume_dt(&k, phi), dV,
                      1e-7 * w * H * k.A_K_m2);
        /* the volume shrinks as the piston strokes in */
        ck_assert_abs(kinematics_dvolume_dt(&k, phi),
                      -k.A_K_m2 * kinematics_velocity(&k, phi),
                      1e-12 * w * H * k.A_K_m2);
    }
}
END_TEST

START_TEST(piston_angles_wrap)
{
    struct kinematics k = reference(9);
    int i;

    for (i = 0; i < 9; i++) {
        double a = kinematics_piston_angle(&k, -3.0 * M_PI, i);

        ck_assert(a >= 0.0 && a < 2.0 * M_PI);
        ck_assert_abs(a, fmod(M_PI + 2.0 * M_PI * i / 9, 2.0 * M_PI), 1e-12);
    }
    ck_assert(kinematics_piston_angle(&k, -1e-300, 0) < 2.0 * M_PI);
}
END_TEST

/* Mean and (max - min) / mean of the ideal flow sampled at n points,
 * offset by a fraction of a step so that no sample falls on a kink. */
static void flow_stats(const struct kinematics *k, int n, double *mean,
                       double *nonuni)
{
    double sum = 0.0, qmax = -HUGE_VAL, qmin = HUGE_VAL;
    int j;

    for (j = 0; j < n; j++) {
        double q = kinematics_ideal_flow(k, 2.0 * M_PI * (j + 0.37) / n);

        sum += q;
        qmax = fmax(qmax, q);
        qmin = fmin(qmin, q);
    }
    *mean = sum / n;
    *nonuni = (qmax - qmin) / *mean;
}

START_TEST(ideal_flow_mean_and_nonuniformity)
{
    static const int zs[] = {7, 8, 9, 10, 11};
    int n = 100000, t;

    for (t = 0; t < 5; t++) {
        int z = zs[t];
        struct kinematics k = reference(z);
        double rev_s = 2.0 * M_PI / k.omega_rad_s, mean, nonuni, want, h, tol;

        flow_stats(&k, n, &mean, &nonuni);
        /* the mean is V_g n: the rectangle rule on a periodic function
         * with kinks errs by O(h^2) (h^2 / 24 relative, 1e-10 here) */
        ck_assert_rel(mean, kinematics_displacement(&k) / rev_s, 1e-6);
        want = z % 2 ? M_PI / (2 * z) * tan(M_PI / (4 * z))
                     : M_PI / z * tan(M_PI / (2 * z));
        /* the minima are kinks, missed by up to h |Q'|, the maxima smooth,
         * missed by h^2 |Q''| / 2; |Q'|, |Q''| <= K (z + 1) / 2 with
         * K = A_K omega R_B tan(beta) and Q_mean = K z / pi */
        h = 2.0 * M_PI / n;
        tol = (h + h * h / 2) * (z + 1) / 2.0 * M_PI / z;
        ck_assert_abs(nonuni, want, tol);
        if (z == 9)
            ck_assert_abs(nonuni, 0.01527, 1e-5);
        if (z == 7)
            ck_assert_abs(nonuni, 0.0253, 5e-5);
    }
}
END_TEST

START_TEST(ideal_moment_is_a_sawtooth)
{
    struct kinematics k = reference(9);
    double period = M_PI / 9, sum = 0.0, smax = -HUGE_VAL, smin = HUGE_VAL;
    double dp = 200e5, cb = cos(k.beta_rad), unit;
    int m = 2000, n = 18 * m, j;

    /* M_x in units of dp A_K R_B / cos^2 beta */
    unit = dp * k.A_K_m2 * k.R_B_m / (cb * cb);
    ck_assert_rel(unit, 200e5 * k.A_K_m2 * 39.35e-3 / (cb * cb), 1e-15);
    /* midpoints of n = 18 m steps: the jumps (every pi/9) sit on step
     * boundaries and the slope -sum sin(phi_i) is continuous across them,
     * so the midpoint rule's error terms cancel to O(h^4) */
    for (j = 0; j < n; j++) {
        double phi = 2.0 * M_PI * (j + 0.5) / n;
        double s = kinematics_ideal_moment_sum(&k, phi);

        sum += s;
        smax = fmax(smax, s);
        smin = fmin(smin, s);
        ck_assert_abs(kinematics_ideal_moment_sum(&k, phi + period), s, 1e-12);
    }
    ck_assert_abs(sum / n, 0.0, 1e-9);
    /* between -0.5 and +0.5: the samples come within half a step of the
     * ends, where the slope is at most (z + 1) / 2 */
    ck_assert(smax <= 0.5 + 1e-12 && smin >= -0.5 - 1e-12);
    ck_assert_abs(smax, 0.5, 5.0 * M_PI / n);
    ck_assert_abs(smin, -0.5, 5.0 * M_PI / n);
    /* the jump: +1 where piston 0 enters delivery at phi = 0 */
    ck_assert_abs(kinematics_ideal_moment_sum(&k, 1e-9) -
                      kinematics_ideal_moment_sum(&k, -1e-9),
                  1.0, 1e-7);
}
END_TEST

Suite *kinematics_suite(void)
{
    Suite *s = suite_create("kinematics");
    TCase *tc = tcase_create("closed forms");

    tcase_add_test(tc, displacement_of_the_reference_pump);
    tcase_add_test(tc, init_rejects_invalid_input);
    tcase_add_test(tc, derivatives_consistent_by_finite_differences);
    tcase_add_test(tc, piston_angles_wrap);
    tcase_add_test(tc, ideal_flow_mean_and_nonuniformity);
    tcase_add_test(tc, ideal_moment_is_a_sawtooth);
    suite_add_tcase(s, tc);
    return s;
}
