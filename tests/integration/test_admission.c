/*
 * test_admission.c: what keeps the real daemon from being buried (issue
 * 9): the queue-depth limit (503), the per-token rate (429), both with
 * Retry-After; bulk cancel by filter; the wall-clock limit of an attempt;
 * the retention that purges finished jobs unless kept, and truncates the
 * WAL; a database that cannot grow (507) while reads go on.
 */
#include <check.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "harness.h"
#include "tests/unit/suites.h"

/* One submission: its status; *retry gets Retry-After (0 if none). */
static long try_submit(struct harness_fixture *f, const char *body, int *retry,
                       char *type, size_t tsz)
{
    struct reply r;
    char v[32];
    long s;

    api_call(&f->a, "POST", "/v1/jobs", body, NULL, &r);
    s = r.status;
    *retry = reply_header(&r, "Retry-After", v, sizeof(v))
                 ? (int)strtol(v, NULL, 10)
                 : 0;
    if (type)
        snprintf(type, tsz, "%s",
                 jstr(r.json, "type") ? jstr(r.json, "type") : "");
    reply_free(&r);
    return s;
}

START_TEST(a_full_queue_is_503_and_bulk_cancel_empties_it)
{
    struct harness_fixture f;
    struct reply r;
    char *quick = example_case(0, 0, 0), id[64], type[96];
    int k, retry;
    long s = 0;
    double until;

    fixture_up(
        &f, (const char *const[]){"--workers", "0", "--max-queued", "3", NULL});
    for (k = 0; k < 3; k++)
        submit(&f.a, quick, id, sizeof(id));
    ck_assert_int_eq(try_submit(&f, quick, &retry, type, sizeof(type)), 503);
    ck_assert_ptr_nonnull(strstr(type, "queue-full"));
    ck_assert_int_gt(retry, 0);
    /* a bulk cancel needs a filter, and only unfinished states */
    api_call(&f.a, "POST", "/v1/jobs:cancel", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 400);
    reply_free(&r);
    api_call(&f.a, "POST", "/v1/jobs:cancel?state=succeeded", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 400);
    reply_free(&r);
    api_call(&f.a, "POST", "/v1/jobs:cancel?state=queued", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    ck_assert_double_eq(jnum(r.json, "cancelled"), 3);
    reply_free(&r);
    /* room again once the daemon has counted the queue anew */
    for (until = now_s() + 10; now_s() < until; usleep(50000)) {
        s = try_submit(&f, quick, &retry, NULL, 0);
        if (s == 202)
            break;
    }
    ck_assert_int_eq(s, 202);
    free(quick);
    fixture_down(&f);
}
END_TEST

START_TEST(a_token_past_its_rate_gets_429_with_retry_after)
{
    struct harness_fixture f;
    char *quick = example_case(0, 0, 0), id[64], type[96];
    int k, retry;
    long s;

    fixture_up(&f, (const char *const[]){"--workers", "0", "--submit-rate", "1",
                                         "--submit-burst", "3", NULL});
    for (k = 0; k < 3; k++)
        submit(&f.a, quick, id, sizeof(id));
    /* the bucket refills at one a second, so on a slow machine one more
     * may pass before it is empty: go on until the refusal comes */
    for (k = 0; k < 20; k++) {
        s = try_submit(&f, quick, &retry, type, sizeof(type));
        if (s != 202)
            break;
    }
    ck_assert_int_eq(s, 429);
    ck_assert_ptr_nonnull(strstr(type, "too-many-requests"));
    ck_assert_int_ge(retry, 1);
    sleep((unsigned)retry);
    ck_assert_int_eq(try_submit(&f, quick, &retry, NULL, 0), 202);
    free(quick);
    fixture_down(&f);
}
END_TEST

START_TEST(bulk_cancel_by_design_leaves_the_rest)
{
    struct harness_fixture f;
    struct reply r;
    char *quick = example_case(0, 0, 0), *with_design, body[256], did[64];
    char id[64], path[160];
    cJSON *c;

    fixture_up(&f, (const char *const[]){"--workers", "0", NULL});
    api_call(&f.a, "POST", "/v1/designs",
             "{\"name\": \"d\", \"machine\": {\"pistons\": 9, \"piston\": "
             "{\"diameter_m\": 0.021, \"clearance_m\": 10e-6, "
             "\"bushing_length_m\": 0.040, \"length_m\": 0.065, "
             "\"mass_kg\": 0.10}}}",
             NULL, &r);
    ck_assert_int_eq(r.status, 201);
    snprintf(did, sizeof(did), "%s", jstr(r.json, "id"));
    reply_free(&r);
    c = cJSON_Parse(quick);
    cJSON_DeleteItemFromObject(c, "machine");
    snprintf(body, sizeof(body), "\"%s\"", did);
    cJSON_AddItemToObject(c, "design", cJSON_Parse(body));
    with_design = cJSON_PrintUnformatted(c);
    cJSON_Delete(c);
    submit(&f.a, with_design, id, sizeof(id));
    submit(&f.a, with_design, id, sizeof(id));
    submit(&f.a, quick, id, sizeof(id));
    snprintf(path, sizeof(path), "/v1/jobs:cancel?design=%s", did);
    api_call(&f.a, "POST", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    ck_assert_double_eq(jnum(r.json, "cancelled"), 2);
    ck_assert_double_eq(jnum(r.json, "cancelling"), 0);
    reply_free(&r);
    api_call(&f.a, "GET", "/v1/jobs?state=queued", NULL, NULL, &r);
    ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "jobs")),
                     1);
    ck_assert_str_eq(jstr(r.json, "jobs/0/id"), id);
    reply_free(&r);
    free(quick);
    free(with_design);
    fixture_down(&f);
}
END_TEST

