/*
 * test_cycle.c: the whole machine over revolutions (solver/cycle.h) on the
 * reference pump at coarse grids and steps (16 x 8 piston and slipper
 * cells, 48 x 18 block cells, 4 degree steps), so that a run takes
 * seconds: it settles into a periodic motion, its powers balance, the
 * symmetric mode agrees with the full one, motoring runs with losses of the
 * right sign, the fast solves agree with the careful ones, and a run that
 * cannot be solved says where and why.
 */
#include <math.h>
#include <string.h>

#include "solver/cycle.h"
#include "solver/errors.h"
#include "solver/sparse.h"
#include "suites.h"
#include "testutil.h"

static void reference(struct cycle_machine *m, struct cycle_operating *op,
                      struct cycle_numerics *nu)
{
    static const struct block_geometry block = {9,
                                                {0.031, 0.035, 0.044, 0.048},
                                                {0.050, 0.056},
                                                26.0,
                                                {13.0, 164.0},
                                                {194.0, 343.0}};
    double deg = M_PI / 180.0;

    memset(m, 0, sizeof(*m));
    m->z = 9;
    m->R_B_m = 0.03935;
    m->beta_max_rad = 17.0 * deg;
    m->piston = (struct piston_geometry){0.021, 10e-6, 0.040};
    m->piston_length_m = 0.065;
    m->piston_mass_kg = 0.10;
    m->piston_com_m = 0.023;
    m->slipper = (struct slipper_geometry){0.009, 0.013, 1.0e-3, 0.07};
    m->slipper_mass_kg = 0.035;
    m->hold_down_N = 0.0;
    m->retainer_play_m = 30e-6;
    m->retainer_stiffness_N_m = 1e8;
    m->ball_height_m = 0.008;
    m->block = block;
    m->spring_force_N = 1500.0;
    /* the spline at the balls' mean position (case-format.md's default) */
    m->block_support_m = 0.065 - 0.03935 * tan(17.0 * deg);
    m->vp.kidney_rad = 26.0 * deg;
    m->vp.r_inner_m = 0.035;
    m->vp.r_outer_m = 0.044;
    m->vp.hp_rad[0] = 13.0 * deg;
    m->vp.hp_rad[1] = 164.0 * deg;
    m->vp.lp_rad[0] = 194.0 * deg;
    m->vp.lp_rad[1] = 343.0 * deg;
    m->vp.groove_rad = 4.0 * deg;
    m->vp.groove_area_m2 = 4e-6;
    m->vp.Cd = 0.7;
    m->vp.dp_transition_Pa = 1e4;
    m->V_dead_m3 = 3e-6;
    m->V_hp_m3 = 1e-4;
    m->contact_stiffness_Pa_m = 1.1e14;
    *op = (struct cycle_operating){
        CHAMBER_PUMP, 3000 * 2 * M_PI / 60, 220e5, 20e5, 1e5, 1.0, 52.0, 52.0,
        52.0};
    cycle_numerics_default(nu);
    nu->grid_piston[0] = nu->grid_slipper[0] = 16;
    nu->grid_piston[1] = nu->grid_slipper[1] = 8;
    nu->grid_block[0] = 48;
    nu->grid_block[1] = 18;
    nu->step_rad = 4.0 * deg; /* 40 deg between pistons: 10 steps */
    nu->newton_tol = 1e-4;
    nu->revolutions_min = 3;
    nu->revolutions_max = 20;
    nu->fields_every_rad = 90.0 * deg;
    /* the reference case's protocol (docs/validation.md): the block's three
     * revolutions from 2 um, as the paper's */
    nu->protocol = CYCLE_PROTOCOL_PAPER;
}

static double series_mean(const struct cycle_result *r, int s)
{
    double sum = 0.0;
    int k;

    for (k = 0; k < r->n; k++)
        sum += r->series[s][k];
    return sum / r->n;
}

/* max - min of series s over the revolution. */
static double swing(const struct cycle_result *r, int s)
{
    double lo = INFINITY, hi = -INFINITY;
    int k;

    for (k = 0; k < r->n; k++) {
        lo = fmin(lo, r->series[s][k]);
        hi = fmax(hi, r->series[s][k]);
    }
    return hi - lo;
}

