/*
 * test_cycle_case.c: a cycle case in the solver and through run_case():
 * case_model_cycle() fills every member of solver/cycle.h's structs as
 * the case says (units converted, kidney radii from the block), the
 * format's defaults are the solver's, a short run returns every series
 * with one value per step and a summary of positive losses, or a clear
 * error and nothing else, and a stop through the hook ends the run.
 * The runs are short on purpose: coarse grids, 2 degree steps, two to
 * four revolutions.
 */
#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "api/case_cost.h"
#include "api/case_model.h"
#include "api/run.h"
#include "solver/chamber.h"
#include "solver/cycle.h"
#include "solver/gap_elastic.h"
#include "suites.h"
#include "testcase.h"
#include "testrepo.h"

#define DEG (M_PI / 180.0)

static char *reference_case(void)
{
    char path[4096], *text;

    ck_assert_int_eq(
        test_repo_path(path, sizeof(path), "api/examples/reference-75cc.json"),
        0);
    text = test_read_file(path, NULL);
    ck_assert_msg(text != NULL, "cannot read %s", path);
    return text;
}

static void parse(const char *json, struct case_model *m)
{
    struct api_errors e;
    int rc = case_model_parse(json, strlen(json), m, &e);

    ck_assert_msg(rc == API_OK, "case_model_parse: %d, %s: %s", rc,
                  e.n ? e.e[0].pointer : "-", e.n ? e.e[0].detail : "-");
}

/* ---- the conversion ------------------------------------------------------ */

/* The solver's structs of the case json. */
static void convert(const char *json, struct cycle_machine *mc,
                    struct cycle_operating *op, struct cycle_numerics *nu)
{
    struct case_model m;

    parse(json, &m);
    case_model_cycle(&m, mc, op, nu);
}

START_TEST(conversion_fills_the_machine)
{
    char *json = reference_case();
    struct cycle_machine mc;
    struct cycle_operating op;
    struct cycle_numerics nu;

    convert(json, &mc, &op, &nu);
    ck_assert_int_eq(mc.z, 9);
    ck_assert_double_eq(mc.R_B_m, 0.03935);
    ck_assert_double_eq_tol(mc.beta_max_rad, 17 * DEG, 1e-15);
    ck_assert_double_eq(mc.piston.diameter_m, 0.021);
    ck_assert_double_eq(mc.piston.clearance_m, 10e-6);
    ck_assert_double_eq(mc.piston.bushing_length_m, 0.040);
    ck_assert_double_eq(mc.piston_length_m, 0.065);
    ck_assert_double_eq(mc.piston_mass_kg, 0.10);
    ck_assert_double_eq(mc.piston_com_m, 0.023);
    ck_assert_double_eq(mc.slipper.pocket_radius_m, 0.009);
    ck_assert_double_eq(mc.slipper.outer_radius_m, 0.013);
    ck_assert_double_eq(mc.slipper.orifice_diameter_m, 1.0e-3);
    ck_assert_double_eq(mc.slipper.orifice_length_m, 0.070);
    ck_assert_double_eq(mc.slipper_mass_kg, 0.035);
    ck_assert_double_eq(mc.hold_down_N, 0);
    ck_assert_double_eq(mc.retainer_play_m, 30e-6);
    ck_assert_double_eq(mc.retainer_stiffness_N_m, 1e8);
    ck_assert_double_eq(mc.ball_height_m, 0.008);
    ck_assert_int_eq(mc.block.pistons, 9);
    ck_assert_double_eq(mc.block.r_seal_m[0], 0.031);
    ck_assert_double_eq(mc.block.r_seal_m[3], 0.048);
    ck_assert_double_eq(mc.block.r_bearing_m[0], 0.050);
    ck_assert_double_eq(mc.block.r_bearing_m[1], 0.056);
    ck_assert_double_eq(mc.block.kidney_angle_deg, 26); /* block_gap.h: deg */
    ck_assert_double_eq(mc.block.hp_port_deg[1], 164);
    ck_assert_double_eq(mc.block.lp_port_deg[0], 194);
    ck_assert_double_eq(mc.spring_force_N, 1500);
    ck_assert_double_eq(mc.block_support_m, 0.053);
    /* valve_plate.h: radians, and the block's kidney radii R2, R3 */
    ck_assert_double_eq_tol(mc.vp.kidney_rad, 26 * DEG, 1e-15);
    ck_assert_double_eq(mc.vp.r_inner_m, 0.035);
    ck_assert_double_eq(mc.vp.r_outer_m, 0.044);
    ck_assert_double_eq_tol(mc.vp.hp_rad[0], 13 * DEG, 1e-15);
    ck_assert_double_eq_tol(mc.vp.hp_rad[1], 164 * DEG, 1e-15);
    ck_assert_double_eq_tol(mc.vp.lp_rad[0], 194 * DEG, 1e-15);
    ck_assert_double_eq_tol(mc.vp.lp_rad[1], 343 * DEG, 1e-15);
    ck_assert_double_eq_tol(mc.vp.groove_rad, 4 * DEG, 1e-15);
    ck_assert_double_eq(mc.vp.groove_area_m2, 4e-6);
    ck_assert_double_eq(mc.vp.Cd, 0.7);
    ck_assert_double_eq(mc.vp.dp_transition_Pa, 1e4);
    ck_assert_double_eq(mc.V_dead_m3, 3e-6);
    ck_assert_double_eq(mc.V_hp_m3, 1e-4);
    ck_assert_double_eq_tol(mc.contact_stiffness_Pa_m, 1.1e14, 1e-2);
    free(json);
}
END_TEST

