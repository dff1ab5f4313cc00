/*
 * routes_jobs.c: submitting, listing, reading and cancelling jobs, and
 * reading a finished job's result, series and fields.
 *
 * A submission is checked completely before anything is stored: JSON
 * syntax (400 with the position), the design it names (422), the case
 * (case_validate(): 422 with JSON pointers). Only a canonical case enters
 * the queue. Status reads carry the job's version as a strong ETag, so a
 * poller that sends If-None-Match gets 304 until the job changes.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/case.h"
#include "api/floats.h"
#include "api/job_json.h"
#include "api/result_json.h"
#include "clock.h"
#include "digest.h"
#include "queue.h"
#include "routes.h"
#include "service.h"
#include "store.h"
#include "waitlist.h"

#define IDEM_KEY_MAX 128
#define MAX_NAMES    64

static void job_etag(const struct job_record *j, int with_case, char *buf,
                     size_t size)
{
    snprintf(buf, size, "\"%lld%s\"", (long long)j->version,
             with_case ? "c" : "");
}

void routes__send_invalid(struct http_req *r, int rc,
                          const struct api_errors *e, const char *what)
{
    if (rc == API_ENOMEM)
        http_send_problem(r, PROBLEM_INTERNAL, "out of memory");
    else if (rc == API_EUNAVAILABLE)
        http_send_problem(r, PROBLEM_UNAVAILABLE,
                          "the influence matrix the case names cannot be "
                          "read now (the database failed: see the log)");
    else if (e->syntax)
        http_send_problem_errors(r, PROBLEM_MALFORMED_JSON, NULL, e, 0);
    else
        http_send_problem_errors(r, PROBLEM_INVALID, what, e, 0);
}

int routes__idempotency_key(struct http_req *r, const char **key)
{
    const char *k = http_header(r, "Idempotency-Key");
    size_t n, i;

    *key = k;
    if (!k)
        return 0;
    n = strlen(k);
    for (i = 0; i < n && k[i] > 32 && k[i] < 127; i++)
        ;
    if (n == 0 || n > IDEM_KEY_MAX || i != n) {
        struct api_errors e;

        memset(&e, 0, sizeof(e));
        e.n = 1;
        snprintf(e.e[0].pointer, sizeof(e.e[0].pointer), "Idempotency-Key");
        snprintf(e.e[0].detail, sizeof(e.e[0].detail),
                 "must be 1 to %d visible ASCII characters", IDEM_KEY_MAX);
        http_send_problem_errors(r, PROBLEM_BAD_PARAMETER, e.e[0].detail, &e,
                                 1);
        return -1;
    }
    return 0;
}

int routes__resolve_case(struct http_req *r, const char *prefix,
                         struct job_submit *sub, const char *body, size_t len,
                         const char **text, size_t *tlen, char **owned)
{
    struct service *svc = http_service(r);
    struct design_record d;
    char *machine = NULL;
    int rc;

    *owned = NULL;
    *text = body;
    *tlen = len;
    if (!sub->has_design)
        return 0;
    rc = store_design_get(svc->store, sub->design_id, sub->design_revision, &d,
                          &machine);
    if (rc == STORE_ENOTFOUND) {
        struct api_errors e;

        memset(&e, 0, sizeof(e));
        e.n = 1;
        snprintf(e.e[0].pointer, sizeof(e.e[0].pointer), "%s/design", prefix);
        snprintf(e.e[0].detail, sizeof(e.e[0].detail), "no design %s%s%.0d",
                 sub->design_id, sub->design_revision ? " with revision " : "",
                 sub->design_revision);
        http_send_problem_errors(r, PROBLEM_INVALID, e.e[0].detail, &e, 0);
        return -1;
    }
    if (rc != STORE_OK) {
        http_send_store_error(r, rc, "design");
        return -1;
    }
    /* "design": "d_..." names the latest revision: the job records
     * which one that was */
    sub->design_revision = d.revision;
    rc = job_json_submit_with_machine(body, len, machine, owned);
    free(machine);
    if (rc != API_OK) {
        http_send_problem(r, PROBLEM_INTERNAL, "out of memory");
        return -1;
    }
    *text = *owned;
    *tlen = strlen(*owned);
    return 0;
}