static void run_ok(const struct cycle_machine *m,
                   const struct cycle_operating *op,
                   const struct cycle_numerics *nu, struct cycle_result *r)
{
    char msg[512] = "";
    int rc =
        cycle_run(m, op, &test_oil_hlp32, nu, NULL, NULL, r, msg, sizeof(msg));

    ck_assert_msg(rc == 0, "cycle failed (%d): %s", rc, msg);
}

/* What a run reported: its progress must only move forward. */
struct progress_log {
    int calls, revolution;
    double fraction, phi_deg;
};

static int log_progress(void *ctx, const struct cycle_progress *p)
{
    struct progress_log *l = ctx;

    ck_assert_double_ge(p->fraction, l->fraction);
    ck_assert_double_lt(p->fraction, 1.0);
    ck_assert_int_ge(p->revolution, l->revolution);
    ck_assert(p->revolution > l->revolution || p->phi_deg > l->phi_deg);
    l->fraction = p->fraction;
    l->revolution = p->revolution;
    l->phi_deg = p->phi_deg;
    l->calls++;
    return 0;
}

START_TEST(balances_its_power)
{
    /* Three revolutions of the paper's protocol: every loss is positive;
     * eq. 34 holds by definition, and the gaps' dissipation equals the
     * friction power plus the pressure work of the gap flows plus the
     * squeeze work, to the 1 % of each gap's power split (slipper_gap:
     * energy_of_mechanics_balances), 2 % here; the run reports itself as
     * not settled (the block still creeps: creeping_block_is_not_settled
     * and docs/validation.md). */
    struct cycle_machine m;
    struct cycle_operating op;
    struct cycle_numerics nu;
    struct cycle_result r;
    const struct cycle_summary *s = &r.sum;
    double dp;
    size_t k;
    struct progress_log log = {0, 0, 0.0, 0.0};
    char msg[512] = "";

    reference(&m, &op, &nu);
    dp = op.p_high_Pa - op.p_low_Pa;
    ck_assert_msg(cycle_run(&m, &op, &test_oil_hlp32, &nu, log_progress, &log,
                            &r, msg, sizeof(msg)) == 0,
                  "%s", msg);
    ck_assert_int_eq(s->revolutions, nu.revolutions_min);
    ck_assert_int_eq(cycle_settled(s, &nu), 0);
    /* progress once a step, monotone, and near its end at the end */
    ck_assert_int_eq(log.calls, s->revolutions * r.n);
    ck_assert_int_eq(log.revolution, s->revolutions);
    ck_assert_double_gt(log.fraction, 0.8);
    ck_assert_int_eq(r.n, 90);
    ck_assert_double_gt(s->Q_SG_m3_s, 0.0);
    ck_assert_double_gt(s->Q_SB_m3_s, 0.0);
    ck_assert_double_gt(s->Q_Se_m3_s, 0.0);
    ck_assert_double_gt(s->M_SK_Nm, 0.0);
    ck_assert_double_gt(s->M_SG_Nm, 0.0);
    ck_assert_double_gt(s->M_SB_Nm, 0.0);
    ck_assert_rel(s->P_S_W, op.omega_rad_s * s->M_S_Nm + dp * s->Q_Se_m3_s,
                  1e-12);
    ck_assert_rel(s->P_dissipated_W,
                  op.omega_rad_s * s->M_S_Nm + s->P_leak_W + s->P_squeeze_W,
                  0.02);
    ck_assert_double_gt(s->eta_v, 0.9);
    ck_assert_double_lt(s->eta_v, 1.0);
    ck_assert_double_gt(s->eta_hm, 0.5);
    ck_assert_double_lt(s->eta_hm, 1.0);
    ck_assert_rel(s->eta_t, s->eta_v * s->eta_hm, 1e-12);
    /* the port pressure is held at p_high by the rig's pressure control */
    ck_assert_rel(series_mean(&r, CS_P_HP), op.p_high_Pa, 0.005);
    /* fields every 90 degrees for the three gaps */
    ck_assert_uint_eq(r.n_fields, 12);
    for (k = 0; k < r.n_fields; k++)
        ck_assert_ptr_nonnull(r.fields[k].p);
    cycle_result_free(&r);
}
END_TEST

