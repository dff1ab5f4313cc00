/*
 * test_api.c: the HTTP API of the real daemon (build/swashgap serve on a
 * loopback port with a fresh database and its own local workers): the
 * round trip of a job, every kind of bad input, designs, auth. Every
 * response is checked against api/openapi.json by the harness.
 */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "api/floats.h"
#include "harness.h"
#include "openapi_check.h"
#include "server/http.h"
#include "tests/unit/suites.h"

/* ---- server-sent events ---- */

struct events {
    char text[256 * 1024];
    size_t len;
    int done; /* an "event: done" arrived */
    int n_progress;
    long long last_id;
    struct openapi *doc;
    char bad[512]; /* first schema violation */
};

static int on_events(void *ctx, const char *data, size_t n)
{
    struct events *e = ctx;
    char *end;

    if (e->len + n >= sizeof(e->text))
        return 1;
    memcpy(e->text + e->len, data, n);
    e->len += n;
    e->text[e->len] = '\0';
    /* look at every complete event */
    for (end = strstr(e->text, "\n\n"); end; end = strstr(e->text, "\n\n")) {
        char *id = strstr(e->text, "id: "), *ev = strstr(e->text, "event: ");
        char *dt = strstr(e->text, "data: ");
        size_t used = (size_t)(end + 2 - e->text);

        *end = '\0';
        if (ev && dt && id) {
            char *nl = strchr(dt, '\n'), msg[400];
            long long v = strtoll(id + 4, NULL, 10);

            if (nl)
                *nl = '\0';
            if (!e->bad[0] &&
                openapi_check_schema(e->doc, "Job", dt + 6, msg, sizeof(msg)))
                snprintf(e->bad, sizeof(e->bad), "%s", msg);
            if (v <= e->last_id && !e->bad[0])
                snprintf(e->bad, sizeof(e->bad), "event ids not increasing");
            e->last_id = v;
            if (!strncmp(ev + 7, "done", 4))
                e->done = 1;
            else
                e->n_progress++;
        }
        memmove(e->text, e->text + used, e->len - used + 1);
        e->len -= used;
    }
    return e->done;
}

/* Reads job id's event stream until "done" or timeout_ms. */
static void read_events(struct harness_fixture *f, const char *id,
                        const char *last_event_id, struct events *e,
                        long timeout_ms, long status)
{
    struct client *c = client_create(f->d.url, NULL, NULL);
    struct client_request q = {.method = "GET"};
    struct client_response resp;
    char path[128], hdr[64];
    const char *headers[2] = {NULL, NULL};

    memset(e, 0, sizeof(*e));
    e->doc = f->a.doc;
    snprintf(path, sizeof(path), "/v1/jobs/%s/events", id);
    if (last_event_id) {
        snprintf(hdr, sizeof(hdr), "Last-Event-ID: %s", last_event_id);
        headers[0] = hdr;
    }
    q.path = path;
    q.headers = headers;
    q.timeout_ms = timeout_ms;
    q.sink = on_events;
    q.sink_ctx = e;
    client_do(c, &q, &resp);
    ck_assert_int_eq(resp.status, status);
    ck_assert_msg(!e->bad[0], "event stream: %s", e->bad);
    client_response_free(&resp);
    client_destroy(c);
}

/* ---- the round trip ---- */

