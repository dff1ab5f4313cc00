/*
 * json_util.c: parsing, RFC 3339 times and member adders shared by
 * the service's JSON encoders and decoders (see json_util.h).
 *
 * Invariant: every adder is a no-op once *oom is set, so an encoder's
 * result is either complete or NULL, never a document with a member
 * silently missing.
 */
#include <stdio.h>
#include <string.h>

#include "json_syntax.h"
#include "json_util.h"
#include "spec.h"

static void on_nul(void *ctx, const char *pointer, int in_key, const char *key)
{
    struct api_errors *err = ctx;

    if (in_key)
        spec_error(err, pointer,
                   "holds the key \"%.120s\" with the character U+0000: no "
                   "key may contain it",
                   key);
    else
        spec_error(err, pointer, "must not contain the character U+0000");
}

int json_util_parse(const char *text, size_t len, cJSON **root,
                    struct api_errors *err)
{
    struct json_syntax_error se;
    struct api_errors scratch;

    *root = NULL;
    if (!err)
        err = &scratch;
    memset(err, 0, sizeof(*err));
    if (json_syntax_check(text, len, &se)) {
        err->syntax = 1;
        err->offset = se.offset;
        err->line = se.line;
        err->column = se.column;
        snprintf(err->detail, sizeof(err->detail), "%s", se.reason);
        return API_EINVALID;
    }
    if (json_syntax_find_nul(text, len, on_nul, err) > 0)
        return API_EINVALID;
    /* cJSON skips a byte order mark only in a text longer than four
     * bytes: skip it here, so that "\xEF\xBB\xBF" "2" parses too */
    if (len >= 3 && !memcmp(text, "\xEF\xBB\xBF", 3)) {
        text += 3;
        len -= 3;
    }
    /* valid JSON (json_syntax.h): NULL from cJSON means out of memory */
    *root = cJSON_ParseWithLengthOpts(text, len, NULL, 0);
    return *root ? API_OK : API_ENOMEM;
}

/* Days since 1970-01-01 to a proleptic Gregorian date (the well-known
 * era-based conversion): plain arithmetic, where gmtime_r() would take
 * glibc's time zone lock on every call of every request thread. */
static void civil_from_days(int64_t z, int *y, int *m, int *d)
{
    int64_t era, doe, yoe, doy, mp;

    z += 719468;
    era = (z >= 0 ? z : z - 146096) / 146097;
    doe = z - era * 146097;
    yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    mp = (5 * doy + 2) / 153;
    *d = (int)(doy - (153 * mp + 2) / 5 + 1);
    *m = (int)(mp < 10 ? mp + 3 : mp - 9);
    *y = (int)(yoe + era * 400 + (*m <= 2));
}

void json_util_time(char *buf, size_t size, int64_t ms)
{
    int64_t sec = ms >= 0 ? ms / 1000 : (ms - 999) / 1000;
    int64_t days = sec >= 0 ? sec / 86400 : (sec - 86399) / 86400;
    int64_t rem = sec - days * 86400;
    int y, m, d;

    civil_from_days(days, &y, &m, &d);
    snprintf(buf, size, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", y, m, d,
             (int)(rem / 3600), (int)(rem / 60 % 60), (int)(rem % 60),
             (int)(ms - sec * 1000));
}

static cJSON *add(cJSON *o, const char *k, cJSON *v, int *oom)
{
    if (*oom || !v || !cJSON_AddItemToObject(o, k, v)) {
        cJSON_Delete(v);
        *oom = 1;
        return NULL;
    }
    return v;
}

cJSON *json_util_add_str(cJSON *o, const char *k, const char *v, int *oom)
{
    return *oom ? NULL : add(o, k, cJSON_CreateString(v ? v : ""), oom);
}

cJSON *json_util_add_str_or_null(cJSON *o, const char *k, const char *v,
                                 int *oom)
{
    if (*oom)
        return NULL;
    return add(o, k, v && *v ? cJSON_CreateString(v) : cJSON_CreateNull(), oom);
}

cJSON *json_util_add_num(cJSON *o, const char *k, double v, int *oom)
{
    return *oom ? NULL : add(o, k, cJSON_CreateNumber(v), oom);
}

cJSON *json_util_add_bool(cJSON *o, const char *k, int v, int *oom)
{
    return *oom ? NULL : add(o, k, cJSON_CreateBool(v != 0), oom);
}

