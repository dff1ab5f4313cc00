/*
 * test_block_gap.c: the block/valve plate gap against annular-seal closed
 * forms (leakage, viscous torque, squeeze of an annulus), the kidney
 * geometry, and the bookkeeping of its flows.
 */
#include <math.h>

#include "solver/block_gap.h"
#include "solver/errors.h"
#include "suites.h"
#include "testutil.h"

static const double R[6] = {0.0315, 0.0350, 0.0440, 0.0475, 0.050, 0.056};

/* The reference valve plate, or one whose ports meet at 0 and 180 deg, so
 * that the whole kidney ring is at one pressure when ports and bores are. */
static struct block_geometry geometry(int bridges)
{
    struct block_geometry g = {0};
    int k;

    g.pistons = 9;
    for (k = 0; k < 4; k++)
        g.r_seal_m[k] = R[k];
    g.r_bearing_m[0] = R[4];
    g.r_bearing_m[1] = R[5];
    g.kidney_angle_deg = 26.0;
    g.hp_port_deg[0] = bridges ? 15.0 : 0.0;
    g.hp_port_deg[1] = bridges ? 165.0 : 180.0;
    g.lp_port_deg[0] = bridges ? 195.0 : 180.0;
    g.lp_port_deg[1] = bridges ? 345.0 : 360.0;
    return g;
}

static struct block_state uniform(double h, double p_ring)
{
    struct block_state st = {0};
    int k;

    st.h_m[0] = st.h_m[1] = st.h_m[2] = h;
    for (k = 0; k < 9; k++) {
        st.p_bore_Pa[k] = p_ring;
        st.T_bore_C[k] = 52.0;
    }
    st.p_high_Pa = st.p_low_Pa = p_ring;
    st.T_high_C = st.T_low_C = st.T_case_C = 52.0;
    return st;
}

static struct block_gap *solve(const struct block_geometry *geo,
                               const struct block_state *st, int ni, int nj,
                               enum film_cavitation cav, struct block_result *r)
{
    struct block_gap *g = block_gap_create(geo, ni, nj);
    struct film_options o;
    int rc;

    ck_assert_ptr_nonnull(g);
    film_options_default(&o);
    o.cavitation = cav;
    rc = block_gap_solve(g, st, &test_oil_const, &o, r);
    ck_assert_msg(rc == 0, "solve failed: %s", block_gap_errmsg(g));
    return g;
}

START_TEST(sealing_land_leakage)
{
    /* Both sealing lands are annular seals between the kidney ring at p
     * and the case at 0: Q = pi h^3 p / (6 mu ln(Ro/Ri)) each, exact for a
     * radial ln profile up to its second-order error; the bearing land has
     * case pressure on both sides and leaks nothing. */
    struct block_geometry geo = geometry(0);
    struct block_state st = uniform(5e-6, 200e5);
    struct block_result r;
    struct block_gap *g = solve(&geo, &st, 72, 40, FILM_CAV_NONE, &r);
    double k = M_PI * pow(5e-6, 3) * 200e5 / (6 * 0.0167), ring;
    int b;

    ck_assert_rel(r.Q_inner_m3_s, k / log(R[1] / R[0]), 1e-3);
    ck_assert_rel(r.Q_outer_m3_s, k / log(R[3] / R[2]), 1e-3);
    ck_assert_abs(r.Q_bearing_m3_s, 0.0, 1e-9 * r.Q_outer_m3_s);
    ck_assert_rel(r.Q_case_m3_s, r.Q_inner_m3_s + r.Q_outer_m3_s, 1e-12);
    /* what the ring loses, the case gains */
    ring = r.Q_high_m3_s + r.Q_low_m3_s;
    for (b = 0; b < 9; b++)
        ring += r.Q_bore_m3_s[b];
    ck_assert_rel(ring, r.Q_case_m3_s, 1e-9);
    block_gap_destroy(g);
}
END_TEST

