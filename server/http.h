/*
 * http.h: the HTTP daemon (libmicrohttpd) and what route handlers may do
 * with a request.
 *
 * The routes are one table in http.c: {method, path, handler, body limit,
 * rights}. Paths match segment by segment; "{name}" matches one segment
 * (letters, digits, '_', '-', '.'), "{id}:cancel" one that ends in
 * ":cancel". Before a handler runs the daemon has answered, as
 * problem+json, an unknown path (404), a known path with another method
 * (405, with Allow), a missing or insufficient token (401, 403), a body on
 * a route without one or above its limit (413), a body that is not of
 * the route's media type (415: application/json but for an influence
 * matrix's application/octet-stream); bodies are read incrementally into
 * a buffer capped at the route's limit.
 *
 * Threading: libmicrohttpd's epoll loop on a pool of threads. A handler
 * runs on one of them and must not block: it answers at once, or parks
 * the connection on a waitlist and is called again when woken. Every
 * http_send_* call queues exactly one response and takes ownership of the
 * body it is given; a handler that returns without sending or parking
 * gets a 500.
 */
#ifndef SWASHGAP_HTTP_H
#define SWASHGAP_HTTP_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#include "api/problem.h"
#include "auth.h"

struct service;
struct http;
struct http_req;
struct MHD_Connection;

typedef void (*http_handler_fn)(struct http_req *r);

struct http_route {
    const char *method;
    const char *path;
    http_handler_fn handler;
    size_t body_limit; /* bytes; 0: the route takes no body */
    unsigned need;     /* AUTH_* rights, 0: open to anyone */
    const char *media; /* the body's media type; NULL: application/json */
};

struct http_options {
    const char *host; /* numeric IPv4 or IPv6 address */
    int port;         /* 0: any free port */
    int threads;      /* epoll threads; 0: one per core */
    int max_connections;
    int max_per_ip;
    int timeout_s;            /* idle connections are closed */
    size_t conn_memory;       /* per-connection buffer for headers */
    int header_timeout_s;     /* a new connection's request headers within
                                 this (0: 20); a kept-alive one's within
                                 timeout_s of the last answer */
    int body_timeout_s;       /* a request's body within this of its headers
                                 (0: 120) */
    const char *unix_path;    /* NULL, or a Unix socket to listen on too,
                                 for local workers and health checks */
    int unix_max_connections; /* its own limit (0: 64) */
    int log_requests;         /* a log line per request at debug level, and
                                 per failed one (5xx) at warn, at most 10 a
                                 second */
};

/* Starts listening. On failure returns -1 with the reason in msg. */
int http_start(struct service *svc, const struct http_options *o,
               struct http **out, char *msg, size_t msz);

/* The port it listens on (useful with port 0). */
int http_port(const struct http *h);

/* Connections open now (parked ones included). */
int http_connections(struct http *h);

/* The Unix socket it listens on too, or NULL. */
const char *http_unix_path(const struct http *h);

/* Ends the connections that did not send their request in time (see
 * conns.h); returns how many. For the owner's periodic housekeeping. */
int http_sweep(struct http *h);

/* Stops accepting connections; those open are served on. */
void http_quiesce(struct http *h);

/* Closes everything and frees h; every parked connection must have been
 * woken first. Accepts NULL. */
void http_stop(struct http *h);

/* The route table, for the metrics labels and the OpenAPI test. */
const struct http_route *http_routes(size_t *n);

/* Whether path matches a route's pattern: "/"-separated segments, each
 * literal or "{name}" with an optional literal suffix ("{id}:cancel");
 * the captured segments go to params in order (server/http_path.c). */
#define HTTP_MAX_PARAMS 4
#define HTTP_PARAM_SIZE 80 /* a SHA-256 in hex (64) and its NUL fit */
int http_path_match(const char *pattern, const char *path,
                    char params[][HTTP_PARAM_SIZE]);

/* ---- for handlers ---- */

struct service *http_service(const struct http_req *r);
struct MHD_Connection *http_connection(const struct http_req *r);
const struct auth_principal *http_who(const struct http_req *r);
/* The request path, and the i-th "{...}" of the route's path. */
const char *http_path(const struct http_req *r);
const char *http_param(const struct http_req *r, int i);
/* Whether the request is a HEAD (its handler is the GET route's). */
int http_is_head(const struct http_req *r);
/* A query argument or header, NULL if absent. */
const char *http_query(const struct http_req *r, const char *key);
const char *http_header(const struct http_req *r, const char *name);
/* The body read so far (all of it, when the handler runs): NUL-ended. */
const char *http_body(const struct http_req *r, size_t *len);

