/*
 * routes_design_views.c: what the design database shows about one
 * design: the jobs and the studies that ran on it, and what changed
 * between two of its revisions.
 *
 * The lists are those of GET /v1/jobs?design= and GET /v1/studies?design=
 * (the same filters and pages), answered 404 for a design that does not
 * exist. The diff compares the revisions as they were stored, field by
 * field (api/design_diff.c).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/design_json.h"
#include "routes.h"
#include "service.h"
#include "store.h"

/* 0 if design {id} exists, else -1 with the 404 (or 500) sent. */
static int design_exists(struct http_req *r)
{
    struct design_record d;
    int rc =
        store_design_get(http_service(r)->store, http_param(r, 0), 0, &d, NULL);

    if (rc == STORE_OK)
        return 0;
    http_send_store_error(r, rc, "no such design");
    return -1;
}

void routes_designs_jobs(struct http_req *r)
{
    if (design_exists(r) == 0)
        routes__jobs_list(r, http_param(r, 0));
}

void routes_designs_studies(struct http_req *r)
{
    if (design_exists(r) == 0)
        routes__studies_list(r, http_param(r, 0));
}

void routes_designs_diff(struct http_req *r)
{
    struct service *svc = http_service(r);
    struct design_record a, b;
    char *ma = NULL, *mb = NULL, etag[48];
    struct http_headers h = {0};
    long from, to;
    int rc;

    if (http_query_long(r, "from", 1, 1000000000, 0, &from) < 0 ||
        http_query_long(r, "to", 1, 1000000000, 0, &to) < 0)
        return;
    if (!from) {
        http_send_bad_parameter(r, "from",
                                "from= names the revision to compare from");
        return;
    }
    rc = store_design_get(svc->store, http_param(r, 0), (int)from, &a, &ma);
    if (rc == STORE_OK)
        rc = store_design_get(svc->store, http_param(r, 0), (int)to, &b, &mb);
    if (rc != STORE_OK) {
        http_send_store_error(r, rc, "no such design or revision");
    } else {
        /* revisions never change: the pair names the answer */
        snprintf(etag, sizeof(etag), "\"%d-%d\"", a.revision, b.revision);
        if (http_etag_matches(r, etag)) {
            http_send_not_modified(r, etag);
        } else {
            h.etag = etag;
            http_send_json(r, 200, design_json_diff(&a, ma, &b, mb), &h);
        }
    }
    free(ma);
    free(mb);
}
