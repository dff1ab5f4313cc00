/*
 * worker_json.c: claim, heartbeat and result messages (see worker_json.h).
 *
 * Invariant: a parsed result holds only arrays whose shape, value count
 * and decoded byte count agree, with names that fit struct run_array, so
 * the store can write them without checking again.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base64.h"
#include "floats.h"
#include "json_util.h"
#include "spec.h"
#include "worker_json.h"

static const char *const outcome_names[] = {
#define WORKER_OUTCOME_NAME(name, text) text,
    WORKER_OUTCOMES(WORKER_OUTCOME_NAME)
#undef WORKER_OUTCOME_NAME
};

/* An integer member within [lo, hi]; 1 found, 0 absent, -1 bad. */
static int get_int(const cJSON *o, const char *k, long lo, long hi, long *out,
                   const char *pointer, struct api_errors *err)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);

    if (!v)
        return 0;
    if (!cJSON_IsNumber(v) || v->valuedouble != floor(v->valuedouble) ||
        v->valuedouble < (double)lo || v->valuedouble > (double)hi) {
        spec_error(err, pointer, "must be an integer in [%ld, %ld]", lo, hi);
        return -1;
    }
    *out = (long)v->valuedouble;
    return 1;
}

/* Parses body as an object whose keys are among keys. */
static cJSON *parse_object(const char *body, size_t len,
                           const char *const *keys, struct api_errors *err,
                           int *rc)
{
    cJSON *root;

    *rc = json_util_parse(body, len, &root, err);
    if (*rc != API_OK)
        return NULL;
    *rc = API_EINVALID;
    if (!cJSON_IsObject(root)) {
        spec_error(err, "", "must be a JSON object");
        cJSON_Delete(root);
        return NULL;
    }
    json_util_check_keys(root, keys, "", err);
    *rc = API_OK;
    return root;
}

char *worker_json_claim_encode(const struct worker_claim *c)
{
    cJSON *o = cJSON_CreateObject();
    int oom = o == NULL;

    json_util_add_str(o, "worker", c->worker, &oom);
    json_util_add_num(o, "wait_s", c->wait_s, &oom);
    return json_util_finish(o, oom);
}

int worker_json_claim_parse(const char *body, size_t len,
                            struct worker_claim *c, struct api_errors *err)
{
    static const char *const keys[] = {"worker", "wait_s", NULL};
    int rc;
    long w = 0;
    cJSON *root = parse_object(body, len, keys, err, &rc);

    memset(c, 0, sizeof(*c));
    if (!root)
        return rc;
    json_util_get_required_str(root, "worker", c->worker, sizeof(c->worker),
                               "/worker", err);
    if (get_int(root, "wait_s", 0, 60, &w, "/wait_s", err) > 0)
        c->wait_s = (int)w;
    cJSON_Delete(root);
    return err->n ? API_EINVALID : API_OK;
}

char *worker_json_assignment_encode(const struct job_record *j,
                                    const char *case_json, int lease_s,
                                    int heartbeat_ms)
{
    cJSON *o = cJSON_CreateObject();
    int oom = o == NULL;

    json_util_add_str(o, "job_id", j->id, &oom);
    json_util_add_str(o, "lease", j->lease, &oom);
    json_util_add_num(o, "attempt", j->attempt, &oom);
    json_util_add_num(o, "lease_s", lease_s, &oom);
    json_util_add_num(o, "heartbeat_ms", heartbeat_ms, &oom);
    json_util_add_raw(o, "case", case_json, &oom);
    return json_util_finish(o, oom);
}

int worker_json_assignment_parse(const char *text, size_t len,
                                 struct worker_assignment *a)
{
    static const char *const keys[] = {
        "job_id", "lease", "attempt", "lease_s", "case", "heartbeat_ms", NULL};
    struct api_errors err;
    long v;
    int rc;
    cJSON *root = parse_object(text, len, keys, &err, &rc);
    const cJSON *c;

