/*
 * http.c: the HTTP daemon: the route table, the request life cycle and
 * the response helpers (see http.h).
 *
 * A request's life: libmicrohttpd calls on_request() once with the
 * headers (the route is matched, rights, media type and declared length
 * checked, and an early error answered at once), once per piece of body
 * (appended to a buffer capped at the route's limit) and once at the end,
 * when the handler runs. A parked handler runs again on every wake. When
 * the request ends, on_completed() counts it, logs it and frees it.
 * Invariant: a request has queued at most one response; r->status is its
 * status.
 */
#include <arpa/inet.h>
#include <netinet/in.h>
#include <errno.h>
#include <microhttpd.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <unistd.h>

#include "api/case_matrix.h"
#include "buf.h"
#include "clock.h"
#include "conns.h"
#include "http.h"
#include "listen.h"
#include "log.h"
#include "metrics.h"
#include "routes.h"
#include "service.h"
#include "store.h"

#define KIB              ((size_t)1024)
#define MIB              (1024 * KIB)
#define LOG_FAILED_PER_S 10 /* warn lines of failed requests a second */
/* body bytes swallowed past a route's limit, so that the answer can be a
 * 413, before the connection is cut instead */
#define DISCARD_SLACK (64 * MIB)
/* binary bodies (routes with a media type of their own) read and handled
 * at once: each may hold CASE_MATRIX_MAX_BYTES twice */
#define HTTP_MAX_BINARY_BODIES 2

static const struct http_route routes[] = {
    {"POST", "/v1/jobs", routes_jobs_submit, MIB, AUTH_SUBMIT, NULL},
    {"GET", "/v1/jobs", routes_jobs_list, 0, AUTH_READ, NULL},
    {"GET", "/v1/jobs/{id}", routes_jobs_get, 0, AUTH_READ, NULL},
    {"GET", "/v1/jobs/{id}/events", sse_events, 0, AUTH_READ, NULL},
    {"POST", "/v1/jobs:cancel", routes_jobs_cancel_many, 0, AUTH_SUBMIT, NULL},
    {"POST", "/v1/jobs/{id}:cancel", routes_jobs_cancel, KIB, AUTH_SUBMIT,
     NULL},
    {"POST", "/v1/jobs/{id}:keep", routes_jobs_keep, 0, AUTH_SUBMIT, NULL},
    {"GET", "/v1/jobs/{id}/result", routes_jobs_result, 0, AUTH_READ, NULL},
    {"GET", "/v1/jobs/{id}/series", routes_jobs_series, 0, AUTH_READ, NULL},
    {"GET", "/v1/jobs/{id}/partial", routes_jobs_partial, 0, AUTH_READ, NULL},
    {"GET", "/v1/jobs/{id}/fields", routes_jobs_fields, 0, AUTH_READ, NULL},
    {"GET", "/v1/jobs/{id}/fields/{gap}/{quantity}", routes_jobs_field, 0,
     AUTH_READ, NULL},
    {"POST", "/v1/studies", routes_studies_submit, MIB, AUTH_SUBMIT, NULL},
    {"GET", "/v1/studies", routes_studies_list, 0, AUTH_READ, NULL},
    {"GET", "/v1/studies/{id}", routes_studies_get, 0, AUTH_READ, NULL},
    {"GET", "/v1/studies/{id}/events", sse_study_events, 0, AUTH_READ, NULL},
    {"POST", "/v1/studies/{id}:cancel", routes_studies_cancel, KIB, AUTH_SUBMIT,
     NULL},
    {"GET", "/v1/studies/{id}/results", routes_studies_results, 0, AUTH_READ,
     NULL},
    {"POST", "/v1/designs", routes_designs_create, 256 * KIB, AUTH_SUBMIT,
     NULL},
    {"GET", "/v1/designs", routes_designs_list, 0, AUTH_READ, NULL},
    {"GET", "/v1/designs/{id}", routes_designs_get, 0, AUTH_READ, NULL},
    {"GET", "/v1/designs/{id}/jobs", routes_designs_jobs, 0, AUTH_READ, NULL},
    {"GET", "/v1/designs/{id}/studies", routes_designs_studies, 0, AUTH_READ,
     NULL},
    {"GET", "/v1/designs/{id}/diff", routes_designs_diff, 0, AUTH_READ, NULL},
    {"PUT", "/v1/designs/{id}", routes_designs_update, 256 * KIB, AUTH_SUBMIT,
     NULL},
    {"DELETE", "/v1/designs/{id}", routes_designs_delete, 0, AUTH_SUBMIT, NULL},
    {"PUT", "/v1/influence-matrices/{sha256}", routes_matrices_put,
     CASE_MATRIX_MAX_BYTES, AUTH_SUBMIT, "application/octet-stream"},
    {"GET", "/v1/influence-matrices/{sha256}", routes_matrices_get, 0,
     AUTH_READ, NULL},
    {"POST", "/v1/worker/claim", routes_worker_claim, 4 * KIB, AUTH_WORKER,
     NULL},
    {"POST", "/v1/worker/jobs/{id}/heartbeat", routes_worker_heartbeat,
     16 * KIB, AUTH_WORKER, NULL},
    {"PUT", "/v1/worker/jobs/{id}/result", routes_worker_result, 256 * MIB,
     AUTH_WORKER, NULL},
    {"GET", "/v1/worker/influence-matrices/{sha256}", routes_matrices_get, 0,
     AUTH_WORKER, NULL},
    {"GET", "/v1/health", routes_meta_health, 0, 0, NULL},
    {"GET", "/v1/metrics", routes_meta_metrics, 0, AUTH_READ, NULL},
    {"GET", "/v1/openapi.json", routes_meta_openapi, 0, 0, NULL},
    {"GET", "/", routes_web_index, 0, 0, NULL},
    {"GET", "/ui/{file}", routes_web_file, 0, 0, NULL},
    {"GET", "/ui/vendor/{file}", routes_web_vendor, 0, 0, NULL},
    {"GET", "/ui/examples/{file}", routes_web_example, 0, 0, NULL},
};