START_TEST(conversion_fills_operating_and_numerics)
{
    char *json = reference_case();
    struct cycle_machine mc;
    struct cycle_operating op;
    struct cycle_numerics nu;
    int k;

    convert(json, &mc, &op, &nu);
    ck_assert_int_eq(op.mode, CHAMBER_PUMP);
    ck_assert_double_eq_tol(op.omega_rad_s, 100 * M_PI, 1e-12);
    ck_assert_double_eq(op.p_high_Pa, 220e5);
    ck_assert_double_eq(op.p_low_Pa, 20e5);
    ck_assert_double_eq(op.p_case_Pa, 1e5);
    ck_assert_double_eq(op.fraction, 1);
    ck_assert_double_eq(op.T_high_C, 52);
    ck_assert_double_eq(op.T_low_C, 52);
    ck_assert_double_eq(op.T_case_C, 52);
    /* the film options of every gap, as the gap analysis converts them */
    ck_assert_int_eq(nu.film.thermal, 1);
    ck_assert_int_eq(nu.film.walls, FILM_WALLS_ISOTHERMAL);
    ck_assert_double_eq(nu.film.wall_T_C, 52);
    ck_assert_int_eq(nu.film.cavitation, FILM_CAV_GUEMBEL);
    ck_assert_double_eq(nu.film.tol, 1e-4);
    ck_assert_int_eq(nu.film.max_iter, 100);
    ck_assert_double_eq(nu.film.h_floor_m, 1e-7);
    ck_assert_int_eq(nu.film.warm_start, 1);
    ck_assert_int_eq(nu.film.want_unit, 1);
    ck_assert_double_eq_tol(nu.film.contact_stiffness_Pa_m, 1.1e14, 1e-2);
    ck_assert_int_eq(nu.grid_piston[0], 32);
    ck_assert_int_eq(nu.grid_slipper[1], 16);
    ck_assert_int_eq(nu.grid_block[0], 48);
    ck_assert_int_eq(nu.grid_block[1], 18);
    ck_assert_double_eq_tol(nu.step_rad, 0.5 * DEG, 1e-16);
    ck_assert_int_eq(nu.revolutions_min, 3);
    ck_assert_int_eq(nu.revolutions_max, 20);
    ck_assert_double_eq(nu.periodic_tol, 0.02);
    ck_assert_double_eq(nu.drift_tol, 0.001);
    ck_assert_double_eq(nu.squeeze_tol, 0.01);
    ck_assert_int_eq(nu.protocol, CYCLE_PROTOCOL_PAPER);
    ck_assert_int_eq(nu.full, 0);
    ck_assert_double_eq(nu.film_tol, 0.01);
    ck_assert_double_eq(nu.newton_tol, 1e-4);
    ck_assert_double_eq_tol(nu.fields_every_rad, 10 * DEG, 1e-15);
    for (k = 0; k < 4; k++)
        ck_assert_double_eq(nu.e0_m[k], 0);
    ck_assert_double_eq(nu.h_slipper0_m, 10e-6);
    ck_assert_double_eq(nu.h_block0_m, 2e-6);
    free(json);
}
END_TEST