/* Queues the canonical case; sends the 202. */
static void enqueue(struct http_req *r, const struct job_submit *sub,
                    const char *canonical, const char *key, const char *body,
                    size_t len)
{
    struct service *svc = http_service(r);
    struct store_job_new n = {0};
    struct job_record j;
    unsigned char hash[DIGEST_SIZE];
    char id[JOB_ID_SIZE], name[JOB_NAME_SIZE], analysis[16], loc[64];
    char etag[32];
    struct http_headers h = {0};
    int rc, replayed = 0;

    if (job_json_case_info(canonical, strlen(canonical), name, sizeof(name),
                           analysis, sizeof(analysis)) != API_OK) {
        http_send_problem(r, PROBLEM_INTERNAL, "cannot read the case back");
        return;
    }
    digest_time_id(id, sizeof(id), "j_", clock_now_ms(), 11);
    digest_hash(body, len, hash);
    n.id = id;
    n.case_json = canonical;
    n.name = name;
    n.analysis = analysis;
    n.design_id = sub->has_design ? sub->design_id : NULL;
    n.design_revision = sub->design_revision;
    n.owner = http_who(r)->id;
    n.idem_key = key;
    n.body_hash = hash;
    n.max_attempts = queue_options(svc->queue)->max_attempts;
    n.now_ms = clock_now_ms();
    rc = queue_submit(svc->queue, &n, &j, &replayed);
    if (rc == STORE_EMISMATCH) {
        http_send_problem(r, PROBLEM_IDEMPOTENCY,
                          "Idempotency-Key '%s' was used with another body",
                          key);
        return;
    }
    if (rc != STORE_OK) {
        http_send_store_error(r, rc, "submit");
        return;
    }
    snprintf(loc, sizeof(loc), "/v1/jobs/%s", j.id);
    job_etag(&j, 0, etag, sizeof(etag));
    h.location = loc;
    h.etag = etag;
    if (replayed) {
        h.name[0] = "Idempotent-Replayed";
        h.value[0] = "true";
    }
    http_send_json(r, 202, job_json_encode(&j, NULL), &h);
}

int routes__admit(struct http_req *r, long long n)
{
    struct service *svc = http_service(r);
    const struct queue_options *o = queue_options(svc->queue);
    int wait_s, rc = queue_admit_n(svc->queue, http_who(r)->id, n, &wait_s);

    if (rc == QUEUE_OK)
        return 0;
    http_set_retry_after(r, wait_s);
    if (rc == QUEUE_EFULL)
        http_send_problem(r, PROBLEM_QUEUE_FULL,
                          "the queue has no room for %lld more jobs: it "
                          "takes %d at most (--max-queued); submit again "
                          "later",
                          n, o->max_queued);
    else
        http_send_problem(r, PROBLEM_TOO_MANY,
                          "%s has used its %.0f submissions per second "
                          "(burst %.0f, --submit-rate); wait %d s",
                          http_who(r)->id, o->rate_per_s, o->rate_burst,
                          wait_s);
    return -1;
}

int routes__may_change(struct http_req *r, const char *owner, const char *what)
{
    const struct auth_principal *w = http_who(r);

    if ((w->grants & AUTH_ADMIN) || !strcmp(w->id, owner))
        return 0;
    http_send_problem(r, PROBLEM_FORBIDDEN,
                      "%s belongs to %s: only its owner's token or an "
                      "admin's may change it",
                      what, owner[0] ? owner : "nobody (made before owners)");
    return -1;
}

const char *routes__owner_filter(struct http_req *r)
{
    const char *o = http_query(r, "owner");

    return o && !strcmp(o, "me") ? http_who(r)->id : o;
}

void routes_jobs_submit(struct http_req *r)
{
    struct service *svc = http_service(r);
    struct job_submit sub;
    struct case_limits limits;
    struct routes_matrices mx;
    struct api_errors err;
    const char *key, *body, *text;
    char *owned = NULL, *canonical = NULL;
    size_t len, tlen;
    int rc;

    if (atomic_load(&svc->draining)) {
        http_send_problem(r, PROBLEM_UNAVAILABLE,
                          "the server is shutting down; submit again later");
        return;
    }
    if (routes__admit(r, 1) < 0)
        return;
    if (routes__idempotency_key(r, &key) < 0)
        return;
    body = http_body(r, &len);
    rc = job_json_submit_parse(body, len, &sub, &err);
    if (rc != API_OK) {
        routes__send_invalid(r, rc, &err, "the submission is not valid");
        return;
    }
    if (routes__resolve_case(r, "", &sub, body, len, &text, &tlen, &owned) < 0)
        return;
    memset(&err, 0, sizeof(err));
    limits.max_seconds = svc->max_case_seconds;
    routes__matrices_init(&mx, r, &limits);
    rc = case_validate_limited(text, tlen, &limits, &canonical, &err);
    routes__matrices_free(&mx);
    free(owned);
    if (rc != API_OK) {
        routes__send_invalid(r, rc, &err, "the case is not valid");
        return;
    }
    enqueue(r, &sub, canonical, key, body, len);
    free(canonical);
}

