/*
 * test_faults.c: nothing is lost. The real daemon with its real workers,
 * killed with SIGKILL mid-job (a worker, then the daemon itself), stopped
 * with SIGTERM, flooded with 200 concurrent submissions, given a case the
 * solver fails on (and one whose elastic slipper tips, with its long
 * reason), a cancel, and a remote worker that stops heart-beating.
 *
 * The slow case is the example piston gap on a 256 x 128 grid (about 4 s
 * here); the quick one on its default grid (milliseconds).
 */
#include <check.h>
#include <errno.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "harness.h"
#include "server/embed.h"
#include "server/store.h"
#include "tests/unit/suites.h"

#define SLOW_NI 256
#define SLOW_NJ 128

/* Whether pid is a live process (not gone, not a zombie). */
static int alive(pid_t pid)
{
    char state;
    long ppid;

    return proc_stat(pid, &state, &ppid) == 0 && state != 'Z' && state != 'X';
}

static void stop_daemon(struct daemon *d)
{
    int rc = daemon_signal(d, SIGTERM, 30);

    if (rc != 0)
        daemon_dump_log(d);
    ck_assert_msg(rc == 0, "the daemon ended with %d after SIGTERM", rc);
}

static struct cJSON *get_job(struct api *a, const char *id, struct reply *r)
{
    char path[128];

    snprintf(path, sizeof(path), "/v1/jobs/%s", id);
    api_call(a, "GET", path, NULL, NULL, r);
    ck_assert_int_eq(r->status, 200);
    return r->json;
}

START_TEST(killed_worker_job_reruns_and_succeeds_once)
{
    struct tmpdir t;
    struct daemon d = {0};
    struct api a;
    struct reply r;
    char *slow = example_case(SLOW_NI, SLOW_NJ, 0), id[64], path[128];
    pid_t kids[8];
    int n;

    tmpdir_make(&t);
    daemon_start(&d, &t, (const char *const[]){"--workers", "1", NULL});
    api_open(&a, &d, NULL);
    submit(&a, slow, id, sizeof(id));
    ck_assert_str_eq(wait_state(&a, id, "running", 20), "running");
    n = daemon_children(&d, kids, 8);
    ck_assert_int_eq(n, 1);
    usleep(300000); /* mid-job */
    ck_assert_int_eq(kill(kids[0], SIGKILL), 0);
    ck_assert_str_eq(wait_state(&a, id, "succeeded,failed", 90), "succeeded");
    get_job(&a, id, &r);
    ck_assert_double_eq(jnum(r.json, "attempt"), 2); /* run again, once */
    reply_free(&r);
    snprintf(path, sizeof(path), "/v1/jobs/%s/result", id);
    api_call(&a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    reply_free(&r);
    /* one result uploaded, the killed attempt's never. The metrics count
     * a request when it has ended, which may be after the job's state
     * changed (the upload's answer is still on its way): wait for the
     * count rather than read it once */
    ck_assert_msg(wait_metric(&a, "swashgap_worker_restarts_total 1\n", 30),
                  "the killed worker was not counted as restarted");
    ck_assert_msg(wait_metric(&a,
                              "route=\"PUT /v1/worker/jobs/{id}/result\","
                              "status=\"200\"} 1\n",
                              30),
                  "not exactly one result upload");
    api_close(&a);
    stop_daemon(&d);
    free(slow);
    tmpdir_remove(&t);
}
END_TEST

START_TEST(killed_daemon_restarts_with_every_job)
{
    struct tmpdir t;
    struct daemon d = {0};
    struct api a;
    struct reply r;
    struct store *s;
    struct store_migration migs[16];
    struct store_options so = {0};
    char *slow = example_case(SLOW_NI, SLOW_NJ, 0),
         *quick = example_case(0, 0, 0);
    char ids[6][64], msg[256];
    pid_t kids[8];
    int n, k;
    double until;

    tmpdir_make(&t);
    daemon_start(&d, &t, (const char *const[]){"--workers", "2", NULL});
    api_open(&a, &d, NULL);
    for (k = 0; k < 6; k++)
        submit(&a, k < 2 ? slow : quick, ids[k], sizeof(ids[k]));
    ck_assert_str_eq(wait_state(&a, ids[0], "running", 20), "running");
    n = daemon_children(&d, kids, 8);
    ck_assert_int_eq(n, 2);
    ck_assert_int_eq(daemon_signal(&d, SIGKILL, 10), -SIGKILL);
    /* the workers die with it */
    for (until = now_s() + 5; now_s() < until;)
        if (!alive(kids[0]) && !alive(kids[1]))
            break;
        else
            usleep(10000);
    ck_assert_msg(!alive(kids[0]) && !alive(kids[1]),
                  "local workers outlived their daemon");
    api_close(&a);

    daemon_start(&d, &t, (const char *const[]){"--workers", "2", NULL});
    api_open(&a, &d, NULL);
    api_call(&a, "GET", "/v1/jobs", NULL, NULL, &r);
    ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "jobs")),
                     6);
    reply_free(&r);
    for (k = 0; k < 6; k++)
        ck_assert_str_eq(wait_state(&a, ids[k], "succeeded,failed", 120),
                         "succeeded");
    api_close(&a);
    stop_daemon(&d);

    n = embed_migrations(migs, 16);
    so.migrations = migs;
    so.n_migrations = (size_t)n;
    ck_assert_int_eq(store_open(d.db, &so, &s, msg, sizeof(msg)), STORE_OK);
    ck_assert_int_eq(store_integrity_check(s, msg, sizeof(msg)), STORE_OK);
    ck_assert_str_eq(msg, "ok");
    store_close(s);
    free(slow);
    free(quick);
    tmpdir_remove(&t);
}
END_TEST

