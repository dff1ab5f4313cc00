/*
 * test_store.c: the SQLite store on a fresh database file per test:
 * migrations, the job state machine with leases, idempotency, results,
 * designs with revisions, tokens, and out-of-memory at every allocation.
 */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "server/embed.h"
#include "server/store.h"
#include "suites.h"
#include "tests/unit/tmpdir.h"

#define CASE_TEXT "{\"name\":\"t\",\"analysis\":\"gap\"}"

static struct store_migration migs[8];
static int n_migs;

static struct store *open_fresh(struct tmpdir *t)
{
    struct store_options o = {0};
    struct store *s = NULL;
    char msg[256], path[600];
    int rc;

    n_migs = embed_migrations(migs, 8);
    ck_assert_int_ge(n_migs, 1);
    o.migrations = migs;
    o.n_migrations = (size_t)n_migs;
    o.readers = 2;
    tmpdir_path(t, "store.db", path, sizeof(path));
    rc = store_open(path, &o, &s, msg, sizeof(msg));
    ck_assert_msg(rc == STORE_OK, "store_open: %d %s", rc, msg);
    return s;
}

static void submit(struct store *s, const char *id, const char *key,
                   unsigned char hash_byte, int max_attempts,
                   struct job_record *j, int *replayed)
{
    unsigned char hash[STORE_HASH_SIZE];
    struct store_job_new n = {0};

    memset(hash, hash_byte, sizeof(hash));
    n.id = id;
    n.case_json = CASE_TEXT;
    n.name = "t";
    n.analysis = "gap";
    n.owner = "anonymous";
    n.idem_key = key;
    n.body_hash = key ? hash : NULL;
    n.max_attempts = max_attempts;
    n.now_ms = 1000;
    ck_assert_int_eq(store_job_insert(s, &n, j, replayed), STORE_OK);
}

static void fill_array(struct run_array *a, const char *gap, const char *q,
                       double angle, int nj, int ni)
{
    size_t k;

    memset(a, 0, sizeof(*a));
    snprintf(a->gap, sizeof(a->gap), "%s", gap);
    snprintf(a->quantity, sizeof(a->quantity), "%s", q);
    snprintf(a->unit, sizeof(a->unit), "Pa");
    a->angle_deg = angle;
    a->rank = ni > 1 ? 2 : 1;
    a->shape[0] = nj;
    a->shape[1] = ni;
    a->n = (size_t)nj * (size_t)ni;
    a->data = malloc(4 * a->n);
    ck_assert_ptr_nonnull(a->data);
    for (k = 0; k < a->n; k++)
        a->data[k] = (float)k * 0.5f + (float)angle;
}

#define GROUP_THREADS 8
#define GROUP_EACH    40

struct group_arg {
    struct store *s;
    int t, failed, replays;
};

/* GROUP_EACH insertions, every fifth with the key shared by all
 * threads (one job; the others replay it) */
static void *group_main(void *arg)
{
    struct group_arg *g = arg;
    unsigned char hash[STORE_HASH_SIZE];
    struct store_job_new n = {0};
    struct job_record j;
    char id[32];
    int k, replayed;

    memset(hash, 7, sizeof(hash));
    for (k = 0; k < GROUP_EACH; k++) {
        snprintf(id, sizeof(id), "j_%d_%d", g->t, k);
        n.id = id;
        n.case_json = CASE_TEXT;
        n.owner = "anonymous";
        n.idem_key = k % 5 ? NULL : "shared";
        n.body_hash = hash;
        n.max_attempts = 3;
        n.now_ms = 1000;
        if (store_job_insert(g->s, &n, &j, &replayed) != STORE_OK ||
            strcmp(j.id, replayed ? j.id : id))
            g->failed++;
        g->replays += replayed;
    }
    return NULL;
}