START_TEST(symmetric_agrees_with_full)
{
    /* The symmetric mode takes pistons 1..8 from piston 0's history; the
     * full mode simulates each. Over a settled revolution they agree to
     * 2 %: each gap's mean leakage relative to the total leakage, its
     * torque loss relative to the total, the outlet flow and the swash
     * plate moment relative to themselves (the block leaks a hundredth of
     * the total, as h^3 of a 1 um film: on its own it differs by 5 %); the
     * swash plate moment's mean, a small difference of a moment that
     * swings by some 500 N m in a revolution, relative to itself plus 5 %
     * of its swing (0.1 % of the swing over 2 %). */
    static const int means[] = {CS_Q_SK_ALL, CS_Q_SG_ALL, CS_Q_SB,  CS_M_SK,
                                CS_M_SG,     CS_M_SB,     CS_Q_OUT, CS_M_SX};
    struct cycle_machine m;
    struct cycle_operating op;
    struct cycle_numerics nu;
    struct cycle_result rs, rf;
    size_t k;

    reference(&m, &op, &nu);
    /* six revolutions, for the full mode's pistons, each started at its
     * own angle, to lose their start-up whirl; a 20 um retainer play: in
     * the full mode slipper 7 starts in the low-pressure stroke and, at
     * these coarse grids, tilts into contact as it lifts towards a 30 um
     * stop (docs/cycle.md) */
    nu.revolutions_min = 6;
    m.retainer_play_m = 20e-6;
    run_ok(&m, &op, &nu, &rs);
    nu.full = 1;
    run_ok(&m, &op, &nu, &rf);
    for (k = 0; k < sizeof(means) / sizeof(means[0]); k++) {
        double a = series_mean(&rs, means[k]), b = series_mean(&rf, means[k]);
        double scale = k < 3   ? rf.sum.Q_Se_m3_s
                       : k < 6 ? rf.sum.M_S_Nm
                       : k < 7 ? fabs(b)
                               : fabs(b) + 0.05 * swing(&rf, CS_M_SX);

        ck_assert_msg(fabs(a - b) < 0.02 * scale,
                      "%s: symmetric %.6g, full %.6g",
                      cycle_series_name(means[k]), a, b);
    }
    cycle_result_free(&rs);
    cycle_result_free(&rf);
}
END_TEST

/* Series s at the step nearest shaft angle deg. */
static double series_at(const struct cycle_result *r, int s, double deg)
{
    int k = (int)lround(deg / 360.0 * r->n) - 1;

    return r->series[s][k < 0 ? 0 : k];
}