#define NROUTES (sizeof(routes) / sizeof(routes[0]))

struct http {
    struct MHD_Daemon *d;
    MHD_socket quiesced;   /* the listen socket after http_quiesce() */
    struct MHD_Daemon *ud; /* the local listener (Unix socket), or NULL */
    MHD_socket uquiesced;
    char unix_path[108];
    struct conns *conns; /* deadlines of both listeners' connections */
    struct service *svc;
    int log_requests;
    atomic_ulong next_id;
    atomic_int binary_bodies; /* binary bodies being read and handled */
    pthread_mutex_t log_mu;   /* the rate of failed-request lines: */
    long log_second;          /* the second being counted */
    int log_lines;            /* lines written in it */
    unsigned long log_held;   /* lines held back since the last one */
};

struct http_req {
    struct http *h;
    struct MHD_Connection *conn;
    const struct http_route *route;
    int route_index;
    unsigned long id;
    char method[8];
    char path[256];
    char params[HTTP_MAX_PARAMS][HTTP_PARAM_SIZE];
    struct buf body;
    int too_large;
    size_t discarded;
    struct auth_principal who;
    double t0;
    int status;
    int queued;
    int close_after;   /* answer with Connection: close */
    int has_body;      /* the headers announce a body */
    int retry_after_s; /* a handler's Retry-After; 0: the kind's own */
    int binary_body;   /* counted in h->binary_bodies */
    void *state;
    void (*state_free)(void *);
};

const struct http_route *http_routes(size_t *n)
{
    *n = NROUTES;
    return routes;
}

/* ---- matching ------------------------------------------------------------
 */

/* The route for (method, path): its index, or -1 with *allow listing the
 * methods the path has (empty: unknown path). HEAD runs the GET route
 * (libmicrohttpd sends the headers of its answer and no body), so every
 * GET route answers HEAD too. */
static int find_route(const char *method, const char *path,
                      char params[][HTTP_PARAM_SIZE], char *allow, size_t asz)
{
    char scratch[HTTP_MAX_PARAMS][HTTP_PARAM_SIZE];
    const char *want = strcmp(method, "HEAD") ? method : "GET";
    size_t k, n = 0;

    allow[0] = '\0';
    for (k = 0; k < NROUTES; k++) {
        if (!http_path_match(routes[k].path, path, scratch))
            continue;
        if (!strcmp(routes[k].method, want)) {
            memcpy(params, scratch, sizeof(scratch));
            return (int)k;
        }
        n += (size_t)snprintf(allow + n, n < asz ? asz - n : 0, "%s%s%s",
                              n ? ", " : "", routes[k].method,
                              strcmp(routes[k].method, "GET") ? "" : ", HEAD");
    }
    return -1;
}

/* ---- responses -----------------------------------------------------------
 */

static void add_header(struct MHD_Response *resp, const char *k, const char *v)
{
    if (v && MHD_add_response_header(resp, k, v) != MHD_YES)
        log_kv(LOG_WARN, "http_header_failed", "header", k, NULL);
}

static void queue(struct http_req *r, int status, struct MHD_Response *resp)
{
    if (!resp) {
        log_kv(LOG_ERROR, "http_response_failed", "path", r->path, NULL);
        return;
    }
    if (MHD_queue_response(r->conn, (unsigned)status, resp) == MHD_YES) {
        r->status = status;
        r->queued = 1;
    } else {
        log_kv(LOG_ERROR, "http_queue_failed", "path", r->path, NULL);
    }
    MHD_destroy_response(resp);
}

