/*
 * spec.c: the engine that parses and writes JSON objects against the
 * declarative tables of spec.h.
 *
 * A parse walks the members of each object in document order, so errors
 * come out in document order; a member is looked up in its table by key
 * (tables are short: a linear search). The JSON pointer of the current
 * value is kept in one buffer that grows by one escaped token per level
 * and shrinks back on return. Errors beyond API_MAX_FIELD_ERRORS are
 * counted but not kept. The text of the document has passed
 * json_syntax_check(), so every string is valid UTF-8.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "spec.h"

#define POINTER_MAX 512

struct parser {
    struct api_errors *err;
    char ptr[POINTER_MAX];
    size_t len;
    int count;
};

/* ---- errors and messages ------------------------------------------------ */

/* Copies at most n-1 bytes of src to dst without splitting a UTF-8
 * sequence, replacing control characters by '?' (they come from user
 * text and end up in terminals and logs). */
static void copy_clean(char *dst, size_t n, const char *src)
{
    size_t k = 0, len = strlen(src);

    if (len > n - 1) {
        len = n - 1;
        while (len > 0 && ((unsigned char)src[len] & 0xC0) == 0x80)
            len--;
    }
    for (k = 0; k < len; k++) {
        unsigned char c = (unsigned char)src[k];

        dst[k] = (c < 0x20 || c == 0x7F) ? '?' : (char)c;
    }
    dst[len] = '\0';
}

void spec_error(struct api_errors *err, const char *pointer, const char *fmt,
                ...)
{
    struct api_field_error *e;
    va_list ap;

    if (err->n >= API_MAX_FIELD_ERRORS) {
        err->truncated = 1;
        return;
    }
    e = &err->e[err->n++];
    copy_clean(e->pointer, sizeof(e->pointer), pointer);
    va_start(ap, fmt);
    vsnprintf(e->detail, sizeof(e->detail), fmt, ap);
    va_end(ap);
}