static void check_result(struct harness_fixture *f, const char *id)
{
    struct reply r, b;
    char path[256], shape[32];
    const cJSON *vals, *v;
    int n, k;
    float *le;
    const char *accept[] = {"Accept: application/octet-stream", NULL};

    snprintf(path, sizeof(path), "/v1/jobs/%s/result", id);
    api_call(&f->a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    ck_assert_ptr_nonnull(cJSON_GetObjectItem(r.json, "summary"));
    ck_assert_msg(cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "fields")) > 0,
                  "no fields in %s", r.raw.body.data);
    reply_free(&r);

    snprintf(path, sizeof(path), "/v1/jobs/%s/series", id);
    api_call(&f->a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    reply_free(&r);
    snprintf(path, sizeof(path), "/v1/jobs/%s/series?names=no_such", id);
    api_call(&f->a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 400);
    ck_assert_str_eq(jstr(r.json, "errors/0/parameter"), "names");
    reply_free(&r);

    snprintf(path, sizeof(path), "/v1/jobs/%s/fields", id);
    api_call(&f->a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    snprintf(path, sizeof(path), "%s", jstr(r.json, "fields/0/href"));
    reply_free(&r);

    /* one field as JSON and as raw floats: the same values */
    api_call(&f->a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    api_call(&f->a, "GET", path, NULL, accept, &b);
    ck_assert_int_eq(b.status, 200);
    ck_assert_str_eq(b.content_type, "application/octet-stream");
    vals = cJSON_GetObjectItem(r.json, "values");
    n = cJSON_GetArraySize(vals);
    ck_assert_int_gt(n, 0);
    ck_assert_uint_eq(b.raw.body.len, 4 * (size_t)n);
    ck_assert_ptr_nonnull(reply_header(&b, "X-Shape", shape, sizeof(shape)));
    ck_assert_int_eq(
        (int)jnum(r.json, "shape/0") * (int)jnum(r.json, "shape/1"), n);
    le = malloc(4 * (size_t)n);
    floats_from_le((const unsigned char *)b.raw.body.data, (size_t)n, le);
    k = 0;
    cJSON_ArrayForEach(v, vals)
    {
        /* 9 significant digits round-trip a float32 exactly */
        if (cJSON_IsNumber(v))
            ck_assert_float_eq((float)v->valuedouble, le[k]);
        k++;
    }
    free(le);
    reply_free(&r);
    reply_free(&b);
}

START_TEST(round_trip_submit_watch_and_read)
{
    struct harness_fixture f;
    struct reply r;
    struct events ev;
    char *quick = example_case(0, 0, 0), *medium = example_case(192, 96, 0);
    char id[64], id2[64], path[128], etag[32], hdr[64], ver[24];
    const char *inm[2] = {hdr, NULL};
    int saw_304 = 0;

    fixture_up(&f, (const char *const[]){"--workers", "2", NULL});
    submit(&f.a, quick, id, sizeof(id));

    /* poll with If-None-Match: 304 until the job changes */
    snprintf(path, sizeof(path), "/v1/jobs/%s", id);
    for (int k = 0; k < 500; k++) {
        api_call(&f.a, "GET", path, NULL, k ? inm : NULL, &r);
        if (r.status == 304) {
            saw_304 = 1;
            reply_free(&r);
            continue;
        }
        ck_assert_int_eq(r.status, 200);
        ck_assert_ptr_nonnull(reply_header(&r, "ETag", etag, sizeof(etag)));
        snprintf(hdr, sizeof(hdr), "If-None-Match: %s", etag);
        if (!strcmp(jstr(r.json, "state"), "succeeded")) {
            ck_assert_double_eq(jnum(r.json, "progress/fraction"), 1.0);
            reply_free(&r);
            break;
        }
        reply_free(&r);
        usleep(5000);
    }
    api_call(&f.a, "GET", path, NULL, inm, &r); /* nothing changed since */
    ck_assert_int_eq(r.status, 304);
    reply_free(&r);
    (void)saw_304;
    check_result(&f, id);

    /* watch a job that runs about a second over server-sent events */
    submit(&f.a, medium, id2, sizeof(id2));
    read_events(&f, id2, NULL, &ev, 60000, 200);
    ck_assert_msg(ev.done, "no done event");
    ck_assert_int_ge(ev.n_progress, 1);
    ck_assert_str_eq(wait_state(&f.a, id2, "succeeded", 1), "succeeded");
    /* resuming after the last event: nothing more, 204 (EventSource
     * stops retrying) */
    snprintf(ver, sizeof(ver), "%lld", ev.last_id);
    read_events(&f, id2, ver, &ev, 10000, 204);
    ck_assert_int_eq(ev.done + ev.n_progress, 0);
    /* resuming from an early id: the current state, as "done" */
    read_events(&f, id2, "1", &ev, 10000, 200);
    ck_assert_int_eq(ev.done, 1);

    /* the job with its canonical case; lists with filters and pages */
    snprintf(path, sizeof(path), "/v1/jobs/%s?include=case", id);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_str_eq(jstr(r.json, "case/analysis"), "gap");
    reply_free(&r);
    api_call(&f.a, "GET", "/v1/jobs?page_size=1", NULL, NULL, &r);
    ck_assert_str_eq(jstr(r.json, "jobs/0/id"), id2);
    snprintf(path, sizeof(path), "/v1/jobs?page_size=1&page_token=%s",
             jstr(r.json, "next_page_token"));
    reply_free(&r);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_str_eq(jstr(r.json, "jobs/0/id"), id);
    reply_free(&r);
    api_call(&f.a, "GET", "/v1/jobs?state=queued,running", NULL, NULL, &r);
    ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "jobs")),
                     0);
    reply_free(&r);
    api_call(&f.a, "GET", "/v1/jobs?state=sleeping", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 400);
    reply_free(&r);

    /* health, metrics, the document itself */
    api_call(&f.a, "GET", "/v1/health", NULL, NULL, &r);
    ck_assert_str_eq(jstr(r.json, "status"), "ok");
    reply_free(&r);
    api_call(&f.a, "GET", "/v1/metrics", NULL, NULL, &r);
    ck_assert_ptr_nonnull(
        strstr(r.raw.body.data, "swashgap_jobs{state=\"succeeded\"} 2"));
    ck_assert_ptr_nonnull(strstr(r.raw.body.data, "swashgap_queue_depth 0"));
    ck_assert_ptr_nonnull(strstr(r.raw.body.data,
                                 "swashgap_http_requests_total{route=\"POST "
                                 "/v1/jobs\",status=\"202\"} 2"));
    reply_free(&r);
    /* counted after the commit that the state came from: waited for */
    ck_assert(
        wait_metric(&f.a, "swashgap_solve_duration_seconds_count 2\n", 30));
    api_call(&f.a, "GET", "/v1/openapi.json", NULL, NULL, &r);
    ck_assert_str_eq(jstr(r.json, "openapi"), "3.1.0");
    reply_free(&r);
    free(quick);
    free(medium);
    fixture_down(&f);
}
END_TEST