/* The state filter "queued,running" as a bit mask; -1 (400 sent) for an
 * unknown name. */
static long state_mask(struct http_req *r)
{
    const char *v = http_query(r, "state");
    char name[16];
    long mask = 0;
    enum job_state s;

    while (v && *v) {
        size_t n = strcspn(v, ",");

        snprintf(name, sizeof(name), "%.*s", (int)n, v);
        if (n >= sizeof(name) || job_json_state_parse(name, &s) != 0) {
            struct api_errors e;

            memset(&e, 0, sizeof(e));
            e.n = 1;
            snprintf(e.e[0].pointer, sizeof(e.e[0].pointer), "state");
            snprintf(e.e[0].detail, sizeof(e.e[0].detail),
                     "'%.*s' is not a job state", (int)(n < 20 ? n : 20), v);
            http_send_problem_errors(r, PROBLEM_BAD_PARAMETER, e.e[0].detail,
                                     &e, 1);
            return -1;
        }
        mask |= 1L << s;
        v += n + (v[n] == ',');
    }
    return mask;
}

void routes_jobs_list(struct http_req *r)
{
    routes__jobs_list(r, http_query(r, "design"));
}

void routes__jobs_list(struct http_req *r, const char *design)
{
    struct service *svc = http_service(r);
    struct store_job_filter f = {0};
    struct job_record *jobs;
    char token[HTTP_TOKEN_SIZE], what[200];
    long mask;
    long long before;
    int size, n, rc;

    mask = state_mask(r);
    if (mask < 0)
        return;
    f.state_mask = (unsigned)mask;
    f.design_id = design;
    f.study_id = http_query(r, "study");
    f.owner = routes__owner_filter(r);
    /* a token is bound to the filter it was made for */
    snprintf(what, sizeof(what),
             "jobs|state=%ld|design=%.40s|study=%.40s|owner=%.40s", mask,
             f.design_id ? f.design_id : "", f.study_id ? f.study_id : "",
             f.owner ? f.owner : "");
    if (http_query_page(r, what, 50, 200, &size, &before) < 0)
        return;
    f.before_seq = before;
    f.limit = size + 1; /* one more tells whether a next page exists */
    jobs = malloc((size_t)f.limit * sizeof(*jobs));
    if (!jobs) {
        http_send_problem(r, PROBLEM_INTERNAL, "out of memory");
        return;
    }
    rc = store_job_list(svc->store, &f, jobs, &n);
    if (rc != STORE_OK) {
        free(jobs);
        http_send_store_error(r, rc, "list");
        return;
    }
    token[0] = '\0';
    if (n > size) {
        n = size;
        http_page_token(what, jobs[n - 1].seq, token, sizeof(token));
    }
    http_send_json(
        r, 200, job_json_encode_list(jobs, (size_t)n, token[0] ? token : NULL),
        NULL);
    free(jobs);
}

/* Reads job {id}; on failure sends 404 or 500 and returns -1. */
static int load_job(struct http_req *r, struct job_record *j, char **case_json)
{
    int rc =
        store_job_get(http_service(r)->store, http_param(r, 0), j, case_json);

    if (rc == STORE_OK)
        return 0;
    if (rc == STORE_ENOTFOUND)
        http_send_problem(r, PROBLEM_NOT_FOUND, "no job %s", http_param(r, 0));
    else
        http_send_store_error(r, rc, "job");
    return -1;
}

void routes_jobs_get(struct http_req *r)
{
    const char *inc = http_query(r, "include");
    int with_case = inc && !strcmp(inc, "case");
    struct job_record j;
    char *case_json = NULL, etag[32];
    struct http_headers h = {0};

    if (inc && !with_case) {
        http_send_bad_parameter(r, "include", "include may only be 'case'");
        return;
    }
    if (load_job(r, &j, with_case ? &case_json : NULL) < 0)
        return;
    job_etag(&j, with_case, etag, sizeof(etag));
    if (http_etag_matches(r, etag)) {
        free(case_json);
        http_send_not_modified(r, etag);
        return;
    }
    h.etag = etag;
    h.cache_control = "no-cache";
    http_send_json(r, 200, job_json_encode(&j, case_json), &h);
    free(case_json);
}

