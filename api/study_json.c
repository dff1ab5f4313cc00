/*
 * study_json.c: studies (see study_json.h): the submission and its axes,
 * the points made from the base case, the study's JSON form and its
 * results as JSON and CSV.
 *
 * Invariants: the canonical axes always list their values (a range is
 * kept beside the values it made), so that a point's values are read
 * back from the stored axes alone; the order of the points is fixed by
 * the axes and the mode, and so is the same wherever it is computed.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "json_pointer.h"
#include "json_util.h"
#include "spec.h"
#include "study_json.h"

#define MAX_VALUES 100000 /* values of one axis */
#define LABEL_SIZE 160

/* ---- the submission --------------------------------------------------- */

/* The values of range r at pointer pre ("/axes/2/range") as a new array,
 * or NULL with errors added. */
static cJSON *range_values(const cJSON *r, const char *pre, long long cap,
                           struct api_errors *err)
{
    static const char *const keys[] = {"from", "to", "count", "scale", NULL};
    const cJSON *from = cJSON_GetObjectItemCaseSensitive(r, "from");
    const cJSON *to = cJSON_GetObjectItemCaseSensitive(r, "to");
    const cJSON *count = cJSON_GetObjectItemCaseSensitive(r, "count");
    const cJSON *scale = cJSON_GetObjectItemCaseSensitive(r, "scale");
    char p[STUDY_POINTER_SIZE + 16];
    int geometric = 0, n0 = err->n, k, n;
    double a, b;
    cJSON *out;

    if (!cJSON_IsObject(r)) {
        spec_error(err, pre,
                   "must be {\"from\", \"to\", \"count\", "
                   "\"scale\"?}");
        return NULL;
    }
    json_util_check_keys(r, keys, pre, err);
    snprintf(p, sizeof(p), "%s/from", pre);
    if (!cJSON_IsNumber(from))
        spec_error(err, p, "is required: a number");
    snprintf(p, sizeof(p), "%s/to", pre);
    if (!cJSON_IsNumber(to))
        spec_error(err, p, "is required: a number");
    snprintf(p, sizeof(p), "%s/count", pre);
    if (!cJSON_IsNumber(count) || count->valuedouble < 1 ||
        count->valuedouble > (double)(cap < MAX_VALUES ? cap : MAX_VALUES) ||
        count->valuedouble != floor(count->valuedouble))
        spec_error(err, p, "is required: an integer in [1, %lld]",
                   cap < MAX_VALUES ? cap : (long long)MAX_VALUES);
    snprintf(p, sizeof(p), "%s/scale", pre);
    if (scale &&
        (!cJSON_IsString(scale) || (strcmp(scale->valuestring, "linear") &&
                                    strcmp(scale->valuestring, "geometric"))))
        spec_error(err, p, "must be \"linear\" or \"geometric\"");
    else if (scale)
        geometric = !strcmp(scale->valuestring, "geometric");
    if (err->n > n0)
        return NULL;
    a = from->valuedouble;
    b = to->valuedouble;
    if (geometric && !(a * b > 0)) {
        spec_error(err, pre,
                   "a geometric range needs from and to of one sign, "
                   "neither 0");
        return NULL;
    }
    n = (int)count->valuedouble;
    out = cJSON_CreateArray();
    for (k = 0; out && k < n; k++) {
        double t = n > 1 ? (double)k / (n - 1) : 0.0;
        double v = k == n - 1 && n > 1 ? b
                   : geometric         ? a * pow(b / a, t)
                                       : a + (b - a) * t;

        if (!cJSON_AddItemToArray(out, cJSON_CreateNumber(v))) {
            cJSON_Delete(out);
            return NULL;
        }
    }
    return out;
}

/* Checks axis k (a) and appends its canonical form to axes. */
static void parse_axis(const cJSON *a, int k, long long cap, cJSON *axes,
                       struct study_input *in, struct api_errors *err)
{
    static const char *const keys[] = {"pointer", "values", "range", NULL};
    const cJSON *ptr = cJSON_GetObjectItemCaseSensitive(a, "pointer");
    const cJSON *vals = cJSON_GetObjectItemCaseSensitive(a, "values");
    const cJSON *range = cJSON_GetObjectItemCaseSensitive(a, "range");
    char pre[32], p[48];
    cJSON *o, *v = NULL;
    int n0 = err->n, j;