START_TEST(group_commit_writes_concurrent_insertions_together)
{
    struct tmpdir t;
    struct store_options o = {0};
    struct store *s = NULL;
    struct group_arg g[GROUP_THREADS];
    pthread_t th[GROUP_THREADS];
    int64_t counts[JOB_NSTATES];
    char msg[256], path[600];
    int k, replays = 0;

    tmpdir_make(&t);
    n_migs = embed_migrations(migs, 8);
    o.migrations = migs;
    o.n_migrations = (size_t)n_migs;
    o.group_commit = 1;
    tmpdir_path(&t, "store.db", path, sizeof(path));
    ck_assert_int_eq(store_open(path, &o, &s, msg, sizeof(msg)), STORE_OK);
    for (k = 0; k < GROUP_THREADS; k++) {
        g[k] = (struct group_arg){s, k, 0, 0};
        ck_assert_int_eq(pthread_create(&th[k], NULL, group_main, &g[k]), 0);
    }
    for (k = 0; k < GROUP_THREADS; k++) {
        pthread_join(th[k], NULL);
        ck_assert_int_eq(g[k].failed, 0);
        replays += g[k].replays;
    }
    /* every keyed insertion but the first replayed the first */
    ck_assert_int_eq(replays, GROUP_THREADS * GROUP_EACH / 5 - 1);
    ck_assert_int_eq(store_job_counts(s, counts), STORE_OK);
    ck_assert_int_eq(counts[JOB_QUEUED],
                     GROUP_THREADS * GROUP_EACH * 4 / 5 + 1);
    store_close(s);
    tmpdir_remove(&t);
}
END_TEST

START_TEST(migrates_once_and_reopens)
{
    struct tmpdir t;
    struct store *s;
    int v = 0;
    char msg[64];

    tmpdir_make(&t);
    s = open_fresh(&t);
    ck_assert_int_eq(store_schema_version(s, &v), STORE_OK);
    ck_assert_int_eq(v, n_migs);
    ck_assert_int_eq(store_integrity_check(s, msg, sizeof(msg)), STORE_OK);
    ck_assert_str_eq(msg, "ok");
    store_close(s);
    s = open_fresh(&t); /* nothing to migrate the second time */
    ck_assert_int_eq(store_schema_version(s, &v), STORE_OK);
    ck_assert_int_eq(v, n_migs);
    store_close(s);
    tmpdir_remove(&t);
}
END_TEST

START_TEST(failed_migration_rolls_back_and_newer_schema_is_refused)
{
    struct tmpdir t;
    struct store_migration m[3];
    struct store_options o = {0};
    struct store *s = NULL;
    char msg[256], path[600];
    int rc, v;

    tmpdir_make(&t);
    tmpdir_path(&t, "m.db", path, sizeof(path));
    m[0] = (struct store_migration){1, "0001_a.sql", "CREATE TABLE a (x);"};
    m[1] = (struct store_migration){
        2, "0002_b.sql", "CREATE TABLE b (x); INSERT INTO nowhere VALUES (1);"};
    o.migrations = m;
    o.n_migrations = 2;
    rc = store_open(path, &o, &s, msg, sizeof(msg));
    ck_assert_int_eq(rc, STORE_ESCHEMA);
    ck_assert_ptr_null(s);
    ck_assert_msg(strstr(msg, "0002_b.sql") != NULL, "%s", msg);
    /* version 1 stayed, and table b of the failed one did not */
    m[1] = (struct store_migration){2, "0002_b.sql", "CREATE TABLE b (x);"};
    rc = store_open(path, &o, &s, msg, sizeof(msg));
    ck_assert_msg(rc == STORE_OK, "%s", msg);
    ck_assert_int_eq(store_schema_version(s, &v), STORE_OK);
    ck_assert_int_eq(v, 2);
    store_close(s);
    o.n_migrations = 1; /* an older program must not touch it */
    rc = store_open(path, &o, &s, msg, sizeof(msg));
    ck_assert_int_eq(rc, STORE_ESCHEMA);
    ck_assert_msg(strstr(msg, "newer") != NULL, "%s", msg);
    tmpdir_remove(&t);
}
END_TEST