/* ---- bad input ---- */

/* Sends body and checks the status and, if pointer, the first error. */
static void expect(struct harness_fixture *f, const char *method,
                   const char *path, const char *ct, const char *body,
                   long status, const char *pointer)
{
    struct reply r;

    api_call_ct(&f->a, method, path, ct, body, body ? strlen(body) : 0, NULL,
                &r);
    ck_assert_msg(r.status == status, "%s %s: %ld, not %ld: %s", method, path,
                  r.status, status, r.raw.body.data);
    ck_assert_str_eq(r.content_type, "application/problem+json");
    ck_assert_int_eq((long)jnum(r.json, "status"), status);
    if (pointer)
        ck_assert_msg(jstr(r.json, "errors/0/pointer") &&
                          !strcmp(jstr(r.json, "errors/0/pointer"), pointer),
                      "wanted %s in %s", pointer, r.raw.body.data);
    reply_free(&r);
}

/* The example case with one member replaced: text is "KEY": VALUE at
 * the path "machine/piston/clearance_m" style. */
static char *edit_case(const char *path, const char *value_json)
{
    char *text = example_case(0, 0, 0), buf[256], *p, *slash, *out;
    cJSON *c = cJSON_Parse(text), *o;

    free(text);
    snprintf(buf, sizeof(buf), "%s", path);
    o = c;
    for (p = buf; (slash = strchr(p, '/')) != NULL; p = slash + 1) {
        *slash = '\0';
        o = cJSON_GetObjectItemCaseSensitive(o, p);
    }
    cJSON_DeleteItemFromObjectCaseSensitive(o, p);
    cJSON_AddItemToObject(o, p, cJSON_Parse(value_json));
    out = cJSON_PrintUnformatted(c);
    cJSON_Delete(c);
    return out;
}

