/*
 * test_valve_plate.c: kidney/port opening areas (annular-sector overlaps,
 * V-notch grooves, wrap through 0) and the smooth orifice law.
 */
#include <math.h>

#include "solver/errors.h"
#include "solver/valve_plate.h"
#include "suites.h"
#include "testutil.h"

#define DEG (M_PI / 180.0)

/* The reference valve plate (reference-75cc.md): 26 deg kidneys over
 * 35..44 mm, ports 15..165 and 195..345 deg (30 deg bridges, 2 deg of
 * positive overlap each side), 10 deg grooves of 1 mm^2. */
static struct valve_plate reference(double groove_deg)
{
    struct valve_plate vp = {.kidney_rad = 26.0 * DEG,
                             .r_inner_m = 35e-3,
                             .r_outer_m = 44e-3,
                             .hp_rad = {15.0 * DEG, 165.0 * DEG},
                             .lp_rad = {195.0 * DEG, 345.0 * DEG},
                             .groove_rad = groove_deg * DEG,
                             .groove_area_m2 = 1e-6,
                             .Cd = 0.7,
                             .dp_transition_Pa = 1e4};
    return vp;
}

/* Area of an annular sector of dtheta over the kidney radii. */
static double sector(double dtheta)
{
    return 0.5 * dtheta * (44e-3 * 44e-3 - 35e-3 * 35e-3);
}

START_TEST(areas_open_closed_partial)
{
    struct valve_plate vp = reference(0.0);
    double hp, lp;

    /* fully open: the kidney's area */
    valve_plate_areas(&vp, 90.0 * DEG, &hp, &lp);
    ck_assert_rel(hp, sector(26.0 * DEG), 1e-14);
    ck_assert_double_eq(lp, 0.0);
    ck_assert_rel(valve_plate_kidney_area(&vp), sector(26.0 * DEG), 1e-15);
    valve_plate_areas(&vp, 270.0 * DEG, &hp, &lp);
    ck_assert_rel(lp, sector(26.0 * DEG), 1e-14);
    ck_assert_double_eq(hp, 0.0);
    /* closed on both bridges (and within the 2 deg of overlap) */
    for (double th = -1.9; th <= 1.9; th += 0.1) {
        valve_plate_areas(&vp, th * DEG, &hp, &lp);
        ck_assert(hp == 0.0 && lp == 0.0);
        valve_plate_areas(&vp, (180.0 + th) * DEG, &hp, &lp);
        ck_assert(hp == 0.0 && lp == 0.0);
    }
    /* partly open: kidney 7..33 deg over the port from 15: 18 deg */
    valve_plate_areas(&vp, 20.0 * DEG, &hp, &lp);
    ck_assert_rel(hp, sector(18.0 * DEG), 1e-13);
    /* leaving the HP port at 165: kidney 160..186 keeps 5 deg */
    valve_plate_areas(&vp, 173.0 * DEG, &hp, &lp);
    ck_assert_rel(hp, sector(5.0 * DEG), 1e-12);
    ck_assert_double_eq(lp, 0.0);
    /* theta = -20 deg is 340: kidney 327..353 keeps 18 deg of the LP
     * port's end at 345 */
    valve_plate_areas(&vp, -20.0 * DEG, &hp, &lp);
    ck_assert_rel(lp, sector(18.0 * DEG), 1e-12);
    ck_assert_double_eq(hp, 0.0);
}
END_TEST

