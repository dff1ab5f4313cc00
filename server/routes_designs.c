/*
 * routes_designs.c: the team's design database: create, read, list,
 * update (a new revision, guarded by If-Match) and delete.
 *
 * A design's ETag is its revision ("3"); PUT and a conditional DELETE
 * name the revision they change in If-Match (RFC 9110: "*" or a list of
 * entity tags, compared as opaque strings, never as numbers), so two
 * engineers editing the same design cannot overwrite each other silently
 * (412). The
 * machine is checked with case_validate() before it is stored; only
 * errors under /machine count, since a design is not a whole case.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/case.h"
#include "api/design_json.h"
#include "clock.h"
#include "digest.h"
#include "routes.h"
#include "service.h"
#include "store.h"

static void design_etag(int revision, char *buf, size_t size)
{
    snprintf(buf, size, "\"%d\"", revision);
}

/* Reads and checks a create or update body into in; -1 with the error
 * sent. in must be freed with design_json_input_free() either way. */
static int read_input(struct http_req *r, struct design_input *in)
{
    struct api_errors err;
    const char *body;
    char *probe = NULL, *canonical = NULL;
    size_t len;
    int rc;

    body = http_body(r, &len);
    rc = design_json_parse(body, len, in, &err);
    if (rc == API_OK)
        rc = design_json_probe_case(in->machine_json, &probe);
    else if (rc == API_EINVALID) {
        http_send_problem_errors(
            r, err.syntax ? PROBLEM_MALFORMED_JSON : PROBLEM_INVALID,
            err.syntax ? NULL : "the design is not valid", &err, 0);
        return -1;
    }
    if (rc == API_OK) {
        memset(&err, 0, sizeof(err));
        rc = case_validate(probe, strlen(probe), &canonical, &err);
        free(probe);
        free(canonical);
        if (rc == API_EINVALID && design_json_machine_errors(&err) > 0) {
            http_send_problem_errors(r, PROBLEM_INVALID,
                                     "the machine is not valid", &err, 0);
            return -1;
        }
        if (rc == API_EINVALID)
            rc = API_OK; /* only the parts a design does not hold */
    }
    if (rc != API_OK) {
        http_send_problem(r, PROBLEM_INTERNAL, "out of memory");
        return -1;
    }
    return 0;
}

static void send_design(struct http_req *r, int status,
                        const struct design_record *d, const char *machine)
{
    char etag[24], loc[64];
    struct http_headers h = {0};

    design_etag(d->revision, etag, sizeof(etag));
    snprintf(loc, sizeof(loc), "/v1/designs/%s", d->id);
    h.etag = etag;
    h.location = status == 201 ? loc : NULL;
    h.cache_control = "no-cache";
    http_send_json(r, status, design_json_encode(d, machine), &h);
}

void routes_designs_create(struct http_req *r)
{
    struct service *svc = http_service(r);
    struct design_input in;
    struct design_record d;
    char id[JOB_ID_SIZE];
    int rc;

    if (read_input(r, &in) < 0) {
        design_json_input_free(&in);
        return;
    }
    digest_time_id(id, sizeof(id), "d_", clock_now_ms(), 11);
    snprintf(in.owner, sizeof(in.owner), "%s", http_who(r)->id);
    rc = store_design_create(svc->store, id, &in, clock_now_ms(), &d);
    if (rc == STORE_OK)
        send_design(r, 201, &d, in.machine_json);
    else
        http_send_store_error(r, rc, "design");
    design_json_input_free(&in);
}

void routes_designs_get(struct http_req *r)
{
    struct service *svc = http_service(r);
    struct design_record d;
    char *machine = NULL, etag[24];
    long rev;
    int rc;

    if (http_query_long(r, "revision", 1, 1000000000, 0, &rev) < 0)
        return;
    rc = store_design_get(svc->store, http_param(r, 0), (int)rev, &d, &machine);
    if (rc != STORE_OK) {
        http_send_store_error(
            r, rc, rev ? "no such design revision" : "no such design");
        return;
    }
    design_etag(d.revision, etag, sizeof(etag));
    if (http_etag_matches(r, etag))
        http_send_not_modified(r, etag);
    else
        send_design(r, 200, &d, machine);
    free(machine);
}