    memset(a, 0, sizeof(*a));
    if (!root)
        return rc;
    json_util_get_required_str(root, "job_id", a->job_id, sizeof(a->job_id),
                               "/job_id", &err);
    json_util_get_required_str(root, "lease", a->lease, sizeof(a->lease),
                               "/lease", &err);
    if (get_int(root, "attempt", 1, 1000, &v, "/attempt", &err) > 0)
        a->attempt = (int)v;
    if (get_int(root, "lease_s", 1, 86400, &v, "/lease_s", &err) > 0)
        a->lease_s = (int)v;
    if (get_int(root, "heartbeat_ms", 10, 3600000, &v, "/heartbeat_ms", &err) >
        0)
        a->heartbeat_ms = (int)v;
    c = cJSON_GetObjectItemCaseSensitive(root, "case");
    rc = API_EINVALID;
    if (!err.n && cJSON_IsObject(c)) {
        a->case_json = cJSON_PrintUnformatted(c);
        rc = a->case_json ? API_OK : API_ENOMEM;
    }
    cJSON_Delete(root);
    return rc;
}

char *worker_json_beat_encode(const char *lease, const struct job_progress *p)
{
    cJSON *o = cJSON_CreateObject();
    int oom = o == NULL;
    cJSON *pr;

    json_util_add_str(o, "lease", lease, &oom);
    pr = json_util_add_obj(o, "progress", &oom);
    json_util_add_num(pr, "fraction", p->fraction, &oom);
    json_util_add_str(pr, "stage", p->stage, &oom);
    if (p->revolution > 0)
        json_util_add_num(pr, "revolution", p->revolution, &oom);
    if (isfinite(p->shaft_angle_deg))
        json_util_add_num(pr, "shaft_angle_deg", p->shaft_angle_deg, &oom);
    return json_util_finish(o, oom);
}

static void parse_progress(const cJSON *pr, struct job_progress *p,
                           struct api_errors *err)
{
    static const char *const keys[] = {"fraction", "stage", "revolution",
                                       "shaft_angle_deg", NULL};
    const cJSON *v;
    long r;

    if (!cJSON_IsObject(pr)) {
        spec_error(err, "/progress", "must be an object");
        return;
    }
    json_util_check_keys(pr, keys, "/progress", err);
    v = cJSON_GetObjectItemCaseSensitive(pr, "fraction");
    if (!cJSON_IsNumber(v) || !(v->valuedouble >= 0.0) || v->valuedouble > 1.0)
        spec_error(err, "/progress/fraction", "must be a number in [0, 1]");
    else
        p->fraction = v->valuedouble;
    json_util_get_str(pr, "stage", p->stage, sizeof(p->stage),
                      "/progress/stage", err);
    if (get_int(pr, "revolution", 1, 1000000, &r, "/progress/revolution", err) >
        0)
        p->revolution = (int)r;
    v = cJSON_GetObjectItemCaseSensitive(pr, "shaft_angle_deg");
    if (v && (!cJSON_IsNumber(v) || !(fabs(v->valuedouble) <= 1e6)))
        spec_error(err, "/progress/shaft_angle_deg", "must be a number");
    else if (v)
        p->shaft_angle_deg = v->valuedouble;
}

int worker_json_beat_parse(const char *body, size_t len, char *lease,
                           struct job_progress *p, struct api_errors *err)
{
    static const char *const keys[] = {"lease", "progress", NULL};
    int rc;
    cJSON *root = parse_object(body, len, keys, err, &rc);
    const cJSON *pr;

    memset(p, 0, sizeof(*p));
    p->shaft_angle_deg = NAN;
    lease[0] = '\0';
    if (!root)
        return rc;
    json_util_get_required_str(root, "lease", lease, WORKER_LEASE_SIZE,
                               "/lease", err);
    pr = cJSON_GetObjectItemCaseSensitive(root, "progress");
    if (pr)
        parse_progress(pr, p, err);
    cJSON_Delete(root);
    return err->n ? API_EINVALID : API_OK;
}

char *worker_json_beat_reply_encode(const struct job_record *j)
{
    cJSON *o = cJSON_CreateObject();
    int oom = o == NULL;

    json_util_add_str(o, "state", job_json_state_name(j->state), &oom);
    json_util_add_bool(o, "cancel", j->state == JOB_CANCELLING, &oom);
    json_util_add_time_or_null(o, "lease_expires_at", j->lease_until_ms, &oom);
    return json_util_finish(o, oom);
}

