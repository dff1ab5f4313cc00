/*
 * test_slipper_gap.c: the slipper as a hydrostatic pad fed through an
 * orifice (verification.md), its viscous torque and friction, the
 * exactness of its squeeze Jacobian, and its unit responses made after a
 * solve without them.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "solver/errors.h"
#include "solver/slipper_gap.h"
#include "suites.h"
#include "testutil.h"

static const struct slipper_geometry ref_slipper = {.pocket_radius_m = 0.009,
                                                    .outer_radius_m = 0.013,
                                                    .orifice_diameter_m =
                                                        1.0e-3,
                                                    .orifice_length_m = 0.08};

static struct slipper_state parallel(double h, double p_D)
{
    struct slipper_state st = {0};

    st.h_m[0] = st.h_m[1] = st.h_m[2] = h;
    st.p_chamber_Pa = p_D;
    st.p_case_Pa = 0.0;
    st.T_chamber_C = st.T_case_C = 52.0;
    return st;
}

static struct slipper_gap *solve(const struct slipper_state *st, int ni, int nj,
                                 enum film_cavitation cav,
                                 struct slipper_result *r)
{
    struct slipper_gap *g = slipper_gap_create(&ref_slipper, ni, nj);
    struct film_options o;
    int rc;

    ck_assert_ptr_nonnull(g);
    film_options_default(&o);
    o.cavitation = cav;
    rc = slipper_gap_solve(g, st, &test_oil_const, &o, r);
    ck_assert_msg(rc == 0, "solve failed: %s", slipper_gap_errmsg(g));
    return g;
}

START_TEST(orifice_fed_hydrostatic_pad)
{
    /* p_s/p_D = R_g/(R_c + R_g); p(r) = p_s ln(Ro/r)/ln(Ro/Ri);
     * Q = pi h^3 p_s / (6 mu ln(Ro/Ri)); W = pi p_s (Ro^2 - Ri^2) /
     * (2 ln(Ro/Ri)). Uniform radial cells: the ln profile is resolved to
     * second order, 2e-4 on 32 cells; tolerance 1e-3. */
    double Ri = 0.009, Ro = 0.013, h = 15e-6, pD = 220e5, mu = 0.0167;
    double L = log(Ro / Ri), dc = 1e-3, lc = 0.08;
    double Rc = 128 * mu * lc / (M_PI * pow(dc, 4));
    double Rg = 6 * mu * L / (M_PI * pow(h, 3)), ps = pD * Rg / (Rc + Rg);
    struct slipper_state st = parallel(h, pD);
    struct slipper_result r;
    struct slipper_gap *g = solve(&st, 24, 32, FILM_CAV_NONE, &r);
    const struct film *f = slipper_gap_film(g);
    int j;

    ck_assert_rel(r.p_pocket_Pa, ps, 1e-3);
    for (j = 0; j < f->g.nj; j++)
        ck_assert_abs(f->p[j * 24 + 5],
                      r.p_pocket_Pa * log(Ro / f->g.s_c[j]) / L, 1e-3 * ps);
    ck_assert_rel(r.Q_case_m3_s, M_PI * pow(h, 3) * ps / (6 * mu * L), 1e-3);
    ck_assert_rel(r.Q_orifice_m3_s, r.Q_case_m3_s, 1e-9);
    ck_assert_rel(r.F_z_N, M_PI * ps * (Ro * Ro - Ri * Ri) / (2 * L), 1e-3);
    ck_assert_abs(r.M_x_Nm, 0.0, 1e-9 * r.F_z_N * Ro);
    slipper_gap_destroy(g);
}
END_TEST

START_TEST(spinning_annulus_torque)
{
    /* M = pi mu omega (Ro^4 - Ri^4) / (2h), against the spin; midpoint
     * rule on r^3 over 24 uniform cells: 1e-4; tolerance 1e-3. */
    double h = 12e-6, w = 150.0, mu = 0.0167, Ri = 0.009, Ro = 0.013;
    struct slipper_state st = parallel(h, 0.0);
    struct slipper_result r;
    struct slipper_gap *g;

    st.omega_rad_s = w;
    g = solve(&st, 24, 24, FILM_CAV_NONE, &r);
    ck_assert_rel(-r.M_T_Nm,
                  M_PI * mu * w * (pow(Ro, 4) - pow(Ri, 4)) / (2 * h), 1e-3);
    slipper_gap_destroy(g);
}
END_TEST