START_TEST(viscous_torque_of_the_lands)
{
    /* M = pi mu omega / (2h) sum over the film lands of (Ro^4 - Ri^4),
     * the kidney ring being all openings and ports; midpoint rule on r^3
     * with at least 3 cells per land: 3e-4; tolerance 1e-3. */
    struct block_geometry geo = geometry(0);
    struct block_state st = uniform(3e-6, 0.0);
    struct block_result r;
    struct block_gap *g;
    double w = 314.159, sum;

    st.omega_rad_s = w;
    g = solve(&geo, &st, 72, 24, FILM_CAV_NONE, &r);
    sum = pow(R[1], 4) - pow(R[0], 4) + pow(R[3], 4) - pow(R[2], 4) +
          pow(R[5], 4) - pow(R[4], 4);
    ck_assert_rel(r.M_T_Nm, M_PI * 0.0167 * w * sum / (2 * 3e-6), 1e-3);
    ck_assert_rel(r.s.power_loss_W, r.M_T_Nm * w, 1e-3);
    block_gap_destroy(g);
}
END_TEST

START_TEST(annulus_squeeze)
{
    /* Each land squeezed between zero pressures carries
     * W = 3 pi mu V / (2 h^3) [Ro^4 - Ri^4 - (Ro^2 - Ri^2)^2 / ln(Ro/Ri)].
     * Second order: 0.6 % with 7 cells across each sealing land (nj 40),
     * 0.15 % with 14 (nj 80) (with two-point faces at the land edges it
     * was 2.5 % and 0.6 %). The test asserts 1 % at nj 40 and that doubling
     * the cells divides the error by more than 3. The unit responses carry
     * the same load per unit velocity. */
    struct block_geometry geo = geometry(0);
    struct block_state st = uniform(4e-6, 0.0);
    struct block_result r;
    struct block_gap *g;
    double V = 1e-4, h = 4e-6, W = 0.0, Wu, err[2];
    int k, z;

    for (z = 0; z < 6; z += 2) {
        double a = R[z], b = R[z + 1];

        W += 3 * M_PI * 0.0167 * V / (2 * pow(h, 3)) *
             (pow(b, 4) - pow(a, 4) - pow(b * b - a * a, 2) / log(b / a));
    }
    for (k = 0; k < 3; k++)
        st.dh_m_s[k] = -V;
    for (k = 0; k < 2; k++) {
        g = solve(&geo, &st, 48, k ? 80 : 40, FILM_CAV_NONE, &r);
        err[k] = fabs(r.F_z_N / W - 1);
        Wu = -(r.jac[0][0] + r.jac[0][1] + r.jac[0][2]) * V;
        ck_assert_rel(Wu, r.F_z_N, 1e-9);
        block_gap_destroy(g);
    }
    ck_assert_msg(err[0] < 0.01, "error %.3g at nj 40", err[0]);
    ck_assert_msg(err[1] < err[0] / 3, "errors %.3g, %.3g: not second order",
                  err[0], err[1]);
}
END_TEST

START_TEST(kidney_openings)
{
    /* At 1 degree per cell the kidney of each bore covers 26 cells of the
     * ring: its area is 26/360 of the kidney annulus; bores over the HP
     * port leak into the gap, and with the reference bridges some ring
     * cells are film. */
    struct block_geometry geo = geometry(1);
    struct block_state st = uniform(3e-6, 20e5);
    struct block_result r;
    struct block_gap *g;
    double want = 26.0 / 360.0 * M_PI * (R[2] * R[2] - R[1] * R[1]);
    int k, film_ring = 0;
    const struct film *f;

    st.p_high_Pa = 220e5;
    for (k = 0; k < 9; k++)
        st.p_bore_Pa[k] = (k >= 1 && k <= 3) ? 220e5 : 20e5;
    g = solve(&geo, &st, 360, 16, FILM_CAV_GUEMBEL, &r);
    ck_assert_rel(r.kidney_area_m2, want, 1e-9);
    ck_assert_double_gt(r.Q_bore_m3_s[2], 0.0);
    ck_assert_double_gt(r.Q_high_m3_s, 0.0);
    f = block_gap_film(g);
    for (k = 0; k < f->n; k++)
        if (f->region[k] == 0 && f->g.s_c[k / 360] > R[1] &&
            f->g.s_c[k / 360] < R[2])
            film_ring++;
    ck_assert_int_gt(film_ring, 0);
    ck_assert_msg(fabs(r.s.rep.mass.imbalance_m3_s) <
                      1e-9 * r.s.rep.mass.out_m3_s,
                  "no cavitation here: mass must balance (%g)",
                  r.s.rep.mass.imbalance_m3_s);
    block_gap_destroy(g);
}
END_TEST

