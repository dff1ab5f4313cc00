/*
 * result_json.c: summaries, series and fields as JSON (see result_json.h).
 *
 * Invariant: value arrays are printed straight into one buffer sized for
 * the worst case (16 bytes a value), never through a cJSON item per
 * value, so a 512 x 256 field costs one allocation, not 131,072.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "json_util.h"
#include "result_json.h"

#define VALUE_TEXT_MAX 17 /* "-1.23456789e-123," */

static char *values_text(const float *v, size_t n)
{
    char *buf = malloc(n * VALUE_TEXT_MAX + 3);
    size_t k, o = 0;

    if (!buf)
        return NULL;
    buf[o++] = '[';
    for (k = 0; k < n; k++) {
        if (k)
            buf[o++] = ',';
        if (isfinite(v[k]))
            o +=
                (size_t)snprintf(buf + o, VALUE_TEXT_MAX, "%.9g", (double)v[k]);
        else
            o += (size_t)snprintf(buf + o, VALUE_TEXT_MAX, "null");
    }
    buf[o++] = ']';
    buf[o] = '\0';
    return buf;
}

static void add_values(cJSON *o, const struct run_array *a, int *oom)
{
    char *text;

    if (*oom)
        return;
    text = values_text(a->data, a->n);
    if (!text) {
        *oom = 1;
        return;
    }
    json_util_add_raw(o, "values", text, oom);
    free(text);
}

static void add_shape(cJSON *o, const struct run_array *a, int *oom)
{
    cJSON *s = json_util_add_arr(o, "shape", oom);

    if (*oom)
        return;
    if (!cJSON_AddItemToArray(s, cJSON_CreateNumber(a->shape[0])) ||
        !cJSON_AddItemToArray(s, cJSON_CreateNumber(a->shape[1])))
        *oom = 1;
}

static cJSON *push_obj(cJSON *arr, int *oom)
{
    cJSON *o;

    if (*oom)
        return NULL;
    o = cJSON_CreateObject();
    if (!o || !cJSON_AddItemToArray(arr, o)) {
        cJSON_Delete(o);
        *oom = 1;
        return NULL;
    }
    return o;
}

static void describe_field(cJSON *o, const char *job_id,
                           const struct run_array *a, int *oom)
{
    char href[160];

    json_util_add_str(o, "gap", a->gap, oom);
    json_util_add_str(o, "quantity", a->quantity, oom);
    json_util_add_str(o, "unit", a->unit, oom);
    json_util_add_num(o, "angle_deg", a->angle_deg, oom);
    add_shape(o, a, oom);
    snprintf(href, sizeof(href), "/v1/jobs/%s/fields/%s/%s?angle_deg=%.9g",
             job_id, a->gap, a->quantity, a->angle_deg);
    json_util_add_str(o, "href", href, oom);
}

static void add_field_list(cJSON *root, const char *job_id,
                           const struct run_array *a, size_t n, int *oom)
{
    cJSON *arr = json_util_add_arr(root, "fields", oom);
    size_t k;

    for (k = 0; k < n && !*oom; k++)
        describe_field(push_obj(arr, oom), job_id, &a[k], oom);
}

char *result_json_summary(const char *job_id, const char *summary_json,
                          const struct run_array *series, size_t n_series,
                          const struct run_array *fields, size_t n_fields)
{
    cJSON *root = cJSON_CreateObject(), *arr;
    int oom = root == NULL;
    size_t k;

    json_util_add_str(root, "job_id", job_id, &oom);
    json_util_add_raw(root, "summary", summary_json, &oom);
    arr = json_util_add_arr(root, "series", &oom);
    for (k = 0; k < n_series && !oom; k++)
        if (!cJSON_AddItemToArray(arr, cJSON_CreateString(series[k].quantity)))
            oom = 1;
    add_field_list(root, job_id, fields, n_fields, &oom);
    return json_util_finish(root, oom);
}

/* Adds "series" with every array's values to root. */
static void add_series(cJSON *root, const struct run_array *a, size_t n,
                       int *oom)
{
    cJSON *arr = json_util_add_arr(root, "series", oom), *o;
    size_t k;

    for (k = 0; k < n && !*oom; k++) {
        o = push_obj(arr, oom);
        json_util_add_str(o, "name", a[k].quantity, oom);
        json_util_add_str(o, "unit", a[k].unit, oom);
        json_util_add_num(o, "n", (double)a[k].n, oom);
        add_values(o, &a[k], oom);
    }
}

char *result_json_partial(const char *job_id, const char *summary_json,
                          const struct run_array *a, size_t n)
{
    cJSON *root = cJSON_CreateObject();
    int oom = root == NULL;

    json_util_add_str(root, "job_id", job_id, &oom);
    json_util_add_raw(root, "summary", summary_json, &oom);
    add_series(root, a, n, &oom);
    return json_util_finish(root, oom);
}

char *result_json_series(const char *job_id, const struct run_array *a,
                         size_t n)
{
    cJSON *root = cJSON_CreateObject();
    int oom = root == NULL;

    json_util_add_str(root, "job_id", job_id, &oom);
    add_series(root, a, n, &oom);
    return json_util_finish(root, oom);
}

char *result_json_field_list(const char *job_id, const struct run_array *a,
                             size_t n)
{
    cJSON *root = cJSON_CreateObject();
    int oom = root == NULL;

    json_util_add_str(root, "job_id", job_id, &oom);
    add_field_list(root, job_id, a, n, &oom);
    return json_util_finish(root, oom);
}

char *result_json_field(const char *job_id, const struct run_array *a)
{
    cJSON *root = cJSON_CreateObject();
    int oom = root == NULL;

    json_util_add_str(root, "job_id", job_id, &oom);
    json_util_add_str(root, "gap", a->gap, &oom);
    json_util_add_str(root, "quantity", a->quantity, &oom);
    json_util_add_str(root, "unit", a->unit, &oom);
    json_util_add_num(root, "angle_deg", a->angle_deg, &oom);
    add_shape(root, a, &oom);
    add_values(root, a, &oom);
    return json_util_finish(root, oom);
}