START_TEST(sliding_friction_of_parallel_land)
{
    /* A parallel film sliding at u: no hydrodynamic pressure, friction
     * mu u A_land / h against the motion, exact on the polar cells (their
     * areas sum to the annulus). */
    double h = 20e-6, u[2] = {8.0, -5.0}, mu = 0.0167;
    double A = M_PI * (0.013 * 0.013 - 0.009 * 0.009);
    struct slipper_state st = parallel(h, 0.0);
    struct slipper_result r;
    struct slipper_gap *g;

    st.u_m_s[0] = u[0];
    st.u_m_s[1] = u[1];
    g = solve(&st, 32, 8, FILM_CAV_NONE, &r);
    ck_assert_rel(r.F_T_x_N, -mu * u[0] * A / h, 1e-9);
    ck_assert_rel(r.F_T_y_N, -mu * u[1] * A / h, 1e-9);
    ck_assert_abs(r.F_z_N, 0.0, 1e-6);
    /* all of the shear power is dissipated: Couette only */
    ck_assert_rel(r.s.power_loss_W, mu * (u[0] * u[0] + u[1] * u[1]) * A / h,
                  1e-9);
    ck_assert_rel(r.s.friction_power_W, r.s.power_loss_W, 1e-9);
    slipper_gap_destroy(g);
}
END_TEST

START_TEST(squeeze_jacobian_is_exact)
{
    /* For a fixed film shape the pressure is linear in the squeeze
     * velocities: a finite step in each dh_k must change (F_z, M_x, M_y)
     * by exactly jac * step, pocket included, to round-off. */
    struct slipper_state st = parallel(10e-6, 200e5);
    struct slipper_result r0, r1;
    struct slipper_gap *g;
    struct film_options o;
    int k, m;

    st.h_m[1] = 14e-6;
    st.u_m_s[0] = 10.0;
    st.omega_rad_s = 20.0;
    st.dh_m_s[0] = -1e-4;
    g = solve(&st, 32, 12, FILM_CAV_NONE, &r0);
    film_options_default(&o);
    o.cavitation = FILM_CAV_NONE;
    for (k = 0; k < 3; k++) {
        struct slipper_state s1 = st;
        double d = 2e-4, got[3], scale = fabs(r0.F_z_N);

        s1.dh_m_s[k] += d;
        ck_assert_int_eq(slipper_gap_solve(g, &s1, &test_oil_const, &o, &r1),
                         0);
        got[0] = r1.F_z_N - r0.F_z_N;
        got[1] = r1.M_x_Nm - r0.M_x_Nm;
        got[2] = r1.M_y_Nm - r0.M_y_Nm;
        for (m = 0; m < 3; m++)
            ck_assert_abs(got[m], r0.jac[m][k] * d,
                          1e-8 * scale * (m ? 0.013 : 1.0));
    }
    slipper_gap_destroy(g);
}
END_TEST

static double *copy(const double *x, size_t n)
{
    double *y = malloc(n * sizeof(double));

    ck_assert_ptr_nonnull(y);
    memcpy(y, x, n * sizeof(double));
    return y;
}