START_TEST(guembel_imbalance_is_the_clipping)
{
    /* api/examples/gap-block.json: the block tilted (3, 2.5, 2 um) at
     * shaft angle 0 with the piezoviscous oil. Its mass balance misses by
     * about a tenth of the inflow with Guembel; this shows the miss is the
     * clipping's and nothing else: the same film closes to round-off
     * without cavitation and with the mass-conserving model, and with
     * Guembel the miss is exactly the fluid the clipped cells create, the
     * sum of their net outflows at p_cav (film_predict()'s w0: in - out
     * - dV/dt = -created), to
     * round-off. Tolerance 1e-9 of the inflow: round-off of the solve. */
    static const enum film_cavitation cav[3] = {FILM_CAV_NONE, FILM_CAV_JFO,
                                                FILM_CAV_GUEMBEL};
    struct block_geometry geo = geometry(1);
    struct block_state st = uniform(0.0, 20e5);
    int k, c;

    st.h_m[0] = 3.0e-6;
    st.h_m[1] = 2.5e-6;
    st.h_m[2] = 2.0e-6;
    st.omega_rad_s = 2.0 * M_PI * 3000.0 / 60.0;
    st.p_high_Pa = 220e5;
    st.p_case_Pa = 1e5;
    for (k = 0; k < 9; k++)
        st.p_bore_Pa[k] = (k >= 1 && k <= 4) ? 220e5 : 20e5;
    for (k = 0; k < 3; k++) {
        struct block_gap *g = block_gap_create(&geo, 96, 36);
        struct block_result r;
        struct film_options o;
        const struct film_mass_balance *m = &r.s.rep.mass;
        const struct film *f;
        double created = 0.0;

        ck_assert_ptr_nonnull(g);
        film_options_default(&o);
        o.cavitation = cav[k];
        ck_assert_int_eq(block_gap_solve(g, &st, &test_oil_hlp32, &o, &r), 0);
        f = block_gap_film(g);
        if (cav[k] != FILM_CAV_NONE)
            ck_assert_int_gt(r.s.rep.cavitated_cells, 100);
        if (cav[k] != FILM_CAV_GUEMBEL) {
            ck_assert_msg(fabs(m->imbalance_m3_s) <= 1e-9 * m->in_m3_s,
                          "cavitation %d: imbalance %.3g of inflow %.3g",
                          cav[k], m->imbalance_m3_s, m->in_m3_s);
        } else {
            for (c = 0; c < f->n; c++)
                if (!f->region[c] && f->cav[c])
                    created += f->w0[c];
            ck_assert_double_gt(fabs(m->imbalance_m3_s), 0.05 * m->in_m3_s);
            ck_assert_abs(m->imbalance_m3_s, -created, 1e-9 * m->in_m3_s);
        }
        block_gap_destroy(g);
    }
}
END_TEST

Suite *block_gap_suite(void)
{
    Suite *s = suite_create("block_gap");
    TCase *tc = tcase_create("closed_form");

    tcase_add_test(tc, sealing_land_leakage);
    tcase_add_test(tc, viscous_torque_of_the_lands);
    tcase_add_test(tc, annulus_squeeze);
    tcase_add_test(tc, kidney_openings);
    tcase_add_test(tc, guembel_imbalance_is_the_clipping);
    suite_add_tcase(s, tc);
    return s;
}
