/*
 * job_json.c: JSON forms of jobs and submissions (see job_json.h).
 *
 * Invariant: an encoded job never contains its lease secret; optional
 * parts (design, progress, error, times not reached) are JSON null rather
 * than absent, so that a client's schema has one shape per state.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "job_json.h"
#include "json_util.h"
#include "spec.h"

static const char *const state_names[] = {
#define JOB_STATE_NAME(name, text) text,
    JOB_STATES(JOB_STATE_NAME)
#undef JOB_STATE_NAME
};

const char *job_json_state_name(enum job_state s)
{
    if ((int)s < 0 || s >= JOB_NSTATES)
        return "unknown";
    return state_names[s];
}

int job_json_state_parse(const char *name, enum job_state *s)
{
    int k;

    for (k = 0; k < JOB_NSTATES; k++) {
        if (!strcmp(name, state_names[k])) {
            *s = (enum job_state)k;
            return 0;
        }
    }
    return -1;
}

int job_json_state_terminal(enum job_state s)
{
    return s == JOB_SUCCEEDED || s == JOB_FAILED || s == JOB_CANCELLED;
}

static void add_progress(cJSON *o, const struct job_progress *p, int *oom)
{
    cJSON *pr;

    if (p->updated_ms <= 0) {
        if (!*oom && !cJSON_AddNullToObject(o, "progress"))
            *oom = 1;
        return;
    }
    pr = json_util_add_obj(o, "progress", oom);
    json_util_add_num(pr, "fraction", p->fraction, oom);
    json_util_add_str(pr, "stage", p->stage, oom);
    if (p->revolution > 0)
        json_util_add_num(pr, "revolution", p->revolution, oom);
    if (isfinite(p->shaft_angle_deg))
        json_util_add_num(pr, "shaft_angle_deg", p->shaft_angle_deg, oom);
    json_util_add_time_or_null(pr, "updated_at", p->updated_ms, oom);
}

static void add_links(cJSON *o, const struct job_record *j, int *oom)
{
    cJSON *l = json_util_add_obj(o, "links", oom);
    char buf[96];

    snprintf(buf, sizeof(buf), "/v1/jobs/%s", j->id);
    json_util_add_str(l, "self", buf, oom);
    snprintf(buf, sizeof(buf), "/v1/jobs/%s/events", j->id);
    json_util_add_str(l, "events", buf, oom);
    if (!job_json_state_terminal(j->state)) {
        snprintf(buf, sizeof(buf), "/v1/jobs/%s:cancel", j->id);
        json_util_add_str(l, "cancel", buf, oom);
    }
    if (j->state == JOB_SUCCEEDED) {
        snprintf(buf, sizeof(buf), "/v1/jobs/%s/result", j->id);
        json_util_add_str(l, "result", buf, oom);
        snprintf(buf, sizeof(buf), "/v1/jobs/%s/series", j->id);
        json_util_add_str(l, "series", buf, oom);
        snprintf(buf, sizeof(buf), "/v1/jobs/%s/fields", j->id);
        json_util_add_str(l, "fields", buf, oom);
    }
}

static void encode_into(cJSON *o, const struct job_record *j,
                        const char *case_json, int *oom)
{
    cJSON *d;

    json_util_add_str(o, "id", j->id, oom);
    json_util_add_str(o, "state", job_json_state_name(j->state), oom);
    json_util_add_num(o, "version", (double)j->version, oom);
    json_util_add_str(o, "name", j->name, oom);
    json_util_add_str(o, "analysis", j->analysis, oom);
    if (j->design_id[0]) {
        d = json_util_add_obj(o, "design", oom);
        json_util_add_str(d, "id", j->design_id, oom);
        json_util_add_num(d, "revision", j->design_revision, oom);
    } else {
        json_util_add_str_or_null(o, "design", NULL, oom);
    }
    json_util_add_num(o, "attempt", j->attempt, oom);
    json_util_add_num(o, "max_attempts", j->max_attempts, oom);
    json_util_add_str_or_null(o, "worker", j->worker, oom);
    add_progress(o, &j->progress, oom);
    json_util_add_time_or_null(o, "created_at", j->created_ms, oom);
    json_util_add_time_or_null(o, "started_at", j->started_ms, oom);
    json_util_add_time_or_null(o, "finished_at", j->finished_ms, oom);
    if (j->error_code[0]) {
        d = json_util_add_obj(o, "error", oom);
        json_util_add_str(d, "code", j->error_code, oom);
        json_util_add_str(d, "message", j->error_message, oom);
    } else {
        json_util_add_str_or_null(o, "error", NULL, oom);
    }
    json_util_add_bool(o, "kept", j->kept, oom);
    json_util_add_str(o, "owner", j->owner, oom);
    if (j->study_id[0]) {
        d = json_util_add_obj(o, "study", oom);
        json_util_add_str(d, "id", j->study_id, oom);
        json_util_add_num(d, "point", j->study_point, oom);
    } else {
        json_util_add_str_or_null(o, "study", NULL, oom);
    }
    add_links(o, j, oom);
    if (case_json)
        json_util_add_raw(o, "case", case_json, oom);
}

char *job_json_encode(const struct job_record *j, const char *case_json)
{
    cJSON *o = cJSON_CreateObject();
    int oom = o == NULL;

    if (o)
        encode_into(o, j, case_json, &oom);
    return json_util_finish(o, oom);
}

static void encode_item(cJSON *o, const void *item, int *oom)
{
    encode_into(o, item, NULL, oom);
}

char *job_json_encode_list(const struct job_record *j, size_t n,
                           const char *next_page_token)
{
    return json_util_encode_list("jobs", j, n, sizeof(*j), encode_item,
                                 next_page_token);
}

static void parse_design(const cJSON *d, struct job_submit *s,
                         struct api_errors *err)
{
    static const char *const keys[] = {"id", "revision", NULL};
    const cJSON *rev;

    if (cJSON_IsString(d)) {
        if (strlen(d->valuestring) >= sizeof(s->design_id) ||
            !d->valuestring[0]) {
            spec_error(err, "/design", "is not a design id");
            return;
        }
        memcpy(s->design_id, d->valuestring, strlen(d->valuestring) + 1);
        return;
    }
    if (!cJSON_IsObject(d)) {
        spec_error(err, "/design",
                   "must be a design id or {\"id\", \"revision\"}");
        return;
    }
    json_util_check_keys(d, keys, "/design", err);
    json_util_get_required_str(d, "id", s->design_id, sizeof(s->design_id),
                               "/design/id", err);
    rev = cJSON_GetObjectItemCaseSensitive(d, "revision");
    if (!rev)
        return;
    if (!cJSON_IsNumber(rev) || rev->valuedouble < 1 ||
        rev->valuedouble > 1e9 || rev->valuedouble != floor(rev->valuedouble))
        spec_error(err, "/design/revision", "must be an integer >= 1");
    else
        s->design_revision = (int)rev->valuedouble;
}

int job_json_submit_parse(const char *body, size_t len, struct job_submit *s,
                          struct api_errors *err)
{
    cJSON *root;
    const cJSON *d, *m;
    int rc;

    memset(s, 0, sizeof(*s));
    rc = json_util_parse(body, len, &root, err);
    if (rc != API_OK)
        return rc;
    if (!cJSON_IsObject(root)) {
        spec_error(err, "", "a case must be a JSON object");
        cJSON_Delete(root);
        return API_EINVALID;
    }
    d = cJSON_GetObjectItemCaseSensitive(root, "design");
    /* the rest is the case's, whose own parse reports its duplicates */
    for (m = d ? d->next : NULL; m; m = m->next)
        if (m->string && !strcmp(m->string, "design"))
            spec_error(err, "/design", "appears more than once");
    if (d) {
        s->has_design = 1;
        parse_design(d, s, err);
        if (cJSON_GetObjectItemCaseSensitive(root, "machine"))
            spec_error(err, "/machine",
                       "give either \"machine\" or \"design\", not both");
    }
    cJSON_Delete(root);
    return err->n ? API_EINVALID : API_OK;
}

