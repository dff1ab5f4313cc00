/*
 * routes.h: the handlers of http.c's route table, one file per group:
 * routes_jobs.c (jobs and their results), sse.c (the events of a job or
 * a study), routes_studies.c (studies and their results),
 * routes_designs.c, routes_design_views.c (a design's jobs, studies and
 * the diff of two revisions), routes_matrices.c (influence matrices),
 * routes_worker.c (the worker protocol), routes_meta.c
 * (health, metrics, the OpenAPI document), routes_web.c (the results page
 * and its files). Each is an http_handler_fn: it
 * runs on a daemon thread once the request is complete and checked
 * against the route's limits and rights (see http.h).
 */
#ifndef SWASHGAP_ROUTES_H
#define SWASHGAP_ROUTES_H

#include "api/case.h"
#include "http.h"

void routes_jobs_submit(struct http_req *r);
void routes_jobs_list(struct http_req *r);
void routes_jobs_get(struct http_req *r);
void routes_jobs_cancel(struct http_req *r);
void routes_jobs_cancel_many(struct http_req *r);
void routes_jobs_keep(struct http_req *r);
void routes_jobs_result(struct http_req *r);
void routes_jobs_series(struct http_req *r);
void routes_jobs_fields(struct http_req *r);
void routes_jobs_field(struct http_req *r);
void routes_jobs_partial(struct http_req *r);

void sse_events(struct http_req *r);
void sse_study_events(struct http_req *r);

void routes_studies_submit(struct http_req *r);
void routes_studies_list(struct http_req *r);
void routes_studies_get(struct http_req *r);
void routes_studies_cancel(struct http_req *r);
void routes_studies_results(struct http_req *r);

void routes_designs_create(struct http_req *r);
void routes_designs_list(struct http_req *r);
void routes_designs_get(struct http_req *r);
void routes_designs_update(struct http_req *r);
void routes_designs_delete(struct http_req *r);
void routes_designs_jobs(struct http_req *r);
void routes_designs_studies(struct http_req *r);
void routes_designs_diff(struct http_req *r);

void routes_matrices_put(struct http_req *r);
void routes_matrices_get(struct http_req *r);

void routes_worker_claim(struct http_req *r);
void routes_worker_heartbeat(struct http_req *r);
void routes_worker_result(struct http_req *r);

void routes_meta_health(struct http_req *r);
void routes_meta_metrics(struct http_req *r);
void routes_meta_openapi(struct http_req *r);

void routes_web_index(struct http_req *r);
void routes_web_file(struct http_req *r);
void routes_web_vendor(struct http_req *r);
void routes_web_example(struct http_req *r);

/* ---- what the route files share (routes_jobs.c) ---- */

struct api_errors;
struct job_submit;

/* Sends a case or submission error: syntax as 400, fields as 422 with
 * detail what; API_ENOMEM as 500, API_EUNAVAILABLE (an influence matrix
 * could not be read) as 503. */
void routes__send_invalid(struct http_req *r, int rc,
                          const struct api_errors *e, const char *what);

/* The Idempotency-Key header into *key (NULL if absent); -1 (400 sent)
 * if it is not 1..128 visible ASCII characters. */
int routes__idempotency_key(struct http_req *r, const char **key);

/* The case a submission names: the body itself, or the body with the
 * machine of the design revision it names (*owned then holds it); an
 * unknown design is a 422 at prefix + "/design". Returns 0, or -1 with
 * the error sent. */
int routes__resolve_case(struct http_req *r, const char *prefix,
                         struct job_submit *sub, const char *body, size_t len,
                         const char **text, size_t *tlen, char **owned);

/* Admission of a submission that queues n jobs: -1 with 503 (the queue
 * has no room) or 429 (the token's rate) sent, both with Retry-After. */
int routes__admit(struct http_req *r, long long n);

/* Whether the request may cancel or delete what owner made: its own
 * token's, or an admin's (with auth off, anyone's). -1 with a 403 naming
 * what (e.g. "job j_...") and its owner sent. */
int routes__may_change(struct http_req *r, const char *owner, const char *what);

/* The influence-matrix resolver of a submission's validation
 * (case_limits.matrix; routes_matrices.c): reads the matrices a case
 * names from the store, keeping the last two read for the request's life
 * (the points of a study name the same: a block's and a slipper's). */
#define ROUTES_MATRICES_KEPT 2
struct routes_matrices {
    struct service *svc;
    struct routes_matrix_kept {
        char sha256[CASE_SHA256_HEX + 1];
        void *data;
        size_t len;
    } kept[ROUTES_MATRICES_KEPT];
    int next; /* the place the next one read goes to */
};

/* Points lim's resolver at m; routes__matrices_free() frees what it
 * kept. */
void routes__matrices_init(struct routes_matrices *m, struct http_req *r,
                           struct case_limits *lim);
void routes__matrices_free(struct routes_matrices *m);

/* The lists of jobs and studies (their query's filters and page), of
 * design's only if design is not NULL. */
void routes__jobs_list(struct http_req *r, const char *design);
void routes__studies_list(struct http_req *r, const char *design);

/* The owner= filter of a list: NULL (absent), the caller's own id for
 * "me", or the value. */
const char *routes__owner_filter(struct http_req *r);

#endif
