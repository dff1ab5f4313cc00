/*
 * test_service_json.c: the service's JSON forms in api/: base64 and the
 * little-endian floats of arrays, problem details, jobs (never showing
 * their lease), submissions that name a design, the worker messages (a
 * result survives encode and parse bit for bit), result encoders, and
 * every decoder under a failing allocator.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "api/base64.h"
#include "api/design_json.h"
#include "api/floats.h"
#include "api/job_json.h"
#include "api/json_util.h"
#include "api/problem.h"
#include "api/result_json.h"
#include "api/worker_json.h"
#include "suites.h"

START_TEST(base64_round_trips_and_rejects_junk)
{
    unsigned char in[64], out[64];
    char text[128];
    size_t n, len;
    long got;

    for (n = 0; n < sizeof(in); n++)
        in[n] = (unsigned char)(n * 37 + 11);
    for (n = 0; n <= 10; n++) {
        len = base64_encode(in, n, text);
        ck_assert_uint_eq(len + 1, base64_encoded_size(n));
        got = base64_decode(text, len, out, sizeof(out));
        ck_assert_int_eq(got, (long)n);
        ck_assert_int_eq(memcmp(in, out, n), 0);
    }
    ck_assert_str_eq((base64_encode("foobar", 6, text), text), "Zm9vYmFy");
    ck_assert_str_eq((base64_encode("fo", 2, text), text), "Zm8=");
    ck_assert_int_eq(base64_decode("Zm8", 3, out, 8), -1);      /* length */
    ck_assert_int_eq(base64_decode("Zm=8", 4, out, 8), -1);     /* '=' inside */
    ck_assert_int_eq(base64_decode("Zm9=", 4, out, 8), -1);     /* bits left */
    ck_assert_int_eq(base64_decode("Zm 8", 4, out, 8), -1);     /* space */
    ck_assert_int_eq(base64_decode("Zm9vYmFy", 8, out, 5), -1); /* room */
}
END_TEST

START_TEST(floats_are_little_endian)
{
    float v[2] = {1.0f, -2.5f}, back[2];
    unsigned char b[8];

    floats_to_le(v, 2, b);
    /* 1.0f is 0x3f800000: its low byte first */
    ck_assert_int_eq(b[0], 0x00);
    ck_assert_int_eq(b[3], 0x3f);
    floats_from_le(b, 2, back);
    ck_assert_int_eq(memcmp(v, back, sizeof(v)), 0);
}
END_TEST

START_TEST(times_print_as_rfc3339_utc)
{
    char b[40];

    json_util_time(b, sizeof(b), 0);
    ck_assert_str_eq(b, "1970-01-01T00:00:00.000Z");
    json_util_time(b, sizeof(b), 951782400000LL + 86399999); /* leap day */
    ck_assert_str_eq(b, "2000-02-29T23:59:59.999Z");
    json_util_time(b, sizeof(b), 4102444800000LL); /* 2100 is no leap year */
    ck_assert_str_eq(b, "2100-01-01T00:00:00.000Z");
    json_util_time(b, sizeof(b), -1);
    ck_assert_str_eq(b, "1969-12-31T23:59:59.999Z");
}
END_TEST

START_TEST(problem_bodies_carry_status_type_and_fields)
{
    struct api_errors e;
    char *body;
    cJSON *j;

    memset(&e, 0, sizeof(e));
    e.n = 1;
    snprintf(e.e[0].pointer, sizeof(e.e[0].pointer), "%s", "/machine/pistons");
    snprintf(e.e[0].detail, sizeof(e.e[0].detail), "%s", "must be <= 15");
    body = problem_json(PROBLEM_INVALID, "the case is not valid", "/v1/jobs",
                        &e, 0);
    j = cJSON_Parse(body);
    ck_assert_int_eq(cJSON_GetObjectItem(j, "status")->valueint, 422);
    ck_assert_str_eq(cJSON_GetObjectItem(j, "type")->valuestring,
                     "urn:swashgap:problem:invalid");
    ck_assert_str_eq(cJSON_GetArrayItem(cJSON_GetObjectItem(j, "errors"), 0)
                         ->child->valuestring,
                     "/machine/pistons");
    cJSON_Delete(j);
    free(body);
    memset(&e, 0, sizeof(e));
    e.syntax = 1;
    e.line = 3;
    e.column = 8;
    snprintf(e.detail, sizeof(e.detail), "%s", "expected ':'");
    body = problem_json(PROBLEM_MALFORMED_JSON, NULL, NULL, &e, 0);
    j = cJSON_Parse(body);
    ck_assert_int_eq(cJSON_GetObjectItem(j, "status")->valueint, 400);
    ck_assert_int_eq(cJSON_GetObjectItem(j, "line")->valueint, 3);
    ck_assert_str_eq(cJSON_GetObjectItem(j, "detail")->valuestring,
                     "expected ':'");
    cJSON_Delete(j);
    free(body);
    ck_assert_int_eq(problem_status(PROBLEM_LEASE_LOST), 409);
    ck_assert_int_eq(problem_status((enum problem_type)999), 500);
}
END_TEST

