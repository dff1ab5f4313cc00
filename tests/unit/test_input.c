/*
 * test_input.c: hostile input to the parsers of api/, as outside clients
 * and the fuzzers of tests/fuzz/ sent it (issue 9): strings that hold
 * U+0000, duplicate keys in the envelopes, texts cJSON reads differently
 * from the syntax check, sections of the wrong type that fed the
 * cross-field checks zeros. Each test reproduces one finding.
 */
#include <check.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/case.h"
#include "api/case_model.h"
#include "api/design_json.h"
#include "api/job_json.h"
#include "api/json_syntax.h"
#include "api/worker_json.h"
#include "solver/cycle.h"
#include "suites.h"
#include "testcase.h"
#include "testrepo.h"

/* ---- U+0000 ---------------------------------------------------------- */

struct found {
    int n;
    char pointer[4][JSON_SYNTAX_POINTER_MAX];
    char key[4][JSON_SYNTAX_POINTER_MAX];
    int in_key[4];
};

static void on_found(void *ctx, const char *pointer, int in_key,
                     const char *key)
{
    struct found *f = ctx;

    if (f->n < 4) {
        snprintf(f->pointer[f->n], sizeof(f->pointer[0]), "%s", pointer);
        snprintf(f->key[f->n], sizeof(f->key[0]), "%s", key ? key : "");
        f->in_key[f->n] = in_key;
    }
    f->n++;
}

static int find(const char *text, struct found *f)
{
    memset(f, 0, sizeof(*f));
    return json_syntax_find_nul(text, strlen(text), on_found, f);
}

START_TEST(nul_is_found_with_its_pointer)
{
    struct found f;

    ck_assert_int_eq(find("{\"a\": \"x\"}", &f), 0);
    /* an escaped backslash before "u0000" is no U+0000 */
    ck_assert_int_eq(find("{\"a\": \"\\\\u0000\"}", &f), 0);
    ck_assert_int_eq(find("{\"a\": \"gap\\u0000evil\"}", &f), 1);
    ck_assert_str_eq(f.pointer[0], "/a");
    ck_assert_int_eq(f.in_key[0], 0);
    ck_assert_int_eq(find("[1, {\"b\": [true, \"\\u0000\"]}]", &f), 1);
    ck_assert_str_eq(f.pointer[0], "/1/b/1");
    /* names are decoded and escaped for the pointer (RFC 6901) */
    ck_assert_int_eq(find("{\"a/b~\\u00e9\": {\"c\": \"\\u0000\"}}", &f), 1);
    ck_assert_str_eq(f.pointer[0], "/a~1b~0\xc3\xa9/c");
    /* a name with U+0000: reported at its object, nothing under it */
    ck_assert_int_eq(
        find(
            "{\"m\": {\"interface\\u0000x\": \"\\u0000\"}, \"z\": \"\\u0000\"}",
            &f),
        2);
    ck_assert_str_eq(f.pointer[0], "/m");
    ck_assert_int_eq(f.in_key[0], 1);
    ck_assert_str_eq(f.key[0], "interface\\u0000x");
    ck_assert_str_eq(f.pointer[1], "/z");
    /* a surrogate pair in a name */
    ck_assert_int_eq(find("{\"\\ud83d\\ude00\": [\"\\u0000\"]}", &f), 1);
    ck_assert_str_eq(f.pointer[0], "/\xf0\x9f\x98\x80/0");
}
END_TEST