void routes_jobs_cancel(struct http_req *r)
{
    struct job_record j;
    char what[64];
    int rc;

    if (load_job(r, &j, NULL) < 0)
        return;
    snprintf(what, sizeof(what), "job %s", j.id);
    if (routes__may_change(r, j.owner, what) < 0)
        return;
    rc = queue_cancel(http_service(r)->queue, http_param(r, 0), &j);

    if (rc == STORE_ECONFLICT) {
        http_send_problem(r, PROBLEM_CONFLICT,
                          "job %s has already finished (%s)", j.id,
                          job_json_state_name(j.state));
        return;
    }
    if (rc == STORE_ENOTFOUND) {
        http_send_problem(r, PROBLEM_NOT_FOUND, "no job %s", http_param(r, 0));
        return;
    }
    if (rc != STORE_OK) {
        http_send_store_error(r, rc, "cancel");
        return;
    }
    /* 202 while the worker has yet to stop; 200 once it is cancelled,
     * also for a job cancelled before (a cancel is idempotent) */
    http_send_json(r, j.state == JOB_CANCELLING ? 202 : 200,
                   job_json_encode(&j, NULL), NULL);
}

void routes_jobs_keep(struct http_req *r)
{
    struct job_record j;
    int rc = store_job_keep(http_service(r)->store, http_param(r, 0), 1, &j);

    if (rc == STORE_ENOTFOUND) {
        http_send_problem(r, PROBLEM_NOT_FOUND, "no job %s", http_param(r, 0));
        return;
    }
    if (rc != STORE_OK) {
        http_send_store_error(r, rc, "keep");
        return;
    }
    http_send_json(r, 200, job_json_encode(&j, NULL), NULL);
}

void routes_jobs_cancel_many(struct http_req *r)
{
    struct service *svc = http_service(r);
    const unsigned open = 1u << JOB_QUEUED | 1u << JOB_RUNNING;
    const char *design = http_query(r, "design");
    long mask = state_mask(r);
    int cancelled, cancelling, rc;
    char body[96];

    if (mask < 0)
        return;
    if (!mask && !design) {
        http_send_bad_parameter(r, "state",
                                "name the jobs to cancel with state= and/or "
                                "design= (state=queued,running: every "
                                "unfinished job)");
        return;
    }
    if (mask & ~(long)open) {
        http_send_bad_parameter(r, "state",
                                "state may only name queued and running: the "
                                "others have nothing to cancel");
        return;
    }
    /* only an admin may cancel other people's jobs (routes__may_change) */
    rc = store_job_cancel_many_owner(
        svc->store, mask ? (unsigned)mask : open, design,
        http_who(r)->grants & AUTH_ADMIN ? NULL : http_who(r)->id,
        clock_now_ms(), &cancelled, &cancelling);
    if (rc != STORE_OK) {
        http_send_store_error(r, rc, "cancel");
        return;
    }
    waitlist_wake(svc->events, NULL);
    snprintf(body, sizeof(body), "{\"cancelled\":%d,\"cancelling\":%d}",
             cancelled, cancelling);
    http_send_json(r, 200, strdup(body), NULL);
}

/* Reads job {id} and checks that it succeeded; sends 404 or 409 and
 * returns -1 otherwise. A result never changes, so its ETag is the job's
 * final version (with suffix, which tells representations apart) and an
 * If-None-Match that names it gets 304 (returns 1). */
static int finished_job(struct http_req *r, struct job_record *j,
                        const char *suffix, char *etag, size_t esz)
{
    struct http_headers h = {0};

    if (load_job(r, j, NULL) < 0)
        return -1;
    if (j->state != JOB_SUCCEEDED) {
        http_send_problem(r, PROBLEM_NOT_FINISHED, "job %s is %s%s%s", j->id,
                          job_json_state_name(j->state),
                          j->error_code[0] ? ": " : "", j->error_message);
        return -1;
    }
    snprintf(etag, esz, "\"r%lld%s\"", (long long)j->version, suffix);
    if (http_etag_matches(r, etag)) {
        /* a field (suffix b or j) has two representations at its URL */
        h.etag = etag;
        if (suffix[0]) {
            h.name[0] = "Vary";
            h.value[0] = "Accept";
        }
        http_send(r, 304, NULL, NULL, 0, &h);
        return 1;
    }
    return 0;
}