void http_send(struct http_req *r, int status, const char *content_type,
               void *body, size_t len, const struct http_headers *h)
{
    struct MHD_Response *resp;
    int k;

    if (r->queued) {
        free(body);
        return;
    }
    resp = MHD_create_response_from_buffer_with_free_callback(
        body ? len : 0, body ? body : "", body ? free : NULL);
    if (!resp) {
        free(body);
        return;
    }
    add_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE, content_type);
    if (h) {
        add_header(resp, MHD_HTTP_HEADER_ETAG, h->etag);
        add_header(resp, MHD_HTTP_HEADER_LOCATION, h->location);
        add_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, h->cache_control);
        for (k = 0; k < HTTP_EXTRA_HEADERS && h->name[k]; k++)
            add_header(resp, h->name[k], h->value[k]);
    }
    queue(r, status, resp);
}

void http_send_static(struct http_req *r, int status, const char *content_type,
                      const void *body, size_t len,
                      const struct http_headers *h)
{
    struct MHD_Response *resp;
    int k;

    if (r->queued)
        return;
    /* persistent: libmicrohttpd neither copies nor frees it, nor writes
     * to it, so the cast of const is safe */
    resp = MHD_create_response_from_buffer(len, (void *)body,
                                           MHD_RESPMEM_PERSISTENT);
    if (!resp)
        return;
    add_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE, content_type);
    if (h) {
        add_header(resp, MHD_HTTP_HEADER_ETAG, h->etag);
        add_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, h->cache_control);
        for (k = 0; k < HTTP_EXTRA_HEADERS && h->name[k]; k++)
            add_header(resp, h->name[k], h->value[k]);
    }
    queue(r, status, resp);
}

void http_send_json(struct http_req *r, int status, char *json,
                    const struct http_headers *h)
{
    if (!json) {
        http_send_problem(r, PROBLEM_INTERNAL, "out of memory");
        return;
    }
    http_send(r, status, "application/json", json, strlen(json), h);
}

void http_send_not_modified(struct http_req *r, const char *etag)
{
    struct http_headers h = {.etag = etag};

    http_send(r, MHD_HTTP_NOT_MODIFIED, NULL, NULL, 0, &h);
}

/* Seconds a client should wait before it tries again after a problem of
 * kind t (the request's own figure if a handler set one), 0: no
 * Retry-After. */
static int retry_after_s(const struct http_req *r, enum problem_type t)
{
    if (r->retry_after_s > 0)
        return r->retry_after_s;
    switch (t) {
    case PROBLEM_UNAVAILABLE:
        return 1;
    case PROBLEM_TOO_MANY:
        return 1;
    case PROBLEM_QUEUE_FULL:
        return 10;
    case PROBLEM_STORAGE:
        return 60;
    default:
        return 0;
    }
}

static void send_problem(struct http_req *r, enum problem_type t,
                         const char *detail, const struct api_errors *e,
                         int param, const char *allow)
{
    char *body = problem_json(t, detail, r->path, e, param), retry[16];
    struct http_headers h = {0};
    int k = 0, wait_s;

    if (!body) {
        static const char oom[] =
            "{\"type\":\"urn:swashgap:problem:internal\",\"title\":"
            "\"Internal error\",\"status\":500,\"detail\":\"out of memory\"}";

        body = malloc(sizeof(oom));
        if (body)
            memcpy(body, oom, sizeof(oom));
        t = PROBLEM_INTERNAL;
    }
    wait_s = retry_after_s(r, t);
    if (t == PROBLEM_UNAUTHORIZED) {
        h.name[k] = MHD_HTTP_HEADER_WWW_AUTHENTICATE;
        h.value[k++] = "Bearer realm=\"swashgap\"";
    } else if (t == PROBLEM_METHOD) {
        h.name[k] = MHD_HTTP_HEADER_ALLOW;
        h.value[k++] = allow;
    } else if (wait_s > 0) {
        snprintf(retry, sizeof(retry), "%d", wait_s);
        h.name[k] = MHD_HTTP_HEADER_RETRY_AFTER;
        h.value[k++] = retry;
    }
    /* an answer before the body was read, or to a request whose framing
     * cannot be trusted: the connection ends after it, since where the
     * next request would start is unknown */
    if (r->close_after) {
        h.name[k] = MHD_HTTP_HEADER_CONNECTION;
        h.value[k++] = "close";
    }
    http_send(r, problem_status(t), PROBLEM_MEDIA_TYPE_NAME, body,
              body ? strlen(body) : 0, &h);
}

void http_send_problem(struct http_req *r, enum problem_type t, const char *fmt,
                       ...)
{
    char detail[512];
    va_list ap;

    va_start(ap, fmt);
    vsnprintf(detail, sizeof(detail), fmt, ap);
    va_end(ap);
    send_problem(r, t, detail, NULL, 0, NULL);
}