START_TEST(fast_agrees_with_careful)
{
    /* Two thermal revolutions stepped the fast way (the energy equation
     * once a step, one balance a step) and the careful way (coupled in
     * every solve of a step's end): the six summary figures of
     * docs/validation.md and the slipper's and the block's films at 90
     * and 270 deg agree within 1 %, and the fast run factorised less.
     * At 2 deg steps: at the suite's 4 deg the mean swash plate moment
     * M_Sx is itself 27 % off its 2 deg value (10.65 against 14.58 N m,
     * careful), and its fast-careful difference at 4 deg (-1.1..-1.3 %
     * at Newton tolerances 1e-5 and 1e-6, before and after the one
     * balance a step) is the step's, not the stepping's. Measured at
     * 2 deg: Q_Se +0.55 %, M_Sx -0.61..-0.66 % (1e-4, 1e-6). */
    struct cycle_machine m;
    struct cycle_operating op;
    struct cycle_numerics nu;
    struct cycle_result rf, rc;
    double a[6], b[6];
    int k, g;
    long ff = 0, fc = 0;

    reference(&m, &op, &nu);
    nu.revolutions_min = nu.revolutions_max = 2;
    nu.film.thermal = 1;
    nu.film.walls = FILM_WALLS_ISOTHERMAL;
    nu.film.wall_T_C = 52.0;
    nu.film.tol = 1e-4;
    nu.step_rad = 2.0 * M_PI / 180.0;
    run_ok(&m, &op, &nu, &rf);
    nu.stepping = CYCLE_STEPPING_CAREFUL;
    run_ok(&m, &op, &nu, &rc);
    a[0] = rf.sum.Q_Se_m3_s, b[0] = rc.sum.Q_Se_m3_s;
    a[1] = rf.sum.Q_SB_m3_s, b[1] = rc.sum.Q_SB_m3_s;
    a[2] = rf.sum.M_SB_Nm, b[2] = rc.sum.M_SB_Nm;
    a[3] = rf.sum.M_S_Nm, b[3] = rc.sum.M_S_Nm;
    a[4] = rf.sum.P_S_W, b[4] = rc.sum.P_S_W;
    a[5] = rf.sum.M_Sx_mean_Nm, b[5] = rc.sum.M_Sx_mean_Nm;
    for (k = 0; k < 6; k++)
        ck_assert_msg(fabs(a[k] - b[k]) <= 0.01 * fabs(b[k]),
                      "figure %d: fast %.6g, careful %.6g", k, a[k], b[k]);
    for (k = 0; k < 12; k++) {
        int q = CS_HG1 + k % 6;
        double deg = k < 6 ? 90.0 : 270.0;
        double hf = series_at(&rf, q, deg), hc = series_at(&rc, q, deg);

        ck_assert_msg(fabs(hf - hc) <= 0.01 * hc,
                      "%s at %g deg: fast %.6g, careful %.6g",
                      cycle_series_name(q), deg, hf, hc);
    }
    for (g = 0; g < 3; g++) {
        ff += rf.sum.linear[g].factorizations;
        fc += rc.sum.linear[g].factorizations;
    }
    ck_assert_msg(ff < fc, "factorisations: fast %ld, careful %ld", ff, fc);
    /* the energy systems by Gauss-Seidel (isothermal walls: dominant),
     * none given up, in either stepping */
    for (g = 0; g < 3; g++) {
        ck_assert_int_gt(rf.sum.linear[g].gs_solves, 0);
        ck_assert_int_eq(rf.sum.linear[g].gs_fallbacks, 0);
        ck_assert_int_eq(rc.sum.linear[g].gs_fallbacks, 0);
        ck_assert_int_le(rf.sum.linear[g].gs_sweeps,
                         SPARSE_GS_MAX_SWEEPS * rf.sum.linear[g].gs_solves);
    }
    cycle_result_free(&rf);
    cycle_result_free(&rc);
}
END_TEST

START_TEST(motoring_has_losses_of_the_right_sign)
{
    /* As a motor, high pressure feeds the chambers as they grow (ports
     * swapped): oil flows into the port (negative outlet flow), the
     * machine takes in more than its displacement (eta_v < 1) and gives
     * less torque than ideal (eta_hm < 1); every loss stays positive. */
    struct cycle_machine m;
    struct cycle_operating op;
    struct cycle_numerics nu;
    struct cycle_result r;
    double deg = M_PI / 180.0;

    reference(&m, &op, &nu);
    op.mode = CHAMBER_MOTOR;
    m.vp.hp_rad[0] = m.block.hp_port_deg[0] = 195.0;
    m.vp.hp_rad[1] = m.block.hp_port_deg[1] = 345.0;
    m.vp.lp_rad[0] = m.block.lp_port_deg[0] = 15.0;
    m.vp.lp_rad[1] = m.block.lp_port_deg[1] = 165.0;
    m.vp.hp_rad[0] *= deg;
    m.vp.hp_rad[1] *= deg;
    m.vp.lp_rad[0] *= deg;
    m.vp.lp_rad[1] *= deg;
    nu.periodic_tol = 0.05;
    run_ok(&m, &op, &nu, &r);
    ck_assert_double_lt(r.sum.Q_out_m3_s, 0.0);
    ck_assert_double_gt(r.sum.Q_Se_m3_s, 0.0);
    ck_assert_double_gt(r.sum.M_S_Nm, 0.0);
    ck_assert_double_gt(r.sum.eta_v, 0.5);
    ck_assert_double_lt(r.sum.eta_v, 1.0);
    ck_assert_double_gt(r.sum.eta_hm, 0.5);
    ck_assert_double_lt(r.sum.eta_hm, 1.0);
    cycle_result_free(&r);
}
END_TEST

