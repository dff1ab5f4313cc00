/*
 * testcase.c: the cases and helpers of testcase.h.
 */
#include <check.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "testcase.h"

const char TEST_DELETE[] = "(delete)";

const char test_case_piston[] =
    "{\"analysis\": \"gap\", \"interface\": \"piston\","
    " \"machine\": {\"piston\": {\"diameter_m\": 0.021,"
    " \"clearance_m\": 1e-5, \"bushing_length_m\": 0.04}},"
    " \"state\": {\"eccentricity_m\": [3e-6, 0, -3e-6, 0],"
    " \"p_chamber_Pa\": 220e5}}";

const char test_case_slipper[] =
    "{\"analysis\": \"gap\", \"interface\": \"slipper\","
    " \"machine\": {\"slipper\": {\"pocket_radius_m\": 0.009,"
    " \"outer_radius_m\": 0.013, \"orifice_diameter_m\": 1e-3,"
    " \"orifice_length_m\": 0.08}},"
    " \"state\": {\"film_m\": [1e-5, 1e-5, 1e-5], \"p_chamber_Pa\": 220e5}}";

const char test_case_block[] =
    "{\"analysis\": \"gap\", \"interface\": \"block\","
    " \"machine\": {\"block\": {\"sealing_land_m\":"
    " [0.0315, 0.035, 0.044, 0.0475], \"bearing_land_m\": [0.05, 0.056]},"
    " \"valve_plate\": {\"kidney_angle_deg\": 26, \"hp_port_deg\": [15, 165],"
    " \"lp_port_deg\": [195, 345]}},"
    " \"state\": {\"film_m\": [3e-6, 2.5e-6, 2e-6], \"speed_rpm\": 3000,"
    " \"p_bore_Pa\": [20e5, 220e5, 220e5, 220e5, 220e5, 20e5, 20e5, 20e5,"
    " 20e5], \"p_high_Pa\": 220e5, \"p_low_Pa\": 20e5}}";

/* The container that holds the last token of pointer, and that token. */
static cJSON *walk(cJSON *root, const char *pointer, char *last, size_t n)
{
    cJSON *at = root;
    const char *p = pointer;

    ck_assert_msg(p[0] == '/', "pointer %s must start with /", pointer);
    for (;;) {
        const char *end = strchr(p + 1, '/');
        size_t len = end ? (size_t)(end - p - 1) : strlen(p + 1);

        ck_assert_msg(len < n, "token too long in %s", pointer);
        memcpy(last, p + 1, len);
        last[len] = '\0';
        if (!end)
            return at;
        if (cJSON_IsArray(at))
            at = cJSON_GetArrayItem(at, (int)strtol(last, NULL, 10));
        else
            at = cJSON_GetObjectItemCaseSensitive(at, last);
        ck_assert_msg(at != NULL, "nothing at %s in the case", pointer);
        p = end;
    }
}

static void apply(cJSON *root, const char *pointer, const char *value)
{
    char key[128];
    cJSON *parent = walk(root, pointer, key, sizeof(key)), *v;

    if (value == TEST_DELETE) {
        cJSON_DeleteItemFromObjectCaseSensitive(parent, key);
        return;
    }
    v = cJSON_Parse(value);
    ck_assert_msg(v != NULL, "value %s is not JSON", value);
    if (cJSON_IsArray(parent))
        ck_assert(
            cJSON_ReplaceItemInArray(parent, (int)strtol(key, NULL, 10), v));
    else if (cJSON_GetObjectItemCaseSensitive(parent, key))
        ck_assert(cJSON_ReplaceItemInObjectCaseSensitive(parent, key, v));
    else
        ck_assert(cJSON_AddItemToObject(parent, key, v));
}

char *test_case_edit(const char *json, ...)
{
    cJSON *root = cJSON_Parse(json);
    const char *pointer;
    char *out;
    va_list ap;

    ck_assert_msg(root != NULL, "the base case is not JSON");
    va_start(ap, json);
    while ((pointer = va_arg(ap, const char *)) != NULL)
        apply(root, pointer, va_arg(ap, const char *));
    va_end(ap);
    out = cJSON_PrintUnformatted(root);
    cJSON_Delete(root);
    ck_assert(out != NULL);
    return out;
}

void test_assert_error(const struct api_errors *e, const char *pointer,
                       const char *text)
{
    char all[4096];
    size_t used = 0;
    int k;

    all[0] = '\0';
    for (k = 0; k < e->n; k++) {
        if (!strcmp(e->e[k].pointer, pointer) && strstr(e->e[k].detail, text))
            return;
        used += (size_t)snprintf(all + used, sizeof(all) - used, "\n  %s: %s",
                                 e->e[k].pointer, e->e[k].detail);
        if (used >= sizeof(all))
            break;
    }
    ck_abort_msg("no error at %s containing \"%s\"; the errors were:%s%s",
                 pointer, text, all, e->syntax ? "\n  (a syntax error)" : "");
}

char *test_text_replace(const char *text, const char *from, const char *to)
{
    const char *at = strstr(text, from);
    size_t n = strlen(text) - strlen(from) + strlen(to) + 1;
    char *out;

    ck_assert_msg(at != NULL, "\"%s\" is not in the text", from);
    out = malloc(n);
    ck_assert_ptr_nonnull(out);
    snprintf(out, n, "%.*s%s%s", (int)(at - text), text, to, at + strlen(from));
    return out;
}

void test_expect_error(const char *json, const char *pointer, const char *text)
{
    struct api_errors e;
    char *canonical = (char *)1;
    int rc = case_validate(json, strlen(json), &canonical, &e);

    ck_assert_int_eq(rc, API_EINVALID);
    ck_assert_ptr_null(canonical);
    ck_assert_int_eq(e.syntax, 0);
    test_assert_error(&e, pointer, text);
}

char *test_expect_valid(const char *json)
{
    struct api_errors e;
    char *canonical = NULL;
    int rc = case_validate(json, strlen(json), &canonical, &e);

    if (rc != API_OK)
        ck_abort_msg("case_validate returned %d; first error %s: %s (of %d)",
                     rc, e.n ? e.e[0].pointer : "-",
                     e.syntax ? e.detail
                     : e.n    ? e.e[0].detail
                              : "-",
                     e.n);
    ck_assert_ptr_nonnull(canonical);
    return canonical;
}

/* ---- fault injection ----------------------------------------------------- */

static long oom_fail_at, oom_count, oom_live;

static void *failing_malloc(size_t n)
{
    void *p;

    if (++oom_count == oom_fail_at)
        return NULL;
    p = malloc(n);
    if (p)
        oom_live++;
    return p;
}

static void counting_free(void *p)
{
    if (p)
        oom_live--;
    free(p);
}

void test_oom_install(long fail_at)
{
    cJSON_Hooks hooks = {failing_malloc, counting_free};

    oom_fail_at = fail_at;
    oom_count = 0;
    cJSON_InitHooks(&hooks);
}

long test_oom_allocations(void)
{
    return oom_count;
}

long test_oom_live(void)
{
    return oom_live;
}

void test_oom_reset(void)
{
    cJSON_InitHooks(NULL);
    oom_live = 0;
}