START_TEST(conversion_of_a_motor_with_every_part)
{
    char *ref = reference_case();
    char *json = test_case_edit(
        ref, "/operating/mode", "\"motor\"", "/machine/valve_plate/hp_port_deg",
        "[195, 345]", "/machine/valve_plate/lp_port_deg", "[15, 165]",
        "/numerics/parts", "\"full\"", "/numerics/initial_eccentricity_m",
        "[1e-6, -2e-6, 3e-6, -4e-6]", "/operating/displacement_fraction", "0.5",
        "/operating/speed_rpm", "1500", NULL);
    struct cycle_machine mc;
    struct cycle_operating op;
    struct cycle_numerics nu;

    convert(json, &mc, &op, &nu);
    ck_assert_int_eq(op.mode, CHAMBER_MOTOR);
    ck_assert_int_eq(nu.full, 1);
    ck_assert_double_eq(op.fraction, 0.5);
    ck_assert_double_eq_tol(op.omega_rad_s, 50 * M_PI, 1e-12);
    ck_assert_double_eq_tol(mc.vp.hp_rad[0], 195 * DEG, 1e-15);
    ck_assert_double_eq(nu.e0_m[1], -2e-6);
    ck_assert_double_eq(nu.e0_m[3], -4e-6);
    free(json);
    free(ref);
}
END_TEST

/* The defaults of the case format are the solver's: a case without
 * numerics converts to cycle_numerics_default() (but for the film
 * options, which are the case's). */
START_TEST(defaults_are_the_solvers)
{
    char *ref = reference_case();
    char *json = test_case_edit(ref, "/numerics", TEST_DELETE, NULL);
    struct cycle_machine mc;
    struct cycle_operating op;
    struct cycle_numerics nu, def;

    convert(json, &mc, &op, &nu);
    cycle_numerics_default(&def);
    ck_assert_double_eq_tol(nu.step_rad, def.step_rad, 1e-16);
    ck_assert_int_eq(nu.revolutions_min, def.revolutions_min);
    ck_assert_int_eq(nu.revolutions_max, def.revolutions_max);
    ck_assert_double_eq(nu.periodic_tol, def.periodic_tol);
    ck_assert_int_eq(nu.full, def.full);
    ck_assert_double_eq(nu.film_tol, def.film_tol);
    ck_assert_double_eq(nu.newton_tol, def.newton_tol);
    ck_assert_double_eq_tol(nu.fields_every_rad, def.fields_every_rad, 1e-15);
    ck_assert_double_eq(nu.h_slipper0_m, def.h_slipper0_m);
    ck_assert_double_eq(nu.h_block0_m, def.h_block0_m);
    ck_assert_mem_eq(nu.e0_m, def.e0_m, sizeof(def.e0_m));
    ck_assert_mem_eq(nu.grid_piston, def.grid_piston, sizeof(def.grid_piston));
    ck_assert_mem_eq(nu.grid_slipper, def.grid_slipper,
                     sizeof(def.grid_slipper));
    ck_assert_mem_eq(nu.grid_block, def.grid_block, sizeof(def.grid_block));
    ck_assert_int_eq(nu.film.warm_start, def.film.warm_start);
    free(json);
    free(ref);
}
END_TEST

/* ---- runs ---------------------------------------------------------------- */

/* The reference pump, short: coarse grids, 2 degree steps, two to four
 * revolutions, fields every 90 degrees. */
