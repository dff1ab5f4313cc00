/*
 * worker.c: the worker loop: claim a job over HTTP, run it through
 * run_case() while a second thread heartbeats its progress, upload the
 * outcome (see worker.h).
 *
 * Threads: the main thread claims, solves and uploads; the heartbeat
 * thread, alive during one solve, owns its own HTTP handle and shares
 * only struct beat with the solver's progress hook. The hook never
 * blocks on the network: it copies the progress under a mutex and
 * returns the stop flag, which the heartbeat thread sets when the daemon
 * answers "cancel", when the lease is lost, or on SIGTERM.
 * Invariant: an outcome is uploaded at most once per claim; a worker that
 * lost its lease uploads nothing, since the job is someone else's.
 */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "api/case_matrix.h"
#include "api/case_model.h"
#include "api/run.h"
#include "api/worker_json.h"
#include "client.h"
#include "clock.h"
#include "digest.h"
#include "log.h"
#include "worker.h"

#define CLAIM_SLACK_MS    15000 /* beyond wait_s, for a claim's answer */
#define UPLOAD_TIMEOUT_MS 300000
#define UPLOAD_GIVE_UP_S  3600.0 /* retrying an upload, lease kept */
#define HARD_STOP_GRACE_S 0.6    /* a solve that ignores its stop flag */
#define MATRIX_TRIES      4      /* fetching an influence matrix */
#define MATRIX_TIMEOUT_MS 600000

enum stop_reason { STOP_NONE, STOP_CANCEL, STOP_LOST, STOP_SIGNAL };

struct beat {
    pthread_mutex_t mu;
    pthread_cond_t cv;
    struct job_progress p; /* the latest progress, under mu */
    int done;              /* the upload is over, under mu */
    atomic_int solved;     /* the solve returned: nothing to stop */
    atomic_int stop;       /* what the hook returns */
    atomic_int why;        /* enum stop_reason */
    double stop_at_s;
    struct client *c; /* the heartbeat thread's own */
    const struct worker_assignment *a;
    volatile sig_atomic_t *sig;
};

static void sleep_s(double s)
{
    struct timespec ts;

    ts.tv_sec = (time_t)s;
    ts.tv_nsec = (long)((s - (double)ts.tv_sec) * 1e9);
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR)
        ;
}

/* A client of the daemon, through its Unix socket if there is one. */
static struct client *worker_client(const struct worker_options *o,
                                    volatile sig_atomic_t *abort)
{
    struct client *c = client_create(o->server, o->token, abort);

    if (c && o->socket && client_set_unix_socket(c, o->socket) != 0) {
        client_destroy(c);
        return NULL;
    }
    return c;
}

static int hook(void *ctx, double fraction, const char *stage)
{
    struct beat *b = ctx;

    pthread_mutex_lock(&b->mu);
    b->p.fraction = fraction < 0 ? 0 : fraction > 1 ? 1 : fraction;
    snprintf(b->p.stage, sizeof(b->p.stage), "%s", stage ? stage : "");
    worker_json_stage_parse(b->p.stage, &b->p.revolution,
                            &b->p.shaft_angle_deg);
    pthread_mutex_unlock(&b->mu);
    if (*b->sig && !atomic_load(&b->stop)) {
        atomic_store(&b->why, STOP_SIGNAL);
        atomic_store(&b->stop, 1);
    }
    return atomic_load(&b->stop);
}

static void request_stop(struct beat *b, enum stop_reason why)
{
    if (atomic_load(&b->stop))
        return;
    atomic_store(&b->why, why);
    b->stop_at_s = clock_mono_s();
    atomic_store(&b->stop, 1);
}

/* Uploads an outcome that carries no arrays (cancelled, released). */
static int upload_simple(struct client *c, const struct worker_assignment *a,
                         enum worker_outcome oc)
{
    char path[96], *body = worker_json_result_encode(a->lease, oc, NULL, NULL);
    struct client_request q = {.method = "PUT", .path = path};
    struct client_response resp;
    int rc;