void http_send_problem_errors(struct http_req *r, enum problem_type t,
                              const char *detail, const struct api_errors *e,
                              int param)
{
    send_problem(r, t, detail, e, param, NULL);
}

void http_set_retry_after(struct http_req *r, int seconds)
{
    r->retry_after_s = seconds;
}

void http_send_store_error(struct http_req *r, int rc, const char *what)
{
    char msg[512];

    switch (rc) {
    case STORE_ENOTFOUND:
        http_send_problem(r, PROBLEM_NOT_FOUND, "%s", what);
        return;
    case STORE_ECONFLICT:
        http_send_problem(r, PROBLEM_CONFLICT, "%s", what);
        return;
    case STORE_EMISMATCH:
        http_send_problem(r, PROBLEM_IDEMPOTENCY, "%s", what);
        return;
    case STORE_ECONSTRAINT:
        http_send_problem(r, PROBLEM_INVALID, "%s: %s", what,
                          store_strerror(rc));
        return;
    case STORE_EBUSY:
        http_send_problem(r, PROBLEM_UNAVAILABLE, "the database is busy");
        return;
    case STORE_EFULL:
    case STORE_EDISK:
        store_errmsg(r->h->svc->store, msg, sizeof(msg));
        log_kv(LOG_ERROR, "store_failed", "path", r->path, "error",
               store_strerror(rc), "detail", msg, NULL);
        http_send_problem(r, PROBLEM_STORAGE,
                          "%s: the database cannot be written (%s); what "
                          "is stored can still be read",
                          what, store_strerror(rc));
        return;
    default:
        store_errmsg(r->h->svc->store, msg, sizeof(msg));
        log_kv(LOG_ERROR, "store_failed", "path", r->path, "error",
               store_strerror(rc), "detail", msg, NULL);
        http_send_problem(r, PROBLEM_INTERNAL, "the database failed (%s)",
                          store_strerror(rc));
    }
}

void http_send_stream(struct http_req *r, const char *content_type,
                      ssize_t (*reader)(void *ctx, uint64_t pos, char *buf,
                                        size_t max),
                      void *ctx, void (*free_fn)(void *ctx))
{
    struct MHD_Response *resp = MHD_create_response_from_callback(
        MHD_SIZE_UNKNOWN, 4096, reader, ctx, free_fn);

    if (!resp) {
        free_fn(ctx);
        http_send_problem(r, PROBLEM_INTERNAL, "out of memory");
        return;
    }
    add_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE, content_type);
    add_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "no-cache");
    add_header(resp, "X-Accel-Buffering", "no");
    queue(r, MHD_HTTP_OK, resp);
}

/* ---- request accessors ---------------------------------------------------
 */

struct service *http_service(const struct http_req *r)
{
    return r->h->svc;
}

struct MHD_Connection *http_connection(const struct http_req *r)
{
    return r->conn;
}

const struct auth_principal *http_who(const struct http_req *r)
{
    return &r->who;
}

const char *http_path(const struct http_req *r)
{
    return r->path;
}

const char *http_param(const struct http_req *r, int i)
{
    return i >= 0 && i < HTTP_MAX_PARAMS ? r->params[i] : "";
}

int http_is_head(const struct http_req *r)
{
    return !strcmp(r->method, "HEAD");
}

const char *http_query(const struct http_req *r, const char *key)
{
    return MHD_lookup_connection_value(r->conn, MHD_GET_ARGUMENT_KIND, key);
}

const char *http_header(const struct http_req *r, const char *name)
{
    return MHD_lookup_connection_value(r->conn, MHD_HEADER_KIND, name);
}

const char *http_body(const struct http_req *r, size_t *len)
{
    *len = r->body.len;
    return r->body.data ? r->body.data : "";
}

void *http_state(const struct http_req *r)
{
    return r->state;
}

void http_set_state(struct http_req *r, void *state, void (*free_fn)(void *))
{
    r->state = state;
    r->state_free = free_fn;
}

/* ---- the life cycle ------------------------------------------------------
 */

/* Whether the Content-Type ct is media (parameters after it allowed). */
static int is_media(const char *ct, const char *media)
{
    size_t n = strlen(media);

    return ct && !strncasecmp(ct, media, n) &&
           (ct[n] == '\0' || ct[n] == ';' || ct[n] == ' ');
}

/* What the headers say about the body's framing. */
struct framing {
    int n_length, n_encoding; /* Content-Length, Transfer-Encoding lines */
    int bad_length;           /* a Content-Length that is not 1*DIGIT */
    int chunked_only;         /* the one Transfer-Encoding is "chunked" */
    unsigned long long length;
};

