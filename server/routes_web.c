/*
 * routes_web.c: the results page. GET / is web/index.html; GET
 * /ui/{file} serves web/{file} (the page's scripts and style),
 * /ui/vendor/{file} web/vendor/{file} (the plotting libraries, copied
 * there from node_modules by the Makefile) and /ui/examples/{file}
 * api/examples/{file} (the cases the submit form starts from).
 *
 * Everything is built into the binary (tools/embed.sh), so a copied
 * swashgap serves its page with no files beside it, and only what was
 * built in can be served: a name is looked up in the embedded table, never
 * on the disk, so no path can escape. A name that is not there is a 404
 * problem like any other.
 *
 * The routes need no token, even with auth on: the page holds no data.
 * Its API calls carry the token the user gives it, and every one is
 * checked as usual.
 *
 * Caching: each file's ETag is a hash of its bytes, made once at the
 * first request (pthread_once; read-only after). Cache-Control no-cache
 * makes the browser revalidate each time, which costs one 304 on
 * loopback and shows a new build at once.
 */
#include <microhttpd.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>

#include "digest.h"
#include "embed.h"
#include "routes.h"

#define WEB_MAX_FILES 256
#define WEB_ETAG_SIZE 24 /* '"' + 16 hex digits + '"' + NUL */
#define WEB_NAME_SIZE 128

static char etags[WEB_MAX_FILES][WEB_ETAG_SIZE];
static pthread_once_t etags_once = PTHREAD_ONCE_INIT;

static void make_etags(void)
{
    unsigned char h[DIGEST_SIZE];
    size_t k;
    int b;

    for (k = 0; k < embed_nfiles && k < WEB_MAX_FILES; k++) {
        char *p = etags[k];

        digest_hash(embed_files[k].data, embed_files[k].size, h);
        *p++ = '"';
        for (b = 0; b < 8; b++, p += 2)
            snprintf(p, 3, "%02x", h[b]);
        *p++ = '"';
        *p = '\0';
    }
}

/* The media type of a file name, by its extension. */
static const char *media_type(const char *name)
{
    static const struct {
        const char *ext, *type;
    } types[] = {
        {".html", "text/html; charset=utf-8"},
        {".js", "text/javascript; charset=utf-8"},
        {".mjs", "text/javascript; charset=utf-8"},
        {".css", "text/css; charset=utf-8"},
        {".json", "application/json"},
        {".svg", "image/svg+xml"},
        {".png", "image/png"},
        {".ico", "image/x-icon"},
    };
    size_t n = strlen(name), k, e;

    for (k = 0; k < sizeof(types) / sizeof(types[0]); k++) {
        e = strlen(types[k].ext);
        if (n > e && !strcmp(name + n - e, types[k].ext))
            return types[k].type;
    }
    return "application/octet-stream";
}

/* Sends the embedded file dir/name, or a 404 naming the request. */
static void send_file(struct http_req *r, const char *dir, const char *name)
{
    const struct embed_file *f;
    struct http_headers h = {.cache_control = "no-cache"};
    char path[WEB_NAME_SIZE];
    size_t k;

    f = NULL;
    if ((size_t)snprintf(path, sizeof(path), "%s%s", dir, name) <
            sizeof(path) &&
        name[0] != '.')
        f = embed_find(path);
    if (!f) {
        http_send_problem(r, PROBLEM_NOT_FOUND, "no file %s", http_path(r));
        return;
    }
    pthread_once(&etags_once, make_etags);
    k = (size_t)(f - embed_files);
    if (k < WEB_MAX_FILES) {
        h.etag = etags[k];
        if (http_etag_matches(r, h.etag)) {
            http_send_not_modified(r, h.etag);
            return;
        }
    }
    /* the page must not be framed by another site, nor its types
     * guessed */
    h.name[0] = "X-Content-Type-Options";
    h.value[0] = "nosniff";
    h.name[1] = "X-Frame-Options";
    h.value[1] = "DENY";
    http_send_static(r, MHD_HTTP_OK, media_type(name), f->data, f->size, &h);
}

void routes_web_index(struct http_req *r)
{
    send_file(r, "web/", "index.html");
}

void routes_web_file(struct http_req *r)
{
    send_file(r, "web/", http_param(r, 0));
}

void routes_web_vendor(struct http_req *r)
{
    send_file(r, "web/vendor/", http_param(r, 0));
}

void routes_web_example(struct http_req *r)
{
    send_file(r, "api/examples/", http_param(r, 0));
}
