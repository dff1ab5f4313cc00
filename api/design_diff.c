/*
 * design_diff.c: the difference of two revisions of a design (see
 * design_json_diff() in design_json.h), field by field, by JSON pointer.
 *
 * Invariant: equal subtrees give no change at all, and every change names
 * the deepest member that differs, so that a client can show the fields
 * that changed without comparing anything itself.
 */
#include <stdio.h>
#include <string.h>

#include "design_json.h"
#include "json_util.h"

/* Appends to path (of room size) "/" + key escaped as RFC 6901 says. */
static void push_token(char *path, size_t size, const char *key)
{
    size_t n = strlen(path);

    if (n + 1 < size)
        path[n++] = '/';
    for (; *key && n + 2 < size; key++) {
        if (*key == '~' || *key == '/') {
            path[n++] = '~';
            path[n++] = *key == '~' ? '0' : '1';
        } else {
            path[n++] = *key;
        }
    }
    path[n] = '\0';
}

static void add_change(cJSON *changes, const char *path, const cJSON *a,
                       const cJSON *b, int *oom)
{
    cJSON *c = cJSON_CreateObject();

    if (!c || !cJSON_AddItemToArray(changes, c)) {
        cJSON_Delete(c);
        *oom = 1;
        return;
    }
    json_util_add_str(c, "pointer", path, oom);
    if (!cJSON_AddItemToObject(
            c, "from", a ? cJSON_Duplicate(a, 1) : cJSON_CreateNull()) ||
        !cJSON_AddItemToObject(c, "to",
                               b ? cJSON_Duplicate(b, 1) : cJSON_CreateNull()))
        *oom = 1;
}

/* The changes from a to b (either may be NULL: absent) under path. */
static void diff(const cJSON *a, const cJSON *b, char *path, size_t size,
                 cJSON *changes, int *oom)
{
    size_t n = strlen(path);
    const cJSON *c;
    char idx[16];
    int k;

    if (a && b && cJSON_Compare(a, b, 1))
        return;
    if (a && b && cJSON_IsObject(a) && cJSON_IsObject(b)) {
        for (c = a->child; c; c = c->next) {
            push_token(path, size, c->string);
            diff(c, cJSON_GetObjectItemCaseSensitive(b, c->string), path, size,
                 changes, oom);
            path[n] = '\0';
        }
        for (c = b->child; c; c = c->next) {
            if (cJSON_GetObjectItemCaseSensitive(a, c->string))
                continue;
            push_token(path, size, c->string);
            diff(NULL, c, path, size, changes, oom);
            path[n] = '\0';
        }
        return;
    }
    if (a && b && cJSON_IsArray(a) && cJSON_IsArray(b) &&
        cJSON_GetArraySize(a) == cJSON_GetArraySize(b)) {
        for (k = 0; k < cJSON_GetArraySize(a); k++) {
            snprintf(idx, sizeof(idx), "%d", k);
            push_token(path, size, idx);
            diff(cJSON_GetArrayItem(a, k), cJSON_GetArrayItem(b, k), path, size,
                 changes, oom);
            path[n] = '\0';
        }
        return;
    }
    add_change(changes, path, a, b, oom);
}

/* {"name", "description", "machine"} of a revision, or NULL. */
static cJSON *revision_doc(const struct design_record *d, const char *machine)
{
    cJSON *o = cJSON_CreateObject(), *m = cJSON_Parse(machine ? machine : "{}");
    int oom = o == NULL || m == NULL;

    json_util_add_str(o, "name", d->name, &oom);
    json_util_add_str(o, "description", d->description, &oom);
    if (!oom && cJSON_AddItemToObject(o, "machine", m))
        m = NULL;
    else
        oom = 1;
    cJSON_Delete(m);
    if (oom) {
        cJSON_Delete(o);
        return NULL;
    }
    return o;
}

char *design_json_diff(const struct design_record *a, const char *machine_a,
                       const struct design_record *b, const char *machine_b)
{
    cJSON *o = cJSON_CreateObject(), *da = revision_doc(a, machine_a);
    cJSON *db = revision_doc(b, machine_b), *changes;
    char path[512] = "";
    int oom = !o || !da || !db;

    json_util_add_str(o, "design", a->id, &oom);
    json_util_add_num(o, "from", a->revision, &oom);
    json_util_add_num(o, "to", b->revision, &oom);
    changes = json_util_add_arr(o, "changes", &oom);
    if (!oom)
        diff(da, db, path, sizeof(path), changes, &oom);
    cJSON_Delete(da);
    cJSON_Delete(db);
    return json_util_finish(o, oom);
}
