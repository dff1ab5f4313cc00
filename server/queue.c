/*
 * queue.c: lease policy and wake-ups (see queue.h).
 *
 * Invariant: a wake follows the store call that committed the change, so
 * that a woken waiter that reads the store sees it.
 *
 * Admission: the count of queued jobs is read from the store every tick
 * and raised by each submission in between (never lowered by claims
 * until the next tick), so it may refuse a little early, never late.
 * Rates are token buckets, one per owner, in a small table under rmu;
 * when it is full the bucket used least recently is given up (its owner
 * starts again with a full burst).
 *
 * A full disk: a heartbeat is a write, so on a really full file system
 * (not only past --max-db-mb, where the WAL can still grow) no lease can
 * be renewed, and a worker holding a finished result it cannot upload
 * would lose its lease as soon as room came back, its result thrown away
 * and the job run again. While heartbeats are refused for room, the tick
 * therefore extends every running lease before it ends any, and ends
 * none on a tick where that extension could not be written.
 */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "clock.h"
#include "digest.h"
#include "log.h"
#include "metrics.h"
#include "queue.h"
#include "store.h"
#include "waitlist.h"

#define QUEUE_BUCKETS 512
#define QUEUE_GONE    64 /* workers whose death is remembered */

struct gone {
    char worker[64];
    double at_s;
};

struct bucket {
    char owner[64];
    double tokens, at_s;
};

struct queue {
    struct store *store;
    struct metrics *metrics;
    struct waitlist *claims, *events;
    struct queue_options o;
    atomic_llong queued; /* the store's count at the last tick, plus the
                            submissions since */
    pthread_mutex_t rmu; /* buckets */
    struct bucket buckets[QUEUE_BUCKETS];
    int n_buckets;
    struct gone gone[QUEUE_GONE]; /* under rmu; the oldest is replaced */
    double next_limit_s;          /* the next time-limit check (tick) */
    atomic_llong beat_refused_ms; /* when a heartbeat or result last got
                                     STORE_EFULL/EDISK (wall clock); 0 */
    int expiry_failing;           /* tick only: the last expiry failed */
};

/* A heartbeat or result refused because the database cannot be written:
 * its worker is alive, only the disk keeps it from saying so. */
static void note_refused(struct queue *q, int rc)
{
    if (rc == STORE_EFULL || rc == STORE_EDISK)
        atomic_store(&q->beat_refused_ms, (long long)clock_now_ms());
}

int queue_create(struct store *s, struct metrics *m, struct waitlist *claims,
                 struct waitlist *events, const struct queue_options *o,
                 struct queue **out)
{
    struct queue *q = calloc(1, sizeof(*q));
    int64_t n = 0;

    *out = q;
    if (!q)
        return -1;
    q->store = s;
    q->metrics = m;
    q->claims = claims;
    q->events = events;
    q->o = *o;
    pthread_mutex_init(&q->rmu, NULL);
    if (store_job_queued(s, &n) == 0)
        atomic_store(&q->queued, n);
    return 0;
}

void queue_destroy(struct queue *q)
{
    if (!q)
        return;
    pthread_mutex_destroy(&q->rmu);
    free(q);
}

/* Takes one token of owner's bucket; 0, or the seconds until one is
 * there. */
static int take_token(struct queue *q, const char *owner)
{
    double now = clock_mono_s(), oldest = INFINITY;
    struct bucket *b = NULL;
    int k, victim = 0, wait_s = 0;

    pthread_mutex_lock(&q->rmu);
    for (k = 0; k < q->n_buckets && !b; k++) {
        if (!strcmp(q->buckets[k].owner, owner))
            b = &q->buckets[k];
        else if (q->buckets[k].at_s < oldest) {
            oldest = q->buckets[k].at_s;
            victim = k;
        }
    }
    if (!b) {
        b = &q->buckets[q->n_buckets < QUEUE_BUCKETS ? q->n_buckets++ : victim];
        snprintf(b->owner, sizeof(b->owner), "%s", owner);
        b->tokens = q->o.rate_burst;
        b->at_s = now;
    }
    b->tokens += (now - b->at_s) * q->o.rate_per_s;
    if (b->tokens > q->o.rate_burst)
        b->tokens = q->o.rate_burst;
    b->at_s = now;
    if (b->tokens >= 1)
        b->tokens -= 1;
    else
        wait_s = (int)ceil((1 - b->tokens) / q->o.rate_per_s);
    pthread_mutex_unlock(&q->rmu);
    return wait_s;
}

int queue_admit(struct queue *q, const char *owner, int *retry_s)
{
    return queue_admit_n(q, owner, 1, retry_s);
}

int queue_admit_n(struct queue *q, const char *owner, long long n, int *retry_s)
{
    *retry_s = 0;
    if (q->o.max_queued > 0 &&
        atomic_load(&q->queued) + n > (long long)q->o.max_queued) {
        *retry_s = 10;
        return QUEUE_EFULL;
    }
    if (q->o.rate_per_s > 0) {
        *retry_s = take_token(q, owner ? owner : "");
        if (*retry_s > 0)
            return QUEUE_ERATE;
    }
    return QUEUE_OK;
}