START_TEST(job_runs_through_claim_heartbeat_and_result)
{
    struct tmpdir t;
    struct store *s;
    struct job_record j, k;
    struct job_progress p = {0};
    struct worker_result r = {0};
    struct run_array arr[3], *got = NULL;
    const char *names[] = {"flow"};
    char *text = NULL;
    size_t n = 0;
    int replayed;
    int64_t v;

    tmpdir_make(&t);
    s = open_fresh(&t);
    submit(s, "j_one", NULL, 0, 3, &j, &replayed);
    ck_assert_int_eq(replayed, 0);
    ck_assert_int_eq(j.state, JOB_QUEUED);
    ck_assert_str_eq(j.analysis, "gap");
    ck_assert_int_eq(store_job_claim(s, "w1", "L1", 5000, 2000, &k, &text),
                     STORE_OK);
    ck_assert_str_eq(k.id, "j_one");
    ck_assert_int_eq(k.state, JOB_RUNNING);
    ck_assert_int_eq(k.attempt, 1);
    ck_assert_str_eq(text, CASE_TEXT);
    ck_assert_int_eq(k.lease_until_ms, 7000);
    free(text);
    ck_assert_int_eq(store_job_claim(s, "w2", "L2", 5000, 2000, &k, &text),
                     STORE_ENOTFOUND);
    ck_assert_ptr_null(text);

    /* progress bumps the version; the same progress again does not */
    p.fraction = 0.25;
    p.revolution = 2;
    p.shaft_angle_deg = 145.0;
    snprintf(p.stage, sizeof(p.stage), "revolution 2, 145 deg");
    ck_assert_int_eq(store_job_heartbeat(s, "j_one", "L1", &p, 5000, 3000, &k),
                     STORE_OK);
    v = k.version;
    ck_assert_double_eq(k.progress.fraction, 0.25);
    ck_assert_int_eq(k.progress.revolution, 2);
    ck_assert_int_eq(k.progress.updated_ms, 3000);
    ck_assert_int_eq(k.lease_until_ms, 8000);
    ck_assert_int_eq(store_job_heartbeat(s, "j_one", "L1", &p, 5000, 3500, &k),
                     STORE_OK);
    ck_assert_int_eq(k.version, v);
    ck_assert_int_eq(k.progress.updated_ms, 3000);
    ck_assert_int_eq(k.lease_until_ms, 8500);
    ck_assert_int_eq(store_job_heartbeat(s, "j_one", "L9", &p, 5000, 3500, &k),
                     STORE_ECONFLICT);
    ck_assert_int_eq(store_job_heartbeat(s, "j_none", "L1", &p, 5000, 3500, &k),
                     STORE_ENOTFOUND);

    fill_array(&arr[0], "", "flow", 0.0, 10, 1);
    fill_array(&arr[1], "piston", "pressure", 0.0, 4, 8);
    fill_array(&arr[2], "piston", "pressure", 90.0, 4, 8);
    snprintf(r.lease, sizeof(r.lease), "L1");
    r.outcome = WORKER_SUCCEEDED;
    r.summary_json = "{\"leak\":1}";
    r.series = &arr[0];
    r.n_series = 1;
    r.fields = &arr[1];
    r.n_fields = 2;
    ck_assert_int_eq(store_job_finish(s, "j_one", &r, 4000, &k), STORE_OK);
    ck_assert_int_eq(k.state, JOB_SUCCEEDED);
    ck_assert_int_eq(k.finished_ms, 4000);
    ck_assert_str_eq(k.worker, "w1"); /* who ran it stays on record */
    /* the same upload again: the lease is gone */
    ck_assert_int_eq(store_job_finish(s, "j_one", &r, 4100, &k),
                     STORE_ECONFLICT);

    ck_assert_int_eq(store_result_get(s, "j_one", &text), STORE_OK);
    ck_assert_str_eq(text, "{\"leak\":1}");
    free(text);
    ck_assert_int_eq(store_series_get(s, "j_one", names, 1, 0, &got, &n),
                     STORE_OK);
    ck_assert_uint_eq(n, 1);
    ck_assert_str_eq(got[0].quantity, "flow");
    ck_assert_uint_eq(got[0].n, 10);
    ck_assert_float_eq(got[0].data[9], 4.5f);
    worker_json_arrays_free(got, n);
    ck_assert_int_eq(store_fields_list(s, "j_one", &got, &n), STORE_OK);
    ck_assert_uint_eq(n, 2);
    ck_assert_ptr_null(got[1].data);
    ck_assert_double_eq(got[1].angle_deg, 90.0);
    worker_json_arrays_free(got, n);
    free(arr[0].data); /* arr[0] now receives what the store reads */
    ck_assert_int_eq(
        store_field_get(s, "j_one", "piston", "pressure", 80.0, &arr[0]),
        STORE_OK);
    ck_assert_double_eq(arr[0].angle_deg, 90.0); /* the nearest */
    ck_assert_int_eq(arr[0].shape[0], 4);
    ck_assert_float_eq(arr[0].data[31], 15.5f + 90.0f);
    free(arr[0].data);
    ck_assert_int_eq(
        store_field_get(s, "j_one", "piston", "pressure", NAN, &arr[0]),
        STORE_OK);
    ck_assert_double_eq(arr[0].angle_deg, 0.0); /* the first */
    free(arr[0].data);
    ck_assert_int_eq(
        store_field_get(s, "j_one", "block", "pressure", NAN, &arr[0]),
        STORE_ENOTFOUND);
    free(arr[1].data);
    free(arr[2].data);
    store_close(s);
    tmpdir_remove(&t);
}
END_TEST