START_TEST(unit_responses_after_the_solve_are_its_own)
{
    /* A coupled solve asks for the unit responses of its last film solve
     * only (film_unit_responses()): made after a solve without them, they
     * and film_predict()'s base are those the solve itself gives, bit for
     * bit. A tilted, sliding slipper with Guembel cavitation, so that the
     * pocket's linearised row and the cavitated cells' outflows are in
     * them. */
    struct slipper_state st = parallel(8e-6, 150e5);
    struct slipper_result r;
    struct slipper_gap *g;
    struct film_options o;
    struct film *f;
    size_t n, nu, nd;
    double *keep[5], lump[FILM_MAX_DOF];
    int cav_used, cavitated, i;

    st.h_m[1] = 16e-6;
    st.u_m_s[0] = 15.0;
    st.omega_rad_s = 30.0;
    st.dh_m_s[0] = -2e-4;
    g = solve(&st, 32, 12, FILM_CAV_GUEMBEL, &r);
    f = slipper_gap_film_mut(g);
    n = (size_t)f->n;
    nu = n + (f->south_lumped ? 1 : 0);
    nd = (size_t)f->n_dof;
    cavitated = f->rep.cavitated_cells;
    ck_assert_int_gt(cavitated, 0);
    ck_assert(f->south_lumped);
    cav_used = f->cav_used;
    ck_assert_int_eq(cav_used, FILM_CAV_GUEMBEL);
    keep[0] = copy(f->p_unit, n * nd);
    keep[1] = copy(f->qx, nu);
    keep[2] = copy(f->qx_unit, nu * nd);
    keep[3] = copy(f->w_unit, n * nd);
    keep[4] = copy(f->w0, n);
    memcpy(lump, f->p_lump_unit, sizeof(lump));
    film_options_default(&o);
    o.cavitation = FILM_CAV_GUEMBEL;
    o.want_unit = 0;
    memset(f->p_unit, 0, n * nd * sizeof(double));
    ck_assert_int_eq(slipper_gap_solve(g, &st, &test_oil_const, &o, &r), 0);
    ck_assert_int_eq(f->cav_used, -1); /* no base without them */
    ck_assert_int_eq(f->rep.cavitated_cells, cavitated);
    o.want_unit = 1;
    ck_assert_int_eq(film_unit_responses(f, &o), 0);
    ck_assert_int_eq(f->cav_used, cav_used);
    ck_assert(!memcmp(keep[0], f->p_unit, n * nd * sizeof(double)));
    ck_assert(!memcmp(keep[1], f->qx, nu * sizeof(double)));
    ck_assert(!memcmp(keep[2], f->qx_unit, nu * nd * sizeof(double)));
    ck_assert(!memcmp(keep[3], f->w_unit, n * nd * sizeof(double)));
    ck_assert(!memcmp(keep[4], f->w0, n * sizeof(double)));
    ck_assert(!memcmp(lump, f->p_lump_unit, nd * sizeof(double)));
    for (i = 0; i < 5; i++)
        free(keep[i]);
    slipper_gap_destroy(g);
}
END_TEST

START_TEST(piezoviscous_jacobian_matches_differences)
{
    /* With a piezoviscous oil the pocket's orifice flow is not linear in
     * the reduced pressure (reynolds.c settles it on the solution): the
     * Jacobian is the derivative there, which central differences of the
     * force in each dh_k match to their truncation: 1e-6 of the largest
     * entry of the column (the pocket's linearisation at its first
     * guess instead is 4e-4 off). */
    struct slipper_state st = parallel(10e-6, 200e5);
    struct slipper_result r0, rp, rm;
    struct slipper_gap *g = slipper_gap_create(&ref_slipper, 32, 12);
    struct film_options o;
    int k, m;

    ck_assert_ptr_nonnull(g);
    film_options_default(&o);
    o.cavitation = FILM_CAV_NONE;
    st.h_m[1] = 14e-6;
    st.u_m_s[0] = 10.0;
    st.omega_rad_s = 20.0;
    st.dh_m_s[0] = -1e-4;
    ck_assert_int_eq(slipper_gap_solve(g, &st, &test_oil_hlp32, &o, &r0), 0);
    for (k = 0; k < 3; k++) {
        struct slipper_state s1 = st;
        double d = 1e-6, got[3], big = 0.0;

        s1.dh_m_s[k] = st.dh_m_s[k] + d;
        ck_assert_int_eq(slipper_gap_solve(g, &s1, &test_oil_hlp32, &o, &rp),
                         0);
        s1.dh_m_s[k] = st.dh_m_s[k] - d;
        ck_assert_int_eq(slipper_gap_solve(g, &s1, &test_oil_hlp32, &o, &rm),
                         0);
        got[0] = rp.F_z_N - rm.F_z_N;
        got[1] = rp.M_x_Nm - rm.M_x_Nm;
        got[2] = rp.M_y_Nm - rm.M_y_Nm;
        for (m = 0; m < 3; m++)
            big = fmax(big, fabs(r0.jac[m][k]) * (m ? 1.0 / 0.013 : 1.0));
        for (m = 0; m < 3; m++) {
            ck_assert_abs(got[m] / (2.0 * d), r0.jac[m][k],
                          1e-6 * big * (m ? 0.013 : 1.0));
        }
    }
    slipper_gap_destroy(g);
}
END_TEST