#define FLOOD 200

struct flood {
    const char *url;
    const char *body;
    pthread_barrier_t *go;
    char id[64]; /* "" unless a 202 came */
    long status; /* what came instead */
    char error[256];
};

/* One submission on its own connection, sent when every thread is ready,
 * so that all FLOOD of them are in flight at once. */
static void *flood_main(void *arg)
{
    struct flood *f = arg;
    struct client *c = client_create(f->url, NULL, NULL);
    struct client_request q = {.method = "POST", .path = "/v1/jobs"};
    struct client_response resp;
    char *id;

    q.body = f->body;
    q.len = strlen(f->body);
    q.timeout_ms = 60000;
    pthread_barrier_wait(f->go);
    if (c && client_do(c, &q, &resp) == 0 && resp.status == 202 &&
        (id = strstr(resp.body.data, "\"id\":\"")) != NULL)
        snprintf(f->id, sizeof(f->id), "%.*s", (int)strcspn(id + 6, "\""),
                 id + 6);
    if (c) {
        f->status = resp.status;
        snprintf(f->error, sizeof(f->error), "%s", resp.error);
        client_response_free(&resp);
    }
    client_destroy(c);
    return NULL;
}

static int by_string(const void *a, const void *b)
{
    return strcmp(a, b);
}

