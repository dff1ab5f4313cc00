/*
 * test_http.c: strict HTTP on the real daemon, each test a defect that an
 * outside client found (issue 9): a second daemon on a busy port, long
 * paths, broken framing sent byte by byte on a raw socket, HEAD on every
 * GET route, If-Match as entity tags, idempotent cancel, the end of a
 * finished job's event stream, opaque page tokens, Vary on fields.
 */
#include <check.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "harness.h"
#include "openapi_check.h"
#include "tests/unit/testrepo.h"
#include "server/digest.h"
#include "server/http.h"
#include "solver/deflection.h"
#include "solver/grid.h"
#include "tests/unit/suites.h"

static const char *const no_workers[] = {"--workers", "0", NULL};

/* The body of a raw answer (after the blank line), or "". */
static const char *raw_body(const char *answer)
{
    const char *b = strstr(answer, "\r\n\r\n");

    return b ? b + 4 : "";
}

/* Whether the raw answer has header name (case-insensitive) in its
 * header block, with value into buf. */
static int raw_header(const char *answer, const char *name, char *buf,
                      size_t size)
{
    const char *end = strstr(answer, "\r\n\r\n"), *p = answer;
    size_t n = strlen(name);

    while (p && p < end) {
        p = strstr(p, "\r\n");
        if (!p || p >= end)
            return 0;
        p += 2;
        if (!strncasecmp(p, name, n) && p[n] == ':') {
            const char *v = p + n + 1;

            while (*v == ' ')
                v++;
            snprintf(buf, size, "%.*s", (int)strcspn(v, "\r"), v);
            return 1;
        }
    }
    return 0;
}

/* A raw answer must be a problem+json of status whose body validates. */
static void raw_problem(struct harness_fixture *f, const char *answer,
                        long status, long want, const char *type)
{
    char ct[96], msg[256];

    ck_assert_msg(status == want, "status %ld, not %ld: %.400s", status, want,
                  answer);
    ck_assert(raw_header(answer, "Content-Type", ct, sizeof(ct)));
    ck_assert_str_eq(ct, "application/problem+json");
    ck_assert_msg(openapi_check_schema(f->a.doc, "Problem", raw_body(answer),
                                       msg, sizeof(msg)) == 0,
                  "%s: %s", msg, raw_body(answer));
    if (type)
        ck_assert_ptr_nonnull(strstr(raw_body(answer), type));
}

static int job_count(struct harness_fixture *f)
{
    struct reply r;
    int n;

    api_call(&f->a, "GET", "/v1/jobs", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    n = cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "jobs"));
    reply_free(&r);
    return n;
}

START_TEST(a_busy_port_is_an_error_that_names_it)
{
    struct harness_fixture f;
    struct reply r;
    char port[16], other[700], *err = NULL, *quick = example_case(0, 0, 0);
    char id[64], path[96];
    const char *args[] = {"serve", "--port",    port, "--db",
                          other,   "--workers", "0",  NULL};
    int k;

    fixture_up(&f, no_workers);
    snprintf(port, sizeof(port), "%d", daemon_port(&f.d));
    tmpdir_path(&f.t, "other.db", other, sizeof(other));
    ck_assert_int_eq(swashgap_run_err(args, NULL, &err), 1);
    ck_assert_ptr_nonnull(err);
    ck_assert_msg(strstr(err, "in use") && strstr(err, port),
                  "the error does not name the busy port: %s", err);
    free(err);
    /* one daemon holds the port: every read finds the job */
    submit(&f.a, quick, id, sizeof(id));
    snprintf(path, sizeof(path), "/v1/jobs/%s", id);
    for (k = 0; k < 20; k++) {
        struct api a;

        api_open(&a, &f.d, NULL); /* a new connection each time */
        api_call(&a, "GET", path, NULL, NULL, &r);
        ck_assert_int_eq(r.status, 200);
        reply_free(&r);
        api_close(&a);
    }
    free(quick);
    fixture_down(&f);
}
END_TEST

