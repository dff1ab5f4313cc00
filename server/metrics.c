/*
 * metrics.c: atomic counters and their Prometheus exposition (see
 * metrics.h).
 *
 * Invariant: a counter is only ever incremented; histograms keep
 * per-bucket counts and are summed into cumulative "le" buckets when
 * rendered, so an observation touches one bucket, the sum and the count.
 */
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "buf.h"
#include "metrics.h"

/* The statuses the API answers with; anything else is counted as
 * "other". */
static const int statuses[] = {200, 201, 202, 204, 304, 400, 401, 403,
                               404, 405, 406, 409, 412, 413, 414, 415,
                               422, 428, 429, 500, 501, 503, 507};
#define NSTATUS (int)(sizeof(statuses) / sizeof(statuses[0]))

static const double http_bounds[] = {0.0005, 0.001, 0.0025, 0.005, 0.01,
                                     0.025,  0.05,  0.1,    0.5,   1.0};
#define NHTTP (int)(sizeof(http_bounds) / sizeof(http_bounds[0]))

static const double solve_bounds[] = {0.01, 0.1,  0.5,   1.0,   5.0,   10.0,
                                      30.0, 60.0, 300.0, 900.0, 3600.0};
#define NSOLVE (int)(sizeof(solve_bounds) / sizeof(solve_bounds[0]))

struct histogram {
    atomic_uint_fast64_t bucket[16]; /* per bound, then +Inf */
    atomic_uint_fast64_t count;
    atomic_uint_fast64_t sum_us; /* microseconds */
};

struct metrics {
    int n_routes;
    const char *const *labels;
    atomic_uint_fast64_t *requests; /* (n_routes + 1) x (NSTATUS + 1) */
    struct histogram http, solve;
    atomic_int workers_running, worker_restarts;
    struct slurm_counts {
        atomic_int shown, pending, running;
        atomic_uint_fast64_t submitted, submit_failures;
        atomic_uint_fast64_t ended[METRICS_SLURM_NENDS];
    } slurm;
};

static const char *const slurm_end_names[METRICS_SLURM_NENDS] = {
    "completed",     "failed",    "cancelled", "timeout", "node_fail",
    "out_of_memory", "preempted", "gone",      "other"};

int metrics_create(int n_routes, const char *const *labels,
                   struct metrics **out)
{
    struct metrics *m = calloc(1, sizeof(*m));

    *out = NULL;
    if (!m)
        return -1;
    m->requests =
        calloc((size_t)(n_routes + 1) * (NSTATUS + 1), sizeof(*m->requests));
    if (!m->requests) {
        free(m);
        return -1;
    }
    m->n_routes = n_routes;
    m->labels = labels;
    *out = m;
    return 0;
}

void metrics_destroy(struct metrics *m)
{
    if (!m)
        return;
    free(m->requests);
    free(m);
}

static void observe(struct histogram *h, const double *bounds, int nb,
                    double seconds)
{
    int k = 0;

    while (k < nb && seconds > bounds[k])
        k++;
    atomic_fetch_add(&h->bucket[k], 1);
    atomic_fetch_add(&h->count, 1);
    atomic_fetch_add(&h->sum_us, (uint_fast64_t)(seconds * 1e6 + 0.5));
}

void metrics_http(struct metrics *m, int route, int status, double seconds)
{
    int s = 0;

    if (route < 0 || route >= m->n_routes)
        route = m->n_routes;
    while (s < NSTATUS && statuses[s] != status)
        s++;
    atomic_fetch_add(&m->requests[route * (NSTATUS + 1) + s], 1);
    observe(&m->http, http_bounds, NHTTP, seconds);
}

void metrics_solve(struct metrics *m, double seconds)
{
    observe(&m->solve, solve_bounds, NSOLVE, seconds < 0 ? 0 : seconds);
}

void metrics_workers(struct metrics *m, int running, int restarts)
{
    atomic_store(&m->workers_running, running);
    atomic_store(&m->worker_restarts, restarts);
}

const char *metrics_slurm_end_name(enum metrics_slurm_end why)
{
    return why >= 0 && why < METRICS_SLURM_NENDS ? slurm_end_names[why]
                                                 : "other";
}

void metrics_slurm_workers(struct metrics *m, int pending, int running)
{
    atomic_store(&m->slurm.pending, pending);
    atomic_store(&m->slurm.running, running);
    atomic_store(&m->slurm.shown, 1);
}

void metrics_slurm_submitted(struct metrics *m, int n)
{
    if (n > 0)
        atomic_fetch_add(&m->slurm.submitted, (uint_fast64_t)n);
    else
        atomic_fetch_add(&m->slurm.submit_failures, 1);
}

void metrics_slurm_ended(struct metrics *m, enum metrics_slurm_end why)
{
    if (why < 0 || why >= METRICS_SLURM_NENDS)
        why = METRICS_SLURM_OTHER;
    atomic_fetch_add(&m->slurm.ended[why], 1);
}

