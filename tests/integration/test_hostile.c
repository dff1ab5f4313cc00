/*
 * test_hostile.c: what outside clients sent the real daemon (issue 9)
 * and what it must answer: strings and keys that hold U+0000, duplicate
 * keys in the submission and design envelopes, a section of the wrong
 * type, a cycle that could never settle, and cases that would run for
 * days, each a 422 that names the field; nothing of it is queued. The
 * cost bound is the daemon's --max-case-seconds and `swashgap solve`'s.
 * Every response is checked against api/openapi.json by the harness.
 */
#include <check.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "tests/unit/testcase.h"
#include "tests/unit/suites.h"

struct fixture {
    struct tmpdir t;
    struct daemon d;
    struct api a;
};

static void up(struct fixture *f, const char *const *args)
{
    memset(f, 0, sizeof(*f));
    tmpdir_make(&f->t);
    daemon_start(&f->d, &f->t, args);
    api_open(&f->a, &f->d, NULL);
}

static void down(struct fixture *f)
{
    int rc;

    api_close(&f->a);
    rc = daemon_signal(&f->d, SIGTERM, 20);
    if (rc != 0)
        daemon_dump_log(&f->d);
    ck_assert_msg(rc == 0, "the daemon ended with %d after SIGTERM", rc);
    tmpdir_remove(&f->t);
}

/* POSTs body to path; expects 422 with an error at pointer whose detail
 * holds text. */
static void expect_422(struct fixture *f, const char *path, const char *body,
                       const char *pointer, const char *text)
{
    struct reply r;
    const cJSON *e;

    api_call(&f->a, "POST", path, body, NULL, &r);
    ck_assert_msg(r.status == 422, "%s: %ld, not 422: %s", body, r.status,
                  r.raw.body.data);
    cJSON_ArrayForEach(e, cJSON_GetObjectItem(r.json, "errors"))
    {
        const char *p = jstr(e, "pointer"), *d = jstr(e, "detail");

        if (p && d && !strcmp(p, pointer) && strstr(d, text)) {
            reply_free(&r);
            return;
        }
    }
    ck_abort_msg("no error at \"%s\" with \"%s\" in %s", pointer, text,
                 r.raw.body.data);
}

static int jobs_listed(struct fixture *f)
{
    struct reply r;
    int n;

    api_call(&f->a, "GET", "/v1/jobs", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    n = cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "jobs"));
    reply_free(&r);
    return n;
}

START_TEST(nul_and_duplicate_keys_are_refused)
{
    struct fixture f;
    char *piston = read_example("api/examples/gap-piston.json"), *t;
    const char *design_twice =
        "{\"name\": \"a\", \"machine\": {\"pistons\": 9}, "
        "\"machine\": {\"pistons\": 7}}";
    const char *design_nul = "{\"name\": \"a\\u0000b\", \"machine\": {}}";
    const char *sub_twice =
        "{\"analysis\": \"gap\", \"design\": \"d_1\", \"design\": \"d_2\"}";

    up(&f, (const char *const[]){"--workers", "0", NULL});
    t = test_text_replace(piston, "\"gap\"", "\"gap\\u0000evil\"");
    expect_422(&f, "/v1/jobs", t, "/analysis", "U+0000");
    free(t);
    t = test_text_replace(piston, "\"interface\"", "\"interface\\u0000x\"");
    expect_422(&f, "/v1/jobs", t, "", "interface\\u0000x");
    free(t);
    t = test_text_replace(piston, "\"guembel\"", "\"guembel\\u0000junk\"");
    expect_422(&f, "/v1/jobs", t, "/numerics/cavitation", "U+0000");
    free(t);
    expect_422(&f, "/v1/jobs", sub_twice, "/design", "more than once");
    expect_422(&f, "/v1/designs", design_twice, "/machine", "more than once");
    expect_422(&f, "/v1/designs", design_nul, "/name", "U+0000");
    ck_assert_int_eq(jobs_listed(&f), 0);
    free(piston);
    down(&f);
}
END_TEST