cJSON *json_util_add_time_or_null(cJSON *o, const char *k, int64_t ms, int *oom)
{
    char buf[40];

    if (*oom)
        return NULL;
    if (ms <= 0)
        return add(o, k, cJSON_CreateNull(), oom);
    json_util_time(buf, sizeof(buf), ms);
    return add(o, k, cJSON_CreateString(buf), oom);
}

cJSON *json_util_add_obj(cJSON *o, const char *k, int *oom)
{
    return *oom ? NULL : add(o, k, cJSON_CreateObject(), oom);
}

cJSON *json_util_add_arr(cJSON *o, const char *k, int *oom)
{
    return *oom ? NULL : add(o, k, cJSON_CreateArray(), oom);
}

cJSON *json_util_add_raw(cJSON *o, const char *k, const char *json, int *oom)
{
    return *oom ? NULL : add(o, k, cJSON_CreateRaw(json), oom);
}

char *json_util_finish(cJSON *item, int oom)
{
    char *text = NULL;

    if (item && !oom)
        text = cJSON_PrintUnformatted(item);
    cJSON_Delete(item);
    return text;
}

char *json_util_encode_list(const char *key, const void *items, size_t n,
                            size_t stride,
                            void (*enc)(cJSON *o, const void *item, int *oom),
                            const char *next)
{
    cJSON *root = cJSON_CreateObject();
    int oom = root == NULL;
    cJSON *arr = json_util_add_arr(root, key, &oom);
    size_t k;

    for (k = 0; k < n && !oom; k++) {
        cJSON *o = cJSON_CreateObject();

        if (!o || !cJSON_AddItemToArray(arr, o)) {
            cJSON_Delete(o);
            oom = 1;
            break;
        }
        enc(o, (const char *)items + k * stride, &oom);
    }
    json_util_add_str_or_null(root, "next_page_token", next, &oom);
    return json_util_finish(root, oom);
}

int json_util_get_str(const cJSON *o, const char *k, char *buf, size_t size,
                      const char *pointer, struct api_errors *err)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    size_t n;

    if (!v)
        return 0;
    if (!cJSON_IsString(v)) {
        spec_error(err, pointer, "must be a string");
        return -1;
    }
    n = strlen(v->valuestring);
    if (n >= size) {
        spec_error(err, pointer, "must be at most %zu characters", size - 1);
        return -1;
    }
    memcpy(buf, v->valuestring, n + 1);
    return 1;
}

int json_util_get_required_str(const cJSON *o, const char *k, char *buf,
                               size_t size, const char *pointer,
                               struct api_errors *err)
{
    int rc = json_util_get_str(o, k, buf, size, pointer, err);

    if (rc == 0)
        spec_error(err, pointer, "is required");
    else if (rc > 0 && !buf[0])
        spec_error(err, pointer, "must not be empty");
    return rc > 0 && buf[0];
}

/* Appends the RFC 6901 escape of key ('~' as "~0", '/' as "~1"). */
static void pointer_join(char *buf, size_t size, const char *prefix,
                         const char *key)
{
    size_t n = (size_t)snprintf(buf, size, "%s/", prefix);

    for (; *key && n + 3 < size; key++) {
        if (*key == '~' || *key == '/') {
            buf[n++] = '~';
            buf[n++] = *key == '~' ? '0' : '1';
        } else {
            buf[n++] = *key;
        }
    }
    buf[n < size ? n : size - 1] = '\0';
}

void json_util_check_keys(const cJSON *o, const char *const *names,
                          const char *prefix, struct api_errors *err)
{
    unsigned char seen[JSON_UTIL_MAX_KEYS] = {0};
    const cJSON *m;
    char ptr[160];

    cJSON_ArrayForEach(m, o)
    {
        const char *key = m->string ? m->string : "";
        int k;

        for (k = 0; names[k] && k < JSON_UTIL_MAX_KEYS; k++)
            if (!strcmp(key, names[k]))
                break;
        if (k < JSON_UTIL_MAX_KEYS && names[k] && !seen[k]) {
            seen[k] = 1;
            continue;
        }
        pointer_join(ptr, sizeof(ptr), prefix, key);
        spec_error(err, ptr,
                   k < JSON_UTIL_MAX_KEYS && names[k] ? "appears more than once"
                                                      : "unknown key");
    }
}