static char *short_case(void)
{
    char *ref = reference_case();
    char *json = test_case_edit(
        ref, "/numerics/grid",
        "{\"piston\": [16, 8], \"slipper\": [16, 6], \"block\": [48, 12]}",
        "/numerics/step_deg", "2", "/numerics/revolutions", "2",
        "/numerics/max_revolutions", "4", "/numerics/fields_every_deg", "90",
        NULL);

    free(ref);
    return json;
}

/* The short case made easy for the solver: constant viscosity, no energy
 * equation, and the paper's protocol (its two revolutions, settled or
 * not): a run that must succeed. */
static char *gentle_case(void)
{
    char *s = short_case();
    char *json =
        test_case_edit(s, "/fluid/alpha_p_1_Pa", "0", "/numerics/thermal",
                       "false", "/numerics/protocol", "\"paper\"", NULL);

    free(s);
    return json;
}

struct log {
    int calls, stop_at, decreasing, cycle_reports, periodicity;
    double last;
    char third[96];
};

static int log_progress(void *ctx, double fraction, const char *stage)
{
    struct log *l = ctx;

    ck_assert_ptr_nonnull(stage);
    if (fraction < l->last)
        l->decreasing = 1;
    l->last = fraction;
    if (!strncmp(stage, "revolution ", 11))
        l->cycle_reports++;
    if (strstr(stage, ", periodicity "))
        l->periodicity = 1;
    if (++l->calls == 3)
        snprintf(l->third, sizeof(l->third), "%s", stage);
    return l->calls == l->stop_at;
}

/* run_case() with the progress logged in l. */
static int run_logged(const char *json, struct log *l, struct run_output *out,
                      struct run_error *err)
{
    struct run_hooks hooks = {.progress = log_progress, .ctx = l};

    return run_case(json, strlen(json), &hooks, out, err);
}

static double num(const cJSON *o, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);

    ck_assert_msg(cJSON_IsNumber(v), "no number %s", key);
    return v->valuedouble;
}

/* A successful run: every series, the summary, the fields. */
static void check_output(const struct run_output *out, const struct log *l)
{
    cJSON *s = cJSON_Parse(out->summary_json);
    const cJSON *res = cJSON_GetObjectItemCaseSensitive(s, "result");
    const cJSON *grid = cJSON_GetObjectItemCaseSensitive(s, "grid");
    size_t k;

    ck_assert_ptr_nonnull(res);
    ck_assert_uint_eq(out->n_series, CS_COUNT);
    for (k = 0; k < out->n_series; k++) {
        const struct run_array *a = &out->series[k];

        ck_assert_str_eq(a->quantity, cycle_series_name((int)k));
        ck_assert_str_eq(a->unit, cycle_series_unit((int)k));
        ck_assert_int_eq(a->rank, 1);
        ck_assert_uint_eq(a->n, 180); /* 360 / 2 deg */
        ck_assert_int_eq(a->shape[0], 180);
    }
    /* the angle series: exactly one step after another, to a full turn */
    for (k = 0; k < 180; k++)
        ck_assert_double_eq(out->series[CS_PHI].data[k], 2.0 * (k + 1));
    ck_assert_double_gt(num(res, "Q_Se_m3_s"), 0.0);
    ck_assert_double_gt(num(res, "M_SK_Nm"), 0.0);
    ck_assert_double_gt(num(res, "M_SG_Nm"), 0.0);
    ck_assert_double_gt(num(res, "M_SB_Nm"), 0.0);
    ck_assert_double_eq_tol(num(res, "Q_Se_l_min"), 6e4 * num(res, "Q_Se_m3_s"),
                            1e-12);
    ck_assert_int_ge((int)num(res, "revolutions"), 2);
    ck_assert_int_le((int)num(res, "revolutions"), 4);
    ck_assert_int_eq(cJSON_GetArraySize(grid), 3);
    /* fields at 90, 180, 270, 360 deg, five quantities of three gaps */
    ck_assert_uint_eq(out->n_fields, 4 * 3 * 5);
    for (k = 0; k < out->n_fields; k++) {
        const struct run_array *a = &out->fields[k];

        ck_assert_double_eq(a->angle_deg, 90.0 * (1 + k / 15));
        ck_assert_int_eq(a->rank, 2);
        ck_assert_str_eq(a->gap, k % 15 < 5    ? "piston"
                                 : k % 15 < 10 ? "slipper"
                                               : "block");
    }
    ck_assert_int_eq(out->fields[0].shape[1], 16);
    ck_assert_int_eq(out->fields[10].shape[0], 12);
    ck_assert_int_eq(l->decreasing, 0);
    ck_assert_double_eq(l->last, 1.0);
    ck_assert_int_ge(l->cycle_reports, 180 * (int)num(res, "revolutions"));
    /* the periodicity of revolution r is known during revolution r + 1 */
    if (num(res, "revolutions") >= 3)
        ck_assert_int_eq(l->periodicity, 1);
    cJSON_Delete(s);
}