START_TEST(energy_of_mechanics_balances)
{
    /* Dissipation = shear power of the moving plate + pressure work of
     * the flows + squeeze work, to the discretisation error of the wall
     * shear (second order): 1 % on 48 x 24 cells for a tilted, sliding,
     * spinning, squeezing slipper at 200 bar. */
    struct slipper_state st = parallel(10e-6, 200e5);
    struct slipper_result r;
    struct slipper_gap *g;

    st.h_m[0] = 8e-6;
    st.h_m[2] = 16e-6;
    st.u_m_s[0] = 12.0;
    st.u_m_s[1] = 2.0;
    st.omega_rad_s = 30.0;
    st.dh_m_s[1] = -5e-5;
    g = solve(&st, 48, 24, FILM_CAV_NONE, &r);
    ck_assert_rel(r.s.friction_power_W + r.s.flow_power_W + r.s.squeeze_power_W,
                  r.s.power_loss_W, 0.01);
    slipper_gap_destroy(g);
}
END_TEST

START_TEST(piezoviscous_orifice_balance)
{
    /* With mu = mu0 exp(alpha_p p) the land's leakage is the pad's closed
     * form in reduced pressure, Q = pi h^3 q(p_s) / (6 mu0 ln(Ro/Ri)),
     * q(p) = (1 - exp(-alpha_p p)) / alpha_p, and what the capillary
     * passes at the chamber's viscosity, G (p_D - p_s) with G = pi d^4 /
     * (128 mu(p_D) l), must be the same flow: the pocket node conserves
     * mass. A slipper spinning and sliding, tilted, at the reference's
     * 220 bar (no cavitated cell at this tilt). Tolerances: the balance
     * to 1e-9 of the flow (round-off of the solve); the closed form 2e-3
     * (the tilt perturbs the parallel pad's profile only through the
     * mean height; second-order grid error 2e-4 on 32 cells). */
    double Ri = 0.009, Ro = 0.013, h = 10e-6, pD = 220e5, mu0 = 0.0167;
    double a = test_oil_hlp32.alpha_p_1_Pa, L = log(Ro / Ri);
    double dc = 1e-3, lc = 0.08, G, qs;
    struct slipper_state st = parallel(h, pD);
    struct slipper_gap *g = slipper_gap_create(&ref_slipper, 32, 32);
    struct slipper_result r;
    struct film_options o;
    const struct film_mass_balance *m = &r.s.rep.mass;

    ck_assert_ptr_nonnull(g);
    film_options_default(&o);
    o.cavitation = FILM_CAV_GUEMBEL;
    st.u_m_s[0] = 12.0;
    st.omega_rad_s = 314.0;
    ck_assert_int_eq(slipper_gap_solve(g, &st, &test_oil_hlp32, &o, &r), 0);
    ck_assert_int_eq(r.s.rep.cavitated_cells, 0);
    ck_assert_rel(r.Q_orifice_m3_s, r.Q_case_m3_s, 1e-9);
    ck_assert_msg(fabs(m->imbalance_m3_s) <= 1e-9 * m->in_m3_s,
                  "imbalance %.3g of inflow %.3g", m->imbalance_m3_s,
                  m->in_m3_s);
    G = M_PI * pow(dc, 4) /
        (128.0 * fluid_viscosity(&test_oil_hlp32, pD, 52.0) * lc);
    ck_assert_rel(r.Q_orifice_m3_s, G * (pD - r.p_pocket_Pa), 1e-12);
    qs = -expm1(-a * r.p_pocket_Pa) / a;
    ck_assert_rel(r.Q_case_m3_s, M_PI * pow(h, 3) * qs / (6 * mu0 * L), 2e-3);
    slipper_gap_destroy(g);
}
END_TEST

Suite *slipper_gap_suite(void)
{
    Suite *s = suite_create("slipper_gap");
    TCase *tc = tcase_create("closed_form");

    tcase_add_test(tc, orifice_fed_hydrostatic_pad);
    tcase_add_test(tc, piezoviscous_orifice_balance);
    tcase_add_test(tc, spinning_annulus_torque);
    tcase_add_test(tc, sliding_friction_of_parallel_land);
    tcase_add_test(tc, squeeze_jacobian_is_exact);
    tcase_add_test(tc, unit_responses_after_the_solve_are_its_own);
    tcase_add_test(tc, piezoviscous_jacobian_matches_differences);
    tcase_add_test(tc, energy_of_mechanics_balances);
    suite_add_tcase(s, tc);
    return s;
}