    if (!body)
        return -1;
    snprintf(path, sizeof(path), "/v1/worker/jobs/%s/result", a->job_id);
    q.body = body;
    q.len = strlen(body);
    q.timeout_ms = 10000;
    rc = client_do(c, &q, &resp);
    rc = rc == 0 && resp.status == 200 ? 0 : -1;
    client_response_free(&resp);
    free(body);
    return rc;
}

/* One heartbeat; sets the stop flag from the answer. */
static void heartbeat(struct beat *b)
{
    struct job_progress p;
    char path[96], *body;
    struct client_request q = {.method = "POST", .path = path};
    struct client_response resp;
    int cancel = 0;

    pthread_mutex_lock(&b->mu);
    p = b->p;
    pthread_mutex_unlock(&b->mu);
    body = worker_json_beat_encode(b->a->lease, &p);
    if (!body)
        return;
    snprintf(path, sizeof(path), "/v1/worker/jobs/%s/heartbeat", b->a->job_id);
    q.body = body;
    q.len = strlen(body);
    q.timeout_ms = 10000;
    if (client_do(b->c, &q, &resp) != 0) {
        log_kv(LOG_WARN, "heartbeat_failed", "job", b->a->job_id, "error",
               resp.error, NULL);
    } else if (resp.status == 200 &&
               worker_json_beat_reply_parse(resp.body.data, resp.body.len,
                                            &cancel) == API_OK) {
        if (cancel)
            request_stop(b, STOP_CANCEL);
    } else if (resp.status == 409 || resp.status == 404) {
        log_kv(LOG_WARN, "lease_lost", "job", b->a->job_id, NULL);
        request_stop(b, STOP_LOST);
    }
    client_response_free(&resp);
    free(body);
}

/* A solve that does not return soon after its stop flag is abandoned:
 * the outcome the flag asked for is uploaded from here and the process
 * ends (a local worker is restarted by its daemon). */
static void hard_stop_if_stuck(struct beat *b)
{
    int why = atomic_load(&b->why);

    if (!atomic_load(&b->stop) ||
        clock_mono_s() - b->stop_at_s < HARD_STOP_GRACE_S)
        return;
    log_kv(LOG_WARN, "solve_abandoned", "job", b->a->job_id, NULL);
    if (why == STOP_CANCEL)
        upload_simple(b->c, b->a, WORKER_CANCELLED);
    else if (why == STOP_SIGNAL)
        upload_simple(b->c, b->a, WORKER_RELEASED);
    _exit(0);
}

static void *beat_main(void *arg)
{
    struct beat *b = arg;
    struct timespec until;
    double period = 1e-3 * (b->a->heartbeat_ms > 0 ? b->a->heartbeat_ms : 1000);
    double now, next = clock_mono_s() + period;

    pthread_mutex_lock(&b->mu);
    while (!b->done) {
        clock_gettime(CLOCK_REALTIME, &until);
        until.tv_nsec += 50 * 1000000L; /* look at the flags every 50 ms */
        if (until.tv_nsec >= 1000000000L) {
            until.tv_sec++;
            until.tv_nsec -= 1000000000L;
        }
        pthread_cond_timedwait(&b->cv, &b->mu, &until);
        if (b->done)
            break;
        pthread_mutex_unlock(&b->mu);
        if (*b->sig)
            request_stop(b, STOP_SIGNAL);
        now = clock_mono_s();
        if (now >= next) {
            heartbeat(b);
            next = now + period;
        }
        if (!atomic_load(&b->solved))
            hard_stop_if_stuck(b);
        pthread_mutex_lock(&b->mu);
    }
    pthread_mutex_unlock(&b->mu);
    return NULL;
}