START_TEST(reference_valve_plate_timing)
{
    /* The reference case's valve plate (docs/validation.md) must bring a
     * chamber to its new port's pressure promptly: within 10 % of the
     * pressure difference of the HP port's pressure 2 deg after outer
     * dead centre, and of p_low 2 deg after inner dead centre. The
     * chamber model alone (chamber.h) with the case's plate, volumes and
     * fluid, no leakage, three revolutions from the ports' pressures
     * (periodic to 0.1 % of dp by then: test_chamber.c). */
    char *json = reference_case();
    struct case_model m;
    struct cycle_machine mc;
    struct cycle_operating op;
    struct cycle_numerics nu;
    struct chamber_config cfg = {0};
    struct chamber *c;
    double p[CHAMBER_MAX], p0[CHAMBER_MAX], php, dt, dp;
    int n = 720, k, i, z, checked = 0;

    parse(json, &m);
    case_model_cycle(&m, &mc, &op, &nu);
    ck_assert_int_eq(kinematics_init(&cfg.kin, mc.z, mc.R_B_m, mc.beta_max_rad,
                                     op.fraction, op.omega_rad_s,
                                     mc.piston.diameter_m, mc.V_dead_m3),
                     0);
    cfg.vp = mc.vp;
    case_model_fluid(&m, &cfg.fluid);
    cfg.mode = op.mode;
    cfg.p_high_Pa = op.p_high_Pa;
    cfg.p_low_Pa = op.p_low_Pa;
    cfg.V_hp_m3 = mc.V_hp_m3;
    c = chamber_create(&cfg);
    ck_assert_ptr_nonnull(c);
    z = mc.z;
    for (i = 0; i < z; i++) {
        double ah, al;

        valve_plate_areas(&cfg.vp, 2.0 * M_PI * i / z, &ah, &al);
        p0[i] = ah > al ? op.p_high_Pa : op.p_low_Pa;
    }
    ck_assert_int_eq(chamber_reset(c, 0.0, p0, op.p_high_Pa), 0);
    dt = 2.0 * M_PI / n / op.omega_rad_s;
    for (k = 1; k <= 3 * n; k++) {
        ck_assert_int_eq(chamber_advance(c, k * dt, p, &php), 0);
        if (k <= 2 * n)
            continue;
        dp = php - op.p_low_Pa;
        for (i = 0; i < z; i++) {
            /* piston i's angle in tenths of a degree */
            int a = (int)lround(fmod(k * 3600.0 / n + 3600.0 * i / z, 3600.0));

            if (a == 20) {
                ck_assert_msg(php - p[i] <= 0.1 * dp,
                              "piston %d 2 deg after ODC at %.1f bar, port "
                              "at %.1f bar",
                              i, p[i] / 1e5, php / 1e5);
                checked++;
            } else if (a == 1820) {
                ck_assert_msg(p[i] - op.p_low_Pa <= 0.1 * dp,
                              "piston %d 2 deg after IDC at %.1f bar, p_low "
                              "%.1f bar",
                              i, p[i] / 1e5, op.p_low_Pa / 1e5);
                checked++;
            }
        }
    }
    ck_assert_int_eq(checked, 2 * z);
    chamber_destroy(c);
    free(json);
}
END_TEST