    snprintf(pre, sizeof(pre), "/axes/%d", k);
    if (!cJSON_IsObject(a)) {
        spec_error(err, pre, "must be {\"pointer\", \"values\" or \"range\"}");
        return;
    }
    json_util_check_keys(a, keys, pre, err);
    snprintf(p, sizeof(p), "%s/pointer", pre);
    if (!cJSON_IsString(ptr) || !json_pointer_valid(ptr->valuestring) ||
        strlen(ptr->valuestring) >= STUDY_POINTER_SIZE)
        spec_error(err, p,
                   "is required: a JSON pointer to a field of the case "
                   "(\"/operating/speed_rpm\"), shorter than %d bytes",
                   STUDY_POINTER_SIZE);
    for (j = 0; j < k && cJSON_IsString(ptr); j++) {
        const cJSON *q = cJSON_GetObjectItemCaseSensitive(
            cJSON_GetArrayItem(axes, j), "pointer");

        if (q && json_pointers_overlap(q->valuestring, ptr->valuestring))
            spec_error(err, p, "overlaps axis %d (%s)", j, q->valuestring);
    }
    snprintf(p, sizeof(p), "%s/values", pre);
    if (!vals == !range)
        spec_error(err, pre, "give either \"values\" or \"range\"");
    else if (vals && (!cJSON_IsArray(vals) || !cJSON_GetArraySize(vals) ||
                      cJSON_GetArraySize(vals) > MAX_VALUES))
        spec_error(err, p, "must be an array of 1 to %d values", MAX_VALUES);
    else if (vals)
        v = cJSON_Duplicate(vals, 1);
    else {
        snprintf(p, sizeof(p), "%s/range", pre);
        v = range_values(range, p, cap, err);
    }
    if (err->n > n0 || !v) {
        cJSON_Delete(v);
        if (err->n == n0)
            spec_error(err, pre, "out of memory");
        return;
    }
    in->counts[k] = cJSON_GetArraySize(v);
    o = cJSON_CreateObject();
    if (!o || !cJSON_AddStringToObject(o, "pointer", ptr->valuestring) ||
        !cJSON_AddItemToObject(o, "values", v)) {
        cJSON_Delete(o);
        cJSON_Delete(v);
        spec_error(err, pre, "out of memory");
        return;
    }
    if (range && !cJSON_AddItemToObject(o, "range", cJSON_Duplicate(range, 1)))
        spec_error(err, pre, "out of memory");
    cJSON_AddItemToArray(axes, o);
}

/* The number of points of in, or the first count past cap. */
static long long count_points(const struct study_input *in, long long cap)
{
    long long n = in->mode == STUDY_LIST ? in->counts[0] : 1;
    int k;

    for (k = 0; in->mode == STUDY_GRID && k < in->n_axes; k++) {
        n *= in->counts[k];
        if (n > cap)
            return cap + 1;
    }
    return n;
}

static void parse_axes(const cJSON *axes, long long cap, struct study_input *in,
                       struct api_errors *err)
{
    cJSON *canon;
    int k, n = cJSON_GetArraySize(axes), n0 = err->n;

    if (!cJSON_IsArray(axes) || n < 1 || n > STUDY_MAX_AXES) {
        spec_error(err, "/axes", "is required: an array of 1 to %d axes",
                   STUDY_MAX_AXES);
        return;
    }
    canon = cJSON_CreateArray();
    if (!canon) {
        spec_error(err, "/axes", "out of memory");
        return;
    }
    in->n_axes = n;
    for (k = 0; k < n; k++)
        parse_axis(cJSON_GetArrayItem(axes, k), k, cap, canon, in, err);
    for (k = 1; in->mode == STUDY_LIST && err->n == n0 && k < n; k++)
        if (in->counts[k] != in->counts[0])
            spec_error(err, "/axes",
                       "in list mode every axis needs as many values: axis "
                       "%d has %d, axis 0 %d",
                       k, in->counts[k], in->counts[0]);
    if (err->n == n0) {
        in->n_points = count_points(in, cap);
        if (in->n_points > cap)
            spec_error(err, "/axes",
                       "the study has more than %lld points, the most "
                       "this server takes (--max-study-points)",
                       cap);
    }
    if (err->n == n0)
        in->axes_json = cJSON_PrintUnformatted(canon);
    cJSON_Delete(canon);
}

