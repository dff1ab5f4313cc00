/*
 * test_cycle_loads.c: the external loads of the cycle (solver/
 * cycle_loads.h) against hand calculations: the slipper's normal force
 * from the axial balance of piston and slipper; the piston's moments in
 * the film's own sign convention, so that a film can balance them; the
 * retainer, free below its play and a stiff stop above it; the block's
 * tilting moment from a known lateral load, and the block tilting the way
 * that moment turns it.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "solver/body.h"
#include "solver/cycle_loads.h"
#include "solver/errors.h"
#include "solver/motion.h"
#include "suites.h"
#include "testutil.h"

#define DEG (M_PI / 180.0)

struct rig {
    struct cycle_machine m;
    struct kinematics kin;
    struct cycle_loads L;
};

/* The reference pump's masses and lengths (docs/validation.md) at 3000
 * rpm, one bore or nine. */
static void rig_init(struct rig *r, int z)
{
    memset(r, 0, sizeof(*r));
    r->m.z = z;
    r->m.R_B_m = 0.03935;
    r->m.piston = (struct piston_geometry){0.021, 10e-6, 0.040};
    r->m.piston_length_m = 0.065;
    r->m.piston_mass_kg = 0.10;
    r->m.slipper_mass_kg = 0.035;
    r->m.piston_com_m = 0.023;
    r->m.slipper = (struct slipper_geometry){0.009, 0.013, 1e-3, 0.07};
    r->m.ball_height_m = 0.008;
    r->m.hold_down_N = 20.0;
    r->m.retainer_play_m = 30e-6;
    r->m.retainer_stiffness_N_m = 1e8;
    r->m.block_support_m = 0.053;
    ck_assert_int_eq(kinematics_init(&r->kin, z, 0.03935, 17.0 * DEG, 1.0,
                                     3000.0 * 2.0 * M_PI / 60.0, 0.021, 3e-6),
                     0);
    r->L.m = &r->m;
    r->L.kin = &r->kin;
    r->L.omega_rad_s = r->kin.omega_rad_s;
    r->L.p_case_Pa = 1e5;
}

START_TEST(slipper_normal_force_by_hand)
{
    /* At phi = 60 deg, 220 bar, a piston friction of 15 N towards the
     * plate: N cos(beta) = (p_D - p_case) A_K + (m_K + m_G) omega^2 R_B
     * tan(beta) cos(phi) + F_T. By hand: A_K = 346.36 mm^2, so the
     * pressure gives 7585.2 N; omega^2 R_B tan(beta) cos(phi) = 98696 *
     * 0.03935 * 0.30573 * 0.5 = 593.69 m/s^2 times 0.135 kg = 80.15 N;
     * 7585.2 + 80.15 + 15 = 7680.3 N over cos(17 deg) = 0.95630:
     * N = 8031.3 N. No centrifugal term: it acts across the piston axis
     * and the bore carries it. Tolerance 1e-4: the hand figures' digits. */
    struct rig r;
    double N, F[3], h[3] = {10e-6, 10e-6, 10e-6}, TG[2] = {-5.0, 2.0};
    double Ro = 0.013;

    rig_init(&r, 9);
    N = cycle_loads_slipper_normal(&r.L, 60.0 * DEG, 220e5, 15.0);
    ck_assert_rel(N, 8031.3, 1e-4);
    /* the slipper's load: N, the hold-down, the case pressure on its back
     * (pi Ro^2 p_case = 53.09 N); the friction couple l_b F_TG; no
     * retainer force below the play */
    cycle_loads_slipper(&r.L, 60.0 * DEG, 220e5, 15.0, TG, h, F);
    ck_assert_rel(F[0], -(N + 20.0 + M_PI * Ro * Ro * 1e5), 1e-12);
    ck_assert_rel(F[1], 0.008 * 2.0, 1e-12);
    ck_assert_rel(F[2], 0.008 * 5.0, 1e-12);
}
END_TEST