START_TEST(short_run_returns_every_series_or_a_clear_error)
{
    char *json = short_case();
    struct log l = {0, 0, 0, 0, 0, 0.0, ""};
    struct run_output out;
    struct run_error err;
    int rc = run_logged(json, &l, &out, &err);

    if (rc == API_OK) {
        check_output(&out, &l);
    } else {
        /* the driver's reason: the part, the revolution, the angle */
        ck_assert_msg(rc == API_ESOLVE, "rc %d: %s: %s", rc, err.code,
                      err.message);
        ck_assert_str_eq(err.code, "solve_failed");
        ck_assert_msg(strstr(err.message, "cycle: ") &&
                          strstr(err.message, "revolution") &&
                          strstr(err.message, "(SOLVER_E"),
                      "message: %s", err.message);
        /* what it computed up to the failure, and nothing else: every
         * step of every revolution it ran, no means, no fields */
        ck_assert_int_eq(out.partial, 1);
        ck_assert_ptr_nonnull(strstr(out.summary_json, "\"partial\":true"));
        ck_assert_int_eq((int)out.n_series, CS_COUNT + 1);
        ck_assert_str_eq(out.series[CS_COUNT].quantity, "revolutions");
        ck_assert_int_ge((int)out.series[0].n, 1);
        ck_assert_int_eq((int)out.series[CS_COUNT].n, (int)out.series[0].n);
        ck_assert_int_eq(l.cycle_reports, (int)out.series[0].n);
        ck_assert_ptr_null(out.fields);
    }
    run_output_free(&out);
    free(json);
}
END_TEST

START_TEST(gentle_run_returns_every_series)
{
    char *json = gentle_case();
    struct log l = {0, 0, 0, 0, 0, 0.0, ""};
    struct run_output out;
    struct run_error err;
    int rc = run_logged(json, &l, &out, &err);

    ck_assert_msg(rc == API_OK, "rc %d: %s: %s", rc, err.code, err.message);
    check_output(&out, &l);
    run_output_free(&out);
    free(json);
}
END_TEST

/* machine.deformation with the block's face and the valve plate ten times
 * as stiff as steel (the slippers bronze on steel): the variant of the
 * short reference runs that docs/validation.md measures. */
#define STIFF_FACES                                                            \
    "{\"enabled\": true, \"block_young_modulus_Pa\": 2.1e12, "                 \
    "\"valve_plate_young_modulus_Pa\": 2.1e12}"

START_TEST(cost_counts_deformation)
{
    /* The cost estimate with machine.deformation on: a cycle's slipper
     * and block solves cost 5 rigid ones (an upper bound of what
     * build/bench_elastic measures), its pistons' the same as before; a gap
     * analysis of the block counts GAP_ELASTIC_MAX_ITER film solves, the
     * piston's (always rigid) nothing more. */
    char *ref = reference_case();
    char *soft = test_case_edit(ref, "/machine/deformation",
                                "{\"enabled\": true}", NULL);
    struct case_model m;
    struct case_cost rigid, elastic;
    int k;

    parse(ref, &m);
    case_cost_estimate(&m, &rigid);
    parse(soft, &m);
    case_cost_estimate(&m, &elastic);
    ck_assert_double_eq(elastic.solve_s[CASE_PISTON],
                        rigid.solve_s[CASE_PISTON]);
    for (k = CASE_SLIPPER; k <= CASE_BLOCK; k++)
        ck_assert_double_eq_tol(elastic.solve_s[k], 5.0 * rigid.solve_s[k],
                                1e-12 * rigid.solve_s[k]);
    ck_assert_double_gt(elastic.seconds, 2.0 * rigid.seconds);
    free(soft);
    free(ref);

    soft = test_case_edit(test_case_block, "/machine/deformation",
                          "{\"enabled\": true}", NULL);
    parse(test_case_block, &m);
    case_cost_estimate(&m, &rigid);
    parse(soft, &m);
    case_cost_estimate(&m, &elastic);
    ck_assert_double_eq_tol(elastic.seconds,
                            GAP_ELASTIC_MAX_ITER * rigid.seconds,
                            1e-12 * elastic.seconds);
    free(soft);
}
END_TEST

