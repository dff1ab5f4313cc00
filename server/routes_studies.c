/*
 * routes_studies.c: studies: submitting, listing, reading, cancelling,
 * and their results as JSON or CSV.
 *
 * A submission is checked completely before anything is stored: the
 * envelope and the axes (api/study_json.c), the design the base names,
 * the base itself, and every point the axes make of it, each through
 * case_validate(); a 422 names the axis and the point of every error. The
 * study and all its points are then queued in one transaction, so that a
 * study is there whole or not at all. A study's ETag is its version (its
 * own and its points' together), so a poller's If-None-Match gets 304
 * until any point changes.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/case.h"
#include "api/job_json.h"
#include "api/study_json.h"
#include "clock.h"
#include "digest.h"
#include "queue.h"
#include "routes.h"
#include "service.h"
#include "store.h"

static void study_etag(const struct study_record *s, const char *suffix,
                       char *buf, size_t size)
{
    snprintf(buf, size, "\"%lld%s\"", (long long)s->version, suffix);
}

/* The canonical base of in: the design it names resolved, validated.
 * Returns it malloc'd, or NULL with the error sent. */
static char *base_case(struct http_req *r, const struct study_input *in,
                       const struct case_limits *lim, struct job_submit *sub)
{
    struct api_errors err;
    const char *text;
    char *owned = NULL, *canonical = NULL;
    size_t tlen, len = strlen(in->base_json);
    int rc = job_json_submit_parse(in->base_json, len, sub, &err);

    if (rc != API_OK) {
        study_json_prefix_errors(&err, "/base");
        routes__send_invalid(r, rc, &err, "the base is not valid");
        return NULL;
    }
    if (routes__resolve_case(r, "/base", sub, in->base_json, len, &text, &tlen,
                             &owned) < 0)
        return NULL;
    memset(&err, 0, sizeof(err));
    rc = case_validate_limited(text, tlen, lim, &canonical, &err);
    free(owned);
    if (rc != API_OK) {
        study_json_prefix_errors(&err, "/base");
        routes__send_invalid(r, rc, &err, "the base case is not valid");
        return NULL;
    }
    return canonical;
}

/* Queues the study and its points; sends the 202. */
static void enqueue(struct http_req *r, const struct study_input *in,
                    const struct job_submit *sub, const char *base,
                    char *const *cases, const char *key)
{
    struct service *svc = http_service(r);
    struct store_study_new n = {0};
    struct study_record st;
    unsigned char hash[DIGEST_SIZE];
    char id[JOB_ID_SIZE], loc[64], etag[32];
    char(*ids)[JOB_ID_SIZE] = malloc((size_t)in->n_points * sizeof(*ids));
    struct http_headers h = {0};
    const char *body;
    size_t len;
    int rc, replayed = 0;
    long long k;

    if (!ids) {
        http_send_problem(r, PROBLEM_INTERNAL, "out of memory");
        return;
    }
    for (k = 0; k < in->n_points; k++)
        digest_time_id(ids[k], sizeof(ids[k]), "j_", clock_now_ms(), 11);
    digest_time_id(id, sizeof(id), "s_", clock_now_ms(), 11);
    body = http_body(r, &len);
    digest_hash(body, len, hash);
    n.id = id;
    n.name = in->name;
    n.owner = http_who(r)->id;
    n.mode = in->mode;
    n.base_json = base;
    n.axes_json = in->axes_json;
    n.design_id = sub->has_design ? sub->design_id : NULL;
    n.design_revision = sub->design_revision;
    n.idem_key = key;
    n.body_hash = hash;
    n.n_points = (int)in->n_points;
    n.cases = cases;
    n.job_ids = (const char(*)[JOB_ID_SIZE])ids;
    n.max_attempts = queue_options(svc->queue)->max_attempts;
    n.now_ms = clock_now_ms();
    rc = queue_submit_study(svc->queue, &n, &st, &replayed);
    free(ids);
    if (rc == STORE_EMISMATCH) {
        http_send_problem(r, PROBLEM_IDEMPOTENCY,
                          "Idempotency-Key '%s' was used with another body",
                          key);
        return;
    }
    if (rc != STORE_OK) {
        http_send_store_error(r, rc, "submit");
        return;
    }
    snprintf(loc, sizeof(loc), "/v1/studies/%s", st.id);
    study_etag(&st, "", etag, sizeof(etag));
    h.location = loc;
    h.etag = etag;
    if (replayed) {
        h.name[0] = "Idempotent-Replayed";
        h.value[0] = "true";
    }
    http_send_json(r, 202, study_json_encode(&st, NULL), &h);
    study_json_records_free(&st, 1);
}