int study_json_parse(const char *body, size_t len, long long max_points,
                     struct study_input *in, struct api_errors *err)
{
    static const char *const keys[] = {"name", "base", "axes", "mode", NULL};
    const cJSON *base, *mode;
    cJSON *root;
    int rc;

    memset(in, 0, sizeof(*in));
    rc = json_util_parse(body, len, &root, err);
    if (rc != API_OK)
        return rc;
    if (!cJSON_IsObject(root)) {
        spec_error(err, "", "a study must be a JSON object");
        goto out;
    }
    json_util_check_keys(root, keys, "", err);
    json_util_get_required_str(root, "name", in->name, sizeof(in->name),
                               "/name", err);
    mode = cJSON_GetObjectItemCaseSensitive(root, "mode");
    if (mode && (!cJSON_IsString(mode) || (strcmp(mode->valuestring, "grid") &&
                                           strcmp(mode->valuestring, "list"))))
        spec_error(err, "/mode", "must be \"grid\" or \"list\"");
    else if (mode && !strcmp(mode->valuestring, "list"))
        in->mode = STUDY_LIST;
    base = cJSON_GetObjectItemCaseSensitive(root, "base");
    if (!cJSON_IsObject(base))
        spec_error(err, "/base",
                   "is required: a case, or a case with \"design\" instead "
                   "of \"machine\"");
    else
        in->base_json = cJSON_PrintUnformatted(base);
    parse_axes(cJSON_GetObjectItemCaseSensitive(root, "axes"), max_points, in,
               err);
out:
    cJSON_Delete(root);
    if (err->n)
        return API_EINVALID;
    return in->base_json && in->axes_json ? API_OK : API_ENOMEM;
}

void study_json_input_free(struct study_input *in)
{
    free(in->base_json);
    free(in->axes_json);
    in->base_json = in->axes_json = NULL;
}

void study_json_prefix_errors(struct api_errors *err, const char *prefix)
{
    char p[sizeof(err->e[0].pointer)];
    int k;

    for (k = 0; k < err->n; k++) {
        snprintf(p, sizeof(p), "%s%s", prefix, err->e[k].pointer);
        memcpy(err->e[k].pointer, p, sizeof(p));
    }
}

/* ---- the points ------------------------------------------------------- */

struct axes {
    int n;
    const char *pointer[STUDY_MAX_AXES];
    int ranged[STUDY_MAX_AXES];
    int count[STUDY_MAX_AXES];
    cJSON **value[STUDY_MAX_AXES]; /* the values, by index */
    cJSON *root;
};

static void axes_free(struct axes *a)
{
    int k;

    for (k = 0; k < STUDY_MAX_AXES; k++)
        free(a->value[k]);
    cJSON_Delete(a->root);
    memset(a, 0, sizeof(*a));
}

/* Reads canonical axes; API_OK or API_ENOMEM (or API_EINVALID for text
 * that is not canonical axes). */
static int axes_read(const char *axes_json, struct axes *a)
{
    cJSON *ax, *v;
    int k, j;

    memset(a, 0, sizeof(*a));
    a->root = cJSON_Parse(axes_json);
    if (!a->root)
        return API_ENOMEM;
    a->n = cJSON_GetArraySize(a->root);
    if (!cJSON_IsArray(a->root) || a->n > STUDY_MAX_AXES)
        return API_EINVALID;
    for (k = 0; k < a->n; k++) {
        const cJSON *p;

        ax = cJSON_GetArrayItem(a->root, k);
        p = cJSON_GetObjectItemCaseSensitive(ax, "pointer");
        v = cJSON_GetObjectItemCaseSensitive(ax, "values");
        if (!cJSON_IsString(p) || !cJSON_IsArray(v))
            return API_EINVALID;
        a->pointer[k] = p->valuestring;
        a->ranged[k] = cJSON_GetObjectItemCaseSensitive(ax, "range") != NULL;
        a->count[k] = cJSON_GetArraySize(v);
        a->value[k] = calloc((size_t)a->count[k] + 1, sizeof(cJSON *));
        if (!a->value[k])
            return API_ENOMEM;
        j = 0;
        for (v = v->child; v; v = v->next)
            a->value[k][j++] = v;
    }
    return API_OK;
}