START_TEST(idempotency_key_replays_or_refuses)
{
    struct tmpdir t;
    struct store *s;
    struct job_record a, b;
    struct store_job_new n = {0};
    unsigned char other[STORE_HASH_SIZE];
    int replayed, cnt;
    struct store_job_filter f = {0};
    struct job_record list[4];

    tmpdir_make(&t);
    s = open_fresh(&t);
    submit(s, "j_a", "key-1", 7, 3, &a, &replayed);
    ck_assert_int_eq(replayed, 0);
    submit(s, "j_b", "key-1", 7, 3, &b, &replayed);
    ck_assert_int_eq(replayed, 1);
    ck_assert_str_eq(b.id, "j_a");
    memset(other, 8, sizeof(other));
    n.id = "j_c";
    n.case_json = CASE_TEXT;
    n.owner = "anonymous";
    n.idem_key = "key-1";
    n.body_hash = other;
    n.max_attempts = 3;
    ck_assert_int_eq(store_job_insert(s, &n, &b, &replayed), STORE_EMISMATCH);
    n.owner = "someone-else"; /* keys are per owner */
    ck_assert_int_eq(store_job_insert(s, &n, &b, &replayed), STORE_OK);
    ck_assert_int_eq(replayed, 0);
    f.limit = 4;
    ck_assert_int_eq(store_job_list(s, &f, list, &cnt), STORE_OK);
    ck_assert_int_eq(cnt, 2);
    ck_assert_str_eq(list[0].id, "j_c"); /* newest first */
    f.before_seq = list[0].seq;
    ck_assert_int_eq(store_job_list(s, &f, list, &cnt), STORE_OK);
    ck_assert_int_eq(cnt, 1);
    ck_assert_str_eq(list[0].id, "j_a");
    store_close(s);
    tmpdir_remove(&t);
}
END_TEST

START_TEST(expired_leases_requeue_then_fail)
{
    struct tmpdir t;
    struct store *s;
    struct job_record j;
    struct worker_result r = {0};
    char *text;
    int replayed, n;
    int64_t counts[JOB_NSTATES];

    tmpdir_make(&t);
    s = open_fresh(&t);
    submit(s, "j_x", NULL, 0, 2, &j, &replayed);
    ck_assert_int_eq(store_job_claim(s, "w1", "L1", 100, 1000, &j, &text),
                     STORE_OK);
    free(text);
    ck_assert_int_eq(
        store_job_expire(s, 1050, NULL, "lease expired", NULL, NULL, &n),
        STORE_OK);
    ck_assert_int_eq(n, 0); /* not yet */
    ck_assert_int_eq(
        store_job_expire(s, 1200, NULL, "lease expired", NULL, NULL, &n),
        STORE_OK);
    ck_assert_int_eq(n, 1);
    ck_assert_int_eq(store_job_get(s, "j_x", &j, NULL), STORE_OK);
    ck_assert_int_eq(j.state, JOB_QUEUED);
    ck_assert_int_eq(j.attempt, 1);
    /* the first worker comes back too late: its upload is refused */
    snprintf(r.lease, sizeof(r.lease), "L1");
    r.outcome = WORKER_FAILED;
    ck_assert_int_eq(store_job_finish(s, "j_x", &r, 1300, &j), STORE_ECONFLICT);
    ck_assert_int_eq(store_job_counts_active(s, counts), STORE_OK);
    ck_assert_int_eq(counts[JOB_QUEUED], 1);
    ck_assert_int_eq(store_job_claim(s, "w2", "L2", 100, 1300, &j, &text),
                     STORE_OK);
    free(text);
    ck_assert_int_eq(j.attempt, 2);
    ck_assert_int_eq(store_job_counts_active(s, counts), STORE_OK);
    ck_assert_int_eq(counts[JOB_QUEUED], 0);
    ck_assert_int_eq(counts[JOB_RUNNING], 1);
    /* the second worker dies: its process is gone, no wait for the lease */
    ck_assert_int_eq(
        store_job_expire(s, 1310, "w2", "worker process died", NULL, NULL, &n),
        STORE_OK);
    ck_assert_int_eq(n, 1);
    ck_assert_int_eq(store_job_get(s, "j_x", &j, NULL), STORE_OK);
    ck_assert_int_eq(j.state, JOB_FAILED);
    ck_assert_str_eq(j.error_code, "lease_expired");
    ck_assert_msg(strstr(j.error_message, "worker process died on attempt 2 "
                                          "of 2 (worker w2)") != NULL,
                  "%s", j.error_message);
    ck_assert_int_eq(j.finished_ms, 1310);
    ck_assert_int_eq(store_job_counts(s, counts), STORE_OK);
    ck_assert_int_eq(counts[JOB_FAILED], 1);
    ck_assert_int_eq(counts[JOB_QUEUED], 0);
    /* finished jobs are not counted there */
    ck_assert_int_eq(store_job_counts_active(s, counts), STORE_OK);
    ck_assert_int_eq(counts[JOB_FAILED], 0);
    ck_assert_int_eq(counts[JOB_RUNNING], 0);
    store_close(s);
    tmpdir_remove(&t);
}
END_TEST