void routes_studies_submit(struct http_req *r)
{
    struct service *svc = http_service(r);
    struct study_input in;
    struct job_submit sub;
    struct api_errors err;
    struct case_limits limits = {.max_seconds = svc->max_case_seconds};
    struct routes_matrices mx;
    const char *key, *body;
    char *base = NULL, **cases = NULL;
    size_t len;
    int rc;

    if (atomic_load(&svc->draining)) {
        http_send_problem(r, PROBLEM_UNAVAILABLE,
                          "the server is shutting down; submit again later");
        return;
    }
    if (routes__idempotency_key(r, &key) < 0)
        return;
    routes__matrices_init(&mx, r, &limits);
    body = http_body(r, &len);
    rc = study_json_parse(body, len, svc->max_study_points, &in, &err);
    if (rc != API_OK) {
        routes__send_invalid(r, rc, &err, "the study is not valid");
        goto out;
    }
    if (routes__admit(r, in.n_points) < 0)
        goto out;
    base = base_case(r, &in, &limits, &sub);
    if (!base)
        goto out;
    rc = study_json_points(&in, base, &limits, &cases, &err);
    if (rc != API_OK) {
        routes__send_invalid(r, rc, &err, "a point of the study is not valid");
        goto out;
    }
    enqueue(r, &in, &sub, base, cases, key);
out:
    routes__matrices_free(&mx);
    study_json_cases_free(cases, cases ? in.n_points : 0);
    free(base);
    study_json_input_free(&in);
}

void routes_studies_list(struct http_req *r)
{
    routes__studies_list(r, http_query(r, "design"));
}

void routes__studies_list(struct http_req *r, const char *design)
{
    struct service *svc = http_service(r);
    struct store_study_filter f = {0};
    struct study_record *st;
    char token[HTTP_TOKEN_SIZE], what[160];
    long long before;
    int size, n, rc;

    f.owner = routes__owner_filter(r);
    f.design_id = design;
    snprintf(what, sizeof(what), "studies|owner=%.40s|design=%.40s",
             f.owner ? f.owner : "", f.design_id ? f.design_id : "");
    if (http_query_page(r, what, 20, 100, &size, &before) < 0)
        return;
    f.before_seq = before;
    f.limit = size + 1;
    st = calloc((size_t)f.limit, sizeof(*st));
    if (!st) {
        http_send_problem(r, PROBLEM_INTERNAL, "out of memory");
        return;
    }
    rc = store_study_list(svc->store, &f, st, &n);
    if (rc != STORE_OK) {
        free(st);
        http_send_store_error(r, rc, "studies");
        return;
    }
    token[0] = '\0';
    if (n > size) {
        http_page_token(what, st[size - 1].seq, token, sizeof(token));
        study_json_records_free(&st[size], (size_t)(n - size));
        n = size;
    }
    http_send_json(
        r, 200, study_json_encode_list(st, (size_t)n, token[0] ? token : NULL),
        NULL);
    study_json_records_free(st, (size_t)n);
    free(st);
}

/* Reads study {id}; on failure sends 404 or 500 and returns -1. */
static int load_study(struct http_req *r, struct study_record *st,
                      char **base_json)
{
    int rc = store_study_get(http_service(r)->store, http_param(r, 0), st,
                             base_json);

    if (rc == STORE_OK)
        return 0;
    if (rc == STORE_ENOTFOUND)
        http_send_problem(r, PROBLEM_NOT_FOUND, "no study %s",
                          http_param(r, 0));
    else
        http_send_store_error(r, rc, "study");
    return -1;
}

void routes_studies_get(struct http_req *r)
{
    const char *inc = http_query(r, "include");
    int with_base = inc && !strcmp(inc, "base");
    struct study_record st;
    char *base = NULL, etag[32];
    struct http_headers h = {0};

    if (inc && !with_base) {
        http_send_bad_parameter(r, "include", "include may only be 'base'");
        return;
    }
    if (load_study(r, &st, with_base ? &base : NULL) < 0)
        return;
    study_etag(&st, with_base ? "b" : "", etag, sizeof(etag));
    if (http_etag_matches(r, etag)) {
        http_send_not_modified(r, etag);
    } else {
        h.etag = etag;
        h.cache_control = "no-cache";
        http_send_json(r, 200, study_json_encode(&st, base), &h);
    }
    free(base);
    study_json_records_free(&st, 1);
}