/* The value indices of point p. */
static void point_indices(const struct axes *a, enum study_mode mode,
                          long long p, int *idx)
{
    int k;

    for (k = a->n - 1; k >= 0; k--) {
        if (mode == STUDY_LIST || a->count[k] == 0) {
            idx[k] = (int)p;
            continue;
        }
        idx[k] = (int)(p % a->count[k]);
        p /= a->count[k];
    }
}

/* "speed_rpm=3000, p_high_Pa=2.2e+07": the point's values by the last
 * token of each pointer. */
static void point_label(const struct axes *a, const int *idx, char *buf,
                        size_t size)
{
    size_t n = 0;
    int k;

    buf[0] = '\0';
    for (k = 0; k < a->n && n < size; k++) {
        const char *last = strrchr(a->pointer[k], '/') + 1;
        const cJSON *v = a->value[k][idx[k]];
        char num[32], *text = NULL;

        if (cJSON_IsNumber(v))
            spec_format_number(num, sizeof(num), v->valuedouble);
        else
            text = cJSON_PrintUnformatted(v);
        n += (size_t)snprintf(buf + n, size - n, "%s%s=%.40s", k ? ", " : "",
                              last, text ? text : num);
        free(text);
    }
}

/* The axis whose field pointer p lies in, or -1. */
static int axis_of(const struct axes *a, const char *p)
{
    int k;

    for (k = 0; k < a->n; k++) {
        size_t n = strlen(a->pointer[k]);

        if (!strncmp(p, a->pointer[k], n) && (p[n] == '\0' || p[n] == '/'))
            return k;
    }
    return -1;
}

/* Adds the errors of point p's case to err, each once: an error that
 * another point had at the same place with the same words is not
 * repeated. */
static void point_errors(const struct axes *a, long long p, const int *idx,
                         const struct api_errors *pe, struct api_errors *err,
                         char (*seen)[2 * STUDY_POINTER_SIZE + 240])
{
    char label[LABEL_SIZE], where[STUDY_POINTER_SIZE], key[sizeof(seen[0])];
    int j, s, k;

    point_label(a, idx, label, sizeof(label));
    for (j = 0; j < pe->n; j++) {
        k = axis_of(a, pe->e[j].pointer);
        if (k < 0)
            snprintf(where, sizeof(where), "/base%s", pe->e[j].pointer);
        else if (a->ranged[k])
            snprintf(where, sizeof(where), "/axes/%d/range", k);
        else
            snprintf(where, sizeof(where), "/axes/%d/values/%d", k, idx[k]);
        snprintf(key, sizeof(key), "%s|%s|%s", where, pe->e[j].pointer,
                 pe->e[j].detail);
        for (s = 0; s < err->n && strcmp(seen[s], key); s++)
            ;
        if (s < err->n)
            continue;
        if (err->n < API_MAX_FIELD_ERRORS)
            memcpy(seen[err->n], key, sizeof(key));
        spec_error(err, where, "point %lld (%s): %s: %s", p, label,
                   pe->e[j].pointer, pe->e[j].detail);
    }
}

/* Checks once that every axis can be set in base. */
static void check_settable(const struct axes *a, const cJSON *base,
                           struct api_errors *err)
{
    cJSON *probe = cJSON_Duplicate(base, 1);
    char why[160], p[32];
    int k;

    for (k = 0; probe && k < a->n; k++) {
        if (json_pointer_set(probe, a->pointer[k], cJSON_CreateNull(), why,
                             sizeof(why)) == 0)
            continue;
        snprintf(p, sizeof(p), "/axes/%d/pointer", k);
        spec_error(err, p, "%s: %s", a->pointer[k], why);
    }
    if (!probe)
        spec_error(err, "/axes", "out of memory");
    cJSON_Delete(probe);
}