START_TEST(cancel_and_release)
{
    struct tmpdir t;
    struct store *s;
    struct job_record j;
    struct job_progress p = {0};
    struct worker_result r = {0};
    char *text;
    int replayed, n;

    tmpdir_make(&t);
    s = open_fresh(&t);
    submit(s, "j_q", NULL, 0, 3, &j, &replayed);
    ck_assert_int_eq(store_job_cancel(s, "j_q", 1100, &j), STORE_OK);
    ck_assert_int_eq(j.state, JOB_CANCELLED);
    /* again: the same answer, nothing changed (a cancel is idempotent) */
    ck_assert_int_eq(store_job_cancel(s, "j_q", 1200, &j), STORE_OK);
    ck_assert_int_eq(j.state, JOB_CANCELLED);
    ck_assert_int_eq(j.finished_ms, 1100);
    ck_assert_int_eq(store_job_cancel(s, "j_nope", 1100, &j), STORE_ENOTFOUND);

    submit(s, "j_r", NULL, 0, 3, &j, &replayed);
    ck_assert_int_eq(store_job_claim(s, "w", "L", 1000, 1000, &j, &text),
                     STORE_OK);
    free(text);
    /* hand back: queued again, the attempt not counted */
    snprintf(r.lease, sizeof(r.lease), "L");
    r.outcome = WORKER_RELEASED;
    ck_assert_int_eq(store_job_finish(s, "j_r", &r, 1200, &j), STORE_OK);
    ck_assert_int_eq(j.state, JOB_QUEUED);
    ck_assert_int_eq(j.attempt, 0);
    ck_assert_int_eq(store_job_claim(s, "w", "M", 1000, 1300, &j, &text),
                     STORE_OK);
    free(text);
    ck_assert_int_eq(store_job_cancel(s, "j_r", 1400, &j), STORE_OK);
    ck_assert_int_eq(j.state, JOB_CANCELLING);
    ck_assert_int_eq(store_job_cancel(s, "j_r", 1400, &j), STORE_OK);
    ck_assert_int_eq(store_job_heartbeat(s, "j_r", "M", &p, 1000, 1500, &j),
                     STORE_OK);
    ck_assert_int_eq(j.state, JOB_CANCELLING);
    snprintf(r.lease, sizeof(r.lease), "M");
    r.outcome = WORKER_CANCELLED;
    ck_assert_int_eq(store_job_finish(s, "j_r", &r, 1600, &j), STORE_OK);
    ck_assert_int_eq(j.state, JOB_CANCELLED);
    ck_assert_int_eq(j.finished_ms, 1600);

    /* the daemon's shutdown hands back what its workers still hold */
    submit(s, "j_s", NULL, 0, 3, &j, &replayed);
    ck_assert_int_eq(store_job_claim(s, "local-2", "N", 1000, 1700, &j, &text),
                     STORE_OK);
    free(text);
    ck_assert_int_eq(store_job_release(s, "remote-*", 1800, &n), STORE_OK);
    ck_assert_int_eq(n, 0);
    ck_assert_int_eq(store_job_release(s, "local-*", 1800, &n), STORE_OK);
    ck_assert_int_eq(n, 1);
    ck_assert_int_eq(store_job_get(s, "j_s", &j, NULL), STORE_OK);
    ck_assert_int_eq(j.state, JOB_QUEUED);
    ck_assert_int_eq(j.attempt, 0);
    store_close(s);
    tmpdir_remove(&t);
}
END_TEST

