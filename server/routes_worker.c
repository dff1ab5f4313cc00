/*
 * routes_worker.c: the worker protocol (see api/worker_json.h): claim a
 * job, heartbeat with progress, upload the outcome.
 *
 * A claim that finds no job waits up to its wait_s for one, parked on the
 * claims waitlist, so idle workers cost neither a thread nor a poll loop;
 * it answers 204 when the wait ends empty. Local workers (the daemon's
 * own token) must be named "local-*", its Slurm workers (their own
 * in-memory token) "slurm-*", and other workers neither, because at
 * start-up and when a worker's process or Slurm job ends the daemon
 * ends the leases of its own workers without waiting for them to run
 * out.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/worker_json.h"
#include "clock.h"
#include "queue.h"
#include "routes.h"
#include "service.h"
#include "store.h"
#include "waitlist.h"

/* The daemon's own workers: the principal of their token and the names
 * they must use. */
static const struct {
    const char *principal, *prefix;
} own[] = {{"local", "local-"}, {"slurm", "slurm-"}};
#define N_OWN (sizeof(own) / sizeof(own[0]))

/* NULL if a worker of principal who may be named name, else why not. */
static const char *name_refused(const char *who, const char *name)
{
    size_t k;

    for (k = 0; k < N_OWN; k++) {
        int mine = !strcmp(who, own[k].principal);
        int named = !strncmp(name, own[k].prefix, strlen(own[k].prefix));

        if (mine && !named)
            return k == 0 ? "local workers are named local-*"
                          : "Slurm workers are named slurm-*";
        if (!mine && named)
            return k == 0 ? "the names local-* are the daemon's own "
                            "workers'"
                          : "the names slurm-* are the daemon's own Slurm "
                            "workers'";
    }
    return NULL;
}

struct claim_wait {
    struct waitlist_entry wait;
    struct worker_claim c;
    double started_s, deadline_s;
};

static void send_fields(struct http_req *r, int rc, const struct api_errors *e)
{
    if (rc == API_ENOMEM)
        http_send_problem(r, PROBLEM_INTERNAL, "out of memory");
    else
        http_send_problem_errors(
            r, e->syntax ? PROBLEM_MALFORMED_JSON : PROBLEM_INVALID, NULL, e,
            0);
}

/* A 422 naming the one field at pointer that is wrong, so that a worker
 * sees which, as for the parser's errors (docs/service.md, "Errors"). */
static void send_field(struct http_req *r, const char *pointer,
                       const char *detail)
{
    struct api_errors e;

    memset(&e, 0, sizeof(e));
    e.n = 1;
    snprintf(e.e[0].pointer, sizeof(e.e[0].pointer), "%s", pointer);
    snprintf(e.e[0].detail, sizeof(e.e[0].detail), "%s", detail);
    http_send_problem_errors(r, PROBLEM_INVALID, detail, &e, 0);
}

/* Reads the claim on the first call; NULL (error sent) if it is bad. */
static struct claim_wait *claim_state(struct http_req *r)
{
    struct claim_wait *cw = http_state(r);
    struct api_errors e;
    const char *body;
    size_t len;
    const char *refused;
    int rc;

    if (cw)
        return cw;
    cw = calloc(1, sizeof(*cw));
    if (!cw) {
        http_send_problem(r, PROBLEM_INTERNAL, "out of memory");
        return NULL;
    }
    body = http_body(r, &len);
    rc = worker_json_claim_parse(body, len, &cw->c, &e);
    if (rc != API_OK) {
        free(cw);
        send_fields(r, rc, &e);
        return NULL;
    }
    refused = name_refused(http_who(r)->id, cw->c.worker);
    if (refused) {
        free(cw);
        send_field(r, "/worker", refused);
        return NULL;
    }
    cw->started_s = clock_mono_s();
    cw->deadline_s = cw->started_s + cw->c.wait_s;
    cw->wait.conn = http_connection(r);
    http_set_state(r, cw, free);
    return cw;
}

void routes_worker_claim(struct http_req *r)
{
    struct service *svc = http_service(r);
    struct claim_wait *cw = claim_state(r);
    const struct queue_options *qo = queue_options(svc->queue);
    struct job_record j;
    char *case_json = NULL;
    uint64_t seq;
    int rc;

    if (!cw)
        return;
    for (;;) {
        seq = waitlist_seq(svc->claims);
        if (atomic_load(&svc->draining))
            break;
        /* its worker died while it was parked: nobody would run the job */
        if (queue_claim_stale(svc->queue, cw->c.worker, cw->started_s))
            break;
        rc = queue_claim(svc->queue, cw->c.worker, &j, &case_json);
        if (rc == STORE_OK) {
            http_send_json(r, 200,
                           worker_json_assignment_encode(&j, case_json,
                                                         qo->lease_ms / 1000,
                                                         qo->heartbeat_ms),
                           NULL);
            free(case_json);
            return;
        }
        if (rc != STORE_ENOTFOUND) {
            http_send_store_error(r, rc, "claim");
            return;
        }
        if (clock_mono_s() >= cw->deadline_s)
            break;
        cw->wait.deadline_s = cw->deadline_s;
        if (waitlist_park(svc->claims, &cw->wait, seq))
            return; /* called again when a job comes or the wait ends */
    }
    http_send(r, 204, NULL, NULL, 0, NULL);
}

static void send_lease_error(struct http_req *r, int rc,
                             const struct job_record *j)
{
    if (rc == STORE_ECONFLICT)
        http_send_problem(r, PROBLEM_LEASE_LOST,
                          "the lease on job %s is not yours any more (the "
                          "job is %s, attempt %d)",
                          j->id, job_json_state_name(j->state), j->attempt);
    else if (rc == STORE_ENOTFOUND)
        http_send_problem(r, PROBLEM_NOT_FOUND, "no job %s", http_param(r, 0));
    else
        http_send_store_error(r, rc, "worker update");
}

void routes_worker_heartbeat(struct http_req *r)
{
    struct service *svc = http_service(r);
    struct job_progress p;
    struct job_record j;
    struct api_errors e;
    char lease[WORKER_LEASE_SIZE];
    const char *body;
    size_t len;
    int rc;

    body = http_body(r, &len);
    rc = worker_json_beat_parse(body, len, lease, &p, &e);
    if (rc != API_OK) {
        send_fields(r, rc, &e);
        return;
    }
    rc = queue_heartbeat(svc->queue, http_param(r, 0), lease, &p, &j);
    if (rc != STORE_OK) {
        send_lease_error(r, rc, &j);
        return;
    }
    http_send_json(r, 200, worker_json_beat_reply_encode(&j), NULL);
}

void routes_worker_result(struct http_req *r)
{
    struct service *svc = http_service(r);
    struct worker_result res;
    struct job_record j;
    struct api_errors e;
    const char *body;
    size_t len;
    int rc;

    body = http_body(r, &len);
    rc = worker_json_result_parse(body, len, &res, &e);
    if (rc != API_OK) {
        worker_json_result_free(&res);
        send_fields(r, rc, &e);
        return;
    }
    rc = queue_finish(svc->queue, http_param(r, 0), &res, &j);
    worker_json_result_free(&res);
    if (rc == STORE_ECONSTRAINT) {
        /* the whole body: which list repeats it the store does not say */
        send_field(r, "", "the result repeats a series or field name");
        return;
    }
    if (rc != STORE_OK) {
        send_lease_error(r, rc, &j);
        return;
    }
    http_send_json(r, 200, job_json_encode(&j, NULL), NULL);
}