/* A run that must fail; returns its code, msg holds the reason. */
static int run_fails(const struct cycle_machine *m,
                     const struct cycle_operating *op,
                     const struct cycle_numerics *nu, char *msg, size_t msz)
{
    struct cycle_result r;
    int rc = cycle_run(m, op, &test_oil_hlp32, nu, NULL, NULL, &r, msg, msz);

    ck_assert_msg(rc != 0, "the run did not fail (%d revolutions)",
                  r.sum.revolutions);
    ck_assert_int_eq(r.n, 0); /* nothing it did not converge to */
    ck_assert_ptr_null(r.series[0]);
    return rc;
}

START_TEST(collapsed_film_fails_with_where_and_why)
{
    /* A piston started 2 um deeper into its bore wall than the 10 um
     * clearance allows overlaps the bore beyond what the contact model is
     * trusted with: the run fails at once, naming the part and the angle.
     * (A load alone does not get there: the film held at 0.1 um carries
     * it by squeeze while the contact force grows.) */
    struct cycle_machine m;
    struct cycle_operating op;
    struct cycle_numerics nu;
    char msg[512];

    reference(&m, &op, &nu);
    nu.e0_m[0] = nu.e0_m[2] = 12e-6;
    ck_assert_msg(run_fails(&m, &op, &nu, msg, sizeof(msg)) == SOLVER_ECOLLAPSE,
                  "%s", msg);
    ck_assert_msg(strstr(msg, "piston 0, revolution 1, shaft angle") &&
                      strstr(msg, "collapsed"),
                  "%s", msg);
}
END_TEST

START_TEST(unreachable_tolerances_fail_with_where_and_why)
{
    struct cycle_machine m;
    struct cycle_operating op;
    struct cycle_numerics nu;
    char msg[512];

    /* a Newton tolerance below round-off */
    reference(&m, &op, &nu);
    nu.newton_tol = 1e-18;
    ck_assert_int_eq(run_fails(&m, &op, &nu, msg, sizeof(msg)), SOLVER_ENOCONV);
    ck_assert_msg(strstr(msg, "shaft angle") && strstr(msg, "force balance"),
                  "%s", msg);
    /* a periodicity the revolutions allowed cannot reach */
    reference(&m, &op, &nu);
    nu.protocol = CYCLE_PROTOCOL_SETTLED;
    nu.revolutions_min = 2;
    nu.revolutions_max = 3;
    nu.periodic_tol = 1e-9;
    ck_assert_int_eq(run_fails(&m, &op, &nu, msg, sizeof(msg)), SOLVER_ENOCONV);
    ck_assert_msg(strstr(msg, "did not settle in 3 revolutions"), "%s", msg);
}
END_TEST