int worker_json_beat_reply_parse(const char *text, size_t len, int *cancel)
{
    cJSON *root;
    const cJSON *c;
    int rc = json_util_parse(text, len, &root, NULL);

    if (rc != API_OK)
        return API_EINVALID;
    rc = API_EINVALID;
    c = cJSON_GetObjectItemCaseSensitive(root, "cancel");
    if (cJSON_IsBool(c)) {
        *cancel = cJSON_IsTrue(c);
        rc = API_OK;
    }
    cJSON_Delete(root);
    return rc;
}

int worker_json_stage_parse(const char *stage, int *revolution,
                            double *angle_deg)
{
    int r, used = 0;
    double a;

    if (sscanf(stage, "revolution %d, %lf deg%n", &r, &a, &used) != 2 ||
        used == 0 || r < 1 || !isfinite(a))
        return 0;
    *revolution = r;
    *angle_deg = a;
    return 1;
}

/* ---- result upload ---------------------------------------------------- */

static int add_array(cJSON *list, const struct run_array *a, int field,
                     int *oom)
{
    cJSON *o = cJSON_CreateObject(), *shape;
    size_t nbytes = 4 * a->n;
    unsigned char *le = malloc(nbytes ? nbytes : 1);
    char *b64 = malloc(base64_encoded_size(nbytes));

    if (!o || !le || !b64 || !cJSON_AddItemToArray(list, o)) {
        cJSON_Delete(o);
        free(le);
        free(b64);
        *oom = 1;
        return -1;
    }
    if (field) {
        json_util_add_str(o, "gap", a->gap, oom);
        json_util_add_str(o, "quantity", a->quantity, oom);
    } else {
        json_util_add_str(o, "name", a->quantity, oom);
    }
    json_util_add_str(o, "unit", a->unit, oom);
    if (field)
        json_util_add_num(o, "angle_deg", a->angle_deg, oom);
    shape = json_util_add_arr(o, "shape", oom);
    if (shape &&
        (!cJSON_AddItemToArray(shape, cJSON_CreateNumber(a->shape[0])) ||
         !cJSON_AddItemToArray(shape, cJSON_CreateNumber(a->shape[1]))))
        *oom = 1;
    floats_to_le(a->data, a->n, le);
    base64_encode(le, nbytes, b64);
    free(le);
    json_util_add_str(o, "data", b64, oom);
    free(b64);
    return *oom ? -1 : 0;
}

char *worker_json_result_encode(const char *lease, enum worker_outcome oc,
                                const struct run_output *o,
                                const struct run_error *e)
{
    cJSON *root = cJSON_CreateObject(), *list, *err;
    int oom = root == NULL;
    size_t k;

    json_util_add_str(root, "lease", lease, &oom);
    json_util_add_str(root, "outcome", outcome_names[oc], &oom);
    if (oc == WORKER_SUCCEEDED && o) {
        json_util_add_raw(root, "summary",
                          o->summary_json ? o->summary_json : "{}", &oom);
        list = json_util_add_arr(root, "series", &oom);
        for (k = 0; k < o->n_series && !oom; k++)
            add_array(list, &o->series[k], 0, &oom);
        list = json_util_add_arr(root, "fields", &oom);
        for (k = 0; k < o->n_fields && !oom; k++)
            add_array(list, &o->fields[k], 1, &oom);
    } else if (oc == WORKER_FAILED) {
        /* what a failed cycle computed up to its failure (run.h) */
        if (o && o->partial && o->summary_json) {
            json_util_add_raw(root, "summary", o->summary_json, &oom);
            list = json_util_add_arr(root, "series", &oom);
            for (k = 0; k < o->n_series && !oom; k++)
                add_array(list, &o->series[k], 0, &oom);
        }
        err = json_util_add_obj(root, "error", &oom);
        json_util_add_str(err, "code", e && e->code ? e->code : "failed", &oom);
        json_util_add_str(err, "message", e ? e->message : "", &oom);
    }
    return json_util_finish(root, oom);
}