START_TEST(two_hundred_concurrent_submissions_all_complete)
{
    struct tmpdir t;
    struct daemon d = {0};
    struct api a;
    struct reply r;
    static struct flood fl[FLOOD];
    static char ids[FLOOD][64];
    static pthread_t th[FLOOD];
    pthread_barrier_t go;
    pthread_attr_t attr;
    char *quick = example_case(0, 0, 0), want[64];
    int k, done = 0;
    double until;

    tmpdir_make(&t);
    /* all FLOOD from one address: above the default per-address limit
     * (64), which closes the excess unanswered when more than 64 are open
     * at once, as on a loaded machine (test_floods tests that limit) */
    daemon_start(
        &d, &t,
        (const char *const[]){"--workers", "2", "--max-per-ip", "400", NULL});
    api_open(&a, &d, NULL);
    ck_assert_int_eq(pthread_barrier_init(&go, NULL, FLOOD), 0);
    ck_assert_int_eq(pthread_attr_init(&attr), 0);
    ck_assert_int_eq(pthread_attr_setstacksize(&attr, 256 * 1024), 0);
    for (k = 0; k < FLOOD; k++) {
        fl[k] = (struct flood){d.url, quick, &go, "", 0, ""};
        ck_assert_int_eq(pthread_create(&th[k], &attr, flood_main, &fl[k]), 0);
    }
    for (k = 0; k < FLOOD; k++) {
        pthread_join(th[k], NULL);
        ck_assert_msg(fl[k].id[0], "submission %d got no id (status %ld: %s)",
                      k, fl[k].status, fl[k].error);
        memcpy(ids[k], fl[k].id, sizeof(ids[0]));
    }
    pthread_attr_destroy(&attr);
    pthread_barrier_destroy(&go);
    qsort(ids, FLOOD, sizeof(ids[0]), by_string);
    for (k = 1; k < FLOOD; k++)
        ck_assert_str_ne(ids[k - 1], ids[k]);
    snprintf(want, sizeof(want), "swashgap_jobs{state=\"succeeded\"} %d\n",
             FLOOD);
    for (until = now_s() + 120; !done && now_s() < until;) {
        api_call(&a, "GET", "/v1/metrics", NULL, NULL, &r);
        done = strstr(r.raw.body.data, want) != NULL;
        reply_free(&r);
        if (!done)
            usleep(100000);
    }
    ck_assert_msg(done, "not all %d jobs succeeded", FLOOD);
    api_close(&a);
    stop_daemon(&d);
    free(quick);
    tmpdir_remove(&t);
}
END_TEST

START_TEST(solver_failure_fails_the_job_with_its_reason)
{
    struct tmpdir t;
    struct daemon d = {0};
    struct api a;
    struct reply r;
    char *bad = example_case(0, 0, 1), id[64];

    tmpdir_make(&t);
    daemon_start(&d, &t, (const char *const[]){"--workers", "1", NULL});
    api_open(&a, &d, NULL);
    submit(&a, bad, id, sizeof(id));
    ck_assert_str_eq(wait_state(&a, id, "succeeded,failed", 30), "failed");
    get_job(&a, id, &r);
    ck_assert_str_eq(jstr(r.json, "error/code"), "solve_failed");
    ck_assert_ptr_nonnull(
        strstr(jstr(r.json, "error/message"), "did not converge"));
    ck_assert_double_eq(jnum(r.json, "attempt"), 1); /* not retried */
    reply_free(&r);
    api_close(&a);
    stop_daemon(&d);
    free(bad);
    tmpdir_remove(&t);
}
END_TEST

/* The reference pump on short grids (16 x 6 slipper, 48 x 12 block, 16
 * x 8 piston; 2 degree steps, two revolutions) with machine.deformation
 * on and its defaults: the half-space slipper tips onto its rim at 106
 * degrees of revolution 1 (docs/validation.md, about 5 s here). */
static char *tipping_slipper_case(void)
{
    char *text = read_example("api/examples/reference-75cc.json"), *out;
    cJSON *c = cJSON_Parse(text), *nu, *g;

    free(text);
    ck_assert_ptr_nonnull(c);
    cJSON_AddTrueToObject(cJSON_AddObjectToObject(
                              cJSON_GetObjectItem(c, "machine"), "deformation"),
                          "enabled");
    nu = cJSON_GetObjectItem(c, "numerics");
    g = cJSON_GetObjectItem(nu, "grid");
    cJSON_ReplaceItemInObject(g, "block",
                              cJSON_CreateIntArray((const int[]){48, 12}, 2));
    cJSON_ReplaceItemInObject(g, "slipper",
                              cJSON_CreateIntArray((const int[]){16, 6}, 2));
    cJSON_ReplaceItemInObject(g, "piston",
                              cJSON_CreateIntArray((const int[]){16, 8}, 2));
    cJSON_ReplaceItemInObject(nu, "step_deg", cJSON_CreateNumber(2));
    cJSON_ReplaceItemInObject(nu, "revolutions", cJSON_CreateNumber(2));
    out = cJSON_PrintUnformatted(c);
    cJSON_Delete(c);
    ck_assert_ptr_nonnull(out);
    return out;
}

