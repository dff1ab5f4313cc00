/*
 * design_json.c: JSON forms of designs (see design_json.h).
 *
 * Invariant: a stored machine is the compact print of the object the
 * client sent, so that it parses back to the same members; canonical
 * defaults are filled in when a job uses it, through case_validate().
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "design_json.h"
#include "json_util.h"
#include "spec.h"

int design_json_parse(const char *body, size_t len, struct design_input *in,
                      struct api_errors *err)
{
    static const char *const keys[] = {"name", "description", "machine", NULL};
    cJSON *root;
    const cJSON *m;
    int rc = API_EINVALID;

    memset(in, 0, sizeof(*in));
    rc = json_util_parse(body, len, &root, err);
    if (rc != API_OK)
        return rc;
    rc = API_EINVALID;
    if (!cJSON_IsObject(root)) {
        spec_error(err, "", "a design must be a JSON object");
        goto out;
    }
    json_util_check_keys(root, keys, "", err);
    json_util_get_required_str(root, "name", in->name, sizeof(in->name),
                               "/name", err);
    json_util_get_str(root, "description", in->description,
                      sizeof(in->description), "/description", err);
    m = cJSON_GetObjectItemCaseSensitive(root, "machine");
    if (!m)
        spec_error(err, "/machine", "is required");
    else if (!cJSON_IsObject(m))
        spec_error(err, "/machine", "must be an object");
    if (err->n)
        goto out;
    in->machine_json = cJSON_PrintUnformatted(m);
    rc = in->machine_json ? API_OK : API_ENOMEM;
out:
    cJSON_Delete(root);
    return rc;
}

void design_json_input_free(struct design_input *in)
{
    free(in->machine_json);
    in->machine_json = NULL;
}

int design_json_probe_case(const char *machine_json, char **case_json)
{
    cJSON *root = cJSON_CreateObject();
    int oom = root == NULL;

    json_util_add_raw(root, "machine", machine_json, &oom);
    *case_json = json_util_finish(root, oom);
    return *case_json ? API_OK : API_ENOMEM;
}

int design_json_machine_errors(struct api_errors *err)
{
    int k, n = 0;

    err->syntax = 0;
    for (k = 0; k < err->n; k++) {
        const char *p = err->e[k].pointer;

        if (strncmp(p, "/machine", 8) || (p[8] != '\0' && p[8] != '/'))
            continue;
        if (n != k)
            err->e[n] = err->e[k];
        n++;
    }
    err->n = n;
    return n;
}

static void encode_into(cJSON *o, const struct design_record *d,
                        const char *machine_json, int *oom)
{
    char buf[96];
    cJSON *l;

    json_util_add_str(o, "id", d->id, oom);
    json_util_add_num(o, "revision", d->revision, oom);
    json_util_add_num(o, "latest_revision", d->latest_revision, oom);
    json_util_add_str(o, "name", d->name, oom);
    json_util_add_str(o, "description", d->description, oom);
    json_util_add_time_or_null(o, "created_at", d->created_ms, oom);
    json_util_add_time_or_null(o, "updated_at", d->updated_ms, oom);
    json_util_add_str(o, "owner", d->owner, oom);
    l = json_util_add_obj(o, "links", oom);
    snprintf(buf, sizeof(buf), "/v1/designs/%s", d->id);
    json_util_add_str(l, "self", buf, oom);
    snprintf(buf, sizeof(buf), "/v1/designs/%s/jobs", d->id);
    json_util_add_str(l, "jobs", buf, oom);
    snprintf(buf, sizeof(buf), "/v1/designs/%s/studies", d->id);
    json_util_add_str(l, "studies", buf, oom);
    if (machine_json)
        json_util_add_raw(o, "machine", machine_json, oom);
}

char *design_json_encode(const struct design_record *d,
                         const char *machine_json)
{
    cJSON *o = cJSON_CreateObject();
    int oom = o == NULL;

    if (o)
        encode_into(o, d, machine_json, &oom);
    return json_util_finish(o, oom);
}

static void encode_item(cJSON *o, const void *item, int *oom)
{
    encode_into(o, item, NULL, oom);
}

char *design_json_encode_list(const struct design_record *d, size_t n,
                              const char *next_page_token)
{
    return json_util_encode_list("designs", d, n, sizeof(*d), encode_item,
                                 next_page_token);
}