START_TEST(jobs_encode_without_their_lease)
{
    struct job_record j;
    char *text;
    cJSON *o;

    memset(&j, 0, sizeof(j));
    snprintf(j.id, sizeof(j.id), "%s", "j_abc");
    snprintf(j.lease, sizeof(j.lease), "%s", "l_secret");
    j.state = JOB_RUNNING;
    j.version = 3;
    j.created_ms = 1700000000123;
    j.progress.updated_ms = 1700000000500;
    j.progress.fraction = 0.5;
    j.progress.revolution = 2;
    j.progress.shaft_angle_deg = NAN;
    text = job_json_encode(&j, "{\"analysis\":\"gap\"}");
    ck_assert_ptr_null(strstr(text, "l_secret"));
    o = cJSON_Parse(text);
    ck_assert_str_eq(cJSON_GetObjectItem(o, "created_at")->valuestring,
                     "2023-11-14T22:13:20.123Z");
    ck_assert(cJSON_IsNull(cJSON_GetObjectItem(o, "started_at")));
    ck_assert(cJSON_IsNull(cJSON_GetObjectItem(o, "design")));
    ck_assert_ptr_null(cJSON_GetObjectItem(cJSON_GetObjectItem(o, "progress"),
                                           "shaft_angle_deg"));
    ck_assert_str_eq(
        cJSON_GetObjectItem(cJSON_GetObjectItem(o, "case"), "analysis")
            ->valuestring,
        "gap");
    cJSON_Delete(o);
    free(text);
    text = job_json_encode_list(&j, 1, "p7");
    ck_assert_ptr_nonnull(strstr(text, "\"next_page_token\":\"p7\""));
    free(text);
}
END_TEST

START_TEST(submissions_may_name_a_design)
{
    struct job_submit s;
    struct api_errors e;
    const char *named = "{\"analysis\":\"gap\",\"design\":{\"id\":\"d_x\","
                        "\"revision\":2}}";
    const char *both = "{\"design\":{\"id\":\"d\",\"revision\":1.5},"
                       "\"machine\":{}}";
    char *c;

    ck_assert_int_eq(job_json_submit_parse(named, strlen(named), &s, &e),
                     API_OK);
    ck_assert_int_eq(s.has_design, 1);
    ck_assert_str_eq(s.design_id, "d_x");
    ck_assert_int_eq(s.design_revision, 2);
    ck_assert_int_eq(job_json_submit_with_machine(named, strlen(named),
                                                  "{\"pistons\":9}", &c),
                     API_OK);
    ck_assert_str_eq(c, "{\"analysis\":\"gap\",\"machine\":{\"pistons\":9}}");
    free(c);
    ck_assert_int_eq(job_json_submit_parse("{\"design\":\"d_y\"}", 16, &s, &e),
                     API_OK);
    ck_assert_int_eq(s.design_revision, 0);
    ck_assert_int_eq(job_json_submit_parse(both, strlen(both), &s, &e),
                     API_EINVALID);
    ck_assert_int_eq(e.n, 2);
    ck_assert_str_eq(e.e[0].pointer, "/design/revision");
    ck_assert_str_eq(e.e[1].pointer, "/machine");
    ck_assert_int_eq(job_json_submit_parse("{\"a\":", 5, &s, &e), API_EINVALID);
    ck_assert_int_eq(e.syntax, 1);
    ck_assert_int_eq(e.line, 1);
}
END_TEST

START_TEST(design_machine_errors_are_kept_others_dropped)
{
    struct api_errors e;
    struct design_input in;

    memset(&e, 0, sizeof(e));
    e.n = 3;
    snprintf(e.e[0].pointer, sizeof(e.e[0].pointer), "%s", "/analysis");
    snprintf(e.e[1].pointer, sizeof(e.e[1].pointer), "%s", "/machine/pistons");
    snprintf(e.e[2].pointer, sizeof(e.e[2].pointer), "%s", "/machinery");
    ck_assert_int_eq(design_json_machine_errors(&e), 1);
    ck_assert_str_eq(e.e[0].pointer, "/machine/pistons");
    ck_assert_int_eq(design_json_parse("{\"name\":\"\",\"x\":1}", 17, &in, &e),
                     API_EINVALID);
    ck_assert_int_eq(e.n, 3); /* /x unknown, /name empty, /machine missing */
    design_json_input_free(&in);
}
END_TEST

