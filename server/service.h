/*
 * service.h: what the daemon's route handlers share: the store, the
 * queue, auth, metrics and the waitlists, plus the few settings handlers
 * read. cmd_serve.c builds it before the HTTP daemon starts and tears it
 * down after the daemon stopped; handlers only read the pointers.
 */
#ifndef SWASHGAP_SERVICE_H
#define SWASHGAP_SERVICE_H

#include <stdatomic.h>
#include <stddef.h>

struct store;
struct auth;
struct queue;
struct metrics;
struct waitlist;

struct service {
    struct store *store;
    struct auth *auth;
    struct queue *queue;
    struct metrics *metrics;
    struct waitlist *claims; /* parked POST /v1/worker/claim */
    struct waitlist *events; /* parked GET /v1/jobs/{id}/events */
    int sse_keepalive_ms;    /* comment line on an idle event stream */
    int max_study_points;    /* points a study may have */
    double max_case_seconds; /* refuse cases estimated to cost more
                                (case_validate_limited()); 0: no bound */
    atomic_int draining;     /* 1 once shutdown began: no new jobs */
};

#endif