START_TEST(nul_in_a_case_is_refused_with_its_pointer)
{
    char *t;

    t = test_text_replace(test_case_piston, "\"gap\"", "\"gap\\u0000evil\"");
    test_expect_error(t, "/analysis", "U+0000");
    free(t);
    t = test_text_replace(
        test_case_piston, "\"analysis\"",
        "\"numerics\": {\"cavitation\": \"guembel\\u0000junk\"}, "
        "\"analysis\"");
    test_expect_error(t, "/numerics/cavitation", "U+0000");
    free(t);
    t = test_text_replace(test_case_piston, "\"analysis\"",
                          "\"name\": \"a\\u0000b\", \"analysis\"");
    test_expect_error(t, "/name", "U+0000");
    free(t);
    t = test_text_replace(test_case_piston, "\"interface\"",
                          "\"interface\\u0000x\"");
    test_expect_error(t, "", "interface\\u0000x");
    free(t);
    /* the text \u0000 (an escaped backslash) is an ordinary name */
    t = test_text_replace(test_case_piston, "\"analysis\"",
                          "\"name\": \"\\\\u0000\", \"analysis\"");
    free(test_expect_valid(t));
    free(t);
}
END_TEST

START_TEST(nul_in_an_envelope_is_refused_with_its_pointer)
{
    const char *design = "{\"name\": \"n\\u0000x\", \"machine\": {}}";
    const char *sub = "{\"analysis\": \"gap\", \"design\": \"d_1\\u0000\"}";
    const char *claim = "{\"worker\": \"local-1\\u0000\"}";
    const char *up = "{\"lease\": \"l\", \"outcome\": \"succeeded\\u0000\"}";
    struct design_input in;
    struct job_submit s;
    struct worker_claim c;
    struct worker_result r;
    struct api_errors e;

    ck_assert_int_eq(design_json_parse(design, strlen(design), &in, &e),
                     API_EINVALID);
    test_assert_error(&e, "/name", "U+0000");
    design_json_input_free(&in);
    ck_assert_int_eq(job_json_submit_parse(sub, strlen(sub), &s, &e),
                     API_EINVALID);
    test_assert_error(&e, "/design", "U+0000");
    ck_assert_int_eq(worker_json_claim_parse(claim, strlen(claim), &c, &e),
                     API_EINVALID);
    test_assert_error(&e, "/worker", "U+0000");
    ck_assert_int_eq(worker_json_result_parse(up, strlen(up), &r, &e),
                     API_EINVALID);
    test_assert_error(&e, "/outcome", "U+0000");
    worker_json_result_free(&r);
}
END_TEST

/* ---- duplicate keys in the envelopes --------------------------------- */

START_TEST(duplicate_envelope_keys_are_refused)
{
    const char *design = "{\"name\": \"a\", \"machine\": {\"pistons\": 9}, "
                         "\"machine\": {\"pistons\": 7}}";
    const char *twice = "{\"analysis\": \"gap\", \"design\": \"d_1\", "
                        "\"design\": \"d_2\"}";
    const char *id_twice = "{\"design\": {\"id\": \"d_1\", \"id\": \"d_2\"}}";
    const char *claim = "{\"worker\": \"a\", \"worker\": \"b\"}";
    const char *up = "{\"lease\": \"l\", \"outcome\": \"failed\", \"error\": "
                     "{\"code\": \"x\", \"code\": \"y\"}}";
    struct design_input in;
    struct job_submit s;
    struct worker_claim c;
    struct worker_result r;
    struct api_errors e;

    ck_assert_int_eq(design_json_parse(design, strlen(design), &in, &e),
                     API_EINVALID);
    test_assert_error(&e, "/machine", "appears more than once");
    design_json_input_free(&in);
    ck_assert_int_eq(job_json_submit_parse(twice, strlen(twice), &s, &e),
                     API_EINVALID);
    test_assert_error(&e, "/design", "appears more than once");
    ck_assert_int_eq(job_json_submit_parse(id_twice, strlen(id_twice), &s, &e),
                     API_EINVALID);
    test_assert_error(&e, "/design/id", "appears more than once");
    ck_assert_int_eq(worker_json_claim_parse(claim, strlen(claim), &c, &e),
                     API_EINVALID);
    test_assert_error(&e, "/worker", "appears more than once");
    ck_assert_int_eq(worker_json_result_parse(up, strlen(up), &r, &e),
                     API_EINVALID);
    test_assert_error(&e, "/error/code", "appears more than once");
    worker_json_result_free(&r);
}
END_TEST

