/*
 * routes_matrices.c: the finite-element influence matrices that cases
 * name for their block gap or slipper gap (api/case_matrix.h): PUT stores a
 * matrix file under the SHA-256 of its bytes, GET gives the bytes back (workers
 * fetch them through /v1/worker/influence-matrices/{sha256}).
 *
 * A PUT's body (application/octet-stream, at most CASE_MATRIX_MAX_BYTES,
 * held once in the request's buffer) is hashed and must be what the path
 * names (400 otherwise); a matrix already stored is 200 without being
 * checked or written again; a new one is checked by the solver's loader
 * (422 with its reason) and stored (201). A stored matrix is immutable and
 * never deleted, so its name is an entity tag for ever.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/case_matrix.h"
#include "clock.h"
#include "digest.h"
#include "log.h"
#include "routes.h"
#include "service.h"
#include "store.h"

/* Sends a 400 naming the path parameter sha256. */
static void bad_name(struct http_req *r, const char *detail)
{
    struct api_errors e;

    memset(&e, 0, sizeof(e));
    e.n = 1;
    snprintf(e.e[0].pointer, sizeof(e.e[0].pointer), "sha256");
    snprintf(e.e[0].detail, sizeof(e.e[0].detail), "%s", detail);
    http_send_problem_errors(r, PROBLEM_BAD_PARAMETER, detail, &e, 1);
}

/* The path's name if it is a SHA-256 in lowercase hex, else NULL with a
 * 400 sent. */
static const char *path_name(struct http_req *r)
{
    const char *name = http_param(r, 0);
    size_t k, n = strlen(name);

    for (k = 0; k < n; k++)
        if (!((name[k] >= '0' && name[k] <= '9') ||
              (name[k] >= 'a' && name[k] <= 'f')))
            break;
    if (n != CASE_SHA256_HEX || k != n) {
        bad_name(r, "must be the SHA-256 of the file: 64 lowercase "
                    "hexadecimal digits, as sha256sum prints it");
        return NULL;
    }
    return name;
}

static void send_info(struct http_req *r, int status, const char *name,
                      size_t bytes, const struct case_matrix_info *info)
{
    struct http_headers h = {0};
    char etag[CASE_SHA256_HEX + 3], loc[128];

    snprintf(etag, sizeof(etag), "\"%s\"", name);
    snprintf(loc, sizeof(loc), "/v1/influence-matrices/%s", name);
    h.etag = etag;
    h.location = status == 201 ? loc : NULL;
    http_send_json(r, status, case_matrix_json(name, bytes, info), &h);
}

void routes_matrices_put(struct http_req *r)
{
    struct service *svc = http_service(r);
    const char *name = path_name(r), *body;
    struct store_matrix_new n = {0};
    struct store_matrix_row row;
    struct case_matrix_info info;
    char hex[DIGEST_SHA256_HEX], msg[256];
    size_t len;
    int rc, created;

    if (!name)
        return;
    body = http_body(r, &len);
    digest_sha256_hex(body, len, hex);
    if (strcmp(hex, name) != 0) {
        snprintf(msg, sizeof(msg),
                 "the body's SHA-256 is %s, not the one the path names "
                 "(%zu bytes arrived)",
                 hex, len);
        bad_name(r, msg);
        return;
    }
    rc = store_matrix_find(svc->store, name, &row);
    if (rc == STORE_OK) {
        /* the body is the stored file (its SHA-256): its header says the
         * extra loads, which the store does not keep */
        rc = case_matrix_describe(body, len, &info, msg, sizeof(msg));
        if (rc == API_OK)
            send_info(r, 200, name, row.bytes, &info);
        else
            http_send_problem(r, PROBLEM_INTERNAL,
                              "stored influence matrix: %s",
                              rc == API_ENOMEM ? "out of memory" : msg);
        return;
    }
    if (rc != STORE_ENOTFOUND) {
        http_send_store_error(r, rc, "influence matrix");
        return;
    }
    rc = case_matrix_check_file(body, len, &info, msg, sizeof(msg));
    if (rc == API_ENOMEM) {
        http_send_problem(r, PROBLEM_INTERNAL, "out of memory");
        return;
    }
    if (rc != API_OK) {
        http_send_problem(r, PROBLEM_INVALID, "%s", msg);
        return;
    }
    n.sha256 = name;
    n.grid_kind = info.kind;
    n.ni = info.ni;
    n.nj = info.nj;
    n.data = body;
    n.len = len;
    n.owner = http_who(r)->id;
    n.now_ms = clock_now_ms();
    rc = store_matrix_put(svc->store, &n, &created);
    if (rc == STORE_OK)
        send_info(r, created ? 201 : 200, name, len, &info);
    else
        http_send_store_error(r, rc, "influence matrix");
}