/* Reads one array object of a result into a; pointer names it. */
static int parse_array(const cJSON *o, int field, struct run_array *a,
                       const char *pointer, struct api_errors *err)
{
    static const char *const series_keys[] = {"name", "unit", "shape", "data",
                                              NULL};
    static const char *const field_keys[] = {
        "gap", "quantity", "unit", "angle_deg", "shape", "data", NULL};
    const cJSON *shape = cJSON_GetObjectItemCaseSensitive(o, "shape");
    const cJSON *data = cJSON_GetObjectItemCaseSensitive(o, "data");
    const cJSON *ang;
    char p[200];
    double d0, d1;
    long s0, s1;
    int n0 = err->n;
    unsigned char *bytes;
    long got;
    size_t dlen;

    if (!cJSON_IsObject(o)) {
        spec_error(err, pointer, "must be an object");
        return API_EINVALID;
    }
    json_util_check_keys(o, field ? field_keys : series_keys, pointer, err);
    snprintf(p, sizeof(p), "%s/%s", pointer, field ? "quantity" : "name");
    if (field) {
        char pg[200];

        snprintf(pg, sizeof(pg), "%s/gap", pointer);
        if (json_util_get_str(o, "gap", a->gap, sizeof(a->gap), pg, err) == 0)
            spec_error(err, pg, "is required");
    }
    if (json_util_get_str(o, field ? "quantity" : "name", a->quantity,
                          sizeof(a->quantity), p, err) == 0)
        spec_error(err, p, "is required");
    snprintf(p, sizeof(p), "%s/unit", pointer);
    json_util_get_str(o, "unit", a->unit, sizeof(a->unit), p, err);
    ang = cJSON_GetObjectItemCaseSensitive(o, "angle_deg");
    snprintf(p, sizeof(p), "%s/angle_deg", pointer);
    if (ang && (!cJSON_IsNumber(ang) || !isfinite(ang->valuedouble)))
        spec_error(err, p, "must be a number");
    else if (ang)
        a->angle_deg = ang->valuedouble;
    snprintf(p, sizeof(p), "%s/shape", pointer);
    if (!cJSON_IsArray(shape) || cJSON_GetArraySize(shape) != 2 ||
        !cJSON_IsNumber(shape->child) || !cJSON_IsNumber(shape->child->next)) {
        spec_error(err, p, "must be [rows, columns]");
        return API_EINVALID;
    }
    /* range first: a double outside long's range (1e300, inf) must not
     * reach the conversion */
    d0 = shape->child->valuedouble;
    d1 = shape->child->next->valuedouble;
    s0 = d0 >= 1 && d0 <= WORKER_MAX_VALUES ? (long)d0 : 0;
    s1 = d1 >= 1 && d1 <= WORKER_MAX_VALUES ? (long)d1 : 0;
    if (s0 < 1 || s1 < 1 || (double)s0 != d0 || (double)s1 != d1 ||
        s0 > WORKER_MAX_VALUES / s1) {
        spec_error(err, p,
                   "must be positive integers, at most %ld "
                   "values",
                   WORKER_MAX_VALUES);
        return API_EINVALID;
    }
    if (!field && s1 != 1) {
        spec_error(err, p, "a series has shape [n, 1]");
        return API_EINVALID;
    }
    snprintf(p, sizeof(p), "%s/data", pointer);
    if (!cJSON_IsString(data)) {
        spec_error(err, p, "must be base64 text");
        return API_EINVALID;
    }
    if (err->n > n0)
        return API_EINVALID;
    a->rank = field ? 2 : 1;
    a->shape[0] = (int)s0;
    a->shape[1] = (int)s1;
    a->n = (size_t)s0 * (size_t)s1;
    dlen = strlen(data->valuestring);
    bytes = malloc(4 * a->n);
    a->data = malloc(4 * a->n);
    if (!bytes || !a->data) {
        free(bytes);
        return API_ENOMEM;
    }
    got = base64_decode(data->valuestring, dlen, bytes, 4 * a->n);
    if (got != (long)(4 * a->n)) {
        free(bytes);
        spec_error(err, p,
                   "must be base64 of %zu little-endian "
                   "float32 values",
                   a->n);
        return API_EINVALID;
    }
    floats_from_le(bytes, a->n, a->data);
    free(bytes);
    return API_OK;
}

static int parse_arrays(const cJSON *root, const char *key, int field,
                        struct run_array **out, size_t *n,
                        struct api_errors *err)
{
    const cJSON *list = cJSON_GetObjectItemCaseSensitive(root, key);
    const cJSON *o;
    char p[64];
    int count, rc = API_OK;
    size_t k = 0;

