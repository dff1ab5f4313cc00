/*
 * http_params.c: what a route reads from its request beyond the path:
 * integer query parameters, page tokens (opaque, bound to their list's
 * filter: AIP-158) and entity-tag preconditions (RFC 9110). Only http.h's
 * accessors reach the request, so this file knows nothing of the server.
 */
#include <limits.h>
#include <microhttpd.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "digest.h"
#include "http.h"

void http_send_bad_parameter(struct http_req *r, const char *key,
                             const char *fmt, ...)
{
    struct api_errors e;
    va_list ap;

    memset(&e, 0, sizeof(e));
    e.n = 1;
    snprintf(e.e[0].pointer, sizeof(e.e[0].pointer), "%s", key);
    va_start(ap, fmt);
    vsnprintf(e.e[0].detail, sizeof(e.e[0].detail), fmt, ap);
    va_end(ap);
    http_send_problem_errors(r, PROBLEM_BAD_PARAMETER, e.e[0].detail, &e, 1);
}

int http_query_long(struct http_req *r, const char *key, long lo, long hi,
                    long dflt, long *out)
{
    const char *v = http_query(r, key);
    char *end;
    long x;

    *out = dflt;
    if (!v)
        return 0;
    x = strtol(v, &end, 10);
    if (end == v || *end || x < lo || x > hi) {
        http_send_bad_parameter(r, key, "must be an integer in [%ld, %ld]", lo,
                                hi);
        return -1;
    }
    *out = x;
    return 0;
}

/* The mask and check of a page token: BLAKE2b of the list's filter
 * (what), and of the filter with the position. */
static void token_keys(const char *what, uint64_t seq, uint64_t *mask,
                       unsigned char check[DIGEST_SIZE])
{
    unsigned char h[DIGEST_SIZE];
    char text[600];
    int k;

    digest_hash(what, strlen(what), h);
    *mask = 0;
    for (k = 0; k < 8; k++)
        *mask = *mask << 8 | h[k];
    snprintf(text, sizeof(text), "%s|%llu", what, (unsigned long long)seq);
    digest_hash(text, strlen(text), check);
}

void http_page_token(const char *what, long long seq, char *buf, size_t size)
{
    unsigned char check[DIGEST_SIZE];
    uint64_t mask;
    size_t k, n = 0;

    token_keys(what, (uint64_t)seq, &mask, check);
    n += (size_t)snprintf(buf, size, "%016llx",
                          (unsigned long long)((uint64_t)seq ^ mask));
    for (k = 0; k < HTTP_TOKEN_CHECK && n < size; k++)
        n += (size_t)snprintf(buf + n, size - n, "%02x", check[k]);
}

/* The position a page token of list what names; 0 if it is not one this
 * server made for that list. */
static long long page_token_seq(const char *what, const char *t)
{
    unsigned char check[DIGEST_SIZE];
    char hex[17], want[64];
    uint64_t x, mask, seq;
    char *end;

    if (strlen(t) != 16 + 2 * HTTP_TOKEN_CHECK)
        return 0;
    memcpy(hex, t, 16);
    hex[16] = '\0';
    x = strtoull(hex, &end, 16);
    if (*end)
        return 0;
    token_keys(what, 0, &mask, check);
    seq = x ^ mask;
    if (seq == 0 || seq > INT64_MAX)
        return 0;
    http_page_token(what, (long long)seq, want, sizeof(want));
    return strcmp(want, t) ? 0 : (long long)seq;
}

int http_query_page(struct http_req *r, const char *what, int dflt, int max,
                    int *size, long long *before)
{
    const char *t = http_query(r, "page_token");
    long n;

    /* AIP-158: a page_size above the maximum is coerced to it */
    if (http_query_long(r, "page_size", 0, LONG_MAX, 0, &n) < 0)
        return -1;
    *size = n == 0 ? dflt : n > max ? max : (int)n;
    *before = 0;
    if (!t || !*t)
        return 0;
    *before = page_token_seq(what, t);
    if (*before <= 0) {
        http_send_bad_parameter(
            r, "page_token",
            "is not a page_token this server gave out for this "
            "list and filter");
        return -1;
    }
    return 0;
}

/* The next entity tag of list *p (RFC 9110 8.8.3: [W/] DQUOTE *etagc
 * DQUOTE, elements separated by commas and optional white space): 1 with
 * the opaque tag in [*tag, *tag + *n) (quotes included) and *weak, 0 at
 * the end of the list, -1 if the list is malformed. */
static int next_etag(const char **p, const char **tag, size_t *n, int *weak)
{
    const char *s = *p, *q;

    while (*s == ' ' || *s == '\t' || *s == ',')
        s++;
    if (!*s)
        return 0;
    *weak = s[0] == 'W' && s[1] == '/';
    if (*weak)
        s += 2;
    if (*s != '"')
        return -1;
    for (q = s + 1; *q && *q != '"'; q++)
        if ((unsigned char)*q < 0x21 || *q == 0x7f)
            return -1;
    if (*q != '"')
        return -1;
    *tag = s;
    *n = (size_t)(q + 1 - s);
    s = q + 1;
    while (*s == ' ' || *s == '\t')
        s++;
    if (*s && *s != ',')
        return -1;
    *p = s;
    return 1;
}

int http_etag_list_match(const char *v, const char *etag, int weak_ok)
{
    const char *p = v, *tag, *mine = etag;
    size_t n, mn;
    int weak, rc, mine_weak = etag[0] == 'W' && etag[1] == '/';

    while (*p == ' ' || *p == '\t')
        p++;
    if (p[0] == '*') {
        for (p++; *p == ' ' || *p == '\t'; p++)
            ;
        return *p ? -1 : 1;
    }
    if (mine_weak)
        mine += 2;
    mn = strlen(mine);
    while ((rc = next_etag(&p, &tag, &n, &weak)) == 1) {
        /* strong comparison: neither may be weak (RFC 9110 8.8.3.2) */
        if ((weak_ok || (!weak && !mine_weak)) && n == mn &&
            !memcmp(tag, mine, n)) {
            /* the rest must still parse */
            while ((rc = next_etag(&p, &tag, &n, &weak)) == 1)
                ;
            return rc < 0 ? -1 : 1;
        }
    }
    return rc;
}

int http_etag_matches(const struct http_req *r, const char *etag)
{
    const char *inm = http_header(r, MHD_HTTP_HEADER_IF_NONE_MATCH);

    /* weak comparison, as RFC 9110 wants for If-None-Match; a malformed
     * header is no match, so the full answer goes out */
    return inm && http_etag_list_match(inm, etag, 1) == 1;
}

int http_if_match(const struct http_req *r, const char *current)
{
    const char *v = http_header(r, MHD_HTTP_HEADER_IF_MATCH);

    if (!v)
        return HTTP_PRE_NONE;
    return http_etag_list_match(v, current, 0) == 1 ? HTTP_PRE_OK
                                                    : HTTP_PRE_FAILED;
}