START_TEST(creeping_block_is_not_settled)
{
    /* The estimate's 3.5 mm sealing lands (31.5..35, 44..47.5 mm) carry
     * some 93 % of the block's press-on force hydrostatically at a
     * parallel film; the rest needs a squeeze, so the block sinks a little
     * every revolution and its motion can repeat itself to 2 % while it
     * does. The settled criterion must see it: the run fails naming the
     * block's creep or drift, and the paper's protocol, which stops after
     * its revolutions, reports it as not settled with the block's creep
     * squeeze above the 1 % tolerance. */
    struct cycle_machine m;
    struct cycle_operating op;
    struct cycle_numerics nu;
    struct cycle_result r;
    char msg[512];

    reference(&m, &op, &nu);
    nu.protocol = CYCLE_PROTOCOL_SETTLED;
    m.block.r_seal_m[0] = 0.0315;
    m.block.r_seal_m[3] = 0.0475;
    nu.revolutions_max = 6;
    nu.periodic_tol = 1.0; /* the creep alone */
    ck_assert_int_eq(run_fails(&m, &op, &nu, msg, sizeof(msg)), SOLVER_ENOCONV);
    /* the first test that fails is named (at six revolutions the slipper
     * may still be settling too); the block's own figure below */
    ck_assert_msg(strstr(msg, "did not settle") &&
                      (strstr(msg, "creeps") || strstr(msg, "drifts")),
                  "%s", msg);
    nu.protocol = CYCLE_PROTOCOL_PAPER;
    nu.revolutions_min = 3;
    run_ok(&m, &op, &nu, &r);
    ck_assert_int_eq(r.sum.revolutions, 3);
    ck_assert_int_eq(cycle_settled(&r.sum, &nu), 0);
    ck_assert_msg(r.sum.squeeze[2] > nu.squeeze_tol,
                  "block squeeze %.3g of its load", r.sum.squeeze[2]);
    cycle_result_free(&r);
}
END_TEST

START_TEST(pistons_whirl_does_not_keep_a_run_from_settling)
{
    /* The pistons' half-speed whirl flips sign from one revolution to the
     * next; the two-revolution average cancels it. Stopped at three times
     * the tolerance (until 2026-12-18), it left the whirl there: this run
     * failed after 12 revolutions naming e1 (0.091 against 0.02), and the
     * reference case on these grids at 2 degree steps after 30 (0.0595),
     * whatever the block did. Averaged until the tolerance, what keeps it
     * from settling is the block's drift (0.87 % a revolution), as the
     * physics has it (creeping_block_is_not_settled, docs/validation.md). */
    struct cycle_machine m;
    struct cycle_operating op;
    struct cycle_numerics nu;
    char msg[512];

    reference(&m, &op, &nu);
    nu.protocol = CYCLE_PROTOCOL_SETTLED;
    nu.revolutions_max = 12;
    nu.periodic_tol = 0.02;
    ck_assert_int_eq(run_fails(&m, &op, &nu, msg, sizeof(msg)), SOLVER_ENOCONV);
    ck_assert_msg(strstr(msg, "did not settle") && strstr(msg, "block") &&
                      !strstr(msg, "e1_m") && !strstr(msg, "e2_m") &&
                      !strstr(msg, "e3_m") && !strstr(msg, "e4_m"),
                  "%s", msg);
}
END_TEST

static int stop_at_second(void *ctx, const struct cycle_progress *p)
{
    int *calls = ctx;

    ck_assert_double_ge(p->fraction, 0.0);
    ck_assert_double_le(p->fraction, 1.0);
    return ++*calls >= 2;
}

START_TEST(progress_can_stop_a_run)
{
    struct cycle_machine m;
    struct cycle_operating op;
    struct cycle_numerics nu;
    struct cycle_result r;
    char msg[512];
    int calls = 0;

    reference(&m, &op, &nu);
    ck_assert_int_eq(cycle_run(&m, &op, &test_oil_hlp32, &nu, stop_at_second,
                               &calls, &r, msg, sizeof(msg)),
                     SOLVER_ESTOPPED);
    ck_assert_int_eq(calls, 2);
}
END_TEST

Suite *cycle_suite(void)
{
    Suite *s = suite_create("cycle");
    TCase *tc = tcase_create("machine");

    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, balances_its_power);
    tcase_add_test(tc, symmetric_agrees_with_full);
    tcase_add_test(tc, motoring_has_losses_of_the_right_sign);
    tcase_add_test(tc, fast_agrees_with_careful);
    tcase_add_test(tc, collapsed_film_fails_with_where_and_why);
    tcase_add_test(tc, unreachable_tolerances_fail_with_where_and_why);
    tcase_add_test(tc, creeping_block_is_not_settled);
    tcase_add_test(tc, pistons_whirl_does_not_keep_a_run_from_settling);
    tcase_add_test(tc, progress_can_stop_a_run);
    suite_add_tcase(s, tc);
    return s;
}