START_TEST(areas_wrap_through_zero)
{
    /* a port from 0 and one up to 2 pi: kidneys reaching across 0 */
    struct valve_plate vp = reference(0.0);
    double hp, lp, hp2, lp2;

    vp.hp_rad[0] = 0.0;
    vp.hp_rad[1] = 150.0 * DEG;
    vp.lp_rad[0] = 200.0 * DEG;
    vp.lp_rad[1] = 2.0 * M_PI;
    /* kidney -8..18 deg: 18 deg over HP, 8 deg over the LP end */
    valve_plate_areas(&vp, 5.0 * DEG, &hp, &lp);
    ck_assert_rel(hp, sector(18.0 * DEG), 1e-12);
    ck_assert_rel(lp, sector(8.0 * DEG), 1e-12);
    /* the same kidney named by any turn */
    valve_plate_areas(&vp, 5.0 * DEG + 2.0 * M_PI, &hp2, &lp2);
    ck_assert_rel(hp2, hp, 1e-12);
    ck_assert_rel(lp2, lp, 1e-12);
    valve_plate_areas(&vp, 5.0 * DEG - 4.0 * M_PI, &hp2, &lp2);
    ck_assert_rel(hp2, hp, 1e-12);
    ck_assert_rel(lp2, lp, 1e-12);
    /* kidney 342..368 deg */
    valve_plate_areas(&vp, 355.0 * DEG, &hp, &lp);
    ck_assert_rel(hp, sector(8.0 * DEG), 1e-12);
    ck_assert_rel(lp, sector(18.0 * DEG), 1e-12);
}
END_TEST

START_TEST(groove_rises_quadratically)
{
    struct valve_plate vp = reference(10.0);
    double G = vp.groove_area_m2, hp, lp;

    /* HP groove 5..15 deg; the kidney's leading edge is at theta + 13 */
    for (double x = 0.0; x <= 10.0; x += 0.5) {
        valve_plate_areas(&vp, (5.0 + x - 13.0) * DEG, &hp, &lp);
        ck_assert_abs(hp, G * (x / 10.0) * (x / 10.0), 1e-12 * G);
    }
    /* before the tip: nothing */
    valve_plate_areas(&vp, (5.0 - 0.1 - 13.0) * DEG, &hp, &lp);
    ck_assert_double_eq(hp, 0.0);
    /* past the port's edge the groove stays open beside the overlap */
    valve_plate_areas(&vp, (15.0 + 3.0 - 13.0) * DEG, &hp, &lp);
    ck_assert_rel(hp, G + sector(3.0 * DEG), 1e-12);
    /* and the opening is capped at the kidney's area */
    valve_plate_areas(&vp, 30.0 * DEG, &hp, &lp);
    ck_assert_rel(hp, sector(26.0 * DEG), 1e-14);
    /* the LP groove 185..195 deg, its penetration 8 deg at theta = 180 */
    valve_plate_areas(&vp, 180.0 * DEG, &hp, &lp);
    ck_assert_rel(lp, 0.64 * G, 1e-9);
    ck_assert_double_eq(hp, 0.0);
    /* no groove at the trailing edges: leaving the HP port at 165 */
    valve_plate_areas(&vp, (165.0 + 13.0 - 0.5) * DEG, &hp, &lp);
    ck_assert_rel(hp, sector(0.5 * DEG), 1e-9);
}
END_TEST

START_TEST(areas_symmetric_and_continuous)
{
    struct valve_plate vp = reference(10.0), plain = reference(0.0);
    double h = 0.01 * DEG, prev_hp = -1.0, prev_lp = -1.0;
    /* the steepest rise: a sector's d(area)/d(theta), or the groove's
     * 2 G / g at the port edge */
    double slope = fmax(sector(1.0), 2.0 * vp.groove_area_m2 / vp.groove_rad);

    for (double th = 0.0; th < 2.0 * M_PI; th += h) {
        double hp, lp, hp2, lp2;

        /* the plate is the same after half a turn with the ports swapped */
        valve_plate_areas(&vp, th, &hp, &lp);
        valve_plate_areas(&vp, th + M_PI, &hp2, &lp2);
        ck_assert_abs(hp, lp2, 1e-12 * sector(1.0));
        ck_assert_abs(lp, hp2, 1e-12 * sector(1.0));
        /* continuous: no step larger than the steepest slope allows */
        if (prev_hp >= 0.0) {
            ck_assert_abs(hp, prev_hp, 1.001 * slope * h);
            ck_assert_abs(lp, prev_lp, 1.001 * slope * h);
        }
        prev_hp = hp;
        prev_lp = lp;
        /* without grooves each port's opening is symmetric about its
         * middle (90 deg for HP) */
        valve_plate_areas(&plain, 90.0 * DEG + th, &hp, &lp);
        valve_plate_areas(&plain, 90.0 * DEG - th, &hp2, &lp2);
        ck_assert_abs(hp, hp2, 1e-12 * sector(1.0));
    }
}
END_TEST

