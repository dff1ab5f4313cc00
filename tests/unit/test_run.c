/*
 * test_run.c: run_case() on gap cases: the summary agrees with the fields
 * it came with, every gap reports its own numbers and grid, a solver
 * failure carries its reason and no numbers, invalid cases are refused,
 * progress ends at 1.0 and a stop request is honoured, the JSON output
 * holds every field, and out-of-memory in cJSON is an error. The summary
 * of a cycle (run_summary.h) from a cycle_summary of known numbers: every
 * member under its key, the flows in l/min, the cost per part, the grids,
 * and out-of-memory. The cycle's runs are in test_cycle_case.c.
 */
#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "api/run.h"
#include "api/run_summary.h"
#include "solver/block_gap.h"
#include "solver/piston_gap.h"
#include "solver/gap_elastic.h"
#include "solver/slipper_gap.h"
#include "suites.h"
#include "testcase.h"
#include "testutil.h"

static cJSON *run_ok(const char *json, struct run_output *out)
{
    struct run_error err;
    int rc = run_case(json, strlen(json), NULL, out, &err);
    cJSON *summary;

    ck_assert_msg(rc == API_OK, "run_case: %d %s: %s", rc, err.code,
                  err.message);
    summary = cJSON_Parse(out->summary_json);
    ck_assert_ptr_nonnull(summary);
    return summary;
}

static double num(const cJSON *o, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);

    ck_assert_msg(cJSON_IsNumber(v), "no number %s", key);
    return v->valuedouble;
}

static const cJSON *obj(const cJSON *o, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);

    ck_assert_msg(v != NULL, "no %s", key);
    return v;
}

static const struct run_array *field(const struct run_output *o,
                                     const char *quantity)
{
    size_t k;

    for (k = 0; k < o->n_fields; k++)
        if (!strcmp(o->fields[k].quantity, quantity))
            return &o->fields[k];
    ck_abort_msg("no field %s", quantity);
    return NULL;
}

static void min_max(const struct run_array *a, double *lo, double *hi)
{
    size_t k;

    *lo = *hi = a->data[0];
    for (k = 1; k < a->n; k++) {
        *lo = fmin(*lo, a->data[k]);
        *hi = fmax(*hi, a->data[k]);
    }
}

START_TEST(piston_summary_agrees_with_fields)
{
    char *json = test_case_edit(test_case_piston, "/numerics",
                                "{\"grid\": {\"piston\": [64, 32]}}", NULL);
    struct run_output out;
    cJSON *s = run_ok(json, &out);
    const cJSON *res = obj(s, "result"), *g = obj(obj(s, "grid"), "piston");
    const struct run_array *p = field(&out, "pressure");
    const struct run_array *h = field(&out, "film");
    double lo, hi;

    ck_assert_str_eq(obj(s, "interface")->valuestring, "piston");
    ck_assert_str_eq(obj(s, "name")->valuestring, "unnamed");
    ck_assert_int_eq((int)out.n_fields, 5);
    ck_assert_int_eq(p->rank, 2);
    ck_assert_int_eq(p->shape[0], 32); /* nj across */
    ck_assert_int_eq(p->shape[1], 64); /* ni around */
    ck_assert_uint_eq(p->n, 64 * 32);
    ck_assert_str_eq(p->gap, "piston");
    ck_assert_str_eq(p->unit, "Pa");
    /* floats of the same numbers the summary reports */
    min_max(p, &lo, &hi);
    ck_assert_rel(hi, num(res, "p_max_Pa"), 1e-6);
    min_max(h, &lo, &hi);
    ck_assert_rel(lo, num(res, "h_min_m"), 1e-6);
    ck_assert_rel(hi, num(res, "h_max_m"), 1e-6);
    /* e = (3, 0) um at the chamber end, (-3, 0) at the case end: the
     * thinnest cells are the first ring, at z = l/64 and phi = pi/64,
     * where h = c - 3 um (1 - 2/64) cos(pi/64) */
    ck_assert_rel(lo, 1e-5 - 3e-6 * (62.0 / 64.0) * cos(M_PI / 64.0), 1e-6);
    ck_assert_rel(num(res, "leakage_l_min"), 6e4 * num(res, "leakage_m3_s"),
                  1e-12);
    ck_assert_double_eq(num(res, "leakage_m3_s"), num(res, "Q_case_m3_s"));
    ck_assert_int_eq(cJSON_GetArraySize(obj(obj(res, "jacobian"), "values")),
                     4);
    /* the grid a client needs to draw the fields */
    ck_assert_str_eq(obj(g, "kind")->valuestring, "unwrapped");
    ck_assert_int_eq((int)num(g, "ni"), 64);
    ck_assert_int_eq((int)num(g, "nj"), 32);
    ck_assert_double_eq(num(g, "radius_m"), 0.0105);
    ck_assert_int_eq(cJSON_GetArraySize(obj(g, "s_face_m")), 33);
    ck_assert_double_eq_tol(
        cJSON_GetArrayItem(obj(g, "s_face_m"), 32)->valuedouble, 0.04, 1e-15);
    /* mass balance always; energy balance only when thermal */
    ck_assert_double_lt(fabs(num(obj(s, "mass_balance"), "imbalance_m3_s")),
                        1e-6 * num(obj(s, "mass_balance"), "in_m3_s"));
    ck_assert_ptr_null(cJSON_GetObjectItemCaseSensitive(s, "energy_balance"));
    ck_assert_int_ge((int)num(obj(s, "cost"), "factorizations"), 1);
    ck_assert_double_ge(num(obj(s, "cost"), "wall_time_s"), 0.0);
    cJSON_Delete(s);
    run_output_free(&out);
    run_output_free(&out); /* a freed output may be freed again */
    free(json);
}
END_TEST