static void perr(struct parser *p, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void perr(struct parser *p, const char *fmt, ...)
{
    char detail[sizeof(p->err->e[0].detail)];
    va_list ap;

    p->count++;
    va_start(ap, fmt);
    vsnprintf(detail, sizeof(detail), fmt, ap);
    va_end(ap);
    spec_error(p->err, p->ptr, "%s", detail);
}

char *spec_format_number(char *buf, size_t n, double v)
{
    snprintf(buf, n, "%.6g", v);
    return buf;
}

static const char *kind(const cJSON *v)
{
    if (cJSON_IsNull(v))
        return "null";
    if (cJSON_IsBool(v))
        return "a boolean";
    if (cJSON_IsNumber(v))
        return "a number";
    if (cJSON_IsString(v))
        return "a string";
    if (cJSON_IsArray(v))
        return "an array";
    if (cJSON_IsObject(v))
        return "an object";
    return "an invalid value";
}

/* " m" for a unit, "" for none or "1". */
static void unit_suffix(char *buf, size_t n, const char *unit)
{
    if (!unit || !unit[0] || !strcmp(unit, "1"))
        buf[0] = '\0';
    else
        snprintf(buf, n, " %s", unit);
}

/* The user's string for a message: quoted, at most 40 bytes, cleaned. */
static void quote_user(char *buf, size_t n, const char *s)
{
    char part[44];

    copy_clean(part, sizeof(part) - 3, s);
    snprintf(buf, n, "\"%s%s\"", part, strlen(s) > strlen(part) ? "..." : "");
}

/* ---- JSON pointer -------------------------------------------------------- */

static size_t ptr_push(struct parser *p, const char *key)
{
    size_t old = p->len;
    const char *s;

    if (p->len + 1 < POINTER_MAX)
        p->ptr[p->len++] = '/';
    for (s = key; *s; s++) {
        const char *esc = *s == '~' ? "~0" : *s == '/' ? "~1" : NULL;
        size_t need = esc ? 2 : 1;

        if (p->len + need >= POINTER_MAX)
            break;
        if (esc) {
            memcpy(p->ptr + p->len, esc, 2);
        } else {
            p->ptr[p->len] = *s;
        }
        p->len += need;
    }
    p->ptr[p->len] = '\0';
    return old;
}

static size_t ptr_push_index(struct parser *p, int i)
{
    char tok[16];

    snprintf(tok, sizeof(tok), "%d", i);
    return ptr_push(p, tok);
}

static void ptr_pop(struct parser *p, size_t old)
{
    p->len = old;
    p->ptr[old] = '\0';
}

/* ---- values -------------------------------------------------------------- */

static void *at(void *base, size_t off)
{
    return (char *)base + off;
}

static const void *cat(const void *base, size_t off)
{
    return (const char *)base + off;
}

static void set_has(const struct spec_field *f, void *base, int has)
{
    if (f->flags & SPEC_HAS)
        *(int *)at(base, f->has_offset) = has;
}

/* Checks v against [lo, hi] with the field's open/closed bounds; returns 0
 * or reports and returns -1. */
static int check_range(struct parser *p, const struct spec_field *f, double v,
                       double lo, double hi, int open_lo, int open_hi)
{
    char b[32], g[32], u[24];
    int below = open_lo ? !(v > lo) : !(v >= lo);
    int above = open_hi ? !(v < hi) : !(v <= hi);

    if (!below && !above)
        return 0;
    unit_suffix(u, sizeof(u), f->unit);
    spec_format_number(b, sizeof(b), below ? lo : hi);
    spec_format_number(g, sizeof(g), v);
    if (!strcmp(b, g))
        snprintf(g, sizeof(g), "%.17g", v);
    if (below)
        perr(p, "must be %s %s%s (got %s)", open_lo ? ">" : ">=", b, u, g);
    else
        perr(p, "must be %s %s%s (got %s)", open_hi ? "<" : "<=", b, u, g);
    return -1;
}

/* One number of field f, element k (-1: a scalar). */
static int parse_number(struct parser *p, const struct spec_field *f, int k,
                        const cJSON *v, double *out)
{
    double x, lo = f->min, hi = f->max;
    int open_lo = (f->flags & SPEC_MIN_OPEN) != 0;
    int open_hi = (f->flags & SPEC_MAX_OPEN) != 0;
    char g[32];

    *out = NAN;
    if (!cJSON_IsNumber(v)) {
        perr(p, "must be a number (got %s)", kind(v));
        return -1;
    }
    x = v->valuedouble;
    if (!isfinite(x)) {
        perr(p, "must be a finite number (got one too large for a double)");
        return -1;
    }
    if (f->type == SPEC_INTEGER && x != floor(x)) {
        perr(p, "must be an integer (got %s)",
             spec_format_number(g, sizeof(g), x));
        return -1;
    }
    if (k >= 0 && f->bounds) {
        lo = f->bounds[k][0];
        hi = f->bounds[k][1];
        open_lo = open_hi = 0;
    }
    if (check_range(p, f, x, lo, hi, open_lo, open_hi))
        return -1;
    *out = x;
    return 0;
}

static void store_number(const struct spec_field *f, void *base, int k,
                         double x)
{
    if (f->type == SPEC_INTEGER) {
        int *dst = at(base, f->offset);

        dst[k] = isfinite(x) ? (int)x : SPEC_BAD_INT;
    } else {
        double *dst = at(base, f->offset);

        dst[k] = x;
    }
}

/* Stores the value of a member that failed, so that cross-field checks
 * see it as unknown. */
static void mark_bad(const struct spec_field *f, void *base)
{
    int k, n = f->len > 0 ? f->len : f->len == SPEC_VARLEN ? f->max_len : 1;

    switch (f->type) {
    case SPEC_NUMBER:
    case SPEC_INTEGER:
        for (k = 0; k < n; k++)
            store_number(f, base, k, NAN);
        if (f->len == SPEC_VARLEN)
            *(int *)at(base, f->count_offset) = SPEC_BAD_INT;
        break;
    case SPEC_BOOL:
    case SPEC_ENUM:
        *(int *)at(base, f->offset) = SPEC_BAD_INT;
        break;
    default:
        break;
    }
}

/* Marks every field of an object that failed as a whole (not an object)
 * as failed, nested objects too, so that no check reads zeros as if they
 * had been given. */
static void mark_bad_object(const struct spec_object *o, void *base)
{
    int k;

    for (k = 0; k < o->n; k++) {
        const struct spec_field *f = &o->fields[k];

        if (f->type == SPEC_OBJECT && f->object)
            mark_bad_object(f->object, at(base, f->offset));
        else
            mark_bad(f, base);
    }
}

static void parse_array(struct parser *p, const struct spec_field *f,
                        const cJSON *v, void *base)
{
    int n = cJSON_GetArraySize(v), want = f->len, k;
    const char *what = f->type == SPEC_INTEGER ? "integers" : "numbers";
    const cJSON *e;
    double x;

    if (!cJSON_IsArray(v)) {
        if (want > 0)
            perr(p, "must be an array of %d %s (got %s)", want, what, kind(v));
        else
            perr(p, "must be an array of %s (got %s)", what, kind(v));
        n = 0;
    } else if (want > 0 && n != want) {
        perr(p, "must have %d elements (got %d)", want, n);
        n = 0;
    } else if (want == SPEC_VARLEN && (n < 1 || n > f->max_len)) {
        perr(p, "must have 1 to %d elements (got %d)", f->max_len, n);
        n = 0;
    }
    if (n == 0) {
        mark_bad(f, base);
        return;
    }
    if (want == SPEC_VARLEN)
        *(int *)at(base, f->count_offset) = n;
    k = 0;
    cJSON_ArrayForEach(e, v)
    {
        size_t old = ptr_push_index(p, k);

        parse_number(p, f, k, e, &x);
        store_number(f, base, k, x);
        ptr_pop(p, old);
        k++;
    }
}

static void parse_string(struct parser *p, const struct spec_field *f,
                         const cJSON *v, void *base)
{
    char *dst = at(base, f->offset);
    const char *s;
    size_t chars = 0, bytes;

    dst[0] = '\0';
    if (!cJSON_IsString(v)) {
        perr(p, "must be a string (got %s)", kind(v));
        return;
    }
    for (s = v->valuestring; *s; s++) {
        if ((unsigned char)*s < 0x20 || *s == 0x7F) {
            perr(p, "must not contain control characters");
            return;
        }
        if (((unsigned char)*s & 0xC0) != 0x80)
            chars++;
    }
    bytes = (size_t)(s - v->valuestring);
    if ((double)chars < f->min || (double)chars > f->max || bytes >= f->cap) {
        perr(p, "must be %g to %g characters long (got %zu)", f->min, f->max,
             chars);
        return;
    }
    memcpy(dst, v->valuestring, bytes + 1);
}

static void parse_enum(struct parser *p, const struct spec_field *f,
                       const cJSON *v, void *base)
{
    int *dst = at(base, f->offset), k;
    char list[160], got[64];
    size_t used = 0;

    *dst = SPEC_BAD_INT;
    if (cJSON_IsString(v)) {
        for (k = 0; f->names[k]; k++) {
            if (!strcmp(v->valuestring, f->names[k])) {
                *dst = k;
                return;
            }
        }
    }
    list[0] = '\0';
    for (k = 0; f->names[k] && used < sizeof(list); k++)
        used += (size_t)snprintf(list + used, sizeof(list) - used, "%s\"%s\"",
                                 k ? ", " : "", f->names[k]);
    if (cJSON_IsString(v))
        quote_user(got, sizeof(got), v->valuestring);
    else
        snprintf(got, sizeof(got), "%s", kind(v));
    perr(p, "must be one of %s (got %s)", list, got);
}

static void parse_members(struct parser *p, const struct spec_object *o,
                          const cJSON *json, void *base);

static void parse_value(struct parser *p, const struct spec_field *f,
                        const cJSON *v, void *base)
{
    const struct spec_field *use = f;
    const char *why = NULL;
    double x;

    set_has(f, base, 1);
    if ((f->flags & SPEC_NULLABLE) && cJSON_IsNull(v)) {
        set_has(f, base, 0);
        return;
    }
    switch (f->type) {
    case SPEC_NUMBER:
    case SPEC_INTEGER:
        if (f->len != 0) {
            parse_array(p, f, v, base);
        } else {
            parse_number(p, f, -1, v, &x);
            store_number(f, base, 0, x);
        }
        break;
    case SPEC_BOOL:
        *(int *)at(base, f->offset) = cJSON_IsTrue(v) ? 1 : 0;
        if (!cJSON_IsBool(v)) {
            *(int *)at(base, f->offset) = SPEC_BAD_INT;
            perr(p, "must be true or false (got %s)", kind(v));
        }
        break;
    case SPEC_ENUM:
        parse_enum(p, f, v, base);
        break;
    case SPEC_STRING:
        parse_string(p, f, v, base);
        break;
    case SPEC_OBJECT:
        if (f->choose) {
            use = f->choose(base, &why);
            if (!use) {
                if (why)
                    perr(p, "%s", why);
                break;
            }
        }
        if (!cJSON_IsObject(v)) {
            perr(p, "must be an object (got %s)", kind(v));
            mark_bad_object(use->object, at(base, use->offset));
            break;
        }
        parse_members(p, use->object, v, at(base, use->offset));
        break;
    }
}

/* An absent member: its default, or an error if it is required. */
static void parse_absent(struct parser *p, const struct spec_field *f,
                         void *base)
{
    int k, n;

    set_has(f, base, 0);
    if (f->flags & SPEC_REQUIRED) {
        mark_bad(f, base);
        perr(p, "is required");
        return;
    }
    if (f->flags & (SPEC_OPTIONAL | SPEC_NULLABLE) || f->choose)
        return;
    switch (f->type) {
    case SPEC_NUMBER:
    case SPEC_INTEGER:
        n = f->len > 0 ? f->len : 1;
        for (k = 0; k < n; k++)
            store_number(f, base, k,
                         f->len > 0 ? (f->def_array ? f->def_array[k] : 0.0)
                                    : f->def);
        break;
    case SPEC_BOOL:
    case SPEC_ENUM:
        *(int *)at(base, f->offset) = (int)f->def;
        break;
    case SPEC_STRING:
        snprintf(at(base, f->offset), f->cap, "%s",
                 f->def_str ? f->def_str : "");
        break;
    case SPEC_OBJECT:
        parse_members(p, f->object, NULL, at(base, f->offset));
        break;
    }
}

/* ---- objects ------------------------------------------------------------- */

static int find_field(const struct spec_object *o, const char *key)
{
    int k;

    for (k = 0; k < o->n; k++)
        if (!strcmp(o->fields[k].key, key))
            return k;
    return -1;
}

/* Edit distance (insert, delete, substitute, all cost 1) of two short
 * ASCII strings, or a large number if either is long. */
static int distance(const char *a, const char *b)
{
    int row[64], la = (int)strlen(a), lb = (int)strlen(b), i, j;

    if (la >= 63 || lb >= 63)
        return 99;
    for (j = 0; j <= lb; j++)
        row[j] = j;
    for (i = 1; i <= la; i++) {
        int diag = row[0];

        row[0] = i;
        for (j = 1; j <= lb; j++) {
            int up = row[j];
            int best = diag + (a[i - 1] != b[j - 1]);

            if (row[j - 1] + 1 < best)
                best = row[j - 1] + 1;
            if (up + 1 < best)
                best = up + 1;
            row[j] = best;
            diag = up;
        }
    }
    return row[lb];
}

static void unknown_key(struct parser *p, const struct spec_object *o,
                        const char *key)
{
    int k, best = -1, dbest = 3;

    if (p->err->n >= API_MAX_FIELD_ERRORS) {
        perr(p, "unknown key"); /* only counted: spare the suggestion */
        return;
    }
    for (k = 0; k < o->n; k++) {
        int d = distance(key, o->fields[k].key);

        if (d < dbest) {
            dbest = d;
            best = k;
        }
    }
    if (best >= 0)
        perr(p, "unknown key (did you mean \"%s\"?)", o->fields[best].key);
    else
        perr(p, "unknown key");
}

static void parse_members(struct parser *p, const struct spec_object *o,
                          const cJSON *json, void *base)
{
    const cJSON *early[SPEC_MAX_FIELDS] = {NULL};
    unsigned char seen[SPEC_MAX_FIELDS] = {0};
    const cJSON *m;
    size_t old;
    int k;

    for (k = 0; k < o->n && k < SPEC_MAX_FIELDS; k++) {
        if (!(o->fields[k].flags & SPEC_EARLY) || !json)
            continue;
        early[k] = cJSON_GetObjectItemCaseSensitive(json, o->fields[k].key);
        if (!early[k])
            continue;
        seen[k] = 1;
        old = ptr_push(p, o->fields[k].key);
        parse_value(p, &o->fields[k], early[k], base);
        ptr_pop(p, old);
    }
    cJSON_ArrayForEach(m, json)
    {
        k = find_field(o, m->string);
        old = ptr_push(p, m->string);
        if (k < 0 || k >= SPEC_MAX_FIELDS) {
            unknown_key(p, o, m->string);
        } else if (!seen[k]) {
            seen[k] = 1;
            parse_value(p, &o->fields[k], m, base);
        } else if (early[k] != m) {
            perr(p, "appears more than once"); /* early[k]: parsed first */
        }
        ptr_pop(p, old);
    }
    for (k = 0; k < o->n && k < SPEC_MAX_FIELDS; k++) {
        if (seen[k])
            continue;
        old = ptr_push(p, o->fields[k].key);
        parse_absent(p, &o->fields[k], base);
        ptr_pop(p, old);
    }
}

int spec_parse(const struct spec_object *o, const cJSON *json,
               const char *prefix, void *base, struct api_errors *err)
{
    struct parser p;

    p.err = err;
    p.count = 0;
    snprintf(p.ptr, sizeof(p.ptr), "%s", prefix);
    p.len = strlen(p.ptr);
    parse_members(&p, o, json, base);
    return p.count;
}

/* ---- writing ------------------------------------------------------------- */

static cJSON *make_array(const struct spec_field *f, const void *base)
{
    int n = f->len;

    if (n == SPEC_VARLEN)
        n = *(const int *)cat(base, f->count_offset);
    if (n < 0)
        n = 0;
    if (f->type == SPEC_INTEGER)
        return cJSON_CreateIntArray(cat(base, f->offset), n);
    return cJSON_CreateDoubleArray(cat(base, f->offset), n);
}

static int write_field(const struct spec_field *f, const void *base, cJSON *obj)
{
    const struct spec_field *use = f;
    const char *why = NULL;
    cJSON *item = NULL;
    int v;

    if (f->choose) {
        use = f->choose(base, &why);
        if (!use)
            return 0;
    }
    if ((f->flags & SPEC_HAS) && !*(const int *)cat(base, f->has_offset)) {
        if (!(f->flags & SPEC_NULLABLE))
            return 0;
        return cJSON_AddNullToObject(obj, f->key) ? 0 : API_ENOMEM;
    }
    switch (f->type) {
    case SPEC_NUMBER:
    case SPEC_INTEGER:
        if (f->len != 0)
            item = make_array(f, base);
        else if (f->type == SPEC_INTEGER)
            item = cJSON_CreateNumber(*(const int *)cat(base, f->offset));
        else
            item = cJSON_CreateNumber(*(const double *)cat(base, f->offset));
        break;
    case SPEC_BOOL:
        item = cJSON_CreateBool(*(const int *)cat(base, f->offset));
        break;
    case SPEC_ENUM:
        v = *(const int *)cat(base, f->offset);
        item = cJSON_CreateString(v >= 0 ? f->names[v] : "");
        break;
    case SPEC_STRING:
        item = cJSON_CreateString(cat(base, f->offset));
        break;
    case SPEC_OBJECT:
        item = cJSON_CreateObject();
        if (item && spec_write(use->object, cat(base, use->offset), item)) {
            cJSON_Delete(item);
            return API_ENOMEM;
        }
        break;
    }
    if (!item)
        return API_ENOMEM;
    if (!cJSON_AddItemToObject(obj, f->key, item)) {
        cJSON_Delete(item);
        return API_ENOMEM;
    }
    return 0;
}

int spec_write(const struct spec_object *o, const void *base, cJSON *obj)
{
    int k;

    for (k = 0; k < o->n; k++)
        if (write_field(&o->fields[k], base, obj))
            return API_ENOMEM;
    return 0;
}