START_TEST(an_attempt_past_the_time_limit_fails_with_the_reason)
{
    struct harness_fixture f;
    struct reply r;
    char *slow = example_case(256, 128, 0), *quick = example_case(0, 0, 0);
    char id[64], id2[64], path[128];

    fixture_up(&f, (const char *const[]){"--workers", "1", "--job-time-limit-s",
                                         "1", NULL});
    submit(&f.a, slow, id, sizeof(id));
    ck_assert_str_eq(wait_state(&f.a, id, "succeeded,failed", 60), "failed");
    snprintf(path, sizeof(path), "/v1/jobs/%s", id);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_str_eq(jstr(r.json, "error/code"), "time_limit");
    ck_assert_ptr_nonnull(
        strstr(jstr(r.json, "error/message"), "time limit of 1 s"));
    ck_assert_double_eq(jnum(r.json, "attempt"), 1);
    reply_free(&r);
    /* the worker (or the one that replaced it) runs the next job */
    submit(&f.a, quick, id2, sizeof(id2));
    ck_assert_str_eq(wait_state(&f.a, id2, "succeeded,failed", 60),
                     "succeeded");
    free(slow);
    free(quick);
    fixture_down(&f);
}
END_TEST

/* The status of GET /v1/jobs/{id}{tail}. */
static long job_status(struct harness_fixture *f, const char *id,
                       const char *tail)
{
    struct reply r;
    char path[160];
    long s;

    snprintf(path, sizeof(path), "/v1/jobs/%s%s", id, tail);
    api_call(&f->a, "GET", path, NULL, NULL, &r);
    s = r.status;
    reply_free(&r);
    return s;
}

static long file_size(const char *path)
{
    struct stat st;

    return stat(path, &st) == 0 ? (long)st.st_size : -1;
}