START_TEST(a_long_path_is_414_with_nothing_uninitialised)
{
    struct harness_fixture f;
    char req[1024], answer[8192], allow[256];
    const char *body;
    long st;
    size_t k;

    fixture_up(&f, no_workers);
    for (int len = 250; len <= 300; len += 5) {
        int n = snprintf(req, sizeof(req), "GET /ui/");

        for (k = 0; k < (size_t)len; k++)
            req[n++] = 'a';
        n += snprintf(req + n, sizeof(req) - (size_t)n,
                      " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
        st = raw_request(&f.d, req, (size_t)n, answer, sizeof(answer));
        body = raw_body(answer);
        if (len + 4 >= 256) {
            raw_problem(&f, answer, st, 414, "uri-too-long");
            ck_assert(!raw_header(answer, "Allow", allow, sizeof(allow)));
        } else {
            raw_problem(&f, answer, st, 404, "not-found");
        }
        /* printable JSON only: no stray bytes from the stack */
        for (k = 0; body[k]; k++)
            ck_assert_msg(body[k] >= 0x20 && body[k] < 0x7f,
                          "byte 0x%02x at %zu", (unsigned char)body[k], k);
    }
    fixture_down(&f);
}
END_TEST

START_TEST(broken_framing_is_refused_with_a_problem)
{
    struct harness_fixture f;
    static char req[3 * 1024 * 1024], answer[65536];
    char *c = example_case(0, 0, 0), hv[64];
    size_t len = strlen(c), big = 2 * 1024 * 1024;
    long st;
    int n;

    fixture_up(&f, no_workers);
    /* two Content-Length lines, equal or not */
    for (int extra = 0; extra <= 5; extra += 5) {
        n = snprintf(req, sizeof(req),
                     "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: "
                     "application/json\r\nContent-Length: %zu\r\n"
                     "Content-Length: %zu\r\n\r\n%s",
                     len, len + (size_t)extra, c);
        st = raw_request(&f.d, req, (size_t)n, answer, sizeof(answer));
        raw_problem(&f, answer, st, 400, "bad-framing");
        ck_assert(raw_header(answer, "Connection", hv, sizeof(hv)));
        ck_assert_str_eq(hv, "close");
    }
    /* Content-Length and chunked */
    n = snprintf(req, sizeof(req),
                 "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: "
                 "application/json\r\nContent-Length: %zu\r\n"
                 "Transfer-Encoding: chunked\r\n\r\n%zx\r\n%s\r\n0\r\n\r\n",
                 len, len, c);
    st = raw_request(&f.d, req, (size_t)n, answer, sizeof(answer));
    raw_problem(&f, answer, st, 400, "bad-framing");
    /* a transfer coding that is not understood: answered, not hung */
    n = snprintf(req, sizeof(req),
                 "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: "
                 "application/json\r\nTransfer-Encoding: gzip\r\n\r\nxyz");
    st = raw_request(&f.d, req, (size_t)n, answer, sizeof(answer));
    raw_problem(&f, answer, st, 501, "not-implemented");
    /* TE (what the client accepts in an answer) changes nothing */
    n = snprintf(req, sizeof(req),
                 "GET /v1/health HTTP/1.1\r\nHost: x\r\n"
                 "TE: gzip\r\nConnection: close\r\n\r\n");
    ck_assert_int_eq(raw_request(&f.d, req, (size_t)n, answer, sizeof(answer)),
                     200);
    /* a chunked body over the 1 MiB cap: a 413, not a reset */
    n = snprintf(req, sizeof(req),
                 "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: "
                 "application/json\r\nTransfer-Encoding: chunked\r\n\r\n"
                 "%zx\r\n",
                 big);
    memset(req + n, ' ', big);
    n += (int)big;
    n += snprintf(req + n, sizeof(req) - (size_t)n, "\r\n0\r\n\r\n");
    st = raw_request(&f.d, req, (size_t)n, answer, sizeof(answer));
    raw_problem(&f, answer, st, 413, "too-large");
    /* a valid chunked submission still works */
    n = snprintf(req, sizeof(req),
                 "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: "
                 "application/json\r\nTransfer-Encoding: chunked\r\n"
                 "Connection: close\r\n\r\n%zx\r\n%s\r\n0\r\n\r\n",
                 len, c);
    ck_assert_int_eq(raw_request(&f.d, req, (size_t)n, answer, sizeof(answer)),
                     202);
    /* libmicrohttpd answers a Content-Length it cannot parse itself,
     * before the daemon sees the request (docs/service.md) */
    n = snprintf(req, sizeof(req),
                 "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: "
                 "application/json\r\nContent-Length: "
                 "99999999999999999999999\r\n\r\n");
    st = raw_request(&f.d, req, (size_t)n, answer, sizeof(answer));
    ck_assert_int_eq(st, 413);
    ck_assert_int_eq(job_count(&f), 1);
    free(c);
    fixture_down(&f);
}
END_TEST

/* A path of the route's template with real values. */
static void concrete(const char *tmpl, const char *job, const char *design,
                     const char *study, const char *matrix, char *out, size_t n)
{
    static const struct {
        const char *from, *to;
    } subst[] = {
        {"/ui/vendor/{file}", "/ui/vendor/uPlot.min.css"},
        {"/ui/examples/{file}", "/ui/examples/gap-piston.json"},
        {"/ui/{file}", "/ui/main.js"},
        {"{gap}/{quantity}", "piston/pressure"},
        {"/diff", "/diff?from=1"},
    };
    char buf[256];
    const char *p;
    size_t k;

    snprintf(buf, sizeof(buf), "%s", tmpl);
    for (k = 0; k < sizeof(subst) / sizeof(subst[0]); k++) {
        p = strstr(buf, subst[k].from);
        if (p) {
            char rest[256];

            snprintf(rest, sizeof(rest), "%s", p + strlen(subst[k].from));
            snprintf(buf + (p - buf), sizeof(buf) - (size_t)(p - buf), "%s%s",
                     subst[k].to, rest);
        }
    }
    p = strstr(buf, "{sha256}");
    if (p) {
        char rest[256];

        snprintf(rest, sizeof(rest), "%s", p + strlen("{sha256}"));
        snprintf(buf + (p - buf), sizeof(buf) - (size_t)(p - buf), "%s%s",
                 matrix, rest);
    }
    p = strstr(buf, "{id}");
    if (p)
        snprintf(out, n, "%.*s%s%s", (int)(p - buf), buf,
                 strstr(buf, "/designs/")   ? design
                 : strstr(buf, "/studies/") ? study
                                            : job,
                 p + 4);
    else
        snprintf(out, n, "%s", buf);
}

/* api_call for /v1/ paths (checked against the document); the page's
 * files are not in it, so they go unchecked */
static void call(struct api *a, const char *method, const char *path,
                 struct reply *r)
{
    struct client_request q = {.method = method, .path = path};

    if (!strncmp(path, "/v1/", 4)) {
        api_call(a, method, path, NULL, NULL, r);
        return;
    }
    memset(r, 0, sizeof(*r));
    q.timeout_ms = 10000;
    ck_assert_int_eq(client_do(a->c, &q, &r->raw), 0);
    r->status = r->raw.status;
    ck_assert_ptr_nonnull(client_header(
        &r->raw, "Content-Type", r->content_type, sizeof(r->content_type)));
}

/* The influence matrix file of a 3 x 1 polar grid's half-space (malloc'd,
 * *len bytes). */
static void *tiny_matrix(size_t *len)
{
    static const double faces[2] = {0.01, 0.02};
    struct deflection *d;
    struct grid g;
    void *buf;

    ck_assert_int_eq(grid_init_polar(&g, 3, 1, faces), 0);
    d = deflection_create(&g);
    grid_free(&g);
    ck_assert_ptr_nonnull(d);
    ck_assert_int_eq(
        deflection_set_halfspace(d, 1e11, DEFLECTION_PRODUCT_DENSE), 0);
    *len = deflection_matrix_bytes(3, 1, 0);
    buf = malloc(*len);
    ck_assert_ptr_nonnull(buf);
    ck_assert_int_eq(deflection_write_matrix(d, buf, *len), 0);
    deflection_destroy(d);
    return buf;
}

START_TEST(head_answers_every_get_route_like_get_without_a_body)
{
    struct harness_fixture f;
    struct reply g, h;
    char *quick = example_case(0, 0, 0), id[64], path[256], gl[32], hl[32];
    char design[64], study[64], body[4096], matrix[DIGEST_SHA256_HEX];
    char token[AUTH_TOKEN_SIZE];
    size_t n, k, len;
    const struct http_route *routes = http_routes(&n);
    void *file = tiny_matrix(&len);
    struct api w;
    int seen = 0;

    fixture_up(&f, (const char *const[]){"--workers", "1", NULL});
    token_create(&f.d, "worker", token, sizeof(token));
    api_open(&w, &f.d, token);
    digest_sha256_hex(file, len, matrix);
    snprintf(path, sizeof(path), "/v1/influence-matrices/%s", matrix);
    api_call_ct(&f.a, "PUT", path, "application/octet-stream", file, len, NULL,
                &g);
    ck_assert_int_eq(g.status, 201);
    reply_free(&g);
    free(file);
    submit(&f.a, quick, id, sizeof(id));
    ck_assert_str_eq(wait_state(&f.a, id, "succeeded,failed", 30), "succeeded");
    api_call(&f.a, "POST", "/v1/designs",
             "{\"name\": \"d\", \"machine\": {\"pistons\": 9}}", NULL, &g);
    ck_assert_int_eq(g.status, 201);
    snprintf(design, sizeof(design), "%s", jstr(g.json, "id"));
    reply_free(&g);
    snprintf(body, sizeof(body),
             "{\"name\": \"s\", \"base\": %s, \"axes\": [{\"pointer\": "
             "\"/state/spin_rpm\", \"values\": [1000]}]}",
             quick);
    api_call(&f.a, "POST", "/v1/studies", body, NULL, &g);
    ck_assert_int_eq(g.status, 202);
    snprintf(study, sizeof(study), "%s", jstr(g.json, "id"));
    reply_free(&g);
    /* finished, so that its event stream ends */
    snprintf(path, sizeof(path), "/v1/studies/%s", study);
    for (k = 0; k < 1500; k++) {
        int done;

        api_call(&f.a, "GET", path, NULL, NULL, &g);
        done = !strcmp(jstr(g.json, "state"), "succeeded");
        reply_free(&g);
        if (done)
            break;
        usleep(20000);
    }
    for (k = 0; k < n; k++) {
        if (strcmp(routes[k].method, "GET"))
            continue;
        concrete(routes[k].path, id, design, study, matrix, path, sizeof(path));
        /* the worker protocol's one GET needs a worker token */
        call(strncmp(path, "/v1/worker/", 11) ? &f.a : &w, "GET", path, &g);
        call(strncmp(path, "/v1/worker/", 11) ? &f.a : &w, "HEAD", path, &h);
        ck_assert_msg(h.status == g.status, "HEAD %s: %ld, GET %ld", path,
                      h.status, g.status);
        /* a succeeded job has no partial result: 409 to both */
        ck_assert_msg(g.status == (strstr(path, "/partial") ? 409 : 200),
                      "GET %s: %ld", path, g.status);
        ck_assert_str_eq(h.content_type, g.content_type);
        ck_assert_uint_eq(h.raw.body.len, 0);
        /* the metrics count the GET itself, so they grow */
        if (!strstr(path, "/events") && !strstr(path, "/metrics")) {
            ck_assert_ptr_nonnull(
                reply_header(&h, "Content-Length", hl, sizeof(hl)));
            snprintf(gl, sizeof(gl), "%zu", g.raw.body.len);
            ck_assert_str_eq(hl, gl);
        }
        reply_free(&g);
        reply_free(&h);
        seen++;
    }
    ck_assert_int_ge(seen, 14);
    /* and a 405 lists HEAD wherever it lists GET */
    api_call(&f.a, "DELETE", "/v1/health", NULL, NULL, &g);
    ck_assert_int_eq(g.status, 405);
    ck_assert_ptr_nonnull(reply_header(&g, "Allow", path, sizeof(path)));
    ck_assert_str_eq(path, "GET, HEAD");
    reply_free(&g);
    free(quick);
    api_close(&w);
    fixture_down(&f);
}
END_TEST

static long with_if_match(struct harness_fixture *f, const char *method,
                          const char *path, const char *body,
                          const char *if_match)
{
    char hdr[160];
    const char *h[] = {hdr, NULL};
    struct reply r;
    long s;

    snprintf(hdr, sizeof(hdr), "If-Match: %s", if_match);
    api_call(&f->a, method, path, body, h, &r);
    s = r.status;
    reply_free(&r);
    return s;
}

START_TEST(if_match_takes_entity_tags_never_numbers)
{
    struct harness_fixture f;
    struct reply r;
    char path[96];
    const char *body = "{\"name\": \"d\", \"machine\": {\"pistons\": 9}}";

    fixture_up(&f, no_workers);
    api_call(&f.a, "POST", "/v1/designs", body, NULL, &r);
    ck_assert_int_eq(r.status, 201);
    snprintf(path, sizeof(path), "/v1/designs/%s", jstr(r.json, "id"));
    reply_free(&r);
    /* 2^32 + 1 and 2^33 + 2 were read as revisions 1 and 2 */
    ck_assert_int_eq(with_if_match(&f, "PUT", path, body, "\"4294967297\""),
                     412);
    ck_assert_int_eq(
        with_if_match(&f, "PUT", path, body, "\"99999999999999999999\""), 412);
    ck_assert_int_eq(with_if_match(&f, "PUT", path, body, "1"), 412);
    ck_assert_int_eq(with_if_match(&f, "PUT", path, body, "W/\"1\""), 412);
    ck_assert_int_eq(with_if_match(&f, "PUT", path, body, "\"1\" junk"), 412);
    /* a list that names the latest revision, then "*" */
    ck_assert_int_eq(with_if_match(&f, "PUT", path, body, "\"7\", \"1\""), 200);
    ck_assert_int_eq(with_if_match(&f, "PUT", path, body, "*"), 200);
    /* DELETE honours it too: revision 3 is the latest */
    ck_assert_int_eq(with_if_match(&f, "DELETE", path, NULL, "\"8589934594\""),
                     412);
    ck_assert_int_eq(with_if_match(&f, "DELETE", path, NULL, "\"2\""), 412);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    ck_assert_double_eq(jnum(r.json, "revision"), 3);
    reply_free(&r);
    ck_assert_int_eq(with_if_match(&f, "DELETE", path, NULL, "\"3\""), 204);
    fixture_down(&f);
}
END_TEST

START_TEST(cancel_is_idempotent_and_finished_jobs_offer_none)
{
    struct harness_fixture f;
    struct reply r;
    char *quick = example_case(0, 0, 0), id[64], path[128], ver[32];
    char hdr[64];
    const char *last[] = {hdr, NULL};
    struct client *c;
    struct client_request q = {.method = "GET", .headers = last};
    struct client_response resp;

    fixture_up(&f, no_workers);
    submit(&f.a, quick, id, sizeof(id));
    snprintf(path, sizeof(path), "/v1/jobs/%s:cancel", id);
    for (int k = 0; k < 2; k++) {
        api_call(&f.a, "POST", path, NULL, NULL, &r);
        ck_assert_msg(r.status == 200, "cancel %d: %ld", k, r.status);
        ck_assert_str_eq(jstr(r.json, "state"), "cancelled");
        ck_assert_ptr_null(jstr(r.json, "links/cancel"));
        reply_free(&r);
    }
    snprintf(path, sizeof(path), "/v1/jobs/%s", id);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_ptr_null(jstr(r.json, "links/cancel"));
    snprintf(ver, sizeof(ver), "%.0f", jnum(r.json, "version"));
    reply_free(&r);
    /* the event stream of a finished job: the "done" event first, then
     * 204 to the reconnect that has seen it */
    c = client_create(f.d.url, NULL, NULL);
    snprintf(path, sizeof(path), "/v1/jobs/%s/events", id);
    q.path = path;
    q.timeout_ms = 10000;
    hdr[0] = '\0';
    snprintf(hdr, sizeof(hdr), "X-Nothing: 1");
    ck_assert_int_eq(client_do(c, &q, &resp), 0);
    ck_assert_int_eq(resp.status, 200);
    ck_assert_ptr_nonnull(strstr(resp.body.data, "event: done"));
    client_response_free(&resp);
    snprintf(hdr, sizeof(hdr), "Last-Event-ID: %s", ver);
    ck_assert_int_eq(client_do(c, &q, &resp), 0);
    ck_assert_int_eq(resp.status, 204);
    client_response_free(&resp);
    client_destroy(c);
    free(quick);
    fixture_down(&f);
}
END_TEST

START_TEST(page_tokens_are_opaque_bound_to_their_filter_and_sizes_capped)
{
    struct harness_fixture f;
    struct reply r;
    char *quick = example_case(0, 0, 0), id[3][64], tok[96], path[256];
    int k;

    fixture_up(&f, no_workers);
    for (k = 0; k < 3; k++)
        submit(&f.a, quick, id[k], sizeof(id[k]));
    api_call(&f.a, "GET", "/v1/jobs?state=queued&page_size=1", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    ck_assert_str_eq(jstr(r.json, "jobs/0/id"), id[2]);
    snprintf(tok, sizeof(tok), "%s", jstr(r.json, "next_page_token"));
    reply_free(&r);
    /* not a row id one could guess */
    ck_assert_msg(strspn(tok, "0123456789") < strlen(tok) && tok[0] != 'p',
                  "token %s", tok);
    snprintf(path, sizeof(path),
             "/v1/jobs?state=queued&page_size=1&"
             "page_token=%s",
             tok);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    ck_assert_str_eq(jstr(r.json, "jobs/0/id"), id[1]);
    reply_free(&r);
    /* the same token with another filter is refused */
    snprintf(path, sizeof(path), "/v1/jobs?page_size=1&page_token=%s", tok);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 400);
    ck_assert_str_eq(jstr(r.json, "errors/0/parameter"), "page_token");
    reply_free(&r);
    api_call(&f.a, "GET", "/v1/jobs?page_token=p3", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 400);
    reply_free(&r);
    /* a page_size above the maximum is capped, not refused */
    api_call(&f.a, "GET", "/v1/jobs?page_size=100000", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "jobs")),
                     3);
    reply_free(&r);
    api_call(&f.a, "GET", "/v1/jobs?page_size=-1", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 400);
    reply_free(&r);
    api_call(&f.a, "GET", "/v1/designs?page_size=100000", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    reply_free(&r);
    free(quick);
    fixture_down(&f);
}
END_TEST