START_TEST(thermal_reports_energy_balance)
{
    char *json = test_case_edit(test_case_piston, "/numerics",
                                "{\"thermal\": true, \"grid\": "
                                "{\"piston\": [32, 16]}}",
                                NULL);
    struct run_output out;
    cJSON *s = run_ok(json, &out);
    const cJSON *e = obj(s, "energy_balance");

    ck_assert_double_gt(num(e, "dissipated_W"), 0.0);
    ck_assert_double_lt(fabs(num(e, "imbalance_W")),
                        1e-3 * num(e, "dissipated_W"));
    cJSON_Delete(s);
    run_output_free(&out);
    free(json);
}
END_TEST

START_TEST(slipper_and_block_report_their_own)
{
    struct run_output out;
    cJSON *s = run_ok(test_case_slipper, &out);
    const cJSON *g = obj(obj(s, "grid"), "slipper");

    ck_assert_double_gt(num(obj(s, "result"), "p_pocket_Pa"), 1e5);
    ck_assert_str_eq(obj(g, "kind")->valuestring, "polar");
    ck_assert_double_eq(cJSON_GetArrayItem(obj(g, "s_face_m"), 0)->valuedouble,
                        0.009);
    /* the default grid reaches the fields */
    ck_assert_int_eq(field(&out, "theta")->shape[0], SLIPPER_GAP_DEFAULT_NJ);
    cJSON_Delete(s);
    run_output_free(&out);

    s = run_ok(test_case_block, &out);
    ck_assert_int_eq(cJSON_GetArraySize(obj(obj(s, "result"), "Q_bore_m3_s")),
                     9);
    ck_assert_double_gt(num(obj(s, "result"), "M_T_Nm"), 0.0);
    ck_assert_int_eq(field(&out, "viscosity")->shape[1], BLOCK_GAP_DEFAULT_NI);
    cJSON_Delete(s);
    run_output_free(&out);
}
END_TEST

/* Whether the output has a field of the quantity. */
static int has_field(const struct run_output *o, const char *quantity)
{
    size_t k;

    for (k = 0; k < o->n_fields; k++)
        if (!strcmp(o->fields[k].quantity, quantity))
            return 1;
    return 0;
}