/* A cycle whose elastic slipper tips onto its rim fails with a message
 * that says so (its plane at its three points and where the docs say
 * why, and the two ways round it) before the coupled solve's numbers,
 * and the whole of it, longer than the 511 characters a worker's report
 * once allowed, reaches the job as the worker wrote it, ending in the
 * coupled solve's tolerance. */
START_TEST(a_tipping_slipper_fails_saying_so)
{
    struct tmpdir t;
    struct daemon d = {0};
    struct api a;
    struct reply r;
    char *c = tipping_slipper_case(), id[64];
    const char *msg, *tilt;

    tmpdir_make(&t);
    daemon_start(&d, &t, (const char *const[]){"--workers", "1", NULL});
    api_open(&a, &d, NULL);
    submit(&a, c, id, sizeof(id));
    ck_assert_str_eq(wait_state(&a, id, "succeeded,failed", 120), "failed");
    get_job(&a, id, &r);
    ck_assert_str_eq(jstr(r.json, "error/code"), "solve_failed");
    msg = jstr(r.json, "error/message");
    tilt = strstr(msg, "slipper 0, revolution 1");
    ck_assert_msg(tilt && strstr(tilt, ": tilted onto its rim, its plane ") &&
                      strstr(tilt, "\"How stiff the slipper has to be\"") &&
                      strstr(tilt, "slipper_matrix_sha256") &&
                      strstr(tilt, "gaps \"block\" leaves it rigid"),
                  "%s", msg);
    ck_assert_msg(strlen(msg) > 511 && strstr(msg, "film and deflection") &&
                      strstr(msg, "(tolerance 1e-09 m)"),
                  "%zu characters: %s", strlen(msg), msg);
    reply_free(&r);
    api_close(&a);
    stop_daemon(&d);
    free(c);
    tmpdir_remove(&t);
}
END_TEST

/* A cancel stops a running gap solve (about 4 s here idle, longer on a
 * loaded machine) long before its end: the worker learns it by its next
 * heartbeat (300 ms) and, its solve not returning, uploads the cancel
 * after 0.6 s and exits (docs/service.md). Idle that is 0.6-1.0 s; the
 * bound is the solve's time less a margin, not the latency, which a
 * loaded machine stretches (1.17 s seen with a make test and two busy
 * loops beside it): a timed test would only measure the machine. */
START_TEST(cancel_stops_a_running_gap_solve)
{
    struct tmpdir t;
    struct daemon d = {0};
    struct api a;
    struct reply r;
    char *slow = example_case(SLOW_NI, SLOW_NJ, 0),
         *quick = example_case(0, 0, 0);
    char id[64], id2[64], path[128];
    double t0, dt;

    tmpdir_make(&t);
    daemon_start(&d, &t, (const char *const[]){"--workers", "1", NULL});
    api_open(&a, &d, NULL);
    submit(&a, slow, id, sizeof(id));
    ck_assert_str_eq(wait_state(&a, id, "running", 20), "running");
    usleep(300000);
    snprintf(path, sizeof(path), "/v1/jobs/%s:cancel", id);
    t0 = now_s();
    api_call(&a, "POST", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 202);
    ck_assert_str_eq(jstr(r.json, "state"), "cancelling");
    reply_free(&r);
    ck_assert_str_eq(wait_state(&a, id, "cancelled", 5), "cancelled");
    dt = now_s() - t0;
    ck_assert_msg(dt < 3.0, "the worker took %.2f s to stop", dt);
    fprintf(stderr, "cancel of a gap solve: %.2f s\n", dt);
    /* and the worker (or its successor) takes the next job */
    submit(&a, quick, id2, sizeof(id2));
    ck_assert_str_eq(wait_state(&a, id2, "succeeded", 30), "succeeded");
    api_close(&a);
    stop_daemon(&d);
    free(slow);
    free(quick);
    tmpdir_remove(&t);
}
END_TEST