/* Found by fuzz_submission and fuzz_worker: an empty string was taken for
 * a name, an id or a lease where one is required. */
START_TEST(empty_required_strings_are_refused_with_their_pointer)
{
    const char *design = "{\"name\": \"\", \"machine\": {}}";
    const char *submit = "{\"analysis\": \"gap\", \"design\": "
                         "{\"id\": \"\", \"revision\": 2}}";
    const char *claim = "{\"worker\": \"\"}";
    const char *beat = "{\"lease\": \"\"}";
    const char *up = "{\"lease\": \"\", \"outcome\": \"failed\"}";
    struct design_input in;
    struct job_submit s;
    struct worker_claim c;
    struct worker_result r;
    struct job_progress p;
    struct api_errors e;
    char lease[WORKER_LEASE_SIZE];

    ck_assert_int_eq(design_json_parse(design, strlen(design), &in, &e),
                     API_EINVALID);
    test_assert_error(&e, "/name", "must not be empty");
    design_json_input_free(&in);
    ck_assert_int_eq(job_json_submit_parse(submit, strlen(submit), &s, &e),
                     API_EINVALID);
    test_assert_error(&e, "/design/id", "must not be empty");
    ck_assert_int_eq(worker_json_claim_parse(claim, strlen(claim), &c, &e),
                     API_EINVALID);
    test_assert_error(&e, "/worker", "must not be empty");
    ck_assert_int_eq(worker_json_beat_parse(beat, strlen(beat), lease, &p, &e),
                     API_EINVALID);
    test_assert_error(&e, "/lease", "must not be empty");
    ck_assert_int_eq(worker_json_result_parse(up, strlen(up), &r, &e),
                     API_EINVALID);
    test_assert_error(&e, "/lease", "must not be empty");
    worker_json_result_free(&r);
}
END_TEST

/* ---- texts the syntax check and cJSON read differently --------------- */

/* Found by fuzz_case: cJSON skips a byte order mark only in a text of
 * five bytes or more, so a BOM and one digit was "out of memory". */
START_TEST(a_byte_order_mark_before_a_short_value_is_no_oom)
{
    test_expect_error("\xEF\xBB\xBF"
                      "2",
                      "", "must be a JSON object");
}
END_TEST

/* Found by fuzz_worker: a shape beyond long's range (1e3081 parses as
 * inf) went through (long) before its range check. */
START_TEST(a_result_shape_beyond_long_is_refused)
{
    static const char *const shapes[] = {"[3, 1e3081]", "[1e300, 1]",
                                         "[-1e300, 2]", "[2, 1e19]"};
    struct worker_result r;
    struct api_errors e;
    char up[256];
    size_t k;

    for (k = 0; k < sizeof(shapes) / sizeof(shapes[0]); k++) {
        snprintf(up, sizeof(up),
                 "{\"lease\": \"l\", \"outcome\": \"succeeded\", "
                 "\"summary\": {}, \"series\": [{\"name\": \"a\", "
                 "\"shape\": %s, \"data\": \"AAAAAA8=\"}]}",
                 shapes[k]);
        ck_assert_int_eq(worker_json_result_parse(up, strlen(up), &r, &e),
                         API_EINVALID);
        test_assert_error(&e, "/series/0/shape", "positive integers");
        worker_json_result_free(&r);
    }
}
END_TEST

/* ---- the validator's arithmetic --------------------------------------- */

/* No detail shows a number only broken arithmetic makes. */
static void assert_sane(const struct api_errors *e)
{
    int k;

    for (k = 0; k < e->n; k++)
        ck_assert_msg(!strstr(e->e[k].detail, "inf") &&
                          !strstr(e->e[k].detail, "nan") &&
                          !strstr(e->e[k].detail, "2147483648"),
                      "%s: %s", e->e[k].pointer, e->e[k].detail);
}