START_TEST(deformation_adds_the_deflection)
{
    /* machine.deformation off (the default): five fields and no
     * deflection anywhere, as before; on: the slipper's faces bend (a
     * deflection field with both signs, its range in the result), the
     * coupling's film solves and last change in the cost, and the load
     * moves. A piston gap with it on is refused, naming the field. */
    struct run_output rigid, soft;
    struct run_error err;
    char *json = test_case_edit(test_case_slipper, "/machine/deformation",
                                "{\"enabled\": true}", NULL);
    cJSON *s0 = run_ok(test_case_slipper, &rigid), *s1 = run_ok(json, &soft);
    const cJSON *cost = obj(s1, "cost"), *res = obj(s1, "result");
    const struct run_array *w;
    double lo, hi;

    ck_assert_uint_eq(rigid.n_fields, 5);
    ck_assert(!has_field(&rigid, "deflection"));
    ck_assert_ptr_null(cJSON_GetObjectItemCaseSensitive(
        obj(s0, "cost"), "deflection_iterations"));
    ck_assert_ptr_null(
        cJSON_GetObjectItemCaseSensitive(obj(s0, "result"), "w_min_m"));
    ck_assert_uint_eq(soft.n_fields, 6);
    w = field(&soft, "deflection");
    ck_assert_str_eq(w->unit, "m");
    min_max(w, &lo, &hi);
    ck_assert_double_lt(lo, -1e-8);
    ck_assert_double_gt(hi, 1e-8);
    ck_assert_rel(num(res, "w_min_m"), lo, 1e-6);
    ck_assert_rel(num(res, "w_max_m"), hi, 1e-6);
    ck_assert_double_ge(num(cost, "deflection_iterations"), 2);
    ck_assert_double_le(num(cost, "deflection_change_m"), GAP_ELASTIC_TOL_M);
    ck_assert_double_gt(
        fabs(num(res, "F_z_N") / num(obj(s0, "result"), "F_z_N") - 1.0), 1e-3);
    cJSON_Delete(s0);
    cJSON_Delete(s1);
    run_output_free(&rigid);
    run_output_free(&soft);
    free(json);
    json = test_case_edit(test_case_piston, "/machine/deformation",
                          "{\"enabled\": true}", NULL);
    ck_assert_int_eq(run_case(json, strlen(json), NULL, &rigid, &err),
                     API_EINVALID);
    ck_assert_msg(strstr(err.message, "/machine/deformation/enabled: is for "
                                      "the slipper and block gaps"),
                  "message: %s", err.message);
    free(json);
    /* a slipper gap whose deformation is the block's alone: refused at
     * gaps, not solved rigid behind the engineer's back */
    json = test_case_edit(test_case_slipper, "/machine/deformation",
                          "{\"enabled\": true, \"gaps\": \"block\"}", NULL);
    ck_assert_int_eq(run_case(json, strlen(json), NULL, &rigid, &err),
                     API_EINVALID);
    ck_assert_msg(strstr(err.message, "/machine/deformation/gaps: leaves the "
                                      "slipper gap rigid"),
                  "message: %s", err.message);
    free(json);
    json = test_case_edit(test_case_block, "/machine/deformation",
                          "{\"enabled\": true, \"gaps\": \"piston\"}", NULL);
    ck_assert_int_eq(run_case(json, strlen(json), NULL, &rigid, &err),
                     API_EINVALID);
    ck_assert_msg(strstr(err.message, "/machine/deformation/gaps") &&
                      strstr(err.message, "both"),
                  "message: %s", err.message);
    free(json);
}
END_TEST

START_TEST(solver_failure_has_reason_and_no_numbers)
{
    char *json =
        test_case_edit(test_case_piston, "/numerics",
                       "{\"thermal\": true, \"walls\": \"isothermal\", "
                       "\"max_iterations\": 1, \"tolerance\": 1e-14}",
                       NULL);
    struct run_output out;
    struct run_error err;

    ck_assert_int_eq(run_case(json, strlen(json), NULL, &out, &err),
                     API_ESOLVE);
    ck_assert_str_eq(err.code, "solve_failed");
    ck_assert_msg(strstr(err.message, "piston gap") &&
                      strstr(err.message, "SOLVER_ENOCONV"),
                  "message: %s", err.message);
    ck_assert_ptr_null(out.summary_json);
    ck_assert_ptr_null(out.fields);
    ck_assert_uint_eq(out.n_fields, 0);
    free(json);
}
END_TEST

