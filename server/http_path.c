/*
 * http_path.c: a request path against a route's pattern ("/v1/jobs/{id}",
 * "/v1/jobs/{id}:cancel"), capturing the named segments (see http.h).
 */
#include <string.h>

#include "http.h"

static int param_char(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
           (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
}

/* Matches one path segment seg[0..n) against the pattern segment
 * pat[0..pn); a "{name}suffix" pattern captures into param. */
static int match_segment(const char *pat, size_t pn, const char *seg, size_t n,
                         char *param, int *np)
{
    const char *close;
    size_t sl, k;

    if (pn == 0 || pat[0] != '{')
        return pn == n && !memcmp(pat, seg, n);
    close = memchr(pat, '}', pn);
    if (!close || *np >= HTTP_MAX_PARAMS)
        return 0;
    sl = pn - (size_t)(close + 1 - pat); /* literal suffix length */
    if (n <= sl || memcmp(seg + n - sl, close + 1, sl) ||
        n - sl >= HTTP_PARAM_SIZE)
        return 0;
    for (k = 0; k < n - sl; k++)
        if (!param_char(seg[k]))
            return 0;
    memcpy(param, seg, n - sl);
    param[n - sl] = '\0';
    (*np)++;
    return 1;
}

int http_path_match(const char *pattern, const char *path,
                    char params[][HTTP_PARAM_SIZE])
{
    const char *p = pattern, *u = path;
    int np = 0;

    while (*p && *u) {
        const char *pe, *ue;

        if (*p != '/' || *u != '/')
            return 0;
        p++;
        u++;
        pe = strchr(p, '/');
        ue = strchr(u, '/');
        if (!pe)
            pe = p + strlen(p);
        if (!ue)
            ue = u + strlen(u);
        if (!match_segment(p, (size_t)(pe - p), u, (size_t)(ue - u), params[np],
                           &np))
            return 0;
        p = pe;
        u = ue;
    }
    return *p == '\0' && *u == '\0';
}