START_TEST(check_rejects_bad_plates)
{
    struct valve_plate vp = reference(10.0), bad;

    ck_assert_int_eq(valve_plate_check(&vp), 0);
    bad = vp;
    bad.hp_rad[0] = 350.0 * DEG; /* wraps */
    bad.hp_rad[1] = 20.0 * DEG;
    ck_assert_int_eq(valve_plate_check(&bad), SOLVER_EINVAL);
    bad = vp;
    bad.hp_rad[1] = 30.0 * DEG; /* shorter than a kidney */
    ck_assert_int_eq(valve_plate_check(&bad), SOLVER_EINVAL);
    bad = vp;
    bad.lp_rad[0] = 160.0 * DEG; /* overlaps the HP port */
    ck_assert_int_eq(valve_plate_check(&bad), SOLVER_EINVAL);
    bad = vp;
    bad.groove_rad = 40.0 * DEG; /* the groove reaches into the HP port */
    ck_assert_int_eq(valve_plate_check(&bad), SOLVER_EINVAL);
    bad = vp;
    bad.dp_transition_Pa = 0.0;
    ck_assert_int_eq(valve_plate_check(&bad), SOLVER_EINVAL);
    bad = vp;
    bad.r_outer_m = bad.r_inner_m;
    ck_assert_int_eq(valve_plate_check(&bad), SOLVER_EINVAL);
}
END_TEST

START_TEST(orifice_law)
{
    struct valve_plate vp = reference(10.0);
    double A = 20e-6, rho = 849.0, t = vp.dp_transition_Pa, d;
    static const double dps[] = {-3e7, -1e6, -2e4, -1e4, -10.0, 0.0,
                                 3e3,  1e4,  5e4,  1e6,  2e7};

    /* turbulent far above dp_t: the smoothing factor
     * (1 + (dp_t/dp)^2)^(-1/4) is 1 - 2.5e-7 at dp = 1000 dp_t */
    for (double dp = 1e7; dp <= 3e7; dp += 1e7) {
        double Q = valve_plate_flow(&vp, A, 25e5 + dp, 25e5, rho, &d);

        ck_assert_rel(Q, 0.7 * A * sqrt(2.0 * dp / rho), 1e-6);
    }
    for (size_t k = 0; k < sizeof(dps) / sizeof(dps[0]); k++) {
        double dp = dps[k], pb = 20e5, dq, dq2;
        double Q = valve_plate_flow(&vp, A, pb + dp, pb, rho, &dq);
        /* odd in dp, and dQ/dp_a = -dQ/dp_b */
        double Qr = valve_plate_flow(&vp, A, pb, pb + dp, rho, &dq2);
        /* central differences on p_b with a step of 1e-4 of the scale
         * max(|dp|, dp_t): truncation ~1e-8 of the slope */
        double h = 1e-4 * fmax(fabs(dp), t);
        double fd = (valve_plate_flow(&vp, A, pb + dp, pb + h, rho, NULL) -
                     valve_plate_flow(&vp, A, pb + dp, pb - h, rho, NULL)) /
                    (2 * h);

        ck_assert_abs(Qr, -Q, 1e-15 * fabs(Q));
        ck_assert_rel(dq2, dq, 1e-14);
        ck_assert(dq < 0.0);
        ck_assert_rel(dq, fd, 1e-6);
    }
    /* laminar through 0: slope C_d A sqrt(2/rho) / sqrt(dp_t) */
    valve_plate_flow(&vp, A, 1e5, 1e5, rho, &d);
    ck_assert_rel(-d, 0.7 * A * sqrt(2.0 / rho) / sqrt(t), 1e-14);
}
END_TEST

Suite *valve_plate_suite(void)
{
    Suite *s = suite_create("valve_plate");
    TCase *tc = tcase_create("areas and flow");

    tcase_add_test(tc, areas_open_closed_partial);
    tcase_add_test(tc, areas_wrap_through_zero);
    tcase_add_test(tc, groove_rises_quadratically);
    tcase_add_test(tc, areas_symmetric_and_continuous);
    tcase_add_test(tc, check_rejects_bad_plates);
    tcase_add_test(tc, orifice_law);
    suite_add_tcase(s, tc);
    return s;
}