static enum MHD_Result count_framing(void *cls, enum MHD_ValueKind kind,
                                     const char *key, const char *value)
{
    struct framing *f = cls;
    const char *v = value ? value : "";
    char *end;

    (void)kind;
    if (!strcasecmp(key, MHD_HTTP_HEADER_CONTENT_LENGTH)) {
        f->n_length++;
        f->length = strtoull(v, &end, 10);
        if (v[0] < '0' || v[0] > '9' || *end)
            f->bad_length = 1;
    } else if (!strcasecmp(key, MHD_HTTP_HEADER_TRANSFER_ENCODING)) {
        f->n_encoding++;
        f->chunked_only = !strcasecmp(v, "chunked");
    }
    return MHD_YES;
}

/* The problems of the body's framing (RFC 9112 6): several
 * Content-Length lines, Content-Length with Transfer-Encoding (a request
 * smuggling vector), a transfer coding other than chunked. -1 if none. */
static int framing_checks(struct http_req *r, struct framing *f, char *detail,
                          size_t dsz)
{
    memset(f, 0, sizeof(*f));
    MHD_get_connection_values(r->conn, MHD_HEADER_KIND, count_framing, f);
    if (f->n_length > 1 || f->bad_length) {
        snprintf(detail, dsz, "%s",
                 f->bad_length ? "Content-Length must be one decimal number"
                               : "the request has more than one "
                                 "Content-Length");
        return PROBLEM_FRAMING;
    }
    if (f->n_encoding && f->n_length) {
        snprintf(detail, dsz,
                 "a request may not carry both Content-Length "
                 "and Transfer-Encoding");
        return PROBLEM_FRAMING;
    }
    if (f->n_encoding > 1 || (f->n_encoding && !f->chunked_only)) {
        snprintf(detail, dsz,
                 "the only transfer coding understood here is "
                 "chunked");
        return PROBLEM_NOT_IMPLEMENTED;
    }
    return -1;
}

/* The checks made with the headers: an early problem, or -1 if none. */
static int early_checks(struct http_req *r, int long_path, char *detail,
                        size_t dsz, const char *allow)
{
    struct framing f;
    int has_body, rc = framing_checks(r, &f, detail, dsz);
    const char *media;

    has_body = f.length > 0 || f.n_encoding > 0;
    r->has_body = has_body;
    /* a request whose body is not read ends its connection */
    r->close_after = rc >= 0 || has_body;
    if (rc >= 0)
        return rc;
    if (long_path) {
        snprintf(detail, dsz,
                 "the path has %zu bytes or more; at most %zu "
                 "are accepted",
                 sizeof(r->path), sizeof(r->path) - 1);
        return PROBLEM_URI_TOO_LONG;
    }
    if (!r->route) {
        snprintf(detail, dsz,
                 allow[0] ? "%s is not allowed here; allowed: %s"
                          : "no route %s %s",
                 r->method, allow[0] ? allow : r->path);
        return allow[0] ? PROBLEM_METHOD : PROBLEM_NOT_FOUND;
    }
    rc = auth_check(r->h->svc->auth,
                    http_header(r, MHD_HTTP_HEADER_AUTHORIZATION),
                    r->route->need, &r->who);
    if (rc == AUTH_EMISSING || rc == AUTH_EINVALID) {
        snprintf(detail, dsz, "%s",
                 rc == AUTH_EMISSING
                     ? "this route needs an Authorization: Bearer token"
                     : "the bearer token is unknown, revoked or malformed");
        return PROBLEM_UNAUTHORIZED;
    }
    if (rc == AUTH_EFORBIDDEN) {
        snprintf(detail, dsz, "the token's role may not %s %s", r->method,
                 r->route->path);
        return PROBLEM_FORBIDDEN;
    }
    if (rc != AUTH_OK) {
        snprintf(detail, dsz, "cannot check the token");
        return PROBLEM_INTERNAL;
    }
    media = r->route->media ? r->route->media : "application/json";
    if (has_body && r->route->body_limit == 0) {
        snprintf(detail, dsz, "%s %s takes no body", r->method, r->route->path);
        return PROBLEM_TOO_LARGE;
    }
    if (has_body && f.length > r->route->body_limit) {
        snprintf(detail, dsz,
                 "the body has %llu bytes; at most %zu are "
                 "accepted here",
                 f.length, r->route->body_limit);
        return PROBLEM_TOO_LARGE;
    }
    if (has_body &&
        !is_media(http_header(r, MHD_HTTP_HEADER_CONTENT_TYPE), media)) {
        snprintf(detail, dsz, "the body must be %s", media);
        return PROBLEM_MEDIA_TYPE;
    }
    /* a binary body (an influence matrix, up to 134 MB, held twice while
     * it is checked) waits while HTTP_MAX_BINARY_BODIES others are in */
    if (has_body && r->route->media) {
        if (atomic_fetch_add(&r->h->binary_bodies, 1) >=
            HTTP_MAX_BINARY_BODIES) {
            atomic_fetch_sub(&r->h->binary_bodies, 1);
            snprintf(detail, dsz,
                     "%d uploads of %s are in progress; send it again "
                     "shortly",
                     HTTP_MAX_BINARY_BODIES, media);
            return PROBLEM_UNAVAILABLE;
        }
        r->binary_body = 1;
    }
    /* the body will be read: the connection may be kept */
    r->close_after = 0;
    return -1;
}