START_TEST(bad_input_gets_the_right_problem)
{
    struct harness_fixture f;
    struct reply r;
    char *big, *wrong_type, *unknown, *range, *impossible, *quick, *other;
    char *failing;
    char id[64], path[128], id2[64];
    const char *key1[] = {"Idempotency-Key: k-1", NULL};
    size_t n = 1100 * 1024;

    fixture_up(&f, (const char *const[]){"--workers", "1", NULL});
    /* malformed JSON: 400 with the position */
    api_call(&f.a, "POST", "/v1/jobs", "{\"analysis\": \"gap\",\n  oops}", NULL,
             &r);
    ck_assert_int_eq(r.status, 400);
    ck_assert_double_eq(jnum(r.json, "line"), 2);
    ck_assert_double_eq(jnum(r.json, "column"), 3);
    ck_assert_ptr_nonnull(jstr(r.json, "detail"));
    reply_free(&r);
    wrong_type = edit_case("machine/pistons", "\"nine\"");
    unknown = edit_case("machine/piston/clerance_m", "1e-5");
    range = edit_case("machine/piston/clearance_m", "-1e-5");
    /* in range, but longer than the piston it guides */
    impossible = edit_case("machine/piston/bushing_length_m", "0.1");
    expect(&f, "POST", "/v1/jobs", NULL, wrong_type, 422, "/machine/pistons");
    expect(&f, "POST", "/v1/jobs", NULL, unknown, 422,
           "/machine/piston/clerance_m");
    expect(&f, "POST", "/v1/jobs", NULL, range, 422,
           "/machine/piston/clearance_m");
    expect(&f, "POST", "/v1/jobs", NULL, impossible, 422,
           "/machine/piston/bushing_length_m");
    expect(&f, "POST", "/v1/jobs", NULL, "[1, 2]", 422, NULL);
    /* nothing of it was queued */
    api_call(&f.a, "GET", "/v1/jobs", NULL, NULL, &r);
    ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "jobs")),
                     0);
    reply_free(&r);

    big = malloc(n + 1);
    memset(big, ' ', n);
    big[0] = '{';
    big[n - 1] = '}';
    big[n] = '\0';
    expect(&f, "POST", "/v1/jobs", NULL, big, 413, NULL);
    expect(&f, "POST", "/v1/jobs", "text/plain", "{}", 415, NULL);
    expect(&f, "GET", "/v1/nothing/here", NULL, NULL, 404, NULL);
    expect(&f, "GET", "/v1/jobs/j_nope", NULL, NULL, 404, NULL);
    expect(&f, "GET", "/v1/jobs/j_nope/events", NULL, NULL, 404, NULL);
    expect(&f, "POST", "/v1/jobs/j_nope:cancel", NULL, NULL, 404, NULL);
    api_call(&f.a, "DELETE", "/v1/jobs", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 405);
    ck_assert_ptr_nonnull(reply_header(&r, "Allow", path, sizeof(path)));
    ck_assert_ptr_nonnull(strstr(path, "POST"));
    reply_free(&r);

    /* the same Idempotency-Key: the same job for the same body, 422 for
     * another */
    quick = example_case(0, 0, 0);
    api_call(&f.a, "POST", "/v1/jobs", quick, key1, &r);
    ck_assert_int_eq(r.status, 202);
    snprintf(id, sizeof(id), "%s", jstr(r.json, "id"));
    reply_free(&r);
    api_call(&f.a, "POST", "/v1/jobs", quick, key1, &r);
    ck_assert_int_eq(r.status, 202);
    ck_assert_str_eq(jstr(r.json, "id"), id);
    ck_assert_ptr_nonnull(
        reply_header(&r, "Idempotent-Replayed", path, sizeof(path)));
    reply_free(&r);
    other = edit_case("name", "\"another\"");
    api_call(&f.a, "POST", "/v1/jobs", other, key1, &r);
    ck_assert_int_eq(r.status, 422);
    ck_assert_ptr_nonnull(strstr(jstr(r.json, "type"), "idempotency"));
    reply_free(&r);

    /* cancel of a finished job: 409; the result of a failed one: 409 */
    ck_assert_str_eq(wait_state(&f.a, id, "succeeded,failed", 30), "succeeded");
    snprintf(path, sizeof(path), "/v1/jobs/%s:cancel", id);
    expect(&f, "POST", path, NULL, NULL, 409, NULL);
    failing = example_case(0, 0, 1);
    submit(&f.a, failing, id2, sizeof(id2));
    ck_assert_str_eq(wait_state(&f.a, id2, "succeeded,failed", 30), "failed");
    snprintf(path, sizeof(path), "/v1/jobs/%s/result", id2);
    expect(&f, "GET", path, NULL, NULL, 409, NULL);
    free(failing);

    free(big);
    free(wrong_type);
    free(unknown);
    free(range);
    free(impossible);
    free(quick);
    free(other);
    fixture_down(&f);
}
END_TEST

