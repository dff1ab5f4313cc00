/*
 * client.c: libcurl requests with capped buffers (see client.h).
 *
 * Invariant: the easy handle is reset of per-request options before each
 * request, so nothing of one request leaks into the next but the
 * connection, which libcurl keeps alive.
 */
#include <curl/curl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "client.h"

struct client {
    CURL *curl;
    char *base;
    char auth[160];
    char unix_path[108]; /* "": TCP */
    volatile sig_atomic_t *abort;
    const struct client_request *req;
    struct client_response *resp;
};

int client_global_init(void)
{
    return curl_global_init(CURL_GLOBAL_DEFAULT) == CURLE_OK ? 0 : -1;
}

struct client *client_create(const char *base_url, const char *token,
                             volatile sig_atomic_t *abort)
{
    struct client *c = calloc(1, sizeof(*c));

    if (!c)
        return NULL;
    c->curl = curl_easy_init();
    c->base = strdup(base_url);
    if (!c->curl || !c->base) {
        client_destroy(c);
        return NULL;
    }
    if (token)
        snprintf(c->auth, sizeof(c->auth), "Authorization: Bearer %s", token);
    c->abort = abort;
    return c;
}

int client_set_unix_socket(struct client *c, const char *path)
{
    if (path && strlen(path) >= sizeof(c->unix_path))
        return -1;
    snprintf(c->unix_path, sizeof(c->unix_path), "%s", path ? path : "");
    return 0;
}

void client_destroy(struct client *c)
{
    if (!c)
        return;
    if (c->curl)
        curl_easy_cleanup(c->curl);
    free(c->base);
    free(c);
}

static size_t on_body(char *data, size_t size, size_t n, void *cls)
{
    struct client *c = cls;
    size_t len = size * n;

    if (c->req->sink)
        return c->req->sink(c->req->sink_ctx, data, len) ? 0 : len;
    return buf_append(&c->resp->body, data, len) == BUF_OK ? len : 0;
}

static size_t on_header(char *data, size_t size, size_t n, void *cls)
{
    struct client *c = cls;
    size_t len = size * n;

    /* a final answer after "100 Continue" starts the headers afresh */
    if (len > 5 && !strncmp(data, "HTTP/", 5))
        c->resp->headers.len = 0;
    return buf_append(&c->resp->headers, data, len) == BUF_OK ? len : 0;
}

static int on_progress(void *cls, curl_off_t dt, curl_off_t dn, curl_off_t ut,
                       curl_off_t un)
{
    struct client *c = cls;

    (void)dt;
    (void)dn;
    (void)ut;
    (void)un;
    return c->abort && *c->abort ? 1 : 0;
}