static struct http_req *begin(struct http *h, struct MHD_Connection *c,
                              const char *url, const char *method)
{
    struct http_req *r = calloc(1, sizeof(*r));
    char allow[128], detail[256];
    int early, long_path;

    if (!r)
        return NULL;
    r->h = h;
    r->conn = c;
    r->t0 = clock_mono_s();
    r->id = atomic_fetch_add(&h->next_id, 1) + 1;
    snprintf(r->method, sizeof(r->method), "%s", method);
    snprintf(r->path, sizeof(r->path), "%s", url);
    allow[0] = '\0';
    long_path = strlen(url) >= sizeof(r->path);
    r->route_index =
        long_path ? -1
                  : find_route(method, url, r->params, allow, sizeof(allow));
    r->route = r->route_index >= 0 ? &routes[r->route_index] : NULL;
    buf_init(&r->body, r->route ? r->route->body_limit : 0);
    early = early_checks(r, long_path, detail, sizeof(detail), allow);
    conns_request_started(h->conns, c, early < 0 && r->has_body);
    if (early >= 0)
        send_problem(r, (enum problem_type)early, detail, NULL, 0, allow);
    return r;
}

static enum MHD_Result on_request(void *cls, struct MHD_Connection *c,
                                  const char *url, const char *method,
                                  const char *version, const char *upload_data,
                                  size_t *upload_size, void **con_cls)
{
    struct http_req *r = *con_cls;

    (void)version;
    if (!r) {
        r = begin(cls, c, url, method);
        *con_cls = r;
        return r ? MHD_YES : MHD_NO;
    }
    if (*upload_size) {
        if (!r->too_large &&
            buf_append(&r->body, upload_data, *upload_size) != BUF_OK) {
            r->too_large = 1;
            r->close_after = 1;
        }
        /* libmicrohttpd 0.9.75 cannot queue an answer while a body is
         * coming in, so a body over the cap (chunked: its size was not
         * declared) is swallowed to its end and answered 413 then; one
         * that goes on past DISCARD_SLACK more ends the connection */
        if (r->too_large) {
            r->discarded += *upload_size;
            if (r->discarded > DISCARD_SLACK)
                return MHD_NO;
        }
        *upload_size = 0;
        return MHD_YES;
    }
    if (r->queued)
        return MHD_YES;
    if (r->too_large) {
        http_send_problem(r, PROBLEM_TOO_LARGE,
                          "the body exceeds the %zu bytes accepted here",
                          r->route->body_limit);
        return MHD_YES;
    }
    conns_request_ready(r->h->conns, c);
    r->route->handler(r);
    if (!r->queued &&
        !MHD_get_connection_info(c, MHD_CONNECTION_INFO_CONNECTION_SUSPENDED)
             ->suspended)
        http_send_problem(r, PROBLEM_INTERNAL, "the handler gave no answer");
    return MHD_YES;
}

static void peer_text(struct MHD_Connection *c, char *buf, size_t size)
{
    const union MHD_ConnectionInfo *ci =
        MHD_get_connection_info(c, MHD_CONNECTION_INFO_CLIENT_ADDRESS);
    const struct sockaddr *sa = ci ? ci->client_addr : NULL;

    buf[0] = '\0';
    if (sa && sa->sa_family == AF_INET)
        inet_ntop(AF_INET, &((const struct sockaddr_in *)sa)->sin_addr, buf,
                  (socklen_t)size);
    else if (sa && sa->sa_family == AF_INET6)
        inet_ntop(AF_INET6, &((const struct sockaddr_in6 *)sa)->sin6_addr, buf,
                  (socklen_t)size);
}

/* Whether one more warn line of a failed request may go out this
 * second; counts the ones held back into *held (reported with the next
 * line that goes out). */
static int log_allowed(struct http *h, unsigned long *held)
{
    long now = (long)clock_mono_s();
    int ok;

    pthread_mutex_lock(&h->log_mu);
    if (now != h->log_second) {
        h->log_second = now;
        h->log_lines = 0;
    }
    ok = h->log_lines < LOG_FAILED_PER_S;
    if (ok) {
        h->log_lines++;
        *held = h->log_held;
        h->log_held = 0;
    } else {
        h->log_held++;
    }
    pthread_mutex_unlock(&h->log_mu);
    return ok;
}

/* The request's log line: at debug level (one line per request wrote
 * hundreds of MB an hour under load); a failure of the server (5xx) at
 * warn, at most LOG_FAILED_PER_S of them a second. */