static void fill(struct run_array *a, const char *gap, const char *q, int nj,
                 int ni)
{
    size_t k;

    memset(a, 0, sizeof(*a));
    snprintf(a->gap, sizeof(a->gap), "%s", gap);
    snprintf(a->quantity, sizeof(a->quantity), "%s", q);
    snprintf(a->unit, sizeof(a->unit), "%s", "Pa");
    a->angle_deg = 12.5;
    a->rank = ni > 1 ? 2 : 1;
    a->shape[0] = nj;
    a->shape[1] = ni;
    a->n = (size_t)nj * (size_t)ni;
    a->data = malloc(4 * a->n);
    for (k = 0; k < a->n; k++)
        a->data[k] = (float)sin((double)k) * 1e5f;
    if (a->n > 2)
        a->data[2] = NAN;
}

START_TEST(results_survive_upload_bit_for_bit)
{
    struct run_array s, f;
    struct run_output o = {0};
    struct run_error err = {"solve_failed", "piston gap: no"};
    struct worker_result r;
    struct api_errors e;
    char *text;

    fill(&s, "", "flow", 7, 1);
    fill(&f, "piston", "pressure", 3, 5);
    o.summary_json = "{\"x\":1}";
    o.series = &s;
    o.n_series = 1;
    o.fields = &f;
    o.n_fields = 1;
    text = worker_json_result_encode("l_1", WORKER_SUCCEEDED, &o, NULL);
    ck_assert_int_eq(worker_json_result_parse(text, strlen(text), &r, &e),
                     API_OK);
    ck_assert_int_eq(r.outcome, WORKER_SUCCEEDED);
    ck_assert_str_eq(r.lease, "l_1");
    ck_assert_str_eq(r.summary_json, "{\"x\":1}");
    ck_assert_uint_eq(r.n_series, 1);
    ck_assert_str_eq(r.series[0].quantity, "flow");
    ck_assert_int_eq(memcmp(r.series[0].data, s.data, 4 * s.n), 0);
    ck_assert_uint_eq(r.n_fields, 1);
    ck_assert_int_eq(r.fields[0].shape[1], 5);
    ck_assert_double_eq(r.fields[0].angle_deg, 12.5);
    ck_assert_int_eq(memcmp(r.fields[0].data, f.data, 4 * f.n), 0);
    worker_json_result_free(&r);
    free(text);

    text = worker_json_result_encode("l_1", WORKER_FAILED, NULL, &err);
    ck_assert_int_eq(worker_json_result_parse(text, strlen(text), &r, &e),
                     API_OK);
    ck_assert_str_eq(r.error_code, "solve_failed");
    worker_json_result_free(&r);
    free(text);

    /* a shape that does not match its data is refused with its pointer */
    text = "{\"lease\":\"l\",\"outcome\":\"succeeded\",\"summary\":{},"
           "\"fields\":[{\"gap\":\"piston\",\"quantity\":\"p\",\"unit\":"
           "\"Pa\",\"angle_deg\":0,\"shape\":[2,2],\"data\":\"AAAAAA==\"}]}";
    ck_assert_int_eq(worker_json_result_parse(text, strlen(text), &r, &e),
                     API_EINVALID);
    ck_assert_str_eq(e.e[0].pointer, "/fields/0/data");
    worker_json_result_free(&r);
    free(s.data);
    free(f.data);
}
END_TEST