void routes_studies_cancel(struct http_req *r)
{
    struct service *svc = http_service(r);
    struct study_record st;
    char what[64];
    int rc, cancelled, cancelling;

    if (load_study(r, &st, NULL) < 0)
        return;
    snprintf(what, sizeof(what), "study %s", st.id);
    rc = routes__may_change(r, st.owner, what);
    study_json_records_free(&st, 1);
    if (rc < 0)
        return;
    rc = queue_cancel_study(svc->queue, http_param(r, 0), &st, &cancelled,
                            &cancelling);
    if (rc == STORE_ECONFLICT) {
        http_send_problem(r, PROBLEM_CONFLICT,
                          "study %s has already finished (%s)", st.id,
                          job_json_state_name(study_json_state(&st)));
    } else if (rc == STORE_ENOTFOUND) {
        http_send_problem(r, PROBLEM_NOT_FOUND, "no study %s",
                          http_param(r, 0));
    } else if (rc != STORE_OK) {
        http_send_store_error(r, rc, "cancel");
    } else {
        /* 202 while points are still stopping, as for a job */
        http_send_json(r, st.counts[JOB_CANCELLING] ? 202 : 200,
                       study_json_encode(&st, NULL), NULL);
    }
    study_json_records_free(&st, 1);
}

/* The rows of a study's results, copied out of the store's rows. */
struct rows {
    struct study_point_row *row;
    size_t n, cap;
    int oom;
};

static char *dup_or_null(const char *s)
{
    return s ? strdup(s) : NULL;
}

static int add_row(void *ctx, const struct study_point_row *src)
{
    struct rows *rs = ctx;
    struct study_point_row *r;

    if (rs->n == rs->cap) {
        size_t cap = rs->cap ? 2 * rs->cap : 64;

        r = realloc(rs->row, cap * sizeof(*r));
        if (!r) {
            rs->oom = 1;
            return 1;
        }
        rs->row = r;
        rs->cap = cap;
    }
    r = &rs->row[rs->n++];
    *r = *src;
    r->job_id = strdup(src->job_id);
    r->error_code = strdup(src->error_code);
    r->error_message = strdup(src->error_message);
    r->summary_json = dup_or_null(src->summary_json);
    if (!r->job_id || !r->error_code || !r->error_message ||
        (src->summary_json && !r->summary_json))
        rs->oom = 1;
    return rs->oom;
}

static void rows_free(struct rows *rs)
{
    size_t k;

    for (k = 0; k < rs->n; k++) {
        free((char *)rs->row[k].job_id);
        free((char *)rs->row[k].error_code);
        free((char *)rs->row[k].error_message);
        free((char *)rs->row[k].summary_json);
    }
    free(rs->row);
}

/* Whether the Accept header asks for CSV (text/csv before any JSON). */
static int wants_csv(struct http_req *r)
{
    const char *acc = http_header(r, "Accept");
    const char *csv = acc ? strstr(acc, "text/csv") : NULL;
    const char *json = acc ? strstr(acc, "application/json") : NULL;

    return csv && (!json || csv < json);
}

void routes_studies_results(struct http_req *r)
{
    struct service *svc = http_service(r);
    struct study_record st;
    struct rows rs = {0};
    struct http_headers h = {0};
    int csv = wants_csv(r), rc;
    char etag[32], *text;

    if (load_study(r, &st, NULL) < 0)
        return;
    study_etag(&st, csv ? "c" : "j", etag, sizeof(etag));
    h.etag = etag;
    h.cache_control = "no-cache";
    h.name[0] = "Vary";
    h.value[0] = "Accept";
    if (http_etag_matches(r, etag)) {
        http_send(r, 304, NULL, NULL, 0, &h);
        study_json_records_free(&st, 1);
        return;
    }
    rc = store_study_points(svc->store, st.id, add_row, &rs);
    if (rc != STORE_OK || rs.oom) {
        http_send_store_error(r, rs.oom ? STORE_ENOMEM : rc, "results");
    } else if (csv) {
        text = study_json_results_csv(&st, rs.row, rs.n);
        if (text)
            http_send(r, 200, "text/csv; charset=utf-8", text, strlen(text),
                      &h);
        else
            http_send_problem(r, PROBLEM_INTERNAL, "out of memory");
    } else {
        http_send_json(r, 200, study_json_results(&st, rs.row, rs.n), &h);
    }
    rows_free(&rs);
    study_json_records_free(&st, 1);
}