START_TEST(retention_purges_what_is_not_kept_and_truncates_the_wal)
{
    struct harness_fixture f;
    struct reply r;
    char *quick = example_case(0, 0, 0), gone[64], kept[64], path[160];
    char wal[700];
    double until;
    long s = 0, w = -1;

    fixture_up(&f, (const char *const[]){"--workers", "1", "--retention-s", "2",
                                         NULL});
    submit(&f.a, quick, gone, sizeof(gone));
    submit(&f.a, quick, kept, sizeof(kept));
    snprintf(path, sizeof(path), "/v1/jobs/%s:keep", kept);
    api_call(&f.a, "POST", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    ck_assert(cJSON_IsTrue(cJSON_GetObjectItem(r.json, "kept")));
    reply_free(&r);
    ck_assert_str_eq(wait_state(&f.a, gone, "succeeded", 60), "succeeded");
    ck_assert_str_eq(wait_state(&f.a, kept, "succeeded", 60), "succeeded");
    for (until = now_s() + 20; now_s() < until; usleep(100000)) {
        s = job_status(&f, gone, "");
        if (s == 404)
            break;
    }
    ck_assert_int_eq(s, 404);
    ck_assert_int_eq(job_status(&f, kept, "/result"), 200);
    snprintf(wal, sizeof(wal), "%s-wal", f.d.db);
    for (until = now_s() + 10; now_s() < until; usleep(100000)) {
        w = file_size(wal);
        if (w == 0)
            break;
    }
    ck_assert_msg(w == 0, "the WAL has %ld bytes after the purge", w);
    free(quick);
    fixture_down(&f);
}
END_TEST

START_TEST(a_database_that_cannot_grow_is_507_and_reads_go_on)
{
    struct harness_fixture f;
    struct reply r;
    char *quick = example_case(0, 0, 0), first[64] = "", type[96], path[96];
    int k, retry = 0;
    long s = 0;

    fixture_up(&f, (const char *const[]){"--workers", "0", "--max-db-mb", "1",
                                         "--max-queued", "0", "--submit-rate",
                                         "0", NULL});
    for (k = 0; k < 5000; k++) {
        struct reply q;

        api_call(&f.a, "POST", "/v1/jobs", quick, NULL, &q);
        s = q.status;
        if (s == 202 && !first[0])
            snprintf(first, sizeof(first), "%s", jstr(q.json, "id"));
        if (s != 202) {
            char v[16];

            snprintf(type, sizeof(type), "%s", jstr(q.json, "type"));
            retry = reply_header(&q, "Retry-After", v, sizeof(v)) != NULL;
        }
        reply_free(&q);
        if (s != 202)
            break;
    }
    ck_assert_msg(s == 507, "submission %d: %ld", k, s);
    ck_assert_ptr_nonnull(strstr(type, "insufficient-storage"));
    ck_assert(retry);
    ck_assert_int_gt(k, 10);
    /* what is stored can still be read */
    snprintf(path, sizeof(path), "/v1/jobs/%s", first);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    reply_free(&r);
    api_call(&f.a, "GET", "/v1/jobs?page_size=5", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    reply_free(&r);
    api_call(&f.a, "GET", "/v1/metrics", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    ck_assert_ptr_nonnull(strstr(r.raw.body.data, "swashgap_store_bytes "));
    ck_assert_ptr_nonnull(
        strstr(r.raw.body.data, "swashgap_store_free_bytes "));
    reply_free(&r);
    /* with room again (a larger limit), submissions work again and every
     * job accepted before is there */
    api_close(&f.a);
    ck_assert_int_eq(daemon_signal(&f.d, SIGTERM, 20), 0);
    daemon_start(
        &f.d, &f.t,
        (const char *const[]){"--workers", "0", "--max-queued", "0", NULL});
    api_open(&f.a, &f.d, NULL);
    ck_assert_int_eq(job_status(&f, first, ""), 200);
    ck_assert_int_eq(try_submit(&f, quick, &retry, NULL, 0), 202);
    free(quick);
    fixture_down(&f);
}
END_TEST

Suite *admission_suite(void)
{
    Suite *s = suite_create("admission");
    TCase *tc = tcase_create("daemon");

    tcase_set_timeout(tc, 180);
    tcase_add_test(tc, a_full_queue_is_503_and_bulk_cancel_empties_it);
    tcase_add_test(tc, a_token_past_its_rate_gets_429_with_retry_after);
    tcase_add_test(tc, bulk_cancel_by_design_leaves_the_rest);
    tcase_add_test(tc, an_attempt_past_the_time_limit_fails_with_the_reason);
    tcase_add_test(tc, retention_purges_what_is_not_kept_and_truncates_the_wal);
    tcase_add_test(tc, a_database_that_cannot_grow_is_507_and_reads_go_on);
    suite_add_tcase(s, tc);
    return s;
}