const struct queue_options *queue_options(const struct queue *q)
{
    return &q->o;
}

int queue_submit(struct queue *q, const struct store_job_new *n,
                 struct job_record *out, int *replayed)
{
    int rc = store_job_insert(q->store, n, out, replayed);

    if (rc == 0 && !*replayed) {
        atomic_fetch_add(&q->queued, 1);
        waitlist_wake(q->claims, NULL);
    }
    return rc;
}

/* Wakes the event streams of job j, and of its study if it has one. */
static void wake_job(struct queue *q, const struct job_record *j)
{
    waitlist_wake(q->events, j->id);
    if (j->study_id[0])
        waitlist_wake(q->events, j->study_id);
}

int queue_submit_study(struct queue *q, const struct store_study_new *n,
                       struct study_record *out, int *replayed)
{
    int rc = store_study_insert(q->store, n, out, replayed);

    if (rc == 0 && !*replayed) {
        atomic_fetch_add(&q->queued, n->n_points);
        waitlist_wake(q->claims, NULL);
    }
    return rc;
}

int queue_cancel_study(struct queue *q, const char *id,
                       struct study_record *out, int *cancelled,
                       int *cancelling)
{
    int rc = store_study_cancel(q->store, id, clock_now_ms(), out, cancelled,
                                cancelling);

    /* every point's stream, and the study's */
    if (rc == 0)
        waitlist_wake(q->events, NULL);
    return rc;
}

int queue_claim(struct queue *q, const char *worker, struct job_record *out,
                char **case_json)
{
    char lease[WORKER_LEASE_SIZE];
    int rc;

    digest_random_id(lease, sizeof(lease), "l_", 26);
    rc = store_job_claim(q->store, worker, lease, q->o.lease_ms, clock_now_ms(),
                         out, case_json);
    if (rc == 0) {
        wake_job(q, out);
        log_kv(LOG_INFO, "job_claimed", "job", out->id, "worker", worker, NULL);
    }
    return rc;
}

int queue_heartbeat(struct queue *q, const char *id, const char *lease,
                    const struct job_progress *p, struct job_record *out)
{
    int64_t now = clock_now_ms();
    int rc =
        store_job_heartbeat(q->store, id, lease, p, q->o.lease_ms, now, out);

    note_refused(q, rc);
    /* the store stamps the progress with now only when it changed */
    if (rc == 0 && out->progress.updated_ms == now)
        wake_job(q, out);
    return rc;
}

int queue_finish(struct queue *q, const char *id, const struct worker_result *r,
                 struct job_record *out)
{
    int rc = store_job_finish(q->store, id, r, clock_now_ms(), out);

    note_refused(q, rc);
    if (rc != 0)
        return rc;
    wake_job(q, out);
    if (out->state == JOB_QUEUED)
        waitlist_wake(q->claims, NULL);
    if ((out->state == JOB_SUCCEEDED || out->state == JOB_FAILED) &&
        out->started_ms > 0)
        metrics_solve(q->metrics,
                      1e-3 * (double)(out->finished_ms - out->started_ms));
    log_kv(LOG_INFO, "job_finished", "job", id, "state",
           job_json_state_name(out->state), "error", out->error_code, NULL);
    return 0;
}

int queue_cancel(struct queue *q, const char *id, struct job_record *out)
{
    int rc = store_job_cancel(q->store, id, clock_now_ms(), out);

    if (rc == 0)
        wake_job(q, out);
    return rc;
}

/* The jobs one store call ended (leases run out, time limits), logged once its
 * transaction has committed: RETURNING hands the rows over before the commit,
 * which a full disk refuses, and a log of ends that did not happen (ten a
 * second on a full disk, from every tick) misleads whoever reads it. */
#define QUEUE_ENDED_LOGGED 16

struct ended {
    int n;
    struct {
        char id[JOB_ID_SIZE];
        enum job_state state;
        char error[160];
    } j[QUEUE_ENDED_LOGGED];
};

static void note_ended(void *ctx, const struct job_record *j)
{
    struct ended *e = ctx;

    if (e->n < QUEUE_ENDED_LOGGED) {
        snprintf(e->j[e->n].id, sizeof(e->j[e->n].id), "%s", j->id);
        e->j[e->n].state = j->state;
        snprintf(e->j[e->n].error, sizeof(e->j[e->n].error), "%.159s",
                 j->error_message);
    }
    e->n++;
}

/* Logs what e holds as event if rc says its transaction committed. */
static void log_ended(const struct ended *e, int rc, const char *event)
{
    char more[24];
    int k;

    if (rc != 0)
        return;
    for (k = 0; k < e->n && k < QUEUE_ENDED_LOGGED; k++)
        log_kv(LOG_WARN, event, "job", e->j[k].id, "state",
               job_json_state_name(e->j[k].state), "error", e->j[k].error,
               NULL);
    if (e->n > QUEUE_ENDED_LOGGED) {
        snprintf(more, sizeof(more), "%d", e->n - QUEUE_ENDED_LOGGED);
        log_kv(LOG_WARN, event, "more", more, NULL);
    }
}