START_TEST(piston_moments_have_the_films_sign)
{
    /* The film's force and moment on the piston (piston_gap_integrate)
     * of a ring of pressure at axial position z: a pressure pushing the
     * piston towards -x at z gives M_y = -z F_x (and one towards -y,
     * M_x = z F_y). The external load must use the same convention, or
     * no film could balance it: a pure lateral force F at the ball, with
     * no friction and the centre of mass at the ball (l_sc = 0), must
     * have M = (z_ball F_y, -z_ball F_x). Tolerance: round-off. */
    union body_geometry geo = {.piston = {0.021, 10e-6, 0.040}};
    struct body *b = body_create(BODY_PISTON, &geo, 32, 16);
    const struct film *f;
    double *p, out[4], F[4], TG[2] = {0.0, 0.0}, zb;
    struct rig r;
    int c, j = 11;

    ck_assert_ptr_nonnull(b);
    f = body_film(b);
    p = calloc((size_t)f->n, sizeof(double));
    ck_assert_ptr_nonnull(p);
    /* pressure on the +x half of ring j: pushes the piston towards -x */
    for (c = j * f->g.ni; c < (j + 1) * f->g.ni; c++)
        p[c] = f->g.cos_c[c % f->g.ni] > 0.0 ? 1e6 : 0.0;
    body_integrate(b, p, 0.0, out);
    ck_assert_double_lt(out[0], 0.0);
    ck_assert_rel(out[3], -f->g.s_c[j] * out[0], 1e-12);
    ck_assert_abs(out[1], 0.0, 1e-9 * fabs(out[0]));
    free(p);
    body_destroy(b);

    rig_init(&r, 9);
    r.m.piston_com_m = 0.0;
    r.m.slipper_mass_kg = r.m.piston_mass_kg = 1e-30; /* no F_w */
    cycle_loads_piston(&r.L, 50.0 * DEG, 220e5, 0.0, TG, F);
    zb = 0.065 - kinematics_stroke(&r.kin, 50.0 * DEG);
    ck_assert_rel(F[2], zb * F[1], 1e-12);
    ck_assert_rel(F[3], -zb * F[0], 1e-12);
}
END_TEST

START_TEST(retainer_is_a_stop_with_play)
{
    /* Below the play (30 um) nothing; above it, each point g_k past the
     * play pushes back with k (h_k - play) at R_o (cos, sin)(90, 210,
     * 330 deg): a slipper lifted evenly by 2 um is held by 3 * 1e8 *
     * 2e-6 = 600 N with no moment; one tilted up at g1 alone by 1 um
     * gets 100 N at (0, R_o), M_x = R_o * (-100 N). */
    struct rig r;
    double F[3], below[3] = {29e-6, 10e-6, 29.9e-6};
    double even[3] = {32e-6, 32e-6, 32e-6}, tilt[3] = {31e-6, 20e-6, 20e-6};

    rig_init(&r, 9);
    cycle_loads_retainer(&r.m, below, F);
    ck_assert(F[0] == 0.0 && F[1] == 0.0 && F[2] == 0.0);
    cycle_loads_retainer(&r.m, even, F);
    ck_assert_rel(F[0], -600.0, 1e-9);
    ck_assert_abs(F[1], 0.0, 1e-9);
    ck_assert_abs(F[2], 0.0, 1e-9);
    cycle_loads_retainer(&r.m, tilt, F);
    ck_assert_rel(F[0], -100.0, 1e-9);
    ck_assert_rel(F[1], -0.013 * 100.0, 1e-9);
    ck_assert_abs(F[2], 0.0, 1e-12);
    /* no play: no retainer stop at any lift */
    r.m.retainer_play_m = 0.0;
    cycle_loads_retainer(&r.m, even, F);
    ck_assert(F[0] == 0.0 && F[1] == 0.0 && F[2] == 0.0);
}
END_TEST

