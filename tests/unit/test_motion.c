/*
 * test_motion.c: the force balance of a body on its film (paper eq. 29-31):
 * squeeze velocities that balance a load, against the squeeze closed form;
 * convergence through cavitation; a Newton that cannot converge says so.
 */
#include <math.h>
#include <string.h>

#include "solver/errors.h"
#include "solver/motion.h"
#include "suites.h"
#include "testutil.h"

static const double R[6] = {0.0315, 0.0350, 0.0440, 0.0475, 0.050, 0.056};

/* The reference piston (21 mm, 10 um, 40 mm bushing) as a body. */
static struct body *piston(int ni, int nj)
{
    union body_geometry geo = {.piston = {0.021, 10e-6, 0.040}};
    struct body *b = body_create(BODY_PISTON, &geo, ni, nj);

    ck_assert_ptr_nonnull(b);
    return b;
}

START_TEST(block_sinks_at_the_squeeze_rate)
{
    /* A parallel block film loaded by W with every fixed region and the
     * case at 0: it must approach at V = W / K, K = sum over the lands of
     * 3 pi mu / (2 h^3) [Ro^4 - Ri^4 - (Ro^2 - Ri^2)^2 / ln(Ro/Ri)], the
     * same on all three points (no tilt). The discrete K is 0.6 % off the
     * closed form at nj 40 (block_gap: annulus_squeeze); tolerance 1 %. */
    union body_geometry geo = {0};
    struct block_state *st;
    struct film_options o;
    struct motion_options mo;
    struct motion_stats ms;
    struct body *b;
    double h = 4e-6, W = 5000.0, K = 0.0, F[3] = {-W, 0.0, 0.0};
    char msg[256];
    int k, z;

    geo.block.pistons = 9;
    for (k = 0; k < 4; k++)
        geo.block.r_seal_m[k] = R[k];
    geo.block.r_bearing_m[0] = R[4];
    geo.block.r_bearing_m[1] = R[5];
    geo.block.kidney_angle_deg = 26.0;
    geo.block.hp_port_deg[1] = 180.0;
    geo.block.lp_port_deg[0] = 180.0;
    geo.block.lp_port_deg[1] = 360.0;
    b = body_create(BODY_BLOCK, &geo, 48, 40);
    ck_assert_ptr_nonnull(b);
    st = &b->st.block;
    for (k = 0; k < 3; k++)
        st->h_m[k] = h;
    for (z = 0; z < 6; z += 2)
        K += 3 * M_PI * 0.0167 / (2 * pow(h, 3)) *
             (pow(R[z + 1], 4) - pow(R[z], 4) -
              pow(R[z + 1] * R[z + 1] - R[z] * R[z], 2) / log(R[z + 1] / R[z]));
    film_options_default(&o);
    o.cavitation = FILM_CAV_NONE;
    motion_options_default(&mo);
    ck_assert_int_eq(
        motion_solve(b, F, &test_oil_const, &o, &mo, &ms, msg, sizeof(msg)), 0);
    for (k = 0; k < 3; k++)
        ck_assert_rel(-st->dh_m_s[k], W / K, 0.01);
    /* linear film: one Newton step, a second solve to confirm */
    ck_assert_int_le(ms.iterations, 2);
    ck_assert_double_le(ms.residual, 1e-6);
    body_destroy(b);
}
END_TEST

START_TEST(piston_balances_a_lateral_load)
{
    /* A spinning piston at 20 bar with a tilt, pushed sideways and tilted
     * by an external load: Guembel cavitation changes with the squeeze
     * velocities, and the damped Newton must still bring every component
     * of the balance within its tolerance. */
    struct body *b = piston(32, 16);
    struct piston_state *st = &b->st.piston;
    const struct piston_result *r = &b->res.piston;
    struct film_options o;
    struct motion_options mo;
    struct motion_stats ms;
    double F[4] = {-800.0, 300.0, -6.0, 20.0};
    char msg[256];
    int rc;

    st->e_m[0] = 3e-6;
    st->e_m[2] = -2e-6;
    st->omega_rad_s = 314.159;
    st->v_axial_m_s = -2.0;
    st->p_chamber_Pa = 20e5;
    st->p_case_Pa = 1e5;
    st->T_chamber_C = st->T_case_C = 52.0;
    film_options_default(&o);
    motion_options_default(&mo);
    rc = motion_solve(b, F, &test_oil_hlp32, &o, &mo, &ms, msg, sizeof(msg));
    ck_assert_msg(rc == 0, "%s", msg);
    ck_assert_abs(r->F_x_N + F[0], 0.0, 1e-6 * 800 + 1e-3);
    ck_assert_abs(r->F_y_N + F[1], 0.0, 1e-6 * 800 + 1e-3);
    ck_assert_abs(r->M_x_Nm + F[2], 0.0, 1e-4);
    ck_assert_abs(r->M_y_Nm + F[3], 0.0, 1e-4);
    ck_assert_int_gt(r->s.rep.cavitated_cells, 0);
    body_destroy(b);
}
END_TEST

START_TEST(newton_that_cannot_converge_says_so)
{
    /* One Newton iteration is not enough when the cavitated region moves:
     * the call must fail with the residual, not return the iterate. */
    struct body *b = piston(32, 16);
    struct piston_state *st = &b->st.piston;
    struct film_options o;
    struct motion_options mo;
    struct motion_stats ms;
    double F[4] = {-2000.0, 0.0, 0.0, 0.0};
    char msg[256] = "";
    int rc;

    st->e_m[0] = st->e_m[2] = 8e-6;
    st->omega_rad_s = 314.159;
    st->T_chamber_C = st->T_case_C = 52.0;
    st->p_chamber_Pa = st->p_case_Pa = 1e5;
    film_options_default(&o);
    motion_options_default(&mo);
    mo.max_iter = 1;
    mo.tol = 1e-12;
    rc = motion_solve(b, F, &test_oil_const, &o, &mo, &ms, msg, sizeof(msg));
    ck_assert_int_eq(rc, SOLVER_ENOCONV);
    ck_assert_ptr_nonnull(strstr(msg, "force balance"));
    body_destroy(b);
}
END_TEST

Suite *motion_suite(void)
{
    Suite *s = suite_create("motion");
    TCase *tc = tcase_create("balance");

    tcase_add_test(tc, block_sinks_at_the_squeeze_rate);
    tcase_add_test(tc, piston_balances_a_lateral_load);
    tcase_add_test(tc, newton_that_cannot_converge_says_so);
    suite_add_tcase(s, tc);
    return s;
}