static void refuse(const char *json, struct api_errors *e)
{
    ck_assert_int_eq(case_validate(json, strlen(json), NULL, e), API_EINVALID);
    assert_sane(e);
}

/* Found by a fuzzer (issue 9): a valve plate that is not an object left
 * its fields at zero, so (int)ceil(360 / kidney) ran on 0 deg (undefined
 * behaviour: "must be at least -2147483648") and the ports [0, 0] drew
 * errors of their own. */
START_TEST(a_section_of_the_wrong_type_feeds_no_cross_field_check)
{
    const char *repro =
        "{\"analysis\":\"gap\",\"interface\":\"block\",\"machine\":"
        "{\"block\":{\"sealing_land_m\":[0.03,0.035,0.044,0.0475]},"
        "\"valve_plate\":0}}";
    struct api_errors e;
    char *t;

    refuse(repro, &e);
    test_assert_error(&e, "/machine/valve_plate", "must be an object");
    test_assert_error(&e, "/state", "is required");
    ck_assert_int_eq(e.n, 2);
    /* a section with an error of its own feeds no cross-field rule: the
     * clearance fails, so the eccentricities are not checked against it */
    t = test_case_edit(test_case_piston, "/machine/piston/clearance_m", "0",
                       "/state/eccentricity_m", "[1e-3, 0, 0, 0]", NULL);
    refuse(t, &e);
    ck_assert_int_eq(e.n, 1);
    test_assert_error(&e, "/machine/piston/clearance_m", "must be >");
    free(t);
    t = test_case_edit(test_case_block, "/machine/valve_plate/kidney_angle_deg",
                       "\"wide\"", NULL);
    refuse(t, &e);
    ck_assert_int_eq(e.n, 1);
    free(t);
}
END_TEST

/* Valid values near the limits of a double: a kidney of 5e-324 deg asks
 * for more cells than an int holds, a step that small divides 360 into
 * infinitely many, radii that small tilt a plane past the largest
 * double. Each gets a message with finite numbers. */
START_TEST(tiny_valid_values_give_finite_messages)
{
    char path[4096], *ref, *t;
    struct api_errors e;

    t = test_case_edit(test_case_block, "/machine/valve_plate/kidney_angle_deg",
                       "5e-324", NULL);
    refuse(t, &e);
    test_assert_error(&e, "/numerics/grid/block/0", "can be no grid");
    free(t);
    /* equal heights: a parallel film touches nowhere, whatever the radii */
    t = test_case_edit(test_case_block, "/machine/block/sealing_land_m",
                       "[1e-310, 2e-310, 3e-310, 4e-310]", "/state/film_m",
                       "[2e-6, 2e-6, 2e-6]", NULL);
    free(test_expect_valid(t));
    free(t);
    t = test_case_edit(test_case_block, "/machine/block/sealing_land_m",
                       "[1e-310, 2e-310, 3e-310, 4e-310]", NULL);
    refuse(t, &e);
    test_assert_error(&e, "/state/film_m", "falls to -8.0829e+301 m");
    free(t);
    t = test_case_edit(test_case_block, "/machine/block/sealing_land_m",
                       "[5e-324, 1e-323, 1.5e-323, 2e-323]", NULL);
    refuse(t, &e);
    test_assert_error(&e, "/state/film_m", "far below zero");
    free(t);
    ck_assert_int_eq(
        test_repo_path(path, sizeof(path), "api/examples/reference-75cc.json"),
        0);
    ref = test_read_file(path, NULL);
    ck_assert_ptr_nonnull(ref);
    t = test_case_edit(ref, "/numerics/step_deg", "5e-324", NULL);
    refuse(t, &e);
    test_assert_error(&e, "/numerics/step_deg", "far too small");
    free(t);
    /* the contact stiffness young_modulus_Pa / layer_m overflowed */
    t = test_case_edit(ref, "/machine/contact", "{\"layer_m\": 1e-310}", NULL);
    refuse(t, &e);
    test_assert_error(&e, "/machine/contact/layer_m", "too thin");
    free(t);
    t = test_case_edit(ref, "/numerics/fields_every_deg", "1e-300", NULL);
    refuse(t, &e);
    test_assert_error(&e, "/numerics/fields_every_deg", "multiple of step");
    ck_assert_int_eq(e.n, 1);
    free(t);
    free(ref);
}
END_TEST