/* PUTs the result body, retrying while the daemon cannot take it (it
 * may be restarting, or its disk full: 5xx or no answer) for up to
 * UPLOAD_GIVE_UP_S, heartbeats keeping the lease meanwhile; stops when
 * the lease was lost (b's stop reason). */
static void upload(struct client *c, const struct worker_assignment *a,
                   const char *body, struct beat *b)
{
    char path[96];
    struct client_request q = {.method = "PUT", .path = path};
    struct client_response resp;
    double give_up = clock_mono_s() + UPLOAD_GIVE_UP_S;
    double pause = 0.2;

    snprintf(path, sizeof(path), "/v1/worker/jobs/%s/result", a->job_id);
    q.body = body;
    q.len = strlen(body);
    q.timeout_ms = UPLOAD_TIMEOUT_MS;
    for (;;) {
        int rc = client_do(c, &q, &resp);
        long status = resp.status;

        if (rc == 0 && status >= 200 && status < 500) {
            log_kv(status == 200 ? LOG_INFO : LOG_WARN, "result_uploaded",
                   "job", a->job_id, "answer",
                   status == 200 ? "ok" : resp.body.data, NULL);
            client_response_free(&resp);
            return;
        }
        log_kv(LOG_WARN, "upload_failed", "job", a->job_id, "error",
               rc ? resp.error : resp.body.data, NULL);
        client_response_free(&resp);
        if (clock_mono_s() + pause > give_up ||
            atomic_load(&b->why) == STOP_LOST)
            return;
        sleep_s(pause);
        pause = pause * 2 > 5 ? 5 : pause * 2;
    }
}

/* The upload for what run_case() returned, or NULL if there is nothing to
 * upload (lease lost) or no memory. */
static char *outcome_body(int rc, const struct worker_assignment *a,
                          const struct run_output *out,
                          const struct run_error *err, int why)
{
    struct run_error e = *err;

    if (why == STOP_LOST)
        return NULL;
    if (rc == API_OK)
        return worker_json_result_encode(a->lease, WORKER_SUCCEEDED, out, NULL);
    if (rc == API_ESTOPPED)
        return worker_json_result_encode(
            a->lease, why == STOP_CANCEL ? WORKER_CANCELLED : WORKER_RELEASED,
            NULL, NULL);
    if (!e.code)
        e.code = rc == API_ENOMEM ? "no_memory" : "solve_failed";
    return worker_json_result_encode(a->lease, WORKER_FAILED,
                                     out->partial ? out : NULL, &e);
}

/* ---- the influence matrices a case names ------------------------------ */

/* The last matrix fetched, kept for the next job (the points of a study
 * name the same one); a worker keeps one per part (the block's and the
 * slipper's), in the order of case_matrix_part(). */
struct matrix_cache {
    char sha256[DIGEST_SHA256_HEX];
    void *data;
    size_t len;
};

/* Fetches matrix sha256 from the daemon into m (unless it holds it) and
 * checks that its bytes hash to the name. A transport failure or a 5xx
 * is tried again MATRIX_TRIES times. Returns 0, or -1 with err filled
 * (the job then fails with its reason). */
static int fetch_matrix(struct client *c, const char *sha256,
                        struct matrix_cache *m, struct run_error *err)
{
    char path[128], hex[DIGEST_SHA256_HEX];
    struct client_request q = {.method = "GET", .path = path};
    struct client_response resp;
    double pause = 0.5;
    int k, rc = -1;