int job_json_submit_with_machine(const char *body, size_t len,
                                 const char *machine_json, char **case_json)
{
    cJSON *root = NULL, *m = NULL;
    int rc = API_ENOMEM;

    *case_json = NULL;
    rc = json_util_parse(body, len, &root, NULL);
    if (rc != API_OK)
        goto out;
    rc = API_ENOMEM;
    m = cJSON_Parse(machine_json);
    if (!m)
        goto out;
    rc = API_EINVALID;
    if (!cJSON_IsObject(root) || !cJSON_IsObject(m))
        goto out;
    rc = API_ENOMEM;
    cJSON_DeleteItemFromObjectCaseSensitive(root, "design");
    if (!cJSON_AddItemToObject(root, "machine", m))
        goto out;
    m = NULL;
    *case_json = cJSON_PrintUnformatted(root);
    if (*case_json)
        rc = API_OK;
out:
    cJSON_Delete(root);
    cJSON_Delete(m);
    return rc;
}

int job_json_case_info(const char *case_json, size_t len, char *name,
                       size_t name_size, char *analysis, size_t an_size)
{
    cJSON *root;
    const cJSON *v;
    int rc = json_util_parse(case_json, len, &root, NULL);

    name[0] = analysis[0] = '\0';
    if (rc != API_OK)
        return rc;
    if (!cJSON_IsObject(root)) {
        cJSON_Delete(root);
        return API_EINVALID;
    }
    v = cJSON_GetObjectItemCaseSensitive(root, "name");
    if (cJSON_IsString(v))
        snprintf(name, name_size, "%s", v->valuestring);
    v = cJSON_GetObjectItemCaseSensitive(root, "analysis");
    if (cJSON_IsString(v))
        snprintf(analysis, an_size, "%s", v->valuestring);
    cJSON_Delete(root);
    return API_OK;
}