/* Every 400 for a query parameter names it in errors[].parameter, as
 * docs/service.md promises: the API fuzz (tests/proxy/api_fuzz.test.mjs)
 * found six that said so only in the detail. Each check here runs
 * before the job, study or design is looked up, so none needs to exist. */
START_TEST(every_bad_parameter_names_its_parameter)
{
    static const struct {
        const char *method, *path, *parameter;
    } bad[] = {
        {"GET", "/v1/jobs/j_nope?include=me", "include"},
        {"GET", "/v1/studies/s_nope?include=me", "include"},
        {"POST", "/v1/jobs:cancel", "state"},
        {"POST", "/v1/jobs:cancel?state=succeeded", "state"},
        {"GET", "/v1/jobs/j_nope/fields/slipper/pressure?angle_deg=x",
         "angle_deg"},
        {"GET", "/v1/designs/d_nope/diff?to=2", "from"},
    };
    struct harness_fixture f;
    struct reply r;
    size_t k;

    fixture_up(&f, (const char *const[]){"--workers", "0", NULL});
    for (k = 0; k < sizeof(bad) / sizeof(bad[0]); k++) {
        api_call(&f.a, bad[k].method, bad[k].path, NULL, NULL, &r);
        ck_assert_msg(r.status == 400, "%s %s: %ld %s", bad[k].method,
                      bad[k].path, r.status, r.raw.body.data);
        ck_assert_msg(
            jstr(r.json, "errors/0/parameter") &&
                !strcmp(jstr(r.json, "errors/0/parameter"), bad[k].parameter),
            "%s %s: %s", bad[k].method, bad[k].path, r.raw.body.data);
        ck_assert_ptr_nonnull(jstr(r.json, "errors/0/detail"));
        reply_free(&r);
    }
    fixture_down(&f);
}
END_TEST

/* ---- designs ---- */