    snprintf(path, sizeof(path), "/v1/worker/influence-matrices/%s", sha256);
    q.timeout_ms = MATRIX_TIMEOUT_MS;
    for (k = 0; k < MATRIX_TRIES && strcmp(m->sha256, sha256) != 0; k++) {
        if (k > 0)
            sleep_s(pause *= 2);
        rc = client_do(c, &q, &resp);
        if (rc == 0 && resp.status == 200) {
            digest_sha256_hex(resp.body.data, resp.body.len, hex);
            if (strcmp(hex, sha256) != 0) {
                snprintf(err->message, sizeof(err->message),
                         "influence matrix %s: the daemon sent %zu bytes "
                         "whose SHA-256 is %s",
                         sha256, resp.body.len, hex);
                client_response_free(&resp);
                break;
            }
            free(m->data);
            m->len = resp.body.len;
            m->data = buf_take(&resp.body);
            snprintf(m->sha256, sizeof(m->sha256), "%s", m->data ? sha256 : "");
        } else {
            snprintf(err->message, sizeof(err->message),
                     "influence matrix %s: %s %ld", sha256,
                     rc ? resp.error : "the daemon answered", resp.status);
        }
        client_response_free(&resp);
        if (rc == 0 && resp.status != 200 && resp.status < 500)
            break;
    }
    if (strcmp(m->sha256, sha256) != 0) {
        err->code = "matrix_unavailable";
        return -1;
    }
    return 0;
}

/* Fetches every matrix the job's case names into its part's place of mc
 * (CASE_MATRIX_PARTS of them) and points hooks at them. Returns 0, or -1
 * with err filled. */
static int fetch_matrices(struct client *c, const char *case_json,
                          struct matrix_cache *mc, struct run_hooks *hooks,
                          struct run_error *err)
{
    char sha256[DIGEST_SHA256_HEX];
    int k, itf;

    for (k = 0; k < CASE_MATRIX_PARTS; k++) {
        itf = case_matrix_part(k);
        if (!case_matrix_named(case_json, strlen(case_json), itf, sha256,
                               sizeof(sha256)))
            continue;
        if (fetch_matrix(c, sha256, &mc[k], err) != 0)
            return -1;
        if (itf == CASE_SLIPPER) {
            hooks->slipper_matrix = mc[k].data;
            hooks->slipper_matrix_bytes = mc[k].len;
        } else {
            hooks->block_matrix = mc[k].data;
            hooks->block_matrix_bytes = mc[k].len;
        }
    }
    return 0;
}

static void run_job(const struct worker_options *o,
                    const struct worker_assignment *a, struct client *main_c,
                    struct matrix_cache *mc, volatile sig_atomic_t *sig)
{
    struct beat b;
    struct run_hooks hooks = {.progress = hook, .ctx = &b};
    struct run_output out;
    struct run_error err;
    pthread_t th;
    char *body;
    int rc, started;

    memset(&b, 0, sizeof(b));
    memset(&out, 0, sizeof(out));
    memset(&err, 0, sizeof(err));
    pthread_mutex_init(&b.mu, NULL);
    pthread_cond_init(&b.cv, NULL);
    b.p.shaft_angle_deg = NAN;
    b.a = a;
    b.sig = sig;
    b.c = worker_client(o, NULL);
    started = b.c && pthread_create(&th, NULL, beat_main, &b) == 0;
    if (!started)
        log_kv(LOG_WARN, "no_heartbeat_thread", "job", a->job_id, NULL);
    log_kv(LOG_INFO, "job_started", "job", a->job_id, NULL);
    if (fetch_matrices(main_c, a->case_json, mc, &hooks, &err) != 0)
        rc = API_ESOLVE;
    else
        rc = run_case(a->case_json, strlen(a->case_json), &hooks, &out, &err);
    atomic_store(&b.solved, 1);
    log_kv(LOG_INFO, "job_ended", "job", a->job_id, "code",
           err.code ? err.code : "ok", "message", err.message, NULL);
    /* the heartbeats go on while the outcome is uploaded, so that an
     * upload the daemon cannot take yet (restarting, disk full) keeps
     * the lease and the result is not thrown away */
    body = outcome_body(rc, a, &out, &err, atomic_load(&b.why));
    if (body)
        upload(main_c, a, body, &b);
    free(body);
    pthread_mutex_lock(&b.mu);
    b.done = 1;
    pthread_cond_signal(&b.cv);
    pthread_mutex_unlock(&b.mu);
    if (started)
        pthread_join(th, NULL);
    run_output_free(&out);
    client_destroy(b.c);
    pthread_cond_destroy(&b.cv);
    pthread_mutex_destroy(&b.mu);
}