/* Wakes everyone a batch of ended leases concerns. */
static void woke_after_expiry(struct queue *q, int n)
{
    if (n <= 0)
        return;
    waitlist_wake(q->events, NULL);
    waitlist_wake(q->claims, NULL);
}

/* Ends the leases that ran out, after the extension a full disk calls for
 * (see the top of the file); returns how many ended. */
static int expire_leases(struct queue *q)
{
    struct ended e = {0};
    int64_t now_ms = clock_now_ms();
    long long refused = atomic_load(&q->beat_refused_ms);
    int n = 0, rc = 0;

    if (refused > 0 && now_ms - refused < q->o.lease_ms)
        rc = store_job_lease_grace(q->store, "", now_ms + q->o.lease_ms);
    if (rc == 0) {
        rc = store_job_expire(q->store, now_ms, NULL, "lease expired",
                              note_ended, &e, &n);
        log_ended(&e, rc, "lease_ended");
    }
    /* once per spell, not every tick: the 507s tell the rest */
    if (rc != 0 && !q->expiry_failing)
        log_kv(LOG_ERROR, "lease_expiry_failed", "error", store_strerror(rc),
               NULL);
    else if (rc == 0 && q->expiry_failing)
        log_msg(LOG_INFO, "lease_expiry_resumed", "the store takes writes");
    q->expiry_failing = rc != 0;
    return rc == 0 ? n : 0;
}

int queue_tick(struct queue *q)
{
    int n, over = 0;
    int64_t queued;
    double now = clock_mono_s();

    n = expire_leases(q);
    woke_after_expiry(q, n);
    /* the time limit in whole seconds: a check a second is enough */
    if (q->o.time_limit_s > 0 && now >= q->next_limit_s) {
        struct ended e = {0};
        int rc;

        q->next_limit_s = now + 1.0;
        rc = store_job_time_limit(q->store, clock_now_ms(), q->o.time_limit_s,
                                  note_ended, &e, &over);
        /* logged after the commit, as the leases' ends */
        log_ended(&e, rc, "time_limit");
        if (rc == 0 && over > 0)
            waitlist_wake(q->events, NULL);
    }
    /* counting the queue costs a scan of it: only for the limit */
    if (q->o.max_queued > 0 && store_job_queued(q->store, &queued) == 0)
        atomic_store(&q->queued, queued);
    waitlist_expire(q->claims, now);
    waitlist_expire(q->events, now);
    return n;
}

/* Remembers that worker died now. */
static void note_gone(struct queue *q, const char *worker)
{
    int k, slot = 0;

    pthread_mutex_lock(&q->rmu);
    for (k = 0; k < QUEUE_GONE; k++) {
        if (!strcmp(q->gone[k].worker, worker)) {
            slot = k;
            break;
        }
        if (q->gone[k].at_s < q->gone[slot].at_s)
            slot = k;
    }
    snprintf(q->gone[slot].worker, sizeof(q->gone[slot].worker), "%s", worker);
    q->gone[slot].at_s = clock_mono_s();
    pthread_mutex_unlock(&q->rmu);
}

int queue_claim_stale(struct queue *q, const char *worker, double since_s)
{
    int k, stale = 0;

    pthread_mutex_lock(&q->rmu);
    for (k = 0; k < QUEUE_GONE && !stale; k++)
        stale =
            q->gone[k].at_s >= since_s && !strcmp(q->gone[k].worker, worker);
    pthread_mutex_unlock(&q->rmu);
    return stale;
}

int queue_worker_gone(struct queue *q, const char *worker)
{
    struct ended e = {0};
    int n = 0, rc;

    note_gone(q, worker);
    rc = store_job_expire(q->store, clock_now_ms(), worker,
                          "worker process died", note_ended, &e, &n);
    log_ended(&e, rc, "lease_ended");
    woke_after_expiry(q, rc == 0 ? n : 0);
    return rc;
}

int queue_hand_back(struct queue *q, const char *worker_glob)
{
    int n = 0,
        rc = store_job_release(q->store, worker_glob, clock_now_ms(), &n);

    if (n > 0)
        log_kv(LOG_INFO, "leases_handed_back", "worker", worker_glob, NULL);
    woke_after_expiry(q, n);
    return rc;
}

int queue_recover(struct queue *q, const char *local_glob)
{
    struct ended e = {0};
    int n = 0, rc;
    int64_t now = clock_now_ms();

    rc = store_job_expire(q->store, now, local_glob,
                          "daemon restarted while it ran", note_ended, &e, &n);
    log_ended(&e, rc, "lease_ended");
    if (rc == 0)
        rc = store_job_lease_grace(q->store, local_glob, now + q->o.lease_ms);
    woke_after_expiry(q, n);
    return rc;
}