/* Sets the per-request options; returns the header list to free. */
static struct curl_slist *set_options(struct client *c,
                                      const struct client_request *q, char *url,
                                      size_t usz, int *ok)
{
    struct curl_slist *h = NULL, *t;
    char ct[128];
    size_t k;
    CURL *e = c->curl;

    *ok = 1;
    snprintf(url, usz, "%s%s", c->base, q->path);
    if (c->auth[0] && !q->no_token)
        h = curl_slist_append(h, c->auth);
    if (q->body) {
        snprintf(ct, sizeof(ct), "Content-Type: %s",
                 q->content_type ? q->content_type : "application/json");
        t = curl_slist_append(h, ct);
        h = t ? t : h;
        *ok &= t != NULL;
    }
    t = curl_slist_append(h, "Expect:"); /* no 100-continue round trip */
    h = t ? t : h;
    *ok &= t != NULL;
    for (k = 0; q->headers && q->headers[k]; k++) {
        t = curl_slist_append(h, q->headers[k]);
        h = t ? t : h;
        *ok &= t != NULL;
    }
    curl_easy_reset(e);
    *ok &= curl_easy_setopt(e, CURLOPT_URL, url) == CURLE_OK;
    if (c->unix_path[0])
        *ok &= curl_easy_setopt(e, CURLOPT_UNIX_SOCKET_PATH, c->unix_path) ==
               CURLE_OK;
    *ok &= curl_easy_setopt(e, CURLOPT_NOSIGNAL, 1L) == CURLE_OK;
    *ok &= curl_easy_setopt(e, CURLOPT_CUSTOMREQUEST, q->method) == CURLE_OK;
    *ok &= curl_easy_setopt(e, CURLOPT_HTTPHEADER, h) == CURLE_OK;
    *ok &= curl_easy_setopt(e, CURLOPT_WRITEFUNCTION, on_body) == CURLE_OK;
    *ok &= curl_easy_setopt(e, CURLOPT_WRITEDATA, c) == CURLE_OK;
    *ok &= curl_easy_setopt(e, CURLOPT_HEADERFUNCTION, on_header) == CURLE_OK;
    *ok &= curl_easy_setopt(e, CURLOPT_HEADERDATA, c) == CURLE_OK;
    *ok &= curl_easy_setopt(e, CURLOPT_TIMEOUT_MS, q->timeout_ms) == CURLE_OK;
    *ok &= curl_easy_setopt(e, CURLOPT_CONNECTTIMEOUT_MS, 5000L) == CURLE_OK;
    *ok &= curl_easy_setopt(e, CURLOPT_NOPROGRESS, 0L) == CURLE_OK;
    *ok &=
        curl_easy_setopt(e, CURLOPT_XFERINFOFUNCTION, on_progress) == CURLE_OK;
    *ok &= curl_easy_setopt(e, CURLOPT_XFERINFODATA, c) == CURLE_OK;
    if (!strcmp(q->method, "GET"))
        *ok &= curl_easy_setopt(e, CURLOPT_HTTPGET, 1L) == CURLE_OK;
    /* the answer to HEAD has the headers of a body that does not come */
    if (!strcmp(q->method, "HEAD"))
        *ok &= curl_easy_setopt(e, CURLOPT_NOBODY, 1L) == CURLE_OK;
    if (q->body) {
        *ok &= curl_easy_setopt(e, CURLOPT_POSTFIELDS, q->body) == CURLE_OK;
        *ok &= curl_easy_setopt(e, CURLOPT_POSTFIELDSIZE_LARGE,
                                (curl_off_t)q->len) == CURLE_OK;
    }
    return h;
}

int client_do(struct client *c, const struct client_request *q,
              struct client_response *r)
{
    char url[1024];
    struct curl_slist *h;
    CURLcode rc;
    int ok;

    memset(r, 0, sizeof(*r));
    buf_init(&r->body, CLIENT_BODY_CAP);
    buf_init(&r->headers, 64 * 1024);
    c->req = q;
    c->resp = r;
    h = set_options(c, q, url, sizeof(url), &ok);
    if (!ok) {
        curl_slist_free_all(h);
        snprintf(r->error, sizeof(r->error), "cannot set up the request");
        return -1;
    }
    rc = curl_easy_perform(c->curl);
    curl_slist_free_all(h);
    if (curl_easy_getinfo(c->curl, CURLINFO_RESPONSE_CODE, &r->status) !=
        CURLE_OK)
        r->status = 0;
    /* a sink that says stop ends the transfer as a write error */
    if (rc == CURLE_OK || (rc == CURLE_WRITE_ERROR && q->sink))
        return 0;
    snprintf(r->error, sizeof(r->error), "%s %.120s: %s", q->method, url,
             curl_easy_strerror(rc));
    return -1;
}

void client_response_free(struct client_response *r)
{
    buf_free(&r->body);
    buf_free(&r->headers);
}

const char *client_header(const struct client_response *r, const char *name,
                          char *buf, size_t size)
{
    const char *p = r->headers.data;
    size_t n = strlen(name);

    while (p && *p) {
        const char *eol = strchr(p, '\n');
        size_t len = eol ? (size_t)(eol - p) : strlen(p);

        if (len > n && p[n] == ':' && !strncasecmp(p, name, n)) {
            const char *v = p + n + 1;
            size_t vl;

            while (*v == ' ')
                v++;
            vl = (size_t)(p + len - v);
            while (vl && (v[vl - 1] == '\r' || v[vl - 1] == ' '))
                vl--;
            snprintf(buf, size, "%.*s", (int)vl, v);
            return buf;
        }
        p = eol ? eol + 1 : NULL;
    }
    return NULL;
}
