/*
 * routes_meta.c: GET /v1/health, /v1/metrics (Prometheus text) and
 * /v1/openapi.json (the document built into the binary).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "buf.h"
#include "embed.h"
#include "metrics.h"
#include "routes.h"
#include "service.h"
#include "store.h"

#define METRICS_CAP (4 * 1024 * 1024)

void routes_meta_health(struct http_req *r)
{
    struct service *svc = http_service(r);
    int v = 0, rc = store_schema_version(svc->store, &v);
    char body[160];

    if (rc != STORE_OK) {
        http_send_problem(r, PROBLEM_UNAVAILABLE,
                          "the database is not "
                          "answering");
        return;
    }
    snprintf(body, sizeof(body), "{\"status\":\"%s\",\"schema_version\":%d}",
             atomic_load(&svc->draining) ? "draining" : "ok", v);
    http_send_json(r, 200, strdup(body), NULL);
}

void routes_meta_metrics(struct http_req *r)
{
    struct service *svc = http_service(r);
    int64_t jobs[JOB_NSTATES], db, free_b;
    struct buf b;
    int rc = store_job_counts(svc->store, jobs);

    if (rc != STORE_OK) {
        http_send_store_error(r, rc, "metrics");
        return;
    }
    buf_init(&b, METRICS_CAP);
    if (store_disk(svc->store, &db, &free_b) != STORE_OK)
        db = free_b = -1;
    if (metrics_render(svc->metrics, jobs, &b) != 0 ||
        buf_printf(&b,
                   "# HELP swashgap_store_bytes The database file and its "
                   "WAL.\n# TYPE swashgap_store_bytes gauge\n"
                   "swashgap_store_bytes %lld\n"
                   "# HELP swashgap_store_free_bytes Free space on the file "
                   "system of the database (what an unprivileged user may "
                   "use).\n# TYPE swashgap_store_free_bytes gauge\n"
                   "swashgap_store_free_bytes %lld\n",
                   (long long)db, (long long)free_b) != BUF_OK) {
        buf_free(&b);
        http_send_problem(r, PROBLEM_INTERNAL, "cannot render the metrics");
        return;
    }
    rc = (int)b.len;
    http_send(r, 200, "text/plain; version=0.0.4; charset=utf-8", buf_take(&b),
              (size_t)rc, NULL);
}

void routes_meta_openapi(struct http_req *r)
{
    const struct embed_file *f = embed_find("api/openapi.json");
    struct http_headers h = {.cache_control = "max-age=3600"};
    char *copy;

    if (!f) {
        http_send_problem(r, PROBLEM_INTERNAL, "no OpenAPI document built in");
        return;
    }
    copy = malloc(f->size);
    if (!copy) {
        http_send_problem(r, PROBLEM_INTERNAL, "out of memory");
        return;
    }
    memcpy(copy, f->data, f->size);
    http_send(r, 200, "application/json", copy, f->size, &h);
}