/* A result's JSON; vary: the URL also serves another representation,
 * chosen by Accept, so caches must key on it. */
static void send_result_json(struct http_req *r, char *json, const char *etag,
                             int vary)
{
    struct http_headers h = {.etag = etag, .cache_control = "max-age=86400"};

    if (vary) {
        h.name[0] = "Vary";
        h.value[0] = "Accept";
    }
    http_send_json(r, 200, json, &h);
}

void routes_jobs_result(struct http_req *r)
{
    struct service *svc = http_service(r);
    struct job_record j;
    struct run_array *series = NULL, *fields = NULL;
    size_t ns = 0, nf = 0;
    char *summary = NULL, etag[32];
    int rc;

    if (finished_job(r, &j, "", etag, sizeof(etag)) != 0)
        return;
    rc = store_result_get(svc->store, j.id, &summary);
    if (rc == STORE_OK)
        rc = store_series_get(svc->store, j.id, NULL, 0, 1, &series, &ns);
    if (rc == STORE_OK)
        rc = store_fields_list(svc->store, j.id, &fields, &nf);
    if (rc != STORE_OK)
        http_send_store_error(r, rc, "result");
    else
        send_result_json(
            r, result_json_summary(j.id, summary, series, ns, fields, nf), etag,
            0);
    free(summary);
    worker_json_arrays_free(series, ns);
    worker_json_arrays_free(fields, nf);
}

/* Splits "a,b,c" into up to MAX_NAMES names stored in buf. */
static size_t split_names(const char *v, char *buf, size_t bsz,
                          const char **names)
{
    size_t n = 0;
    char *p;

    snprintf(buf, bsz, "%s", v);
    for (p = buf; *p && n < MAX_NAMES;) {
        names[n++] = p;
        p += strcspn(p, ",");
        if (*p)
            *p++ = '\0';
    }
    return n;
}

void routes_jobs_series(struct http_req *r)
{
    struct service *svc = http_service(r);
    const char *v = http_query(r, "names"), *names[MAX_NAMES];
    struct job_record j;
    struct run_array *a = NULL;
    size_t n = 0, nn = 0, k, m;
    char buf[4096], etag[32];
    int rc;

    if (finished_job(r, &j, "", etag, sizeof(etag)) != 0)
        return;
    if (v)
        nn = split_names(v, buf, sizeof(buf), names);
    rc = store_series_get(svc->store, j.id, v ? names : NULL, nn, 0, &a, &n);
    if (rc != STORE_OK) {
        http_send_store_error(r, rc, "series");
        return;
    }
    for (k = 0; v && k < nn; k++) {
        for (m = 0; m < n && strcmp(a[m].quantity, names[k]); m++)
            ;
        if (m == n) {
            struct api_errors e;

            memset(&e, 0, sizeof(e));
            e.n = 1;
            snprintf(e.e[0].pointer, sizeof(e.e[0].pointer), "names");
            snprintf(e.e[0].detail, sizeof(e.e[0].detail),
                     "job %s has no series '%.100s'", j.id, names[k]);
            http_send_problem_errors(r, PROBLEM_BAD_PARAMETER, e.e[0].detail,
                                     &e, 1);
            worker_json_arrays_free(a, n);
            return;
        }
    }
    send_result_json(r, result_json_series(j.id, a, n), etag, 0);
    worker_json_arrays_free(a, n);
}

void routes_jobs_fields(struct http_req *r)
{
    struct service *svc = http_service(r);
    struct job_record j;
    struct run_array *a = NULL;
    size_t n = 0;
    char etag[32];
    int rc;

    if (finished_job(r, &j, "", etag, sizeof(etag)) != 0)
        return;
    rc = store_fields_list(svc->store, j.id, &a, &n);
    if (rc != STORE_OK) {
        http_send_store_error(r, rc, "fields");
        return;
    }
    send_result_json(r, result_json_field_list(j.id, a, n), etag, 0);
    worker_json_arrays_free(a, n);
}

/* Whether the Accept header prefers the raw floats: it names
 * application/octet-stream and not application/json before it. -1 (406
 * sent) if it accepts neither. */