START_TEST(a_gap_failing_at_a_step_end_is_named)
{
    /* The short reference case with machine.deformation on, the block and
     * the valve plate ten times as stiff as steel: slipper 0 fails in
     * revolution 1 at its rim (docs/validation.md), in a right-hand side at
     * the very end of an output step, where ARKODE cannot be restarted on a
     * shorter step: the run fails with the gap's reason, not with ARKODE's
     * "tstop is behind current t" of a restart at the step's end. Which
     * of the slipper's solves gives up first moves with the path: its
     * coupled film and deflection solve (102 deg when this test was
     * written, 108 at b80cd4c), or at 8734733 its force balance (106 deg,
     * residual 3.1e-4 against 1e-4: the coupled solves converge there). */
    char *s = short_case();
    char *json = test_case_edit(s, "/machine/deformation", STIFF_FACES, NULL);
    struct log l = {0, 0, 0, 0, 0, 0.0, ""};
    struct run_output out;
    struct run_error err;
    int rc = run_logged(json, &l, &out, &err);

    ck_assert_int_ne(rc, API_OK);
    ck_assert_msg(strstr(err.message, "slipper 0") != NULL &&
                      (strstr(err.message, "film and deflection") != NULL ||
                       strstr(err.message, "force balance") != NULL) &&
                      strstr(err.message, "ARKODE") == NULL,
                  "%s", err.message);
    run_output_free(&out);
    free(json);
    free(s);
}
END_TEST

START_TEST(deformed_gentle_run)
{
    /* The gentle run with machine.deformation on (its initial block film
     * 5 um; the block's face and the valve plate ten times as stiff as
     * steel: on the half-spaces of bronze on steel this coarse block
     * lifts off its film in the second revolution, docs/validation.md):
     * the slipper's and the block's fields gain the deflection, the cost
     * counts the coupled film solves of those two parts and none of the
     * pistons'. */
    char *g = gentle_case();
    char *json = test_case_edit(g, "/machine/deformation", STIFF_FACES,
                                "/numerics/initial_block_film_m", "5e-6", NULL);
    struct log l = {0, 0, 0, 0, 0, 0.0, ""};
    struct run_output out;
    struct run_error err;
    int rc = run_logged(json, &l, &out, &err);
    cJSON *s, *cost;
    size_t k, w = 0;

    ck_assert_msg(rc == API_OK, "rc %d: %s: %s", rc, err.code, err.message);
    /* 90, 180, 270, 360 deg: 5 piston, 6 slipper, 6 block quantities */
    ck_assert_uint_eq(out.n_fields, 4 * 17);
    for (k = 0; k < out.n_fields; k++)
        if (!strcmp(out.fields[k].quantity, "deflection")) {
            ck_assert_str_ne(out.fields[k].gap, "piston");
            w++;
        }
    ck_assert_uint_eq(w, 8);
    s = cJSON_Parse(out.summary_json);
    cost = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(s, "cost"), "deflection_solves");
    ck_assert_ptr_nonnull(cost);
    ck_assert_double_eq(num(cost, "piston"), 0.0);
    ck_assert_double_gt(num(cost, "slipper"), 0.0);
    ck_assert_double_gt(num(cost, "block"), 0.0);
    cJSON_Delete(s);
    run_output_free(&out);
    free(json);
    free(g);
}
END_TEST