/* The revision the request's If-Match lets it change (owned: only its
 * owner or an admin may, as for a delete): the latest
 * revision of the design if If-Match is "*" or names its ETag (strong
 * comparison, RFC 9110 13.1.1), 0 if there is no If-Match and it is not
 * required; -1 with the error sent (404, 412 for any other If-Match, a
 * malformed one included, 428 if required and absent). */
static int if_match(struct http_req *r, int required, int owned)
{
    struct service *svc = http_service(r);
    struct design_record d;
    char etag[24], what[64];
    int rc = store_design_get(svc->store, http_param(r, 0), 0, &d, NULL), pre;

    if (rc != STORE_OK) {
        http_send_store_error(r, rc, "no such design");
        return -1;
    }
    snprintf(what, sizeof(what), "design %s", d.id);
    if (owned && routes__may_change(r, d.owner, what) < 0)
        return -1;
    design_etag(d.revision, etag, sizeof(etag));
    pre = http_if_match(r, etag);
    if (pre == HTTP_PRE_NONE && required) {
        http_send_problem(r, PROBLEM_PRECONDITION_REQUIRED,
                          "send If-Match with the ETag of the revision "
                          "this update starts from");
        return -1;
    }
    if (pre == HTTP_PRE_FAILED) {
        http_send_problem(r, PROBLEM_PRECONDITION,
                          "If-Match %.100s does not name the latest revision "
                          "of design %s, which is %s",
                          http_header(r, "If-Match"), d.id, etag);
        return -1;
    }
    return pre == HTTP_PRE_OK ? d.revision : 0;
}

void routes_designs_update(struct http_req *r)
{
    struct service *svc = http_service(r);
    struct design_input in;
    struct design_record d;
    int expected, rc;

    expected = if_match(r, 1, 0);
    if (expected < 0)
        return;
    if (read_input(r, &in) < 0) {
        design_json_input_free(&in);
        return;
    }
    rc = store_design_update(svc->store, http_param(r, 0), expected, &in,
                             clock_now_ms(), &d);
    if (rc == STORE_ECONFLICT)
        http_send_problem(r, PROBLEM_PRECONDITION,
                          "design %s is no longer at revision %d",
                          http_param(r, 0), expected);
    else if (rc == STORE_OK)
        send_design(r, 200, &d, in.machine_json);
    else
        http_send_store_error(r, rc, "no such design");
    design_json_input_free(&in);
}

void routes_designs_delete(struct http_req *r)
{
    struct service *svc = http_service(r);
    int expected = if_match(r, 0, 1), rc;

    if (expected < 0)
        return;
    rc = store_design_delete(svc->store, http_param(r, 0), expected,
                             clock_now_ms());
    if (rc == STORE_ECONFLICT)
        http_send_problem(r, PROBLEM_PRECONDITION,
                          "design %s is no longer at revision %d",
                          http_param(r, 0), expected);
    else if (rc == STORE_OK)
        http_send(r, 204, NULL, NULL, 0, NULL);
    else
        http_send_store_error(r, rc, "no such design");
}

void routes_designs_list(struct http_req *r)
{
    struct service *svc = http_service(r);
    struct design_record *d;
    const char *owner = routes__owner_filter(r);
    char token[HTTP_TOKEN_SIZE], what[64];
    long long before;
    int size, n, rc;

    snprintf(what, sizeof(what), "designs|owner=%.40s", owner ? owner : "");
    if (http_query_page(r, what, 50, 200, &size, &before) < 0)
        return;
    d = malloc((size_t)(size + 1) * sizeof(*d));
    if (!d) {
        http_send_problem(r, PROBLEM_INTERNAL, "out of memory");
        return;
    }
    rc = store_design_list_owner(svc->store, owner, before, size + 1, d, &n);
    token[0] = '\0';
    if (rc == STORE_OK && n > size) {
        n = size;
        http_page_token(what, d[n - 1].seq, token, sizeof(token));
    }
    if (rc == STORE_OK)
        http_send_json(
            r, 200,
            design_json_encode_list(d, (size_t)n, token[0] ? token : NULL),
            NULL);
    else
        http_send_store_error(r, rc, "designs");
    free(d);
}