static void log_request(struct http *h, struct MHD_Connection *c,
                        const struct http_req *r, double dt,
                        enum MHD_RequestTerminationCode toe)
{
    enum log_level level = r->status >= 500 ? LOG_WARN : LOG_DEBUG;
    char st[8], ms[24], id[24], peer[64], held[24];
    unsigned long n_held = 0;

    if (!log_enabled(level) || (level == LOG_WARN && !log_enabled(LOG_DEBUG) &&
                                !log_allowed(h, &n_held)))
        return;
    snprintf(st, sizeof(st), "%d", r->status);
    snprintf(ms, sizeof(ms), "%.3f", 1e3 * dt);
    snprintf(id, sizeof(id), "%lu", r->id);
    snprintf(held, sizeof(held), "%lu", n_held);
    peer_text(c, peer, sizeof(peer));
    log_kv(level, "http", "id", id, "method", r->method, "path", r->path,
           "route", r->route ? r->route->path : "", "status", st, "ms", ms,
           "peer", peer, "who", r->who.id, "end",
           toe == MHD_REQUEST_TERMINATED_COMPLETED_OK ? "ok" : "aborted",
           n_held ? "held_back" : NULL, held, NULL);
}

static void on_completed(void *cls, struct MHD_Connection *c, void **con_cls,
                         enum MHD_RequestTerminationCode toe)
{
    struct http *h = cls;
    struct http_req *r = *con_cls;
    double dt;

    if (!r)
        return;
    dt = clock_mono_s() - r->t0;
    conns_request_done(h->conns, c);
    metrics_http(h->svc->metrics, r->route_index, r->status, dt);
    if (h->log_requests)
        log_request(h, c, r, dt, toe);
    if (r->state_free)
        r->state_free(r->state);
    if (r->binary_body)
        atomic_fetch_sub(&h->binary_bodies, 1);
    buf_free(&r->body);
    free(r);
    *con_cls = NULL;
}

static void mhd_log(void *cls, const char *fmt, va_list ap)
{
    char msg[512];

    (void)cls;
    vsnprintf(msg, sizeof(msg), fmt, ap);
    msg[strcspn(msg, "\n")] = '\0';
    log_kv(LOG_WARN, "libmicrohttpd", "msg", msg, NULL);
}

/* The second daemon, on the Unix socket: the same routes and rights,
 * one thread, its own connection limit. */
static int start_unix(struct http *h, const struct http_options *o,
                      unsigned flags, char *msg, size_t msz)
{
    int fd = listen_unix(o->unix_path, msg, msz);

    if (fd < 0)
        return -1;
    snprintf(h->unix_path, sizeof(h->unix_path), "%s", o->unix_path);
    h->ud = MHD_start_daemon(
        flags & ~(unsigned)MHD_USE_IPv6, 0, NULL, NULL, on_request, h,
        MHD_OPTION_EXTERNAL_LOGGER, mhd_log, NULL, MHD_OPTION_LISTEN_SOCKET, fd,
        MHD_OPTION_CONNECTION_LIMIT,
        (unsigned)(o->unix_max_connections > 0 ? o->unix_max_connections : 64),
        MHD_OPTION_CONNECTION_TIMEOUT, (unsigned)o->timeout_s,
        MHD_OPTION_CONNECTION_MEMORY_LIMIT, o->conn_memory,
        MHD_OPTION_NOTIFY_CONNECTION, conns_notify, h->conns,
        MHD_OPTION_NOTIFY_COMPLETED, on_completed, h, MHD_OPTION_END);
    if (!h->ud) {
        snprintf(msg, msz, "cannot start the HTTP server on %s", o->unix_path);
        close(fd);
        unlink(o->unix_path);
        h->unix_path[0] = '\0';
        return -1;
    }
    return 0;
}

int http_start(struct service *svc, const struct http_options *o,
               struct http **out, char *msg, size_t msz)
{
    struct http *h = calloc(1, sizeof(*h));
    struct sockaddr_in in4;
    struct sockaddr_in6 in6;
    const struct sockaddr *sa;
    socklen_t salen;
    /* epoll on a thread pool, chosen by measurement (docs/benchmarks.md);
     * turbo skips the shutdown() and fcntl() calls libmicrohttpd would
     * make per connection, which halves the tail latency here */
    unsigned flags = MHD_USE_EPOLL_INTERNAL_THREAD | MHD_USE_TURBO |
                     MHD_ALLOW_SUSPEND_RESUME | MHD_USE_ERROR_LOG;
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    unsigned threads = (unsigned)(o->threads > 0 ? o->threads
                                  : cores > 0    ? cores
                                                 : 1);
    int fd;