START_TEST(impossible_and_endless_cases_are_refused)
{
    struct fixture f;
    char *ref = read_example("api/examples/reference-75cc.json"), *t;
    char *piston = read_example("api/examples/gap-piston.json");
    /* issue 9, found by a fuzzer: the valve plate of the wrong type fed
     * (int)ceil(360 / 0) and two spurious port errors */
    const char *plate =
        "{\"analysis\":\"gap\",\"interface\":\"block\",\"machine\":"
        "{\"block\":{\"sealing_land_m\":[0.03,0.035,0.044,0.0475]},"
        "\"valve_plate\":0}}";
    struct reply r;

    up(&f, (const char *const[]){"--workers", "0", NULL});
    api_call(&f.a, "POST", "/v1/jobs", plate, NULL, &r);
    ck_assert_int_eq(r.status, 422);
    ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "errors")),
                     2);
    ck_assert_str_eq(jstr(r.json, "errors/0/pointer"), "/machine/valve_plate");
    ck_assert_str_eq(jstr(r.json, "errors/1/pointer"), "/state");
    reply_free(&r);
    /* the speed-up revolutions do not count: this could never settle */
    t = test_text_replace(ref, "\"max_revolutions\": 20",
                          "\"max_revolutions\": 3");
    expect_422(&f, "/v1/jobs", t, "/numerics/max_revolutions",
               "revolutions + 1 (4)");
    free(t);
    /* issue 9: 1000 revolutions at 0.5 deg on three 1024 x 256 grids */
    t = test_text_replace(ref, "\"max_revolutions\": 20",
                          "\"max_revolutions\": 1000");
    free(ref);
    ref = test_text_replace(t, "\"fields_every_deg\": 10",
                            "\"fields_every_deg\": 0");
    free(t);
    t = test_text_replace(ref, "\"piston\": [32, 16]",
                          "\"piston\": [1024, 256]");
    free(ref);
    ref = test_text_replace(t, "\"slipper\": [32, 16]",
                            "\"slipper\": [1024, 256]");
    free(t);
    t = test_text_replace(ref, "\"block\": [48, 18]", "\"block\": [1024, 256]");
    expect_422(&f, "/v1/jobs", t, "/numerics/max_revolutions",
               "above the bound of 14400 s");
    free(t);
    /* and a thermal piston gap at 1024 x 256, 10000 iterations to 1e-14 */
    t = test_text_replace(
        piston, "\"thermal\": false",
        "\"thermal\": true, \"tolerance\": 1e-14, "
        "\"max_iterations\": 10000, \"walls\": \"isothermal\", "
        "\"grid\": {\"piston\": [1024, 256]}");
    expect_422(&f, "/v1/jobs", t, "/numerics/max_iterations",
               "above the bound");
    free(t);
    ck_assert_int_eq(jobs_listed(&f), 0);
    free(ref);
    free(piston);
    down(&f);
}
END_TEST

START_TEST(the_cost_bound_is_the_daemons_option)
{
    struct fixture f;
    char *ref = read_example("api/examples/reference-75cc.json");
    char id[64];

    /* the default accepts the reference pump; one second does not */
    up(&f, (const char *const[]){"--workers", "0", NULL});
    submit(&f.a, ref, id, sizeof(id));
    down(&f);
    up(&f, (const char *const[]){"--workers", "0", "--max-case-seconds", "1",
                                 NULL});
    expect_422(&f, "/v1/jobs", ref, "/numerics/max_revolutions",
               "above the bound of 1 s");
    down(&f);
    free(ref);
}
END_TEST

START_TEST(the_cost_bound_is_solves_option)
{
    struct tmpdir t;
    char path[600], *out = NULL;
    char *piston = read_example("api/examples/gap-piston.json");
    FILE *fp;

    tmpdir_make(&t);
    tmpdir_path(&t, "piston.json", path, sizeof(path));
    fp = fopen(path, "w");
    ck_assert_ptr_nonnull(fp);
    fputs(piston, fp);
    fclose(fp);
    ck_assert_int_eq(
        swashgap_run((const char *const[]){"solve", path, "--no-fields", NULL},
                     &out),
        0);
    free(out);
    out = NULL;
    ck_assert_int_eq(
        swashgap_run((const char *const[]){"solve", path, "--max-case-seconds",
                                           "1e-9", NULL},
                     &out),
        2);
    free(out);
    out = NULL;
    ck_assert_int_eq(
        swashgap_run((const char *const[]){"solve", path, "--max-case-seconds",
                                           "soon", NULL},
                     &out),
        2);
    free(out);
    free(piston);
    tmpdir_remove(&t);
}
END_TEST

Suite *hostile_suite(void)
{
    Suite *s = suite_create("hostile");
    TCase *tc = tcase_create("hostile");

    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, nul_and_duplicate_keys_are_refused);
    tcase_add_test(tc, impossible_and_endless_cases_are_refused);
    tcase_add_test(tc, the_cost_bound_is_the_daemons_option);
    tcase_add_test(tc, the_cost_bound_is_solves_option);
    suite_add_tcase(s, tc);
    return s;
}