START_TEST(designs_keep_every_revision)
{
    struct tmpdir t;
    struct store *s;
    struct design_input in = {0};
    struct design_record d, list[4];
    char *machine;
    int n;

    tmpdir_make(&t);
    s = open_fresh(&t);
    snprintf(in.name, sizeof(in.name), "75cc");
    in.machine_json = "{\"pistons\":9}";
    ck_assert_int_eq(store_design_create(s, "d_a", &in, 1000, &d), STORE_OK);
    ck_assert_int_eq(d.revision, 1);
    in.machine_json = "{\"pistons\":7}";
    ck_assert_int_eq(store_design_update(s, "d_a", 2, &in, 2000, &d),
                     STORE_ECONFLICT);
    ck_assert_int_eq(store_design_update(s, "d_a", 1, &in, 2000, &d), STORE_OK);
    ck_assert_int_eq(d.revision, 2);
    ck_assert_int_eq(d.latest_revision, 2);
    ck_assert_int_eq(store_design_get(s, "d_a", 1, &d, &machine), STORE_OK);
    ck_assert_str_eq(machine, "{\"pistons\":9}");
    ck_assert_int_eq(d.latest_revision, 2);
    free(machine);
    ck_assert_int_eq(store_design_get(s, "d_a", 0, &d, &machine), STORE_OK);
    ck_assert_str_eq(machine, "{\"pistons\":7}");
    free(machine);
    ck_assert_int_eq(store_design_get(s, "d_a", 3, &d, NULL), STORE_ENOTFOUND);
    ck_assert_int_eq(store_design_list(s, 0, 4, list, &n), STORE_OK);
    ck_assert_int_eq(n, 1);
    ck_assert_int_eq(store_design_delete(s, "d_a", 1, 3000), STORE_ECONFLICT);
    ck_assert_int_eq(store_design_delete(s, "d_a", 2, 3000), STORE_OK);
    ck_assert_int_eq(store_design_get(s, "d_a", 0, &d, NULL), STORE_ENOTFOUND);
    ck_assert_int_eq(store_design_delete(s, "d_a", 0, 3000), STORE_ENOTFOUND);
    ck_assert_int_eq(store_design_list(s, 0, 4, list, &n), STORE_OK);
    ck_assert_int_eq(n, 0);
    store_close(s);
    tmpdir_remove(&t);
}
END_TEST

START_TEST(tokens_store_and_revoke)
{
    struct tmpdir t;
    struct store *s;
    struct store_token tok = {0}, got;
    int n;

    tmpdir_make(&t);
    s = open_fresh(&t);
    snprintf(tok.id, sizeof(tok.id), "abc");
    snprintf(tok.role, sizeof(tok.role), "read");
    memset(tok.hash, 3, sizeof(tok.hash));
    tok.created_ms = 5;
    ck_assert_int_eq(store_token_insert(s, &tok), STORE_OK);
    ck_assert_int_eq(store_token_insert(s, &tok), STORE_ECONSTRAINT);
    snprintf(tok.role, sizeof(tok.role), "root");
    snprintf(tok.id, sizeof(tok.id), "abd");
    ck_assert_int_eq(store_token_insert(s, &tok), STORE_ECONSTRAINT);
    ck_assert_int_eq(store_token_get(s, "abc", &got), STORE_OK);
    ck_assert_str_eq(got.role, "read");
    ck_assert_int_eq(got.hash[31], 3);
    ck_assert_int_eq(got.revoked_ms, 0);
    ck_assert_int_eq(store_token_revoke(s, "abc", 9), STORE_OK);
    ck_assert_int_eq(store_token_revoke(s, "abc", 9), STORE_ENOTFOUND);
    ck_assert_int_eq(store_token_get(s, "abc", &got), STORE_OK);
    ck_assert_int_eq(got.revoked_ms, 9);
    ck_assert_int_eq(store_token_list(s, &got, 1, &n), STORE_OK);
    ck_assert_int_eq(n, 1);
    store_close(s);
    tmpdir_remove(&t);
}
END_TEST