START_TEST(designs_have_revisions_and_feed_jobs)
{
    struct harness_fixture f;
    struct reply r;
    char body[1024], path[128], id[64], job[64], etag[32], hdr[64];
    const char *if_match[] = {hdr, NULL};
    const char *machine =
        "{\"pistons\": 9, \"piston\": {\"diameter_m\": 0.021, "
        "\"clearance_m\": 10e-6, \"bushing_length_m\": 0.040, "
        "\"length_m\": 0.065, \"mass_kg\": 0.10}}";
    char *quick = example_case(0, 0, 0), *with_design;
    cJSON *c;

    fixture_up(&f, (const char *const[]){"--workers", "1", NULL});
    snprintf(body, sizeof(body), "{\"name\": \"75cc\", \"machine\": %s}",
             machine);
    api_call(&f.a, "POST", "/v1/designs", body, NULL, &r);
    ck_assert_int_eq(r.status, 201);
    snprintf(id, sizeof(id), "%s", jstr(r.json, "id"));
    ck_assert_ptr_nonnull(reply_header(&r, "ETag", etag, sizeof(etag)));
    ck_assert_str_eq(etag, "\"1\"");
    reply_free(&r);
    /* a machine that is not valid, with the pointer into the design */
    api_call(&f.a, "POST", "/v1/designs",
             "{\"name\": \"x\", \"machine\": {\"pistons\": 99}}", NULL, &r);
    ck_assert_int_eq(r.status, 422);
    ck_assert_str_eq(jstr(r.json, "errors/0/pointer"), "/machine/pistons");
    reply_free(&r);

    snprintf(path, sizeof(path), "/v1/designs/%s", id);
    snprintf(hdr, sizeof(hdr), "If-None-Match: \"1\"");
    api_call(&f.a, "GET", path, NULL, if_match, &r);
    ck_assert_int_eq(r.status, 304);
    reply_free(&r);
    /* revision 2: a 12 um clearance */
    snprintf(body, sizeof(body), "{\"name\": \"75cc, 12 um\", \"machine\": %s}",
             machine);
    memcpy(strstr(body, "10e-6"), "12e-6", 5);
    api_call(&f.a, "PUT", path, body, NULL, &r);
    ck_assert_int_eq(r.status, 428);
    reply_free(&r);
    snprintf(hdr, sizeof(hdr), "If-Match: \"7\"");
    api_call(&f.a, "PUT", path, body, if_match, &r);
    ck_assert_int_eq(r.status, 412);
    reply_free(&r);
    snprintf(hdr, sizeof(hdr), "If-Match: \"1\"");
    api_call(&f.a, "PUT", path, body, if_match, &r);
    ck_assert_int_eq(r.status, 200);
    ck_assert_double_eq(jnum(r.json, "revision"), 2);
    reply_free(&r);
    snprintf(path, sizeof(path), "/v1/designs/%s?revision=1", id);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_double_eq(jnum(r.json, "machine/piston/clearance_m"), 10e-6);
    ck_assert_double_eq(jnum(r.json, "latest_revision"), 2);
    reply_free(&r);
    api_call(&f.a, "GET", "/v1/designs", NULL, NULL, &r);
    ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "designs")),
                     1);
    reply_free(&r);

    /* a job that names revision 1 instead of giving a machine */
    c = cJSON_Parse(quick);
    cJSON_DeleteItemFromObject(c, "machine");
    snprintf(body, sizeof(body), "{\"id\": \"%s\", \"revision\": 1}", id);
    cJSON_AddItemToObject(c, "design", cJSON_Parse(body));
    with_design = cJSON_PrintUnformatted(c);
    cJSON_Delete(c);
    submit(&f.a, with_design, job, sizeof(job));
    ck_assert_str_eq(wait_state(&f.a, job, "succeeded,failed", 30),
                     "succeeded");
    snprintf(path, sizeof(path), "/v1/jobs/%s?include=case", job);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_str_eq(jstr(r.json, "design/id"), id);
    ck_assert_double_eq(jnum(r.json, "design/revision"), 1);
    ck_assert_double_eq(jnum(r.json, "case/machine/piston/clearance_m"), 10e-6);
    reply_free(&r);

    snprintf(path, sizeof(path), "/v1/designs/%s", id);
    api_call(&f.a, "DELETE", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 204);
    reply_free(&r);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 404);
    reply_free(&r);
    api_call(&f.a, "POST", "/v1/jobs", with_design, NULL, &r);
    ck_assert_int_eq(r.status, 422);
    ck_assert_str_eq(jstr(r.json, "errors/0/pointer"), "/design");
    reply_free(&r);
    free(quick);
    free(with_design);
    fixture_down(&f);
}
END_TEST

/* ---- auth ---- */