START_TEST(cycle_reports_revolutions_and_obeys_cancel_through_its_hook)
{
    struct tmpdir t;
    struct daemon d = {0};
    struct api a;
    struct reply r;
    char *cycle = read_example("api/examples/reference-75cc.json");
    char id[64], path[128];
    pid_t before[4], after[4];
    double until, t0;
    int seen = 0;

    tmpdir_make(&t);
    daemon_start(&d, &t, (const char *const[]){"--workers", "1", NULL});
    api_open(&a, &d, NULL);
    ck_assert_int_eq(daemon_children(&d, before, 4), 1);
    submit(&a, cycle, id, sizeof(id));
    for (until = now_s() + 60; !seen && now_s() < until;) {
        get_job(&a, id, &r);
        seen = jnum(r.json, "progress/revolution") >= 1 &&
               jnum(r.json, "progress/shaft_angle_deg") > 0;
        if (seen)
            ck_assert_ptr_nonnull(
                strstr(jstr(r.json, "progress/stage"), "revolution"));
        reply_free(&r);
        usleep(50000);
    }
    ck_assert_msg(seen, "no progress with revolution and shaft angle");
    snprintf(path, sizeof(path), "/v1/jobs/%s:cancel", id);
    t0 = now_s();
    api_call(&a, "POST", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 202);
    reply_free(&r);
    ck_assert_str_eq(wait_state(&a, id, "cancelled", 5), "cancelled");
    fprintf(stderr, "cancel of a cycle: %.2f s\n", now_s() - t0);
    /* the solver stopped through its hook, not by the worker's exit 0.6 s
     * after the cancel (the same process lives on), which is what says
     * that it was prompt: the seconds a loaded machine adds are not */
    ck_assert_int_eq(daemon_children(&d, after, 4), 1);
    ck_assert_int_eq(after[0], before[0]);
    api_close(&a);
    stop_daemon(&d);
    free(cycle);
    tmpdir_remove(&t);
}
END_TEST

START_TEST(sigterm_hands_running_jobs_back)
{
    struct tmpdir t;
    struct daemon d = {0};
    struct api a;
    struct reply r;
    char *slow = example_case(SLOW_NI, SLOW_NJ, 0), id[64];
    double t0;

    tmpdir_make(&t);
    daemon_start(&d, &t, (const char *const[]){"--workers", "1", NULL});
    api_open(&a, &d, NULL);
    submit(&a, slow, id, sizeof(id));
    ck_assert_str_eq(wait_state(&a, id, "running", 20), "running");
    api_close(&a);
    t0 = now_s();
    stop_daemon(&d);
    ck_assert_msg(now_s() - t0 < 5.0, "shutdown took %.1f s", now_s() - t0);

    daemon_start(&d, &t, (const char *const[]){"--workers", "0", NULL});
    api_open(&a, &d, NULL);
    get_job(&a, id, &r);
    ck_assert_str_eq(jstr(r.json, "state"), "queued");
    ck_assert_double_eq(jnum(r.json, "attempt"), 0); /* not held against it */
    reply_free(&r);
    api_close(&a);
    stop_daemon(&d);
    free(slow);
    tmpdir_remove(&t);
}
END_TEST

/* One worker-protocol request as the fake remote worker. */
static long as_worker(struct api *w, const char *method, const char *path,
                      const char *body, struct reply *r)
{
    api_call(w, method, path, body, NULL, r);
    return r->status;
}