    if (!list)
        return API_OK;
    count = cJSON_GetArraySize(list);
    if (!cJSON_IsArray(list) || count > WORKER_MAX_ARRAYS) {
        snprintf(p, sizeof(p), "/%s", key);
        spec_error(err, p, "must be an array of at most %d arrays",
                   WORKER_MAX_ARRAYS);
        return API_EINVALID;
    }
    *out = calloc((size_t)count + 1, sizeof(**out));
    if (!*out)
        return API_ENOMEM;
    cJSON_ArrayForEach(o, list)
    {
        snprintf(p, sizeof(p), "/%s/%zu", key, k);
        rc = parse_array(o, field, &(*out)[k], p, err);
        k++;
        *n = k; /* so that a failure frees what was filled */
        if (rc != API_OK)
            return rc;
    }
    return API_OK;
}

int worker_json_result_parse(const char *body, size_t len,
                             struct worker_result *r, struct api_errors *err)
{
    static const char *const keys[] = {"lease",  "outcome", "summary", "series",
                                       "fields", "error",   NULL};
    int rc, k;
    char outcome[16];
    cJSON *root = parse_object(body, len, keys, err, &rc);
    const cJSON *sum, *e;

    memset(r, 0, sizeof(*r));
    if (!root)
        return rc;
    json_util_get_required_str(root, "lease", r->lease, sizeof(r->lease),
                               "/lease", err);
    rc = json_util_get_str(root, "outcome", outcome, sizeof(outcome),
                           "/outcome", err);
    for (k = 0; rc > 0 && k < WORKER_NOUTCOMES; k++)
        if (!strcmp(outcome, outcome_names[k]))
            break;
    if (rc <= 0 || k == WORKER_NOUTCOMES) {
        spec_error(err, "/outcome",
                   "must be one of succeeded, failed, "
                   "cancelled, released");
        rc = API_EINVALID;
        goto out;
    }
    r->outcome = (enum worker_outcome)k;
    rc = API_OK;
    if (r->outcome == WORKER_SUCCEEDED) {
        sum = cJSON_GetObjectItemCaseSensitive(root, "summary");
        if (!cJSON_IsObject(sum)) {
            spec_error(err, "/summary", "must be an object");
            rc = API_EINVALID;
            goto out;
        }
        r->summary_json = cJSON_PrintUnformatted(sum);
        rc = r->summary_json ? API_OK : API_ENOMEM;
        if (rc == API_OK)
            rc = parse_arrays(root, "series", 0, &r->series, &r->n_series, err);
        if (rc == API_OK)
            rc = parse_arrays(root, "fields", 1, &r->fields, &r->n_fields, err);
    } else if (r->outcome == WORKER_FAILED) {
        static const char *const error_keys[] = {"code", "message", NULL};

        e = cJSON_GetObjectItemCaseSensitive(root, "error");
        if (cJSON_IsObject(e))
            json_util_check_keys(e, error_keys, "/error", err);
        if (!cJSON_IsObject(e) ||
            json_util_get_str(e, "code", r->error_code, sizeof(r->error_code),
                              "/error/code", err) < 1)
            spec_error(err, "/error", "needs a code");
        json_util_get_str(e, "message", r->error_message,
                          sizeof(r->error_message), "/error/message", err);
        /* a failed cycle's partial result: kept with the failure */
        sum = cJSON_GetObjectItemCaseSensitive(root, "summary");
        if (sum && !cJSON_IsObject(sum))
            spec_error(err, "/summary", "must be an object");
        else if (sum) {
            r->summary_json = cJSON_PrintUnformatted(sum);
            rc = r->summary_json ? API_OK : API_ENOMEM;
            if (rc == API_OK)
                rc = parse_arrays(root, "series", 0, &r->series, &r->n_series,
                                  err);
        }
    }
out:
    cJSON_Delete(root);
    if (rc == API_OK && err->n)
        rc = API_EINVALID;
    return rc;
}

void worker_json_arrays_free(struct run_array *a, size_t n)
{
    size_t k;

    if (!a)
        return;
    for (k = 0; k < n; k++)
        free(a[k].data);
    free(a);
}

void worker_json_result_free(struct worker_result *r)
{
    free(r->summary_json);
    worker_json_arrays_free(r->series, r->n_series);
    worker_json_arrays_free(r->fields, r->n_fields);
    memset(r, 0, sizeof(*r));
}