/* issue 9: max_revolutions equal to revolutions can never settle, since
 * the block's speed-up revolutions do not count. The driver itself, with
 * any periodicity accepted (tolerance 1): revolutions + 1 fails as not
 * settled, revolutions + 2 settles, as the validator's rule says (the
 * settled protocol, its tests all passed by any motion). */
START_TEST(the_speedup_revolutions_do_not_count)
{
    char path[4096], *ref, *t;
    struct case_model m;
    struct cycle_machine mc;
    struct cycle_operating op;
    struct cycle_numerics nu;
    struct cycle_result res;
    struct api_errors e;
    struct fluid fl;
    char msg[512];
    int max;

    ck_assert_int_eq(
        test_repo_path(path, sizeof(path), "api/examples/reference-75cc.json"),
        0);
    ref = test_read_file(path, NULL);
    ck_assert_ptr_nonnull(ref);
    t = test_case_edit(ref, "/numerics/grid",
                       "{\"piston\": [16, 8], \"slipper\": [16, 6], "
                       "\"block\": [48, 12]}",
                       "/numerics/step_deg", "10", "/numerics/thermal", "false",
                       "/numerics/fields_every_deg", "0", NULL);
    ck_assert_int_eq(case_model_parse(t, strlen(t), &m, &e), API_OK);
    case_model_cycle(&m, &mc, &op, &nu);
    case_model_fluid(&m, &fl);
    nu.protocol = CYCLE_PROTOCOL_SETTLED;
    nu.periodic_tol = nu.drift_tol = nu.squeeze_tol = 1.0;
    nu.revolutions_min = 3;
    for (max = 4; max <= 5; max++) {
        nu.revolutions_max = max;
        memset(&res, 0, sizeof(res));
        ck_assert_int_eq(cycle_run(&mc, &op, &fl, &nu, NULL, NULL, &res, msg,
                                   sizeof(msg)) == 0,
                         max == 5);
        if (max == 4)
            ck_assert_msg(strstr(msg, "did not settle in 4"), "%s", msg);
        else
            ck_assert_int_eq(res.sum.revolutions, 5);
        cycle_result_free(&res);
    }
    free(t);
    free(ref);
}
END_TEST

Suite *input_suite(void)
{
    Suite *s = suite_create("input");
    TCase *tc = tcase_create("input");

    tcase_set_timeout(tc, 60);

    tcase_add_test(tc, nul_is_found_with_its_pointer);
    tcase_add_test(tc, nul_in_a_case_is_refused_with_its_pointer);
    tcase_add_test(tc, nul_in_an_envelope_is_refused_with_its_pointer);
    tcase_add_test(tc, duplicate_envelope_keys_are_refused);
    tcase_add_test(tc, empty_required_strings_are_refused_with_their_pointer);
    tcase_add_test(tc, a_byte_order_mark_before_a_short_value_is_no_oom);
    tcase_add_test(tc, a_result_shape_beyond_long_is_refused);
    tcase_add_test(tc, a_section_of_the_wrong_type_feeds_no_cross_field_check);
    tcase_add_test(tc, tiny_valid_values_give_finite_messages);
    tcase_add_test(tc, the_speedup_revolutions_do_not_count);
    suite_add_tcase(s, tc);
    return s;
}