START_TEST(expired_leases_requeue_then_fail_with_the_reason)
{
    struct tmpdir t;
    struct daemon d = {0};
    struct api a, w;
    struct reply r;
    char *quick = example_case(0, 0, 0), *out = NULL, token[128], id[64];
    char lease1[64], path[160], body[256];
    const char *mk[] = {"token", "create", "--role", "worker",
                        "--db",  NULL,     NULL};

    tmpdir_make(&t);
    tmpdir_path(&t, "svc.db", d.db, sizeof(d.db));
    mk[5] = d.db;
    ck_assert_int_eq(swashgap_run(mk, &out), 0);
    snprintf(token, sizeof(token), "%.*s", (int)strcspn(out, "\n"), out);
    free(out);
    daemon_start(&d, &t,
                 (const char *const[]){"--workers", "0", "--lease-s", "1",
                                       "--max-attempts", "2", NULL});
    api_open(&a, &d, NULL);
    api_open(&w, &d, token);
    ck_assert_int_eq(as_worker(&w, "POST", "/v1/worker/claim",
                               "{\"worker\": \"remote-1\", \"wait_s\": 0}", &r),
                     204);
    reply_free(&r);
    submit(&a, quick, id, sizeof(id));
    ck_assert_int_eq(as_worker(&w, "POST", "/v1/worker/claim",
                               "{\"worker\": \"remote-1\", \"wait_s\": 5}", &r),
                     200);
    ck_assert_str_eq(jstr(r.json, "job_id"), id);
    snprintf(lease1, sizeof(lease1), "%s", jstr(r.json, "lease"));
    reply_free(&r);
    snprintf(path, sizeof(path), "/v1/worker/jobs/%s/heartbeat", id);
    snprintf(body, sizeof(body),
             "{\"lease\": \"%s\", \"progress\": {\"fraction\": 0.5, "
             "\"stage\": \"revolution 2, 90 deg\", \"revolution\": 2, "
             "\"shaft_angle_deg\": 90}}",
             lease1);
    ck_assert_int_eq(as_worker(&w, "POST", path, body, &r), 200);
    ck_assert(cJSON_IsFalse(cJSON_GetObjectItem(r.json, "cancel")));
    reply_free(&r);
    get_job(&a, id, &r);
    ck_assert_double_eq(jnum(r.json, "progress/revolution"), 2);
    ck_assert_double_eq(jnum(r.json, "progress/shaft_angle_deg"), 90);
    reply_free(&r);

    /* no more heartbeats: the lease runs out, the job is queued again */
    ck_assert_str_eq(wait_state(&a, id, "queued", 5), "queued");
    ck_assert_int_eq(as_worker(&w, "POST", "/v1/worker/claim",
                               "{\"worker\": \"remote-1\", \"wait_s\": 5}", &r),
                     200);
    ck_assert_double_eq(jnum(r.json, "attempt"), 2);
    reply_free(&r);
    /* the first attempt's upload is too late */
    snprintf(path, sizeof(path), "/v1/worker/jobs/%s/result", id);
    snprintf(body, sizeof(body),
             "{\"lease\": \"%s\", \"outcome\": \"failed\", \"error\": "
             "{\"code\": \"x\", \"message\": \"late\"}}",
             lease1);
    ck_assert_int_eq(as_worker(&w, "PUT", path, body, &r), 409);
    ck_assert_ptr_nonnull(strstr(jstr(r.json, "type"), "lease-lost"));
    reply_free(&r);
    /* the second lease runs out too: no attempts left */
    ck_assert_str_eq(wait_state(&a, id, "failed", 5), "failed");
    get_job(&a, id, &r);
    ck_assert_str_eq(jstr(r.json, "error/code"), "lease_expired");
    ck_assert_ptr_nonnull(strstr(jstr(r.json, "error/message"),
                                 "lease expired on attempt 2 of 2 (worker "
                                 "remote-1)"));
    reply_free(&r);
    api_close(&w);
    api_close(&a);
    stop_daemon(&d);
    free(quick);
    tmpdir_remove(&t);
}
END_TEST

Suite *faults_suite(void)
{
    Suite *s = suite_create("faults");
    TCase *tc = tcase_create("daemon");

    tcase_set_timeout(tc, 240);
    tcase_add_test(tc, solver_failure_fails_the_job_with_its_reason);
    tcase_add_test(tc, a_tipping_slipper_fails_saying_so);
    tcase_add_test(tc, expired_leases_requeue_then_fail_with_the_reason);
    tcase_add_test(tc, cancel_stops_a_running_gap_solve);
    tcase_add_test(tc,
                   cycle_reports_revolutions_and_obeys_cancel_through_its_hook);
    tcase_add_test(tc, sigterm_hands_running_jobs_back);
    tcase_add_test(tc, killed_worker_job_reruns_and_succeeds_once);
    tcase_add_test(tc, killed_daemon_restarts_with_every_job);
    tcase_add_test(tc, two_hundred_concurrent_submissions_all_complete);
    suite_add_tcase(s, tc);
    return s;
}