void routes_matrices_get(struct http_req *r)
{
    struct service *svc = http_service(r);
    const char *name = path_name(r);
    struct http_headers h = {0};
    struct store_matrix_row row;
    char etag[CASE_SHA256_HEX + 3];
    void *data;
    size_t len;
    int rc;

    if (!name)
        return;
    rc = store_matrix_find(svc->store, name, &row);
    if (rc != STORE_OK) {
        http_send_store_error(r, rc, "no such influence matrix");
        return;
    }
    snprintf(etag, sizeof(etag), "\"%s\"", name);
    if (http_etag_matches(r, etag)) {
        http_send_not_modified(r, etag);
        return;
    }
    rc = store_matrix_get(svc->store, name, &data, &len);
    if (rc != STORE_OK) {
        http_send_store_error(r, rc, "no such influence matrix");
        return;
    }
    h.etag = etag;
    h.cache_control = "public, max-age=31536000, immutable";
    http_send(r, 200, "application/octet-stream", data, len, &h);
}

/* The resolver (case_matrix_fn): a matrix kept, or the store's (kept in
 * place of the older of the two). */
static int lookup(void *ctx, const char *sha256_hex, const void **data,
                  size_t *len, char *why, size_t cap)
{
    struct routes_matrices *m = ctx;
    struct routes_matrix_kept *k = NULL;
    void *d;
    size_t n;
    int i, rc;

    for (i = 0; i < ROUTES_MATRICES_KEPT && !k; i++)
        if (m->kept[i].data && !strcmp(m->kept[i].sha256, sha256_hex))
            k = &m->kept[i];
    if (!k) {
        rc = store_matrix_get(m->svc->store, sha256_hex, &d, &n);
        if (rc == STORE_ENOTFOUND) {
            snprintf(why, cap,
                     "names no stored influence matrix: PUT the file to "
                     "/v1/influence-matrices/%.64s first",
                     sha256_hex);
            return CASE_MATRIX_UNKNOWN;
        }
        if (rc != STORE_OK) {
            char msg[256];

            store_errmsg(m->svc->store, msg, sizeof(msg));
            log_kv(LOG_ERROR, "store_failed", "what", "influence matrix",
                   "error", store_strerror(rc), "detail", msg, NULL);
            return rc == STORE_ENOMEM ? API_ENOMEM : API_EUNAVAILABLE;
        }
        k = &m->kept[m->next];
        m->next = (m->next + 1) % ROUTES_MATRICES_KEPT;
        free(k->data);
        k->data = d;
        k->len = n;
        snprintf(k->sha256, sizeof(k->sha256), "%s", sha256_hex);
    }
    *data = k->data;
    *len = k->len;
    return CASE_MATRIX_FOUND;
}

void routes__matrices_init(struct routes_matrices *m, struct http_req *r,
                           struct case_limits *lim)
{
    memset(m, 0, sizeof(*m));
    m->svc = http_service(r);
    lim->matrix = lookup;
    lim->matrix_ctx = m;
}

void routes__matrices_free(struct routes_matrices *m)
{
    int i;

    for (i = 0; i < ROUTES_MATRICES_KEPT; i++) {
        free(m->kept[i].data);
        m->kept[i].data = NULL;
    }
}
