/*
 * openapi_check.c: responses against the OpenAPI document (see
 * openapi_check.h).
 */
#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "openapi_check.h"
#include "tests/unit/testrepo.h"

struct openapi {
    cJSON *doc;
};

struct openapi *openapi_load(void)
{
    char path[4096], *text;
    struct openapi *o;
    size_t len;

    if (test_repo_path(path, sizeof(path), "api/openapi.json"))
        return NULL;
    text = test_read_file(path, &len);
    if (!text)
        return NULL;
    o = calloc(1, sizeof(*o));
    if (o)
        o->doc = cJSON_ParseWithLength(text, len);
    free(text);
    if (o && !o->doc) {
        free(o);
        return NULL;
    }
    return o;
}

void openapi_free(struct openapi *o)
{
    if (!o)
        return;
    cJSON_Delete(o->doc);
    free(o);
}

static void say(char *msg, size_t msz, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void say(char *msg, size_t msz, const char *fmt, ...)
{
    va_list ap;

    va_start(ap, fmt);
    vsnprintf(msg, msz, fmt, ap);
    va_end(ap);
}

/* "#/components/schemas/X" inside the document. */
static const cJSON *resolve(const struct openapi *o, const cJSON *s)
{
    const cJSON *ref = cJSON_GetObjectItemCaseSensitive(s, "$ref");
    const cJSON *node = o->doc;
    char buf[256], *part, *save = NULL;

    if (!cJSON_IsString(ref))
        return s;
    if (strncmp(ref->valuestring, "#/", 2))
        return NULL;
    snprintf(buf, sizeof(buf), "%s", ref->valuestring + 2);
    for (part = strtok_r(buf, "/", &save); part && node;
         part = strtok_r(NULL, "/", &save))
        node = cJSON_GetObjectItemCaseSensitive(node, part);
    return node ? resolve(o, node) : NULL;
}

static int type_is(const cJSON *v, const char *t)
{
    if (!strcmp(t, "object"))
        return cJSON_IsObject(v);
    if (!strcmp(t, "array"))
        return cJSON_IsArray(v);
    if (!strcmp(t, "string"))
        return cJSON_IsString(v);
    if (!strcmp(t, "number"))
        return cJSON_IsNumber(v);
    if (!strcmp(t, "integer"))
        return cJSON_IsNumber(v) && v->valuedouble == floor(v->valuedouble);
    if (!strcmp(t, "boolean"))
        return cJSON_IsBool(v);
    if (!strcmp(t, "null"))
        return cJSON_IsNull(v);
    return 0;
}

static int validate(const struct openapi *o, const cJSON *s, const cJSON *v,
                    const char *at, char *msg, size_t msz);

static int check_type(const cJSON *s, const cJSON *v, const char *at, char *msg,
                      size_t msz)
{
    const cJSON *t = cJSON_GetObjectItemCaseSensitive(s, "type"), *e;

    if (!t)
        return 0;
    if (cJSON_IsString(t)) {
        if (type_is(v, t->valuestring))
            return 0;
        say(msg, msz, "%s: not of type %s", at, t->valuestring);
        return -1;
    }
    cJSON_ArrayForEach(e, t) if (type_is(v, e->valuestring)) return 0;
    say(msg, msz, "%s: of none of the allowed types", at);
    return -1;
}

static int check_enum(const cJSON *s, const cJSON *v, const char *at, char *msg,
                      size_t msz)
{
    const cJSON *en = cJSON_GetObjectItemCaseSensitive(s, "enum"), *e;

    if (!en)
        return 0;
    cJSON_ArrayForEach(e, en) if (cJSON_Compare(e, v, 1)) return 0;
    say(msg, msz, "%s: not one of the enum values", at);
    return -1;
}

static int check_bounds(const cJSON *s, const cJSON *v, const char *at,
                        char *msg, size_t msz)
{
    const cJSON *lo = cJSON_GetObjectItemCaseSensitive(s, "minimum");
    const cJSON *hi = cJSON_GetObjectItemCaseSensitive(s, "maximum");
    const cJSON *xlo = cJSON_GetObjectItemCaseSensitive(s, "exclusiveMinimum");
    const cJSON *xhi = cJSON_GetObjectItemCaseSensitive(s, "exclusiveMaximum");
    const cJSON *ln = cJSON_GetObjectItemCaseSensitive(s, "minLength");
    const cJSON *lx = cJSON_GetObjectItemCaseSensitive(s, "maxLength");

    if (cJSON_IsNumber(v) && ((lo && v->valuedouble < lo->valuedouble) ||
                              (hi && v->valuedouble > hi->valuedouble) ||
                              (xlo && !(v->valuedouble > xlo->valuedouble)) ||
                              (xhi && !(v->valuedouble < xhi->valuedouble)))) {
        say(msg, msz, "%s: %g out of range", at, v->valuedouble);
        return -1;
    }
    if (cJSON_IsString(v) &&
        ((ln && strlen(v->valuestring) < (size_t)ln->valuedouble) ||
         (lx && strlen(v->valuestring) > (size_t)lx->valuedouble))) {
        say(msg, msz, "%s: string length out of range", at);
        return -1;
    }
    return 0;
}

static int check_object(const struct openapi *o, const cJSON *s, const cJSON *v,
                        const char *at, char *msg, size_t msz)
{
    const cJSON *req = cJSON_GetObjectItemCaseSensitive(s, "required");
    const cJSON *props = cJSON_GetObjectItemCaseSensitive(s, "properties");
    const cJSON *add =
        cJSON_GetObjectItemCaseSensitive(s, "additionalProperties");
    const cJSON *e, *m;
    char sub[512];

    if (!cJSON_IsObject(v))
        return 0;
    cJSON_ArrayForEach(e, req)
    {
        if (!cJSON_GetObjectItemCaseSensitive(v, e->valuestring)) {
            say(msg, msz, "%s: misses required \"%s\"", at, e->valuestring);
            return -1;
        }
    }
    cJSON_ArrayForEach(m, v)
    {
        const cJSON *ps = cJSON_GetObjectItemCaseSensitive(props, m->string);

        snprintf(sub, sizeof(sub), "%s/%s", at, m->string);
        if (ps) {
            if (validate(o, ps, m, sub, msg, msz))
                return -1;
        } else if (cJSON_IsFalse(add)) {
            say(msg, msz, "%s: not in the schema", sub);
            return -1;
        }
    }
    return 0;
}

static int check_array(const struct openapi *o, const cJSON *s, const cJSON *v,
                       const char *at, char *msg, size_t msz)
{
    const cJSON *items = cJSON_GetObjectItemCaseSensitive(s, "items");
    const cJSON *prefix = cJSON_GetObjectItemCaseSensitive(s, "prefixItems");
    const cJSON *mn = cJSON_GetObjectItemCaseSensitive(s, "minItems");
    const cJSON *mx = cJSON_GetObjectItemCaseSensitive(s, "maxItems");
    const cJSON *e;
    char sub[512];
    int k = 0, n;

    if (!cJSON_IsArray(v))
        return 0;
    n = cJSON_GetArraySize(v);
    if ((mn && n < mn->valueint) || (mx && n > mx->valueint)) {
        say(msg, msz, "%s: %d items out of range", at, n);
        return -1;
    }
    cJSON_ArrayForEach(e, v)
    {
        /* JSON Schema 2020-12: prefixItems for the first elements, items
         * for the rest */
        const cJSON *each = k < cJSON_GetArraySize(prefix)
                                ? cJSON_GetArrayItem(prefix, k)
                                : items;

        snprintf(sub, sizeof(sub), "%s/%d", at, k++);
        if (each && validate(o, each, e, sub, msg, msz))
            return -1;
    }
    return 0;
}

static int check_of(const struct openapi *o, const cJSON *s, const cJSON *v,
                    const char *at, char *msg, size_t msz)
{
    const cJSON *one = cJSON_GetObjectItemCaseSensitive(s, "oneOf");
    const cJSON *any = cJSON_GetObjectItemCaseSensitive(s, "anyOf");
    const cJSON *list = one ? one : any, *e;
    char scratch[256];
    int hits = 0;

    if (!list)
        return 0;
    cJSON_ArrayForEach(e, list) hits +=
        validate(o, e, v, at, scratch, sizeof(scratch)) == 0;
    if ((one && hits == 1) || (!one && hits >= 1))
        return 0;
    say(msg, msz, "%s: matches %d of the %s alternatives", at, hits,
        one ? "oneOf" : "anyOf");
    return -1;
}

static int validate(const struct openapi *o, const cJSON *s, const cJSON *v,
                    const char *at, char *msg, size_t msz)
{
    s = resolve(o, s);
    if (!s) {
        say(msg, msz, "%s: unresolvable $ref", at);
        return -1;
    }
    if (check_type(s, v, at, msg, msz) || check_enum(s, v, at, msg, msz) ||
        check_bounds(s, v, at, msg, msz) || check_of(o, s, v, at, msg, msz) ||
        check_object(o, s, v, at, msg, msz) ||
        check_array(o, s, v, at, msg, msz))
        return -1;
    return 0;
}

/* Whether the path segment matches the template segment. */
static int seg_match(const char *t, size_t tn, const char *p, size_t pn)
{
    const char *close;
    size_t sl;

    if (tn == 0 || t[0] != '{')
        return tn == pn && !memcmp(t, p, pn);
    close = memchr(t, '}', tn);
    if (!close)
        return 0;
    sl = tn - (size_t)(close + 1 - t);
    return pn > sl && !memcmp(p + pn - sl, close + 1, sl);
}

static int path_match(const char *t, const char *p)
{
    while (*t && *p) {
        const char *te = strchr(t + 1, '/'), *pe = strchr(p + 1, '/');

        if (*t != '/' || *p != '/')
            return 0;
        if (!te)
            te = t + strlen(t);
        if (!pe)
            pe = p + strlen(p);
        if (!seg_match(t + 1, (size_t)(te - t - 1), p + 1,
                       (size_t)(pe - p - 1)))
            return 0;
        t = te;
        p = pe;
    }
    return !*t && !*p;
}

const char *openapi_template(struct openapi *o, const char *path)
{
    const cJSON *paths = cJSON_GetObjectItemCaseSensitive(o->doc, "paths");
    const cJSON *e;

    /* literal templates first: "/v1/jobs/{id}" must not take ":cancel" */
    cJSON_ArrayForEach(e, paths) if (!strchr(e->string, '{') &&
                                     !strcmp(e->string, path)) return e->string;
    cJSON_ArrayForEach(e, paths) if (path_match(e->string, path) &&
                                     strchr(e->string, ':')) return e->string;
    cJSON_ArrayForEach(e,
                       paths) if (path_match(e->string, path)) return e->string;
    return NULL;
}

static const cJSON *operation(struct openapi *o, const char *method,
                              const char *tmpl)
{
    const cJSON *paths = cJSON_GetObjectItemCaseSensitive(o->doc, "paths");
    const cJSON *item = cJSON_GetObjectItemCaseSensitive(paths, tmpl);
    char m[16];
    size_t k;

    for (k = 0; method[k] && k + 1 < sizeof(m); k++)
        m[k] = (char)tolower((unsigned char)method[k]);
    m[k] = '\0';
    return cJSON_GetObjectItemCaseSensitive(item, m);
}

int openapi_has(struct openapi *o, const char *method, const char *tmpl)
{
    return operation(o, method, tmpl) != NULL;
}

void openapi_each(struct openapi *o,
                  void (*fn)(void *ctx, const char *method, const char *tmpl),
                  void *ctx)
{
    const cJSON *paths = cJSON_GetObjectItemCaseSensitive(o->doc, "paths");
    const cJSON *p, *m;
    char up[16];
    size_t k;

    cJSON_ArrayForEach(p, paths) cJSON_ArrayForEach(m, p)
    {
        for (k = 0; m->string[k] && k + 1 < sizeof(up); k++)
            up[k] = (char)toupper((unsigned char)m->string[k]);
        up[k] = '\0';
        fn(ctx, up, p->string);
    }
}

static int check_body(struct openapi *o, const cJSON *schema, const char *body,
                      size_t len, char *msg, size_t msz)
{
    cJSON *v = cJSON_ParseWithLength(body, len);
    int rc;

    if (!v) {
        say(msg, msz, "the body is not JSON: %.200s", body);
        return -1;
    }
    rc = validate(o, schema, v, "", msg, msz);
    cJSON_Delete(v);
    return rc;
}

int openapi_check(struct openapi *o, const char *method, const char *path,
                  long status, const char *content_type, const char *body,
                  size_t len, char *msg, size_t msz)
{
    const char *tmpl = openapi_template(o, path);
    const cJSON *op, *resps, *r, *content, *media, *schema;
    char code[8], mt[96];

    if (!tmpl) {
        say(msg, msz, "%s is not a documented path", path);
        return -1;
    }
    op = operation(o, method, tmpl);
    if (!op) {
        say(msg, msz, "%s %s is not documented", method, tmpl);
        return -1;
    }
    resps = cJSON_GetObjectItemCaseSensitive(op, "responses");
    snprintf(code, sizeof(code), "%ld", status);
    r = cJSON_GetObjectItemCaseSensitive(resps, code);
    if (!r)
        r = cJSON_GetObjectItemCaseSensitive(resps, "default");
    r = r ? resolve(o, r) : NULL;
    if (!r) {
        say(msg, msz, "%s %s: status %ld is not documented", method, tmpl,
            status);
        return -1;
    }
    content = cJSON_GetObjectItemCaseSensitive(r, "content");
    if (!content) {
        if (len == 0)
            return 0;
        say(msg, msz, "%s %s %ld: a body where none is documented", method,
            tmpl, status);
        return -1;
    }
    snprintf(mt, sizeof(mt), "%s", content_type ? content_type : "");
    mt[strcspn(mt, "; ")] = '\0';
    media = cJSON_GetObjectItemCaseSensitive(content, mt);
    if (!media) {
        say(msg, msz, "%s %s %ld: media type '%s' is not documented", method,
            tmpl, status, mt);
        return -1;
    }
    schema = cJSON_GetObjectItemCaseSensitive(media, "schema");
    if (!strstr(mt, "json") || !schema)
        return 0;
    if (check_body(o, schema, body, len, msg, msz)) {
        size_t n = strlen(msg);

        snprintf(msg + n, msz - n, " (%s %s %ld)", method, tmpl, status);
        return -1;
    }
    return 0;
}

int openapi_check_schema(struct openapi *o, const char *name, const char *body,
                         char *msg, size_t msz)
{
    cJSON *s = cJSON_CreateObject();
    char ref[128];
    int rc;

    snprintf(ref, sizeof(ref), "#/components/schemas/%s", name);
    cJSON_AddStringToObject(s, "$ref", ref);
    rc = check_body(o, s, body, strlen(body), msg, msz);
    cJSON_Delete(s);
    return rc;
}