START_TEST(invalid_cases_are_refused)
{
    char *json = test_case_edit(test_case_piston, "/machine/piston/clearance_m",
                                "-1e-5", NULL);
    struct run_output out;
    struct run_error err;

    ck_assert_int_eq(run_case(json, strlen(json), NULL, &out, &err),
                     API_EINVALID);
    ck_assert_str_eq(err.code, "bad_case");
    ck_assert_str_eq(err.message, "/machine/piston/clearance_m: must be > 0 "
                                  "m (got -1e-05)");
    ck_assert_ptr_null(out.summary_json);
    free(json);
    /* a cycle case without the fields a cycle needs */
    json =
        test_case_edit(test_case_piston, "/analysis", "\"cycle\"", "/interface",
                       TEST_DELETE, "/state", TEST_DELETE, NULL);
    ck_assert_int_eq(run_case(json, strlen(json), NULL, &out, &err),
                     API_EINVALID);
    ck_assert_str_eq(err.code, "bad_case");
    ck_assert_msg(strstr(err.message, "required for a cycle analysis") &&
                      strstr(err.message, "(and more errors)"),
                  "message: %s", err.message);
    ck_assert_ptr_null(out.summary_json);
    free(json);
}
END_TEST

struct progress_log {
    int calls, stop_at;
    double last;
    int decreasing;
};

static int log_progress(void *ctx, double fraction, const char *stage)
{
    struct progress_log *l = ctx;

    ck_assert_ptr_nonnull(stage);
    if (fraction < l->last)
        l->decreasing = 1;
    l->last = fraction;
    return ++l->calls == l->stop_at;
}

START_TEST(progress_ends_at_one_and_stop_is_honoured)
{
    struct progress_log log = {0, 0, 0.0, 0};
    struct run_hooks hooks = {.progress = log_progress, .ctx = &log};
    struct run_output out;
    struct run_error err;
    const char *json = test_case_piston;
    int stop;

    ck_assert_int_eq(run_case(json, strlen(json), &hooks, &out, &err), API_OK);
    ck_assert_int_ge(log.calls, 2);
    ck_assert_double_eq(log.last, 1.0);
    ck_assert_int_eq(log.decreasing, 0);
    run_output_free(&out);
    /* a stop at any report before the last ends the run, empty */
    for (stop = 1; stop < log.calls; stop++) {
        struct progress_log l2 = {0, stop, 0.0, 0};

        hooks.ctx = &l2;
        ck_assert_int_eq(run_case(json, strlen(json), &hooks, &out, &err),
                         API_ESTOPPED);
        ck_assert_str_eq(err.code, "stopped");
        ck_assert_ptr_null(out.summary_json);
        ck_assert_ptr_null(out.fields);
    }
}
END_TEST

START_TEST(output_json_holds_every_field)
{
    struct run_output out;
    cJSON *s = run_ok(test_case_slipper, &out), *doc, *f;
    char *text = run_output_json(&out, 1);
    int n = 0;

    ck_assert_ptr_nonnull(text);
    doc = cJSON_Parse(text);
    ck_assert_ptr_nonnull(doc);
    ck_assert_ptr_nonnull(cJSON_GetObjectItemCaseSensitive(doc, "result"));
    ck_assert_int_eq(cJSON_GetArraySize(obj(doc, "series")), 0);
    cJSON_ArrayForEach(f, obj(doc, "fields"))
    {
        const cJSON *shape = obj(f, "shape");
        int size = cJSON_GetArraySize(obj(f, "data"));

        ck_assert_str_eq(obj(f, "gap")->valuestring, "slipper");
        ck_assert_int_eq(size, cJSON_GetArrayItem(shape, 0)->valueint *
                                   cJSON_GetArrayItem(shape, 1)->valueint);
        ck_assert_double_eq(num(f, "angle_deg"), 0.0);
        /* the values are the floats of the output, to 9 digits */
        ck_assert_double_eq(
            (float)cJSON_GetArrayItem(obj(f, "data"), 7)->valuedouble,
            out.fields[n].data[7]);
        n++;
    }
    ck_assert_int_eq(n, 5);
    cJSON_Delete(doc);
    free(text);
    text = run_output_json(&out, 0);
    ck_assert_ptr_null(strstr(text, "\"fields\""));
    ck_assert_ptr_nonnull(strstr(text, "\"result\""));
    free(text);
    cJSON_Delete(s);
    run_output_free(&out);
}
END_TEST