/* The case of point p (idx) as text, or NULL if out of memory. */
static char *point_case(const struct axes *a, const cJSON *base, const int *idx)
{
    cJSON *c = cJSON_Duplicate(base, 1);
    char why[160], *text;
    int k;

    for (k = 0; c && k < a->n; k++) {
        if (json_pointer_set(c, a->pointer[k],
                             cJSON_Duplicate(a->value[k][idx[k]], 1), why,
                             sizeof(why)) != 0) {
            cJSON_Delete(c);
            return NULL;
        }
    }
    text = c ? cJSON_PrintUnformatted(c) : NULL;
    cJSON_Delete(c);
    return text;
}

int study_json_points(const struct study_input *in, const char *base,
                      const struct case_limits *lim, char ***cases,
                      struct api_errors *err)
{
    char(*seen)[2 * STUDY_POINTER_SIZE + 240] = NULL;
    struct api_errors pe;
    struct axes a;
    cJSON *b = cJSON_Parse(base);
    char **out = NULL, *text;
    int idx[STUDY_MAX_AXES], rc;
    long long p;

    *cases = NULL;
    memset(err, 0, sizeof(*err));
    rc = axes_read(in->axes_json, &a);
    if (rc != API_OK || !b)
        goto out;
    rc = API_ENOMEM;
    out = calloc((size_t)in->n_points, sizeof(*out));
    seen = calloc(API_MAX_FIELD_ERRORS, sizeof(*seen));
    if (!out || !seen)
        goto out;
    check_settable(&a, b, err);
    if (err->n) {
        rc = API_EINVALID;
        goto out;
    }
    /* every point is checked, so that the errors name every point that
     * has one, until the list is full */
    for (p = 0; !err->truncated && p < in->n_points; p++) {
        point_indices(&a, in->mode, p, idx);
        text = point_case(&a, b, idx);
        if (!text)
            goto out;
        memset(&pe, 0, sizeof(pe));
        rc = case_validate_limited(text, strlen(text), lim, &out[p], &pe);
        free(text);
        if (rc == API_ENOMEM)
            goto out;
        if (rc == API_EINVALID)
            point_errors(&a, p, idx, &pe, err, seen);
    }
    rc = err->n ? API_EINVALID : API_OK;
out:
    if (rc != API_OK) {
        study_json_cases_free(out, out ? in->n_points : 0);
        out = NULL;
    }
    *cases = out;
    free(seen);
    axes_free(&a);
    cJSON_Delete(b);
    return rc;
}

void study_json_cases_free(char **cases, long long n)
{
    long long k;

    for (k = 0; cases && k < n; k++)
        free(cases[k]);
    free(cases);
}

/* ---- the study -------------------------------------------------------- */

enum job_state study_json_state(const struct study_record *s)
{
    const int64_t *c = s->counts;
    int64_t open = c[JOB_QUEUED] + c[JOB_RUNNING] + c[JOB_CANCELLING];

    if (open > 0) {
        if (s->cancelled_ms)
            return JOB_CANCELLING;
        return open == c[JOB_QUEUED] && open == s->n_points ? JOB_QUEUED
                                                            : JOB_RUNNING;
    }
    if (s->cancelled_ms)
        return JOB_CANCELLED;
    return c[JOB_SUCCEEDED] == s->n_points ? JOB_SUCCEEDED : JOB_FAILED;
}

void study_json_records_free(struct study_record *s, size_t n)
{
    size_t k;

    for (k = 0; s && k < n; k++) {
        free(s[k].axes_json);
        s[k].axes_json = NULL;
    }
}

static const char *const mode_names[] = {"grid", "list"};

static void add_links(cJSON *o, const struct study_record *s, int *oom)
{
    cJSON *l = json_util_add_obj(o, "links", oom);
    char buf[96];

    snprintf(buf, sizeof(buf), "/v1/studies/%s", s->id);
    json_util_add_str(l, "self", buf, oom);
    snprintf(buf, sizeof(buf), "/v1/studies/%s/events", s->id);
    json_util_add_str(l, "events", buf, oom);
    snprintf(buf, sizeof(buf), "/v1/studies/%s/results", s->id);
    json_util_add_str(l, "results", buf, oom);
    snprintf(buf, sizeof(buf), "/v1/jobs?study=%s", s->id);
    json_util_add_str(l, "jobs", buf, oom);
    if (!job_json_state_terminal(study_json_state(s))) {
        snprintf(buf, sizeof(buf), "/v1/studies/%s:cancel", s->id);
        json_util_add_str(l, "cancel", buf, oom);
    }
}