/* One claim on c (which a signal aborts); the job's outcome goes up on
 * up (which it does not). 1 if a job was run, 0 if none came, -2 if the
 * daemon could not be reached, -1 to give up. */
static int claim_once(const struct worker_options *o, int wait_s,
                      struct client *c, struct client *up,
                      struct matrix_cache *mc, volatile sig_atomic_t *sig)
{
    struct worker_claim cl = {.wait_s = wait_s};
    struct client_request q = {.method = "POST", .path = "/v1/worker/claim"};
    struct client_response resp;
    struct worker_assignment a;
    char *body;
    int rc;

    snprintf(cl.worker, sizeof(cl.worker), "%s", o->name);
    body = worker_json_claim_encode(&cl);
    if (!body)
        return 0;
    q.body = body;
    q.len = strlen(body);
    q.timeout_ms = 1000L * wait_s + CLAIM_SLACK_MS;
    rc = client_do(c, &q, &resp);
    free(body);
    if (rc != 0 || resp.status == 204 || resp.status >= 500) {
        if (rc != 0 && !*sig)
            log_kv(LOG_WARN, "claim_failed", "error", resp.error, NULL);
        rc = rc != 0 || resp.status >= 500 ? -2 : 0;
        client_response_free(&resp);
        return rc;
    }
    if (resp.status != 200 ||
        worker_json_assignment_parse(resp.body.data, resp.body.len, &a) !=
            API_OK) {
        log_kv(LOG_ERROR, "claim_refused", "answer", resp.body.data, NULL);
        client_response_free(&resp);
        return -1;
    }
    client_response_free(&resp);
    run_job(o, &a, up, mc, sig);
    free(a.case_json);
    return 1;
}

int worker_run(const struct worker_options *o, volatile sig_atomic_t *sig)
{
    struct client *c = worker_client(o, sig);
    struct client *up = worker_client(o, NULL);
    struct matrix_cache mc[CASE_MATRIX_PARTS];
    double pause = 0.1, busy_s = clock_mono_s(), idle_s;
    int jobs = 0, rc = 0, wait_s, k;

    memset(mc, 0, sizeof(mc));
    if (!c || !up) {
        log_msg(LOG_ERROR, "worker_failed", "out of memory");
        client_destroy(c);
        client_destroy(up);
        return 1;
    }
    log_kv(LOG_INFO, "worker_started", "server", o->server, "name", o->name,
           NULL);
    while (!*sig && (o->max_jobs <= 0 || jobs < o->max_jobs)) {
        /* a claim waits no longer than the idle time left */
        wait_s = o->wait_s;
        if (o->idle_exit_s > 0) {
            idle_s = clock_mono_s() - busy_s;
            if (idle_s >= o->idle_exit_s) {
                log_kv(LOG_INFO, "worker_idle_exit", "name", o->name, NULL);
                break;
            }
            if (o->idle_exit_s - idle_s < wait_s)
                wait_s = (int)ceil(o->idle_exit_s - idle_s);
        }
        rc = claim_once(o, wait_s, c, up, mc, sig);
        if (rc == -1)
            break;
        if (rc == -2) { /* daemon unreachable: back off */
            if (!*sig)
                sleep_s(pause);
            pause = pause * 2 > 5 ? 5 : pause * 2;
            continue;
        }
        pause = 0.1;
        jobs += rc;
        if (rc > 0)
            busy_s = clock_mono_s();
    }
    log_kv(LOG_INFO, "worker_stopped", "name", o->name, NULL);
    for (k = 0; k < CASE_MATRIX_PARTS; k++)
        free(mc[k].data);
    client_destroy(c);
    client_destroy(up);
    return rc == -1 ? 1 : 0;
}
