/*
 * problem.c: RFC 9457 problem details (see problem.h).
 *
 * Invariant: the status, type and title of a kind come from the one list
 * in problem.h; a body always has type, title and status.
 */
#include <stdio.h>
#include <string.h>

#include "json_util.h"
#include "problem.h"

static const struct {
    int status;
    const char *type, *title;
} kinds[] = {
#define PROBLEM_ROW(name, status, type, title) {status, type, title},
    PROBLEM_TYPES(PROBLEM_ROW)
#undef PROBLEM_ROW
};

int problem_status(enum problem_type t)
{
    if ((int)t < 0 || t >= PROBLEM_NTYPES)
        return 500;
    return kinds[t].status;
}

const char *problem_name(enum problem_type t)
{
    if ((int)t < 0 || t >= PROBLEM_NTYPES)
        return "internal";
    return kinds[t].type;
}

static void add_fields(cJSON *root, const struct api_errors *f, int param,
                       int *oom)
{
    cJSON *arr;
    int k;

    if (f->syntax) {
        json_util_add_num(root, "line", f->line, oom);
        json_util_add_num(root, "column", f->column, oom);
        json_util_add_num(root, "offset", (double)f->offset, oom);
    }
    if (f->n == 0)
        return;
    arr = json_util_add_arr(root, "errors", oom);
    for (k = 0; k < f->n && !*oom; k++) {
        cJSON *e = cJSON_CreateObject();

        if (!e || !cJSON_AddItemToArray(arr, e)) {
            cJSON_Delete(e);
            *oom = 1;
            break;
        }
        json_util_add_str(e, param ? "parameter" : "pointer", f->e[k].pointer,
                          oom);
        json_util_add_str(e, "detail", f->e[k].detail, oom);
    }
    if (f->truncated)
        json_util_add_bool(root, "errors_truncated", 1, oom);
}

char *problem_json(enum problem_type t, const char *detail,
                   const char *instance, const struct api_errors *fields,
                   int param_errors)
{
    cJSON *root = cJSON_CreateObject();
    char type[96];
    int oom = root == NULL;

    if ((int)t < 0 || t >= PROBLEM_NTYPES)
        t = PROBLEM_INTERNAL;
    snprintf(type, sizeof(type), "urn:swashgap:problem:%s", kinds[t].type);
    json_util_add_str(root, "type", type, &oom);
    json_util_add_str(root, "title", kinds[t].title, &oom);
    json_util_add_num(root, "status", kinds[t].status, &oom);
    if (detail && *detail)
        json_util_add_str(root, "detail", detail, &oom);
    else if (fields && fields->syntax)
        json_util_add_str(root, "detail", fields->detail, &oom);
    if (instance)
        json_util_add_str(root, "instance", instance, &oom);
    if (fields)
        add_fields(root, fields, param_errors, &oom);
    return json_util_finish(root, oom);
}
