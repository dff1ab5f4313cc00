/*
 * client.h: a small HTTP client on libcurl, for the worker loop and the
 * integration tests: one request at a time on a reused connection, the
 * bearer token sent with each, the body and headers of the answer kept in
 * capped buffers (or the body streamed to a callback, for event streams).
 *
 * Not thread-safe: one handle per thread. client_global_init() must run
 * once before any thread creates a handle.
 */
#ifndef SWASHGAP_CLIENT_H
#define SWASHGAP_CLIENT_H

#include <signal.h>
#include <stddef.h>

#include "buf.h"

#define CLIENT_BODY_CAP (512 * 1024 * 1024)

struct client;

struct client_response {
    long status;        /* 0: no answer (see the return code) */
    struct buf body;    /* NUL-terminated */
    struct buf headers; /* raw header lines */
    char error[256];    /* transport error text */
};

/* A streaming body sink: returns 0 to go on, nonzero to stop. */
typedef int (*client_sink_fn)(void *ctx, const char *data, size_t n);

struct client_request {
    const char *method;       /* "GET", "POST", "PUT", "DELETE" */
    const char *path;         /* "/v1/jobs", appended to the base URL */
    const char *content_type; /* for body; NULL: application/json */
    const void *body;
    size_t len;
    const char *const *headers; /* extra "Name: value", NULL-ended */
    long timeout_ms;            /* whole request; 0: none */
    client_sink_fn sink;        /* may be NULL: keep the body */
    void *sink_ctx;
    int no_token; /* do not send the handle's token */
};

/* Process-wide libcurl set-up; 0 or -1. */
int client_global_init(void);

/* base_url "http://127.0.0.1:8080" (copied); token may be NULL. abort
 * (may be NULL) stops a transfer soon after it becomes nonzero. Returns
 * NULL if out of memory. */
struct client *client_create(const char *base_url, const char *token,
                             volatile sig_atomic_t *abort);
void client_destroy(struct client *c);

/* Connects to path, a Unix socket, instead of the base URL's host and
 * port (which still make the Host header); NULL: TCP again. Copied;
 * 0, or -1 if the path is too long. */
int client_set_unix_socket(struct client *c, const char *path);

/* Performs one request. Returns 0 when an answer came (any status), or
 * -1 with resp->error set when none did. resp must be freed with
 * client_response_free() in both cases. */
int client_do(struct client *c, const struct client_request *req,
              struct client_response *resp);

void client_response_free(struct client_response *r);

/* The value of header name in r (case-insensitive), copied into buf;
 * NULL if absent. */
const char *client_header(const struct client_response *r, const char *name,
                          char *buf, size_t size);

#endif