/* ---- out of memory in cJSON ----------------------------------------------
 */

START_TEST(out_of_memory_in_run_and_output)
{
    char *json = test_case_edit(test_case_block, "/numerics",
                                "{\"grid\": {\"block\": [16, 9]}}", NULL);
    struct run_output out;
    struct run_error err;
    long fail_at, failures = 0;
    int rc = API_ENOMEM;
    char *text = NULL;

    for (fail_at = 1; fail_at < 100000 && rc; fail_at++) {
        test_oom_install(fail_at);
        rc = run_case(json, strlen(json), NULL, &out, &err);
        if (rc) {
            ck_assert_msg(rc == API_ENOMEM, "allocation %ld: rc %d (%s)",
                          fail_at, rc, err.message);
            ck_assert_str_eq(err.code, "no_memory");
            ck_assert_ptr_null(out.summary_json);
            ck_assert_int_eq(test_oom_live(), 0);
            failures++;
        }
    }
    ck_assert_int_eq(rc, API_OK);
    ck_assert_int_gt(failures, 10);
    /* the output keeps its summary alive while run_output_json fails */
    for (fail_at = 1; fail_at < 100000 && !text; fail_at++) {
        long before = test_oom_live();

        test_oom_install(fail_at);
        text = run_output_json(&out, 1);
        if (!text)
            ck_assert_int_eq(test_oom_live(), before);
    }
    ck_assert_ptr_nonnull(text);
    cJSON_free(text);
    run_output_free(&out);
    ck_assert_int_eq(test_oom_live(), 0);
    test_oom_reset();
    free(json);
}
END_TEST

/* ---- the summary of a cycle ---------------------------------------------- */

/* A summary whose every number is distinct, and the real grids of the
 * three gaps on small grids. */
struct cycle_fixture {
    struct cycle_summary sum;
    struct cycle_numerics nu;
    struct piston_gap *pg;
    struct slipper_gap *sg;
    struct block_gap *bg;
    struct run_summary_cycle c;
};

static void cycle_fixture_init(struct cycle_fixture *f)
{
    const struct piston_geometry pgeo = {0.021, 1e-5, 0.04};
    const struct slipper_geometry sgeo = {0.009, 0.013, 1e-3, 0.08};
    const struct block_geometry bgeo = {
        9,         {0.0315, 0.035, 0.044, 0.0475}, {0.05, 0.056}, 26, {15, 165},
        {195, 345}};
    struct cycle_summary *s = &f->sum;
    int k;

    memset(f, 0, sizeof(*f));
    s->Q_SK_m3_s = 1e-7;
    s->Q_SG_m3_s = 2.5e-5;
    s->Q_SB_m3_s = 1e-6;
    s->Q_Se_m3_s = 2.61e-5;
    s->M_SK_Nm = 1.5;
    s->M_SG_Nm = 2.5;
    s->M_SB_Nm = 22.5;
    s->M_S_Nm = 26.5;
    s->P_S_W = 8770;
    s->P_dissipated_W = 8700;
    s->P_leak_W = 570;
    s->P_squeeze_W = -3;
    s->Q_ideal_m3_s = 3.75e-3;
    s->Q_out_m3_s = 3.72e-3;
    s->eta_v = 0.992;
    s->eta_hm = 0.9;
    s->eta_t = 0.8928;
    s->M_Sx_mean_Nm = 17.98;
    s->ripple = 0.021;
    s->periodic_residual = 0.004;
    s->revolutions = 3;
    s->steps = 2160;
    for (k = 0; k < 3; k++) {
        s->gap_solves[k] = 1000 + k;
        s->newton_iterations[k] = 2000 + k;
    }
    s->ode_steps = 2200;
    s->ode_rhs = 4400;
    s->chamber_steps = 9000;
    for (k = 0; k < 4; k++)
        s->wall_s[k] = 1.0 + k;
    s->wall_total_s = 11.0;
    f->pg = piston_gap_create(&pgeo, 16, 8);
    f->sg = slipper_gap_create(&sgeo, 16, 6);
    f->bg = block_gap_create(&bgeo, 48, 12);
    ck_assert(f->pg && f->sg && f->bg);
    f->c.name = "a cycle";
    f->c.sum = s;
    cycle_numerics_default(&f->nu);
    f->c.nu = &f->nu;
    for (k = 0; k < 3; k++) {
        s->drift[k] = 1e-4 * (k + 1);
        s->squeeze[k] = 1e-3 * (k + 1);
    }
    f->c.grids[0] = &piston_gap_film(f->pg)->g;
    f->c.grids[1] = &slipper_gap_film(f->sg)->g;
    f->c.grids[2] = &block_gap_film(f->bg)->g;
    f->c.steps_per_revolution = 720;
}