START_TEST(tokens_and_roles)
{
    struct harness_fixture f;
    char reader[96], submitter[96], worker[96], *quick = example_case(0, 0, 0);
    char bad[96], id[32], *out = NULL;
    struct api as_worker;
    struct reply r;
    const char *revoke[] = {"token", "revoke", NULL, "--db", NULL, NULL};
    const char *open_bind[] = {
        "serve", "--listen", "0.0.0.0",           "--auth",
        "off",   "--db",     "/nonexistent/x.db", NULL};

    memset(&f, 0, sizeof(f));
    tmpdir_make(&f.t);
    tmpdir_path(&f.t, "svc.db", f.d.db, sizeof(f.d.db));
    token_create(&f.d, "read", reader, sizeof(reader));
    token_create(&f.d, "submit", submitter, sizeof(submitter));
    token_create(&f.d, "worker", worker, sizeof(worker));
    daemon_start(&f.d, &f.t,
                 (const char *const[]){"--auth", "on", "--workers", "1", NULL});
    api_open(&f.a, &f.d, submitter);

    ck_assert_int_eq(api_status(&f.d, NULL, "GET", "/v1/jobs", NULL), 401);
    ck_assert_int_eq(api_status(&f.d, NULL, "GET", "/v1/health", NULL), 200);
    snprintf(bad, sizeof(bad), "%s", reader);
    bad[strlen(bad) - 1] = bad[strlen(bad) - 1] == 'a' ? 'b' : 'a';
    ck_assert_int_eq(api_status(&f.d, bad, "GET", "/v1/jobs", NULL), 401);
    ck_assert_int_eq(api_status(&f.d, "garbage", "GET", "/v1/jobs", NULL), 401);
    ck_assert_int_eq(api_status(&f.d, reader, "GET", "/v1/jobs", NULL), 200);
    ck_assert_int_eq(api_status(&f.d, reader, "POST", "/v1/jobs", quick), 403);
    ck_assert_int_eq(api_status(&f.d, submitter, "POST", "/v1/jobs", quick),
                     202);
    ck_assert_int_eq(api_status(&f.d, submitter, "POST", "/v1/worker/claim",
                                "{\"worker\": \"w\"}"),
                     403);
    ck_assert_int_eq(api_status(&f.d, worker, "GET", "/v1/jobs", NULL), 403);
    /* a remote worker may not pose as one of the daemon's own: the 422
     * names the field (the API fuzz found it named none) */
    api_open(&as_worker, &f.d, worker);
    api_call(&as_worker, "POST", "/v1/worker/claim",
             "{\"worker\": \"local-9\"}", NULL, &r);
    ck_assert_int_eq(r.status, 422);
    ck_assert_msg(jstr(r.json, "errors/0/pointer") &&
                      !strcmp(jstr(r.json, "errors/0/pointer"), "/worker"),
                  "%s", r.raw.body.data);
    reply_free(&r);
    api_close(&as_worker);
    ck_assert_int_eq(api_status(&f.d, worker, "POST",
                                "/v1/worker/jobs/j_x/heartbeat",
                                "{\"lease\": \"l_x\"}"),
                     404);
    /* a revoked token is refused from the next request on; its id is
     * what stands between "swg_" and the next '_' */
    snprintf(id, sizeof(id), "%.*s", (int)strcspn(reader + 4, "_"), reader + 4);
    revoke[2] = id;
    revoke[4] = f.d.db;
    ck_assert_int_eq(swashgap_run(revoke, &out), 0);
    free(out);
    ck_assert_int_eq(api_status(&f.d, reader, "GET", "/v1/jobs", NULL), 401);
    /* without auth, a daemon may listen on loopback only */
    ck_assert_int_eq(swashgap_run(open_bind, NULL), 2);
    free(quick);
    fixture_down(&f);
}
END_TEST

struct route_check {
    struct openapi *doc;
    int missing;
    char first[128];
};

static void route_documented(void *ctx, const char *method, const char *tmpl)
{
    struct route_check *rc = ctx;
    size_t n, k;
    const struct http_route *routes = http_routes(&n);
    /* every GET route answers HEAD too (http.c) */
    const char *want = strcmp(method, "HEAD") ? method : "GET";

    for (k = 0; k < n; k++)
        if (!strcmp(routes[k].method, want) && !strcmp(routes[k].path, tmpl))
            return;
    if (!rc->missing++)
        snprintf(rc->first, sizeof(rc->first), "%s %s has no route", method,
                 tmpl);
}

START_TEST(route_table_and_document_agree)
{
    struct openapi *doc = openapi_load();
    struct route_check rc = {doc, 0, ""};
    size_t n, k;
    const struct http_route *routes = http_routes(&n);

    ck_assert_ptr_nonnull(doc);
    for (k = 0; k < n; k++) {
        ck_assert_msg(openapi_has(doc, routes[k].method, routes[k].path),
                      "%s %s is not in api/openapi.json", routes[k].method,
                      routes[k].path);
        if (!strcmp(routes[k].method, "GET"))
            ck_assert_msg(openapi_has(doc, "HEAD", routes[k].path),
                          "HEAD %s is not in api/openapi.json", routes[k].path);
    }
    openapi_each(doc, route_documented, &rc);
    ck_assert_msg(rc.missing == 0, "%s", rc.first);
    openapi_free(doc);
}
END_TEST

Suite *api_suite(void)
{
    Suite *s = suite_create("api");
    TCase *tc = tcase_create("daemon");

    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, route_table_and_document_agree);
    tcase_add_test(tc, round_trip_submit_watch_and_read);
    tcase_add_test(tc, bad_input_gets_the_right_problem);
    tcase_add_test(tc, every_bad_parameter_names_its_parameter);
    tcase_add_test(tc, designs_have_revisions_and_feed_jobs);
    tcase_add_test(tc, tokens_and_roles);
    suite_add_tcase(s, tc);
    return s;
}
