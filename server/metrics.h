/*
 * metrics.h: the daemon's counters, shown by GET /v1/metrics in the
 * Prometheus text format (version 0.0.4).
 *
 * In memory, counted with atomics so that request threads never wait on
 * each other: HTTP requests by route and status, request durations, and
 * solve durations. Jobs by state and the queue depth are read from the
 * store when the metrics are rendered, so they survive a restart; the
 * counters here start from zero with each daemon, as Prometheus expects.
 * Thread-safe.
 */
#ifndef SWASHGAP_METRICS_H
#define SWASHGAP_METRICS_H

#include <stdint.h>

#include "api/job_json.h"

struct metrics;
struct buf;

/* n_routes route labels (borrowed, e.g. "GET /v1/jobs/{id}"); requests
 * that match no route are counted under "unmatched". Returns 0 or -1. */
int metrics_create(int n_routes, const char *const *labels,
                   struct metrics **out);
void metrics_destroy(struct metrics *m);

/* One request: route index (-1 for none), status, duration. */
void metrics_http(struct metrics *m, int route, int status, double seconds);

/* One finished solve (succeeded or failed) and how long it ran. */
void metrics_solve(struct metrics *m, double seconds);

/* Local worker processes running now, and restarts so far. */
void metrics_workers(struct metrics *m, int running, int restarts);

/* Why a Slurm worker's job ended: the final states squeue shows, gone
 * (it left squeue without one), other (a final state not listed). */
enum metrics_slurm_end {
    METRICS_SLURM_COMPLETED,
    METRICS_SLURM_FAILED,
    METRICS_SLURM_CANCELLED,
    METRICS_SLURM_TIMEOUT,
    METRICS_SLURM_NODE_FAIL,
    METRICS_SLURM_OUT_OF_MEMORY,
    METRICS_SLURM_PREEMPTED,
    METRICS_SLURM_GONE,
    METRICS_SLURM_OTHER,
    METRICS_SLURM_NENDS
};

/* The label of an end ("completed", "node_fail", ...). */
const char *metrics_slurm_end_name(enum metrics_slurm_end why);

/* The Slurm executor's workers now: pending (submitted, not started)
 * and running (holding an allocation). Its counters are shown once this
 * was called. */
void metrics_slurm_workers(struct metrics *m, int pending, int running);

/* n workers submitted (one sbatch), or one sbatch that failed (n 0). */
void metrics_slurm_submitted(struct metrics *m, int n);

/* One Slurm worker's job ended. */
void metrics_slurm_ended(struct metrics *m, enum metrics_slurm_end why);

/* Appends the whole exposition to b, with jobs[state] as counted in the
 * store. Returns 0 or -1 (buffer full or out of memory). */
int metrics_render(struct metrics *m, const int64_t jobs[JOB_NSTATES],
                   struct buf *b);

#endif