static void cycle_fixture_free(struct cycle_fixture *f)
{
    piston_gap_destroy(f->pg);
    slipper_gap_destroy(f->sg);
    block_gap_destroy(f->bg);
}

START_TEST(cycle_summary_has_every_member)
{
    struct cycle_fixture f;
    cJSON *s, *res, *cost, *g;
    const char *key = NULL;

    cycle_fixture_init(&f);
    s = run_summary_cycle(&f.c);
    ck_assert_ptr_nonnull(s);
    ck_assert_str_eq(obj(s, "name")->valuestring, "a cycle");
    ck_assert_str_eq(obj(s, "analysis")->valuestring, "cycle");
    res = (cJSON *)obj(s, "result");
    ck_assert_double_eq(num(res, "Q_SK_m3_s"), 1e-7);
    ck_assert_double_eq(num(res, "Q_SG_m3_s"), 2.5e-5);
    ck_assert_double_eq(num(res, "Q_SB_m3_s"), 1e-6);
    ck_assert_double_eq(num(res, "Q_Se_m3_s"), 2.61e-5);
    ck_assert_double_eq(num(res, "M_SK_Nm"), 1.5);
    ck_assert_double_eq(num(res, "M_SG_Nm"), 2.5);
    ck_assert_double_eq(num(res, "M_SB_Nm"), 22.5);
    ck_assert_double_eq(num(res, "M_S_Nm"), 26.5);
    ck_assert_double_eq(num(res, "P_S_W"), 8770);
    ck_assert_double_eq(num(res, "P_dissipated_W"), 8700);
    ck_assert_double_eq(num(res, "P_leak_W"), 570);
    ck_assert_double_eq(num(res, "P_squeeze_W"), -3);
    ck_assert_double_eq(num(res, "Q_ideal_m3_s"), 3.75e-3);
    ck_assert_double_eq(num(res, "Q_out_m3_s"), 3.72e-3);
    ck_assert_double_eq(num(res, "eta_v"), 0.992);
    ck_assert_double_eq(num(res, "eta_hm"), 0.9);
    ck_assert_double_eq(num(res, "eta_t"), 0.8928);
    ck_assert_double_eq(num(res, "M_Sx_mean_Nm"), 17.98);
    {
        const cJSON *st = obj(s, "settling");

        ck_assert_str_eq(obj(st, "protocol")->valuestring, "settled");
        ck_assert(cJSON_IsTrue(obj(st, "settled")));
        ck_assert_double_eq_tol(num(obj(st, "drift"), "block"), 3e-4, 1e-18);
        ck_assert_double_eq(num(obj(st, "squeeze"), "slipper"), 2e-3);
        ck_assert_ptr_null(
            cJSON_GetObjectItemCaseSensitive(obj(st, "drift"), "piston"));
        ck_assert_double_eq(num(st, "drift_tolerance"), 1e-3);
    }
    ck_assert_double_eq(num(res, "ripple"), 0.021);
    ck_assert_double_eq(num(res, "periodic_residual"), 0.004);
    ck_assert_int_eq((int)num(res, "revolutions"), 3);
    /* the flows as a designer reads them: 1 m^3/s = 6e4 l/min */
    ck_assert_double_eq_tol(num(res, "Q_SG_l_min"), 1.5, 1e-12);
    ck_assert_double_eq_tol(num(res, "Q_SK_l_min"), 6e-3, 1e-15);
    ck_assert_double_eq_tol(num(res, "Q_SB_l_min"), 0.06, 1e-14);
    ck_assert_double_eq_tol(num(res, "Q_Se_l_min"), 1.566, 1e-12);
    ck_assert_double_eq_tol(num(res, "Q_ideal_l_min"), 225, 1e-10);
    ck_assert_double_eq_tol(num(res, "Q_out_l_min"), 223.2, 1e-10);
    cost = (cJSON *)obj(s, "cost");
    ck_assert_double_eq(num(obj(cost, "gap_solves"), "piston"), 1000);
    ck_assert_double_eq(num(obj(cost, "gap_solves"), "block"), 1002);
    ck_assert_double_eq(num(obj(cost, "newton_iterations"), "slipper"), 2001);
    ck_assert_double_eq(num(cost, "ode_steps"), 2200);
    ck_assert_double_eq(num(cost, "ode_rhs"), 4400);
    ck_assert_double_eq(num(cost, "chamber_steps"), 9000);
    ck_assert_double_eq(num(cost, "steps"), 2160);
    ck_assert_double_eq(num(cost, "steps_per_revolution"), 720);
    ck_assert_double_eq(num(obj(cost, "wall_time_s"), "piston"), 1.0);
    ck_assert_double_eq(num(obj(cost, "wall_time_s"), "chamber"), 4.0);
    ck_assert_double_eq(num(cost, "wall_total_s"), 11.0);
    /* the grids the fields are drawn on */
    g = (cJSON *)obj(s, "grid");
    ck_assert_str_eq(obj(obj(g, "piston"), "kind")->valuestring, "unwrapped");
    ck_assert_double_eq(num(obj(g, "piston"), "radius_m"), 0.0105);
    ck_assert_str_eq(obj(obj(g, "slipper"), "kind")->valuestring, "polar");
    ck_assert_int_eq((int)num(obj(g, "block"), "ni"), 48);
    ck_assert_int_eq(cJSON_GetArraySize(obj(obj(g, "block"), "s_face_m")), 13);
    ck_assert_int_eq(cJSON_GetArraySize(g), 3);
    /* nothing that is not finite passes */
    ck_assert_int_eq(run_summary_cycle_finite(&f.sum, &key), 1);
    f.sum.ripple = INFINITY;
    ck_assert_int_eq(run_summary_cycle_finite(&f.sum, &key), 0);
    ck_assert_str_eq(key, "ripple");
    cJSON_Delete(s);
    cycle_fixture_free(&f);
}
END_TEST