static void encode_into(cJSON *o, const struct study_record *s,
                        const char *base_json, int *oom)
{
    const int64_t *c = s->counts;
    int64_t done = c[JOB_SUCCEEDED] + c[JOB_FAILED] + c[JOB_CANCELLED];
    cJSON *d, *pr;
    int k;

    json_util_add_str(o, "id", s->id, oom);
    json_util_add_str(o, "name", s->name, oom);
    json_util_add_str(o, "owner", s->owner, oom);
    json_util_add_str(o, "state", job_json_state_name(study_json_state(s)),
                      oom);
    json_util_add_num(o, "version", (double)s->version, oom);
    json_util_add_str(o, "mode", mode_names[s->mode], oom);
    json_util_add_num(o, "points", s->n_points, oom);
    json_util_add_raw(o, "axes", s->axes_json ? s->axes_json : "[]", oom);
    if (s->design_id[0]) {
        d = json_util_add_obj(o, "design", oom);
        json_util_add_str(d, "id", s->design_id, oom);
        json_util_add_num(d, "revision", s->design_revision, oom);
    } else {
        json_util_add_str_or_null(o, "design", NULL, oom);
    }
    d = json_util_add_obj(o, "counts", oom);
    for (k = 0; k < JOB_NSTATES; k++)
        json_util_add_num(d, job_json_state_name((enum job_state)k),
                          (double)c[k], oom);
    pr = json_util_add_obj(o, "progress", oom);
    json_util_add_num(pr, "done", (double)done, oom);
    json_util_add_num(pr, "total", s->n_points, oom);
    json_util_add_num(pr, "fraction",
                      s->n_points ? (double)done / s->n_points : 0, oom);
    json_util_add_num(
        pr, "estimate",
        s->n_points ? ((double)done + s->running_fraction) / s->n_points : 0,
        oom);
    json_util_add_time_or_null(o, "created_at", s->created_ms, oom);
    json_util_add_time_or_null(o, "finished_at", s->finished_ms, oom);
    json_util_add_time_or_null(o, "cancelled_at", s->cancelled_ms, oom);
    add_links(o, s, oom);
    if (base_json)
        json_util_add_raw(o, "base", base_json, oom);
}

char *study_json_encode(const struct study_record *s, const char *base_json)
{
    cJSON *o = cJSON_CreateObject();
    int oom = o == NULL;

    if (o)
        encode_into(o, s, base_json, &oom);
    return json_util_finish(o, oom);
}

static void encode_item(cJSON *o, const void *item, int *oom)
{
    encode_into(o, item, NULL, oom);
}

char *study_json_encode_list(const struct study_record *s, size_t n,
                             const char *next_page_token)
{
    return json_util_encode_list("studies", s, n, sizeof(*s), encode_item,
                                 next_page_token);
}

/* ---- results ---------------------------------------------------------- */

/* Adds every number of summary node v (path so far in path) to figures,
 * named as study_json.h says. */
static void collect_figures(const cJSON *v, char *path, size_t size,
                            cJSON *figures, int *oom)
{
    size_t n = strlen(path);
    const cJSON *c;

    if (cJSON_IsNumber(v)) {
        const char *name = !strncmp(path, "/result/", 8) ? path + 8 : path + 1;

        if (isfinite(v->valuedouble) &&
            !cJSON_GetObjectItemCaseSensitive(figures, name))
            json_util_add_num(figures, name, v->valuedouble, oom);
        return;
    }
    if (!cJSON_IsObject(v))
        return; /* arrays, strings, booleans: not figures */
    for (c = v->child; c; c = c->next) {
        if (n == 0 &&
            (!strcmp(c->string, "cost") || !strcmp(c->string, "grid")))
            continue;
        snprintf(path + n, size - n, "/%s", c->string);
        collect_figures(c, path, size, figures, oom);
        path[n] = '\0';
    }
}