static int render_slurm(struct metrics *m, struct buf *b)
{
    struct slurm_counts *c = &m->slurm;
    int k, rc;

    if (!atomic_load(&c->shown))
        return 0;
    rc = buf_printf(
        b,
        "# HELP swashgap_slurm_workers Slurm workers by state.\n"
        "# TYPE swashgap_slurm_workers gauge\n"
        "swashgap_slurm_workers{state=\"pending\"} %d\n"
        "swashgap_slurm_workers{state=\"running\"} %d\n"
        "# HELP swashgap_slurm_workers_submitted_total Slurm workers "
        "submitted.\n# TYPE swashgap_slurm_workers_submitted_total counter\n"
        "swashgap_slurm_workers_submitted_total %llu\n"
        "# HELP swashgap_slurm_submit_failures_total sbatch runs that "
        "failed.\n# TYPE swashgap_slurm_submit_failures_total counter\n"
        "swashgap_slurm_submit_failures_total %llu\n"
        "# HELP swashgap_slurm_workers_ended_total Slurm workers whose "
        "job ended, by cause.\n"
        "# TYPE swashgap_slurm_workers_ended_total counter\n",
        atomic_load(&c->pending), atomic_load(&c->running),
        (unsigned long long)atomic_load(&c->submitted),
        (unsigned long long)atomic_load(&c->submit_failures));
    for (k = 0; k < METRICS_SLURM_NENDS && rc == 0; k++)
        rc = buf_printf(b,
                        "swashgap_slurm_workers_ended_total{cause=\"%s\"} "
                        "%llu\n",
                        slurm_end_names[k],
                        (unsigned long long)atomic_load(&c->ended[k]));
    return rc;
}

static int render_histogram(struct buf *b, const char *name, const char *help,
                            struct histogram *h, const double *bounds, int nb)
{
    uint_fast64_t cum = 0;
    int k, rc;

    rc = buf_printf(b, "# HELP %s %s\n# TYPE %s histogram\n", name, help, name);
    for (k = 0; k <= nb && rc == 0; k++) {
        cum += atomic_load(&h->bucket[k]);
        if (k < nb)
            rc = buf_printf(b, "%s_bucket{le=\"%g\"} %llu\n", name, bounds[k],
                            (unsigned long long)cum);
        else
            rc = buf_printf(b, "%s_bucket{le=\"+Inf\"} %llu\n", name,
                            (unsigned long long)cum);
    }
    if (rc == 0)
        rc = buf_printf(b, "%s_sum %.6f\n%s_count %llu\n", name,
                        1e-6 * (double)atomic_load(&h->sum_us), name,
                        (unsigned long long)atomic_load(&h->count));
    return rc;
}

static int render_requests(struct metrics *m, struct buf *b)
{
    int r, s, rc;

    rc = buf_printf(b, "# HELP swashgap_http_requests_total HTTP requests "
                       "by route and status.\n"
                       "# TYPE swashgap_http_requests_total counter\n");
    for (r = 0; r <= m->n_routes && rc == 0; r++) {
        const char *label = r < m->n_routes ? m->labels[r] : "unmatched";

        for (s = 0; s <= NSTATUS && rc == 0; s++) {
            uint_fast64_t v = atomic_load(&m->requests[r * (NSTATUS + 1) + s]);
            char st[8];

            if (!v)
                continue;
            if (s < NSTATUS)
                snprintf(st, sizeof(st), "%d", statuses[s]);
            else
                snprintf(st, sizeof(st), "other");
            rc = buf_printf(b,
                            "swashgap_http_requests_total{route=\"%s\","
                            "status=\"%s\"} %llu\n",
                            label, st, (unsigned long long)v);
        }
    }
    return rc;
}

int metrics_render(struct metrics *m, const int64_t jobs[JOB_NSTATES],
                   struct buf *b)
{
    int k, rc;

    rc = buf_printf(b, "# HELP swashgap_jobs Jobs in the store by state.\n"
                       "# TYPE swashgap_jobs gauge\n");
    for (k = 0; k < JOB_NSTATES && rc == 0; k++)
        rc = buf_printf(b, "swashgap_jobs{state=\"%s\"} %lld\n",
                        job_json_state_name((enum job_state)k),
                        (long long)jobs[k]);
    if (rc == 0)
        rc = buf_printf(b,
                        "# HELP swashgap_queue_depth Jobs waiting for a "
                        "worker.\n# TYPE swashgap_queue_depth gauge\n"
                        "swashgap_queue_depth %lld\n"
                        "# HELP swashgap_workers_running Local worker "
                        "processes running.\n"
                        "# TYPE swashgap_workers_running gauge\n"
                        "swashgap_workers_running %d\n"
                        "# HELP swashgap_worker_restarts_total Local "
                        "workers restarted after they died.\n"
                        "# TYPE swashgap_worker_restarts_total counter\n"
                        "swashgap_worker_restarts_total %d\n",
                        (long long)jobs[JOB_QUEUED],
                        atomic_load(&m->workers_running),
                        atomic_load(&m->worker_restarts));
    if (rc == 0)
        rc = render_slurm(m, b);
    if (rc == 0)
        rc = render_requests(m, b);
    if (rc == 0)
        rc = render_histogram(b, "swashgap_http_request_duration_seconds",
                              "Time from request to response.", &m->http,
                              http_bounds, NHTTP);
    if (rc == 0)
        rc = render_histogram(b, "swashgap_solve_duration_seconds",
                              "Time from a job's start to its end, for "
                              "jobs that succeeded or failed.",
                              &m->solve, solve_bounds, NSOLVE);
    return rc == 0 ? 0 : -1;
}