START_TEST(fields_vary_on_accept)
{
    struct harness_fixture f;
    struct reply r;
    char *quick = example_case(0, 0, 0), id[64], path[256], v[64], etag[64];
    char hdr[96];
    const char *oct[] = {"Accept: application/octet-stream", NULL};
    const char *inm[] = {hdr, "Accept: application/octet-stream", NULL};

    fixture_up(&f, (const char *const[]){"--workers", "1", NULL});
    submit(&f.a, quick, id, sizeof(id));
    ck_assert_str_eq(wait_state(&f.a, id, "succeeded,failed", 30), "succeeded");
    snprintf(path, sizeof(path), "/v1/jobs/%s/fields/piston/pressure", id);
    for (int k = 0; k < 2; k++) {
        api_call(&f.a, "GET", path, NULL, k ? oct : NULL, &r);
        ck_assert_int_eq(r.status, 200);
        ck_assert_ptr_nonnull(reply_header(&r, "Vary", v, sizeof(v)));
        ck_assert_str_eq(v, "Accept");
        ck_assert_ptr_nonnull(reply_header(&r, "ETag", etag, sizeof(etag)));
        reply_free(&r);
    }
    snprintf(hdr, sizeof(hdr), "If-None-Match: %s", etag);
    api_call(&f.a, "GET", path, NULL, inm, &r);
    ck_assert_int_eq(r.status, 304);
    ck_assert_ptr_nonnull(reply_header(&r, "Vary", v, sizeof(v)));
    reply_free(&r);
    free(quick);
    fixture_down(&f);
}
END_TEST