/* The figures of a summary as a new object, or NULL. */
static cJSON *figures_of(const char *summary_json, int *oom)
{
    cJSON *root, *f;
    char path[512] = "";

    if (!summary_json)
        return NULL;
    root = cJSON_Parse(summary_json);
    f = cJSON_CreateObject();
    if (!root || !f) {
        *oom = 1;
        cJSON_Delete(root);
        cJSON_Delete(f);
        return NULL;
    }
    collect_figures(root, path, sizeof(path), f, oom);
    cJSON_Delete(root);
    return f;
}

/* One row of the results as JSON; figures (taken) may be NULL. */
static void encode_row(cJSON *arr, const struct axes *a, enum study_mode mode,
                       const struct study_point_row *r, cJSON *figures,
                       int *oom)
{
    cJSON *o = cJSON_CreateObject(), *vals, *e;
    int idx[STUDY_MAX_AXES], k;

    if (!o || !cJSON_AddItemToArray(arr, o)) {
        cJSON_Delete(o);
        cJSON_Delete(figures);
        *oom = 1;
        return;
    }
    json_util_add_num(o, "point", r->point, oom);
    json_util_add_str(o, "job", r->job_id, oom);
    json_util_add_str(o, "state", job_json_state_name(r->state), oom);
    vals = json_util_add_arr(o, "values", oom);
    point_indices(a, mode, r->point, idx);
    for (k = 0; vals && k < a->n; k++) {
        const cJSON *v = idx[k] < a->count[k] ? a->value[k][idx[k]] : NULL;

        if (!cJSON_AddItemToArray(vals, v ? cJSON_Duplicate(v, 1)
                                          : cJSON_CreateNull()))
            *oom = 1;
    }
    if (figures && r->state == JOB_SUCCEEDED) {
        if (!cJSON_AddItemToObject(o, "figures", figures)) {
            cJSON_Delete(figures);
            *oom = 1;
        }
    } else {
        cJSON_Delete(figures);
        json_util_add_str_or_null(o, "figures", NULL, oom);
    }
    if (r->error_code && r->error_code[0]) {
        e = json_util_add_obj(o, "error", oom);
        json_util_add_str(e, "code", r->error_code, oom);
        json_util_add_str(e, "message", r->error_message, oom);
    } else {
        json_util_add_str_or_null(o, "error", NULL, oom);
    }
}

char *study_json_results(const struct study_record *s,
                         const struct study_point_row *rows, size_t n)
{
    cJSON *o = cJSON_CreateObject(), *ax, *pts;
    struct axes a;
    int oom = o == NULL, k;
    size_t r;

    if (axes_read(s->axes_json, &a) != API_OK)
        oom = 1;
    json_util_add_str(o, "study", s->id, &oom);
    json_util_add_str(o, "state", job_json_state_name(study_json_state(s)),
                      &oom);
    ax = json_util_add_arr(o, "axes", &oom);
    for (k = 0; ax && k < a.n; k++)
        if (!cJSON_AddItemToArray(ax, cJSON_CreateString(a.pointer[k])))
            oom = 1;
    pts = json_util_add_arr(o, "points", &oom);
    for (r = 0; pts && !oom && r < n; r++)
        encode_row(pts, &a, s->mode, &rows[r],
                   rows[r].state == JOB_SUCCEEDED
                       ? figures_of(rows[r].summary_json, &oom)
                       : NULL,
                   &oom);
    axes_free(&a);
    return json_util_finish(o, oom);
}

/* ---- CSV -------------------------------------------------------------- */

struct text {
    char *p;
    size_t n, cap;
    int oom;
};

static void text_add(struct text *t, const char *s, size_t n)
{
    if (t->oom)
        return;
    if (t->n + n + 1 > t->cap) {
        size_t cap = t->cap ? 2 * t->cap : 4096;
        char *p;

        while (cap < t->n + n + 1)
            cap *= 2;
        p = realloc(t->p, cap);
        if (!p) {
            t->oom = 1;
            return;
        }
        t->p = p;
        t->cap = cap;
    }
    memcpy(t->p + t->n, s, n);
    t->n += n;
    t->p[t->n] = '\0';
}