static int wants_octets(struct http_req *r)
{
    const char *acc = http_header(r, "Accept");
    const char *oct, *json;

    if (!acc)
        return 0;
    oct = strstr(acc, "application/octet-stream");
    json = strstr(acc, "application/json");
    if (oct && (!json || oct < json))
        return 1;
    if (json || strstr(acc, "*/*") || strstr(acc, "application/*"))
        return 0;
    http_send_problem(r, PROBLEM_NOT_ACCEPTABLE,
                      "fields come as application/json or "
                      "application/octet-stream");
    return -1;
}

static void send_octets(struct http_req *r, const struct run_array *a,
                        const char *etag)
{
    unsigned char *le = malloc(4 * a->n);
    char shape[32], angle[32];
    struct http_headers h = {.etag = etag, .cache_control = "max-age=86400"};

    if (!le) {
        http_send_problem(r, PROBLEM_INTERNAL, "out of memory");
        return;
    }
    floats_to_le(a->data, a->n, le);
    snprintf(shape, sizeof(shape), "%d,%d", a->shape[0], a->shape[1]);
    snprintf(angle, sizeof(angle), "%.9g", a->angle_deg);
    h.name[0] = "X-Shape";
    h.value[0] = shape;
    h.name[1] = "X-Unit";
    h.value[1] = a->unit;
    h.name[2] = "X-Angle-Deg";
    h.value[2] = angle;
    h.name[3] = "X-Format";
    h.value[3] = "float32-le, row-major";
    h.name[4] = "Vary";
    h.value[4] = "Accept";
    http_send(r, 200, "application/octet-stream", le, 4 * a->n, &h);
}

void routes_jobs_field(struct http_req *r)
{
    struct service *svc = http_service(r);
    const char *ang = http_query(r, "angle_deg");
    struct job_record j;
    struct run_array a;
    double angle = NAN;
    char etag[48], *end;
    int octets, rc;

    if (ang) {
        angle = strtod(ang, &end);
        if (end == ang || *end || !isfinite(angle)) {
            http_send_bad_parameter(r, "angle_deg",
                                    "angle_deg must be a number");
            return;
        }
    }
    octets = wants_octets(r);
    if (octets < 0)
        return;
    if (finished_job(r, &j, octets ? "b" : "j", etag, sizeof(etag)) != 0)
        return;
    rc = store_field_get(svc->store, j.id, http_param(r, 1), http_param(r, 2),
                         angle, &a);
    if (rc == STORE_ENOTFOUND) {
        http_send_problem(r, PROBLEM_NOT_FOUND, "job %s has no field %s/%s",
                          j.id, http_param(r, 1), http_param(r, 2));
        return;
    }
    if (rc != STORE_OK) {
        http_send_store_error(r, rc, "field");
        return;
    }
    if (octets)
        send_octets(r, &a, etag);
    else
        send_result_json(r, result_json_field(j.id, &a), etag, 1);
    free(a.data);
}

void routes_jobs_partial(struct http_req *r)
{
    struct service *svc = http_service(r);
    struct job_record j;
    struct run_array *a = NULL;
    size_t n = 0;
    char *summary = NULL, etag[32];
    int rc;

    if (load_job(r, &j, NULL) < 0)
        return;
    if (j.state != JOB_FAILED) {
        http_send_problem(r, PROBLEM_NOT_FINISHED,
                          "job %s is %s: only a failed job has a partial "
                          "result",
                          j.id, job_json_state_name(j.state));
        return;
    }
    snprintf(etag, sizeof(etag), "\"p%lld\"", (long long)j.version);
    if (http_etag_matches(r, etag)) {
        http_send_not_modified(r, etag);
        return;
    }
    rc = store_result_get(svc->store, j.id, &summary);
    if (rc == STORE_ENOTFOUND) {
        http_send_problem(r, PROBLEM_NOT_FOUND,
                          "job %s failed without a partial result (only a "
                          "cycle keeps what it computed)",
                          j.id);
        return;
    }
    if (rc == STORE_OK)
        rc = store_series_get(svc->store, j.id, NULL, 0, 0, &a, &n);
    if (rc != STORE_OK)
        http_send_store_error(r, rc, "partial result");
    else
        send_result_json(r, result_json_partial(j.id, summary, a, n), etag, 0);
    free(summary);
    worker_json_arrays_free(a, n);
}