/* A 400 bad-parameter whose errors[] names the query parameter or header
 * key with the formatted detail (docs/service.md, "Errors": a client
 * finds the parameter to fix there, not only in the prose). */
void http_send_bad_parameter(struct http_req *r, const char *key,
                             const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Reads query argument key as an integer in [lo, hi] into *out (dflt if
 * absent). On a bad value sends a 400 naming the parameter and returns
 * -1; the handler then returns. */
int http_query_long(struct http_req *r, const char *key, long lo, long hi,
                    long dflt, long *out);

/* Bytes of the check in a page token (hex-encoded). */
#define HTTP_TOKEN_CHECK 6
/* Room for a page token. */
#define HTTP_TOKEN_SIZE 48

/* The paging arguments of list what (a text that names the list and its
 * filter, e.g. "jobs|state=3|design="): page_size (default dflt; 1..max,
 * a larger one is coerced to max, as AIP-158 says) and page_token (0 for
 * the first page, else the seq below which the page starts). A token is
 * opaque and bound to what: one made for another list or filter is
 * refused. Sends a 400 and returns -1 on bad values. */
int http_query_page(struct http_req *r, const char *what, int dflt, int max,
                    int *size, long long *before);

/* Writes the page_token of list what that continues below seq into buf
 * (HTTP_TOKEN_SIZE bytes). */
void http_page_token(const char *what, long long seq, char *buf, size_t size);

/* State a handler keeps across being parked and woken; free_fn (may be
 * NULL) runs when the request ends. */
void *http_state(const struct http_req *r);
void http_set_state(struct http_req *r, void *state, void (*free_fn)(void *));

/* Whether the If-None-Match header names etag (or is "*"), compared
 * weakly; a malformed header names nothing. */
int http_etag_matches(const struct http_req *r, const char *etag);

/* Whether list v of entity tags (an If-Match or If-None-Match value:
 * "*" or a comma-separated list of [W/]"..." tags, RFC 9110 8.8.3) names
 * etag: 1 yes, 0 no, -1 if v is malformed. weak_ok: weak comparison
 * (If-None-Match), else strong (If-Match: a W/ tag never matches). */
int http_etag_list_match(const char *v, const char *etag, int weak_ok);

enum { HTTP_PRE_NONE, HTTP_PRE_OK, HTTP_PRE_FAILED };

/* The If-Match precondition of the request against the current entity
 * tag of the resource: HTTP_PRE_NONE without the header, HTTP_PRE_OK if
 * it is "*" or names current (strong comparison), HTTP_PRE_FAILED
 * otherwise, a malformed header included. */
int http_if_match(const struct http_req *r, const char *current);

/* The Retry-After (seconds) of the problem the handler sends next. */
void http_set_retry_after(struct http_req *r, int seconds);

#define HTTP_EXTRA_HEADERS 6

/* Extra headers of a response; any may be NULL. */
struct http_headers {
    const char *etag;
    const char *location;
    const char *cache_control;
    const char *name[HTTP_EXTRA_HEADERS];  /* more headers: name[k] with */
    const char *value[HTTP_EXTRA_HEADERS]; /* value[k], up to a NULL name */
};

/* A response with body[0..len) (taken; may be NULL for none). */
void http_send(struct http_req *r, int status, const char *content_type,
               void *body, size_t len, const struct http_headers *h);
/* A response whose body lives as long as the process (an embedded file):
 * borrowed, never copied or freed. */
void http_send_static(struct http_req *r, int status, const char *content_type,
                      const void *body, size_t len,
                      const struct http_headers *h);
/* application/json; body is NUL-terminated text (taken). NULL body means
 * the encoder ran out of memory: a 500 is sent instead. */
void http_send_json(struct http_req *r, int status, char *json,
                    const struct http_headers *h);
void http_send_not_modified(struct http_req *r, const char *etag);
/* A problem+json error with a formatted detail. */
void http_send_problem(struct http_req *r, enum problem_type t, const char *fmt,
                       ...) __attribute__((format(printf, 3, 4)));
/* ... with field errors (param: they name query parameters). */
void http_send_problem_errors(struct http_req *r, enum problem_type t,
                              const char *detail, const struct api_errors *e,
                              int param);
/* The problem for a failed store call: not found, conflict, or 500/503
 * with the store's message logged. */
void http_send_store_error(struct http_req *r, int store_rc, const char *what);
/* A stream: reader produces the body until it returns end of stream
 * (libmicrohttpd's content reader contract); free_fn frees ctx. */
void http_send_stream(struct http_req *r, const char *content_type,
                      ssize_t (*reader)(void *ctx, uint64_t pos, char *buf,
                                        size_t max),
                      void *ctx, void (*free_fn)(void *ctx));

#endif