START_TEST(worker_messages_round_trip)
{
    struct worker_claim c = {"local-1", 20}, c2;
    struct job_progress p = {0.25, 2, 145.0, "revolution 2, 145 deg", 0}, p2;
    struct job_record j;
    struct worker_assignment a;
    struct api_errors e;
    char *text, lease[WORKER_LEASE_SIZE];
    int rev = 0, cancel = -1;
    double ang = 0;

    text = worker_json_claim_encode(&c);
    ck_assert_int_eq(worker_json_claim_parse(text, strlen(text), &c2, &e),
                     API_OK);
    ck_assert_str_eq(c2.worker, "local-1");
    ck_assert_int_eq(c2.wait_s, 20);
    free(text);
    ck_assert_int_eq(worker_json_claim_parse("{\"wait_s\":99}", 13, &c2, &e),
                     API_EINVALID);

    text = worker_json_beat_encode("l_9", &p);
    ck_assert_int_eq(worker_json_beat_parse(text, strlen(text), lease, &p2, &e),
                     API_OK);
    ck_assert_str_eq(lease, "l_9");
    ck_assert_int_eq(p2.revolution, 2);
    ck_assert_double_eq(p2.shaft_angle_deg, 145.0);
    free(text);

    memset(&j, 0, sizeof(j));
    snprintf(j.id, sizeof(j.id), "%s", "j_1");
    snprintf(j.lease, sizeof(j.lease), "%s", "l_9");
    j.attempt = 1;
    j.state = JOB_CANCELLING;
    text = worker_json_assignment_encode(&j, "{\"analysis\":\"gap\"}", 30, 300);
    ck_assert_int_eq(worker_json_assignment_parse(text, strlen(text), &a),
                     API_OK);
    ck_assert_str_eq(a.lease, "l_9");
    ck_assert_int_eq(a.heartbeat_ms, 300);
    ck_assert_str_eq(a.case_json, "{\"analysis\":\"gap\"}");
    free(a.case_json);
    free(text);
    /* an empty job or lease names no job: refused (found by fuzz_worker) */
    {
        static const char *const empty[] = {
            "{\"job_id\": \"\", \"lease\": \"l_abc\", \"case\": {}}",
            "{\"job_id\": \"j_1\", \"lease\": \"\", \"case\": {}}"};
        int q;

        for (q = 0; q < 2; q++)
            ck_assert_int_eq(
                worker_json_assignment_parse(empty[q], strlen(empty[q]), &a),
                API_EINVALID);
    }
    text = worker_json_beat_reply_encode(&j);
    ck_assert_int_eq(worker_json_beat_reply_parse(text, strlen(text), &cancel),
                     API_OK);
    ck_assert_int_eq(cancel, 1);
    free(text);

    ck_assert_int_eq(
        worker_json_stage_parse("revolution 3, 12.5 deg", &rev, &ang), 1);
    ck_assert_int_eq(rev, 3);
    ck_assert_double_eq(ang, 12.5);
    ck_assert_int_eq(worker_json_stage_parse("piston gap: solving", &rev, &ang),
                     0);
}
END_TEST

START_TEST(field_values_print_as_float32)
{
    struct run_array f;
    char *text;
    cJSON *o, *v;
    int k = 0;

    fill(&f, "piston", "pressure", 2, 3);
    text = result_json_field("j_1", &f);
    o = cJSON_Parse(text);
    cJSON_ArrayForEach(v, cJSON_GetObjectItem(o, "values"))
    {
        if (k == 2)
            ck_assert(cJSON_IsNull(v)); /* NaN */
        else
            ck_assert_float_eq((float)v->valuedouble, f.data[k]);
        k++;
    }
    ck_assert_int_eq(k, 6);
    cJSON_Delete(o);
    free(text);
    free(f.data);
}
END_TEST

/* cJSON's allocator, failing from the nth call on. */
static long alloc_left = -1;

static void *failing_malloc(size_t n)
{
    if (alloc_left >= 0 && alloc_left-- == 0) {
        alloc_left = 0;
        return NULL;
    }
    return malloc(n);
}

START_TEST(decoders_survive_every_failed_allocation)
{
    cJSON_Hooks hooks = {failing_malloc, free};
    const char *upload =
        "{\"lease\":\"l\",\"outcome\":\"succeeded\",\"summary\":{\"a\":[1,2]},"
        "\"series\":[{\"name\":\"q\",\"unit\":\"1\",\"shape\":[1,1],"
        "\"data\":\"AACAPw==\"}]}";
    struct worker_result r;
    struct job_record j;
    struct api_errors e;
    char *text;
    long n;
    int rc, passed = 0;

    memset(&j, 0, sizeof(j));
    cJSON_InitHooks(&hooks);
    for (n = 0; n < 200 && !passed; n++) {
        alloc_left = n;
        rc = worker_json_result_parse(upload, strlen(upload), &r, &e);
        ck_assert(rc == API_OK || rc == API_ENOMEM);
        worker_json_result_free(&r);
        text = job_json_encode(&j, NULL);
        passed = rc == API_OK && text != NULL;
        free(text);
    }
    alloc_left = -1;
    cJSON_InitHooks(NULL);
    ck_assert_msg(passed, "never got through");
    ck_assert_int_gt(n, 5);
}
END_TEST

Suite *service_json_suite(void)
{
    Suite *s = suite_create("service_json");
    TCase *tc = tcase_create("api");

    tcase_add_test(tc, base64_round_trips_and_rejects_junk);
    tcase_add_test(tc, floats_are_little_endian);
    tcase_add_test(tc, times_print_as_rfc3339_utc);
    tcase_add_test(tc, problem_bodies_carry_status_type_and_fields);
    tcase_add_test(tc, jobs_encode_without_their_lease);
    tcase_add_test(tc, submissions_may_name_a_design);
    tcase_add_test(tc, design_machine_errors_are_kept_others_dropped);
    tcase_add_test(tc, results_survive_upload_bit_for_bit);
    tcase_add_test(tc, worker_messages_round_trip);
    tcase_add_test(tc, field_values_print_as_float32);
    tcase_add_test(tc, decoders_survive_every_failed_allocation);
    suite_add_tcase(s, tc);
    return s;
}