START_TEST(block_tilt_from_a_known_lateral_load)
{
    /* One bore at phi = 90 deg, 220 bar, massless parts: its swash plate
     * reaction F_SKy = (p - p_case) A_K tan(beta) acts along the block's
     * +x (towards outer dead centre) at the ball, z_ball = l_K - s(90
     * deg) above section A, so about the spline (0.053 m above section A)
     * M_y = (z_ball - 0.053) F_SKy and M_x = 0. By hand: F_SKy = 219e5 *
     * 346.36e-6 * 0.30573 = 2319.0 N; z_ball = 0.065 - 0.03935 * 0.30573
     * = 0.052969 m: a lever of -0.031 mm, M_y = -0.0719 N m. Moving the
     * spline 10 mm towards the valve plate adds 23.19 N m. */
    struct rig r;
    struct cycle_bore b = {220e5, 0.0, {0.0, 0.0}};
    double M[2], M10[2];

    rig_init(&r, 1);
    r.m.slipper_mass_kg = r.m.piston_mass_kg = 1e-30;
    cycle_loads_block_tilt(&r.L, 90.0 * DEG, &b, M);
    ck_assert_abs(M[0], 0.0, 1e-9);
    ck_assert_abs(M[1], (0.052969 - 0.053) * 2319.0, 2e-3);
    r.m.block_support_m = 0.043;
    cycle_loads_block_tilt(&r.L, 90.0 * DEG, &b, M10);
    ck_assert_rel(M10[1] - M[1], 0.010 * 2319.0, 1e-3);
}
END_TEST

START_TEST(block_tilts_the_way_its_moment_turns)
{
    /* A block on a parallel 3 um film (every region and the case at 1
     * bar), pressed on with 5 kN and turned about +y by 50 N m: a
     * positive M_y carries the +x side towards the plate, so the point
     * g3 (330 deg, x > 0) must approach faster than g2 (210 deg, x < 0)
     * and g1 (90 deg, x = 0) in between. */
    static const double R[6] = {0.031, 0.035, 0.044, 0.048, 0.050, 0.056};
    union body_geometry geo = {0};
    struct film_options o;
    struct motion_options mo;
    struct motion_stats ms;
    struct body *b;
    double F[3] = {-5000.0, 0.0, 50.0}, *dh;
    char msg[256];
    int k;

    geo.block.pistons = 9;
    for (k = 0; k < 4; k++)
        geo.block.r_seal_m[k] = R[k];
    geo.block.r_bearing_m[0] = R[4];
    geo.block.r_bearing_m[1] = R[5];
    geo.block.kidney_angle_deg = 26.0;
    geo.block.hp_port_deg[1] = 180.0;
    geo.block.lp_port_deg[0] = 180.0;
    geo.block.lp_port_deg[1] = 360.0;
    b = body_create(BODY_BLOCK, &geo, 48, 18);
    ck_assert_ptr_nonnull(b);
    for (k = 0; k < 3; k++)
        b->st.block.h_m[k] = 3e-6;
    for (k = 0; k < 9; k++) {
        b->st.block.p_bore_Pa[k] = 1e5;
        b->st.block.T_bore_C[k] = 52.0;
    }
    b->st.block.p_high_Pa = b->st.block.p_low_Pa = b->st.block.p_case_Pa = 1e5;
    b->st.block.T_high_C = b->st.block.T_low_C = b->st.block.T_case_C = 52.0;
    film_options_default(&o);
    o.cavitation = FILM_CAV_NONE;
    motion_options_default(&mo);
    ck_assert_int_eq(
        motion_solve(b, F, &test_oil_const, &o, &mo, &ms, msg, sizeof(msg)), 0);
    dh = body_velocity(b);
    ck_assert_double_lt(dh[2], dh[0]);
    ck_assert_double_lt(dh[0], dh[1]);
    ck_assert_double_lt(dh[0], 0.0);
    body_destroy(b);
}
END_TEST

Suite *cycle_loads_suite(void)
{
    Suite *s = suite_create("cycle_loads");
    TCase *tc = tcase_create("loads");

    tcase_add_test(tc, slipper_normal_force_by_hand);
    tcase_add_test(tc, piston_moments_have_the_films_sign);
    tcase_add_test(tc, retainer_is_a_stop_with_play);
    tcase_add_test(tc, block_tilt_from_a_known_lateral_load);
    tcase_add_test(tc, block_tilts_the_way_its_moment_turns);
    suite_add_tcase(s, tc);
    return s;
}