/* A CSV field (RFC 4180): quoted if it holds a comma, quote or line
 * break; sep goes before it. */
static void csv_field(struct text *t, const char *sep, const char *v)
{
    const char *q;

    text_add(t, sep, strlen(sep));
    if (!strpbrk(v, ",\"\r\n")) {
        text_add(t, v, strlen(v));
        return;
    }
    text_add(t, "\"", 1);
    for (q = v; *q; q++) {
        if (*q == '"')
            text_add(t, "\"\"", 2);
        else
            text_add(t, q, 1);
    }
    text_add(t, "\"", 1);
}

/* The shortest of %.15g, %.17g that reads back as v (as cJSON prints). */
static void shortest(char *buf, size_t size, double v)
{
    snprintf(buf, size, "%.15g", v);
    if (strtod(buf, NULL) != v)
        snprintf(buf, size, "%.17g", v);
}

static void csv_value(struct text *t, const cJSON *v)
{
    char num[32], *s;

    if (!v || cJSON_IsNull(v)) {
        csv_field(t, ",", "");
    } else if (cJSON_IsNumber(v)) {
        shortest(num, sizeof(num), v->valuedouble);
        csv_field(t, ",", num);
    } else if (cJSON_IsString(v)) {
        csv_field(t, ",", v->valuestring);
    } else {
        s = cJSON_PrintUnformatted(v);
        if (!s)
            t->oom = 1;
        csv_field(t, ",", s ? s : "");
        free(s);
    }
}

char *study_json_results_csv(const struct study_record *s,
                             const struct study_point_row *rows, size_t n)
{
    struct text t = {0};
    struct axes a;
    cJSON **fig = calloc(n + 1, sizeof(*fig)), *cols = cJSON_CreateObject();
    const cJSON *c;
    int oom = !fig || !cols || axes_read(s->axes_json, &a) != API_OK, k;
    int idx[STUDY_MAX_AXES];
    char num[32];
    size_t r;

    if (oom)
        memset(&a, 0, sizeof(a));
    /* the figures' columns: every name any point has, in first order */
    for (r = 0; !oom && r < n; r++) {
        if (rows[r].state != JOB_SUCCEEDED)
            continue;
        fig[r] = figures_of(rows[r].summary_json, &oom);
        for (c = fig[r] ? fig[r]->child : NULL; c; c = c->next)
            if (!cJSON_GetObjectItemCaseSensitive(cols, c->string))
                json_util_add_bool(cols, c->string, 1, &oom);
    }
    csv_field(&t, "", "point");
    csv_field(&t, ",", "job");
    csv_field(&t, ",", "state");
    for (k = 0; k < a.n; k++)
        csv_field(&t, ",", a.pointer[k]);
    for (c = cols ? cols->child : NULL; c; c = c->next)
        csv_field(&t, ",", c->string);
    csv_field(&t, ",", "error_code");
    csv_field(&t, ",", "error_message");
    text_add(&t, "\r\n", 2);
    for (r = 0; !oom && r < n; r++) {
        snprintf(num, sizeof(num), "%d", rows[r].point);
        csv_field(&t, "", num);
        csv_field(&t, ",", rows[r].job_id);
        csv_field(&t, ",", job_json_state_name(rows[r].state));
        point_indices(&a, s->mode, rows[r].point, idx);
        for (k = 0; k < a.n; k++)
            csv_value(&t, idx[k] < a.count[k] ? a.value[k][idx[k]] : NULL);
        for (c = cols->child; c; c = c->next)
            csv_value(
                &t, fig[r] ? cJSON_GetObjectItemCaseSensitive(fig[r], c->string)
                           : NULL);
        csv_field(&t, ",", rows[r].error_code ? rows[r].error_code : "");
        csv_field(&t, ",", rows[r].error_message ? rows[r].error_message : "");
        text_add(&t, "\r\n", 2);
    }
    for (r = 0; fig && r < n; r++)
        cJSON_Delete(fig[r]);
    free(fig);
    cJSON_Delete(cols);
    axes_free(&a);
    if (oom || t.oom) {
        free(t.p);
        return NULL;
    }
    return t.p ? t.p : calloc(1, 1);
}