START_TEST(cycle_summary_out_of_memory)
{
    struct cycle_fixture f;
    cJSON *s = NULL;
    long fail_at, failures = 0;

    cycle_fixture_init(&f);
    for (fail_at = 1; fail_at < 100000 && !s; fail_at++) {
        test_oom_install(fail_at);
        s = run_summary_cycle(&f.c);
        if (!s) {
            ck_assert_int_eq(test_oom_live(), 0);
            failures++;
        }
    }
    ck_assert_ptr_nonnull(s);
    ck_assert_int_gt(failures, 50);
    cJSON_Delete(s);
    ck_assert_int_eq(test_oom_live(), 0);
    test_oom_reset();
    cycle_fixture_free(&f);
}
END_TEST

Suite *run_suite(void)
{
    Suite *s = suite_create("run");
    TCase *tc = tcase_create("gap");

    tcase_add_checked_fixture(tc, NULL, test_oom_reset);
    tcase_add_test(tc, piston_summary_agrees_with_fields);
    tcase_add_test(tc, thermal_reports_energy_balance);
    tcase_add_test(tc, slipper_and_block_report_their_own);
    tcase_add_test(tc, deformation_adds_the_deflection);
    tcase_add_test(tc, solver_failure_has_reason_and_no_numbers);
    tcase_add_test(tc, invalid_cases_are_refused);
    tcase_add_test(tc, progress_ends_at_one_and_stop_is_honoured);
    tcase_add_test(tc, output_json_holds_every_field);
    tcase_add_test(tc, out_of_memory_in_run_and_output);
    tcase_add_test(tc, cycle_summary_has_every_member);
    tcase_add_test(tc, cycle_summary_out_of_memory);
    tcase_set_timeout(tc, 120);
    suite_add_tcase(s, tc);
    return s;
}