START_TEST(deformation_names_its_gaps)
{
    /* machine.deformation.gaps "block": the gentle run of
     * deformed_gentle_run with only the block's faces elastic: the
     * deflection is a field of the block's alone, the slipper makes no
     * coupled film solve, and the cost estimate charges the slipper's
     * solves as rigid ones; "slipper" the other way round. */
    static const char *const which[] = {"\"block\"", "\"slipper\""};
    char *g = gentle_case(), *ref = reference_case();
    int k;

    for (k = 0; k < 2; k++) {
        char *json = test_case_edit(
            g, "/machine/deformation", STIFF_FACES, "/machine/deformation/gaps",
            which[k], "/numerics/initial_block_film_m", "5e-6", NULL);
        const char *elastic = k ? "slipper" : "block",
                   *rigid = k ? "block" : "slipper";
        struct log l = {0, 0, 0, 0, 0, 0.0, ""};
        struct run_output out;
        struct run_error err;
        int rc = run_logged(json, &l, &out, &err);
        struct case_model m;
        struct case_cost c0, c1;
        cJSON *s, *cost;
        size_t f, w = 0;

        ck_assert_msg(rc == API_OK, "%s: rc %d: %s: %s", which[k], rc, err.code,
                      err.message);
        for (f = 0; f < out.n_fields; f++)
            if (!strcmp(out.fields[f].quantity, "deflection")) {
                ck_assert_str_eq(out.fields[f].gap, elastic);
                w++;
            }
        ck_assert_uint_eq(w, 4); /* 90, 180, 270, 360 deg */
        s = cJSON_Parse(out.summary_json);
        cost = cJSON_GetObjectItemCaseSensitive(
            cJSON_GetObjectItemCaseSensitive(s, "cost"), "deflection_solves");
        ck_assert_ptr_nonnull(cost);
        ck_assert_double_eq(num(cost, "piston"), 0.0);
        ck_assert_double_eq(num(cost, rigid), 0.0);
        ck_assert_double_gt(num(cost, elastic), 0.0);
        cJSON_Delete(s);
        run_output_free(&out);
        free(json);
        /* the estimate: the rigid gap's solves as without deformation */
        parse(ref, &m);
        case_cost_estimate(&m, &c0);
        json =
            test_case_edit(ref, "/machine/deformation", "{\"enabled\": true}",
                           "/machine/deformation/gaps", which[k], NULL);
        parse(json, &m);
        case_cost_estimate(&m, &c1);
        ck_assert_double_eq(c1.solve_s[k ? CASE_BLOCK : CASE_SLIPPER],
                            c0.solve_s[k ? CASE_BLOCK : CASE_SLIPPER]);
        ck_assert_double_eq_tol(c1.solve_s[k ? CASE_SLIPPER : CASE_BLOCK],
                                5.0 * c0.solve_s[k ? CASE_SLIPPER : CASE_BLOCK],
                                1e-12 *
                                    c0.solve_s[k ? CASE_SLIPPER : CASE_BLOCK]);
        free(json);
    }
    free(ref);
    free(g);
}
END_TEST

START_TEST(stop_through_the_hook)
{
    char *json = gentle_case();
    struct run_output out;
    struct run_error err;
    int stop;

    /* 1: building the machine, 2: starting the cycle, 3: its first step */
    for (stop = 1; stop <= 3; stop++) {
        struct log l = {0, stop, 0, 0, 0, 0.0, ""};

        ck_assert_int_eq(run_logged(json, &l, &out, &err), API_ESTOPPED);
        ck_assert_str_eq(err.code, "stopped");
        ck_assert_int_eq(l.calls, stop);
        ck_assert_ptr_null(out.summary_json);
        ck_assert_ptr_null(out.series);
        ck_assert_ptr_null(out.fields);
        if (stop == 3)
            ck_assert_msg(!strncmp(l.third, "revolution 1, 2 deg", 19),
                          "stage: %s", l.third);
    }
    free(json);
}
END_TEST

Suite *cycle_case_suite(void)
{
    Suite *s = suite_create("cycle_case");
    TCase *conv = tcase_create("conversion");
    TCase *run = tcase_create("run");

    tcase_add_test(conv, conversion_fills_the_machine);
    tcase_add_test(conv, cost_counts_deformation);
    tcase_add_test(conv, conversion_fills_operating_and_numerics);
    tcase_add_test(conv, conversion_of_a_motor_with_every_part);
    tcase_add_test(conv, defaults_are_the_solvers);
    tcase_add_test(conv, reference_valve_plate_timing);
    suite_add_tcase(s, conv);
    tcase_add_test(run, short_run_returns_every_series_or_a_clear_error);
    tcase_add_test(run, gentle_run_returns_every_series);
    tcase_add_test(run, deformed_gentle_run);
    tcase_add_test(run, deformation_names_its_gaps);
    tcase_add_test(run, a_gap_failing_at_a_step_end_is_named);
    tcase_add_test(run, stop_through_the_hook);
    tcase_set_timeout(run, 600);
    suite_add_tcase(s, run);
    return s;
}