/* One pass of open, submit, claim, finish with a result, under the fault
 * injector. Returns 1 if every step succeeded. */
static int faulty_pass(struct tmpdir *t, long fail_at)
{
    struct store_options o = {0};
    struct store *s = NULL;
    struct job_record j;
    struct store_job_new n = {0};
    struct worker_result r = {0};
    struct run_array a;
    char msg[256], path[600], *text = NULL;
    int rc, replayed, ok = 0;

    o.migrations = migs;
    o.n_migrations = (size_t)n_migs;
    o.readers = 1;
    tmpdir_path(t, "fault.db", path, sizeof(path));
    unlink(path);
    fill_array(&a, "piston", "film", 0.0, 2, 2);
    ck_assert_int_eq(store_fault_inject(fail_at), STORE_OK);
    rc = store_open(path, &o, &s, msg, sizeof(msg));
    if (rc != STORE_OK)
        goto out;
    n.id = "j_f";
    n.case_json = CASE_TEXT;
    n.owner = "anonymous";
    n.max_attempts = 1;
    rc = store_job_insert(s, &n, &j, &replayed);
    if (rc == STORE_OK)
        rc = store_job_claim(s, "w", "L", 1000, 1, &j, &text);
    free(text);
    snprintf(r.lease, sizeof(r.lease), "L");
    r.outcome = WORKER_SUCCEEDED;
    r.summary_json = "{}";
    r.fields = &a;
    r.n_fields = 1;
    if (rc == STORE_OK)
        rc = store_job_finish(s, "j_f", &r, 2, &j);
    ok = rc == STORE_OK;
out:
    ck_assert_msg(rc == STORE_OK || rc == STORE_ENOMEM || rc == STORE_EIO ||
                      rc == STORE_ESCHEMA || rc == STORE_ENOTFOUND,
                  "unexpected code %d at allocation %ld", rc, fail_at);
    store_close(s);
    ck_assert_int_eq(store_fault_inject(0), STORE_OK);
    free(a.data);
    return ok;
}

START_TEST(out_of_memory_anywhere_is_an_error_not_a_crash)
{
    struct tmpdir t;
    long k;
    int failures = 0;

    tmpdir_make(&t);
    n_migs = embed_migrations(migs, 8);
    for (k = 1; k < 20000; k += (k < 300 ? 1 : 11)) {
        if (faulty_pass(&t, k))
            break;
        failures++;
    }
    ck_assert_msg(k < 20000, "never passed (%ld)", k);
    ck_assert_int_gt(failures, 50); /* it did reach the allocations */
    tmpdir_remove(&t);
}
END_TEST

Suite *store_suite(void)
{
    Suite *s = suite_create("store");
    TCase *tc = tcase_create("store");
    TCase *fault = tcase_create("faults");

    tcase_add_test(tc, migrates_once_and_reopens);
    tcase_add_test(tc, failed_migration_rolls_back_and_newer_schema_is_refused);
    tcase_add_test(tc, job_runs_through_claim_heartbeat_and_result);
    tcase_add_test(tc, idempotency_key_replays_or_refuses);
    tcase_add_test(tc, expired_leases_requeue_then_fail);
    tcase_add_test(tc, cancel_and_release);
    tcase_add_test(tc, designs_keep_every_revision);
    tcase_add_test(tc, tokens_store_and_revoke);
    tcase_add_test(tc, group_commit_writes_concurrent_insertions_together);
    tcase_set_timeout(fault, 120);
    tcase_add_test(fault, out_of_memory_anywhere_is_an_error_not_a_crash);
    suite_add_tcase(s, tc);
    suite_add_tcase(s, fault);
    return s;
}
