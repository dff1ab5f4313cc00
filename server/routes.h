/*
 * routes.h: the handlers of http.c's route table, one file per group:
 * routes_jobs.c (jobs and their results), sse.c (a job's events),
 * routes_designs.c, routes_worker.c (the worker protocol), routes_meta.c
 * (health, metrics, the OpenAPI document), routes_web.c (the results page
 * and its files). Each is an http_handler_fn: it
 * runs on a daemon thread once the request is complete and checked
 * against the route's limits and rights (see http.h).
 */
#ifndef SWASHGAP_ROUTES_H
#define SWASHGAP_ROUTES_H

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

void sse_events(struct http_req *r);

void routes_designs_create(struct http_req *r);
void routes_designs_list(struct http_req *r);
void routes_designs_get(struct http_req *r);
void routes_designs_update(struct http_req *r);
void routes_designs_delete(struct http_req *r);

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

#endif