    *out = NULL;
    if (!h) {
        snprintf(msg, msz, "out of memory");
        return -1;
    }
    memset(&in4, 0, sizeof(in4));
    memset(&in6, 0, sizeof(in6));
    if (inet_pton(AF_INET, o->host, &in4.sin_addr) == 1) {
        in4.sin_family = AF_INET;
        in4.sin_port = htons((uint16_t)o->port);
        sa = (const struct sockaddr *)&in4;
        salen = sizeof(in4);
    } else if (inet_pton(AF_INET6, o->host, &in6.sin6_addr) == 1) {
        in6.sin6_family = AF_INET6;
        in6.sin6_port = htons((uint16_t)o->port);
        sa = (const struct sockaddr *)&in6;
        salen = sizeof(in6);
        flags |= MHD_USE_IPv6;
    } else {
        snprintf(msg, msz, "'%s' is not a numeric IPv4 or IPv6 address",
                 o->host);
        free(h);
        return -1;
    }
    fd = listen_tcp(sa, salen, o->host, o->port, msg, msz);
    if (fd < 0) {
        free(h);
        return -1;
    }
    h->svc = svc;
    h->log_requests = o->log_requests;
    h->uquiesced = MHD_INVALID_SOCKET;
    h->conns = conns_create(o->header_timeout_s > 0 ? o->header_timeout_s : 20,
                            o->body_timeout_s > 0 ? o->body_timeout_s : 120,
                            o->timeout_s > 0 ? o->timeout_s : 60);
    if (!h->conns) {
        snprintf(msg, msz, "out of memory");
        close(fd);
        free(h);
        return -1;
    }
    pthread_mutex_init(&h->log_mu, NULL);
    h->quiesced = MHD_INVALID_SOCKET;
    h->d = MHD_start_daemon(
        flags, (uint16_t)o->port, NULL, NULL, on_request, h,
        MHD_OPTION_EXTERNAL_LOGGER, mhd_log, NULL, MHD_OPTION_LISTEN_SOCKET, fd,
        MHD_OPTION_THREAD_POOL_SIZE, threads, MHD_OPTION_CONNECTION_LIMIT,
        (unsigned)o->max_connections, MHD_OPTION_PER_IP_CONNECTION_LIMIT,
        (unsigned)o->max_per_ip, MHD_OPTION_CONNECTION_TIMEOUT,
        (unsigned)o->timeout_s, MHD_OPTION_CONNECTION_MEMORY_LIMIT,
        o->conn_memory, MHD_OPTION_NOTIFY_CONNECTION, conns_notify, h->conns,
        MHD_OPTION_NOTIFY_COMPLETED, on_completed, h, MHD_OPTION_END);
    if (!h->d) {
        snprintf(msg, msz, "cannot start the HTTP server on %s port %d",
                 o->host, o->port);
        close(fd);
        conns_destroy(h->conns);
        free(h);
        return -1;
    }
    if (o->unix_path && start_unix(h, o, flags, msg, msz) != 0) {
        http_stop(h);
        return -1;
    }
    *out = h;
    return 0;
}

int http_port(const struct http *h)
{
    const union MHD_DaemonInfo *i =
        MHD_get_daemon_info(h->d, MHD_DAEMON_INFO_BIND_PORT);

    return i ? i->port : -1;
}

int http_connections(struct http *h)
{
    const union MHD_DaemonInfo *i =
        MHD_get_daemon_info(h->d, MHD_DAEMON_INFO_CURRENT_CONNECTIONS);
    int n = i ? (int)i->num_connections : 0;

    if (h->ud) {
        i = MHD_get_daemon_info(h->ud, MHD_DAEMON_INFO_CURRENT_CONNECTIONS);
        n += i ? (int)i->num_connections : 0;
    }
    return n;
}

const char *http_unix_path(const struct http *h)
{
    return h->unix_path[0] ? h->unix_path : NULL;
}

int http_sweep(struct http *h)
{
    return conns_sweep(h->conns, clock_mono_s());
}

void http_quiesce(struct http *h)
{
    /* the sockets are ours to close, but only after MHD_stop_daemon */
    if (h->quiesced == MHD_INVALID_SOCKET)
        h->quiesced = MHD_quiesce_daemon(h->d);
    if (h->ud && h->uquiesced == MHD_INVALID_SOCKET)
        h->uquiesced = MHD_quiesce_daemon(h->ud);
}

void http_stop(struct http *h)
{
    if (!h)
        return;
    MHD_stop_daemon(h->d);
    if (h->quiesced != MHD_INVALID_SOCKET)
        close(h->quiesced);
    if (h->ud) {
        MHD_stop_daemon(h->ud);
        if (h->uquiesced != MHD_INVALID_SOCKET)
            close(h->uquiesced);
    }
    if (h->unix_path[0])
        unlink(h->unix_path);
    conns_destroy(h->conns);
    pthread_mutex_destroy(&h->log_mu);
    free(h);
}