/* Lines of the daemon's log with event=http. */
static int request_lines(const struct daemon *d)
{
    size_t len;
    char *log = test_read_file(d->log, &len), *p;
    int n = 0;

    for (p = log; p && (p = strstr(p, " event=http ")) != NULL; p++)
        n++;
    free(log);
    return n;
}

START_TEST(the_request_log_is_at_debug_level)
{
    struct harness_fixture f;
    struct reply r;
    int k;

    for (int debug = 0; debug <= 1; debug++) {
        fixture_up(&f, debug
                           ? (const char *const[]){"--workers", "0",
                                                   "--log-level", "debug", NULL}
                           : no_workers);
        for (k = 0; k < 300; k++) {
            api_call(&f.a, "GET", "/v1/health", NULL, NULL, &r);
            ck_assert_int_eq(r.status, 200);
            reply_free(&r);
        }
        api_close(&f.a);
        ck_assert_int_eq(daemon_signal(&f.d, SIGTERM, 20), 0);
        if (debug)
            ck_assert_int_ge(request_lines(&f.d), 300);
        else
            ck_assert_int_eq(request_lines(&f.d), 0);
        tmpdir_remove(&f.t);
    }
}
END_TEST

Suite *http_suite(void)
{
    Suite *s = suite_create("http");
    TCase *tc = tcase_create("daemon");

    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, a_busy_port_is_an_error_that_names_it);
    tcase_add_test(tc, a_long_path_is_414_with_nothing_uninitialised);
    tcase_add_test(tc, broken_framing_is_refused_with_a_problem);
    tcase_add_test(tc, head_answers_every_get_route_like_get_without_a_body);
    tcase_add_test(tc, if_match_takes_entity_tags_never_numbers);
    tcase_add_test(tc, cancel_is_idempotent_and_finished_jobs_offer_none);
    tcase_add_test(
        tc, page_tokens_are_opaque_bound_to_their_filter_and_sizes_capped);
    tcase_add_test(tc, fields_vary_on_accept);
    tcase_add_test(tc, the_request_log_is_at_debug_level);
    suite_add_tcase(s, tc);
    return s;
}
