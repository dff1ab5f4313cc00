/*
 * test_studies.c: studies on the real daemon (build/swashgap serve on a
 * loopback port with a fresh database): a 3 x 4 grid of piston-gap cases
 * runs to 12 results in point order; a study with one invalid point is
 * refused whole, naming the axis and the point; cancel stops the points
 * not finished; the CSV results say what the JSON ones say; owners
 * (another submit token gets 403 on cancel and delete, an admin may);
 * the claim order interleaves a study with single jobs; a study survives
 * kill -9 of the daemon with its counts; a design's jobs, studies and
 * the diff of its revisions. Every response is checked against
 * api/openapi.json by the harness.
 */
#include <check.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "harness.h"
#include "server/embed.h"
#include "server/store.h"
#include "tests/unit/suites.h"

#define SLOW_NI 256
#define SLOW_NJ 128

/* A study body: base (a case's JSON, taken into it), its name, mode
 * ("grid" or NULL) and axes as JSON text. malloc'd. */
static char *study_body(const char *name, const char *base, const char *mode,
                        const char *axes)
{
    cJSON *o = cJSON_CreateObject();
    char *text;

    cJSON_AddStringToObject(o, "name", name);
    cJSON_AddItemToObject(o, "base", cJSON_Parse(base));
    cJSON_AddItemToObject(o, "axes", cJSON_Parse(axes));
    if (mode)
        cJSON_AddStringToObject(o, "mode", mode);
    text = cJSON_PrintUnformatted(o);
    cJSON_Delete(o);
    ck_assert_ptr_nonnull(text);
    return text;
}

/* Submits a study; checks the 202 and its Location; its id into id. */
static void submit_study(struct api *a, const char *body, char *id, size_t size)
{
    struct reply r;
    char loc[128], want[128];

    api_call(a, "POST", "/v1/studies", body, NULL, &r);
    ck_assert_msg(r.status == 202, "POST /v1/studies: %ld %s", r.status,
                  r.raw.body.data);
    snprintf(id, size, "%s", jstr(r.json, "id"));
    snprintf(want, sizeof(want), "/v1/studies/%s", id);
    ck_assert_ptr_nonnull(reply_header(&r, "Location", loc, sizeof(loc)));
    ck_assert_str_eq(loc, want);
    reply_free(&r);
}

/* GET /v1/studies/{id} (the caller frees r). */
static void get_study(struct api *a, const char *id, struct reply *r)
{
    char path[128];

    snprintf(path, sizeof(path), "/v1/studies/%s", id);
    api_call(a, "GET", path, NULL, NULL, r);
    ck_assert_int_eq(r->status, 200);
}

/* Polls study id until its state is one of states (comma list) or
 * timeout_s passes; returns the last state (static). */
static const char *wait_study(struct api *a, const char *id, const char *states,
                              double timeout_s)
{
    static char last[32];
    double until = now_s() + timeout_s;
    struct reply r;

    do {
        get_study(a, id, &r);
        snprintf(last, sizeof(last), "%s", jstr(r.json, "state"));
        reply_free(&r);
        for (const char *p = states; *p;) {
            size_t m = strcspn(p, ",");

            if (m == strlen(last) && !strncmp(p, last, m))
                return last;
            p += m + (p[m] == ',');
        }
        usleep(50000);
    } while (now_s() < until);
    return last;
}

static const char grid_axes[] =
    "[{\"pointer\": \"/machine/piston/clearance_m\", \"values\": [8e-6, "
    "10e-6, 12e-6]}, {\"pointer\": \"/state/spin_rpm\", \"range\": "
    "{\"from\": 1000, \"to\": 4000, \"count\": 4}}]";

START_TEST(grid_study_completes_in_point_order)
{
    static const double clearance[3] = {8e-6, 10e-6, 12e-6};
    struct harness_fixture f;
    struct reply r, j;
    char *base = example_case(0, 0, 0), *body, id[64], path[160], etag[64];
    const char *inm[2] = {NULL, NULL};
    char hdr[96];
    const cJSON *pts, *p;
    int k;

    fixture_up(&f, (const char *const[]){"--workers", "2", NULL});
    body = study_body("clearance x speed", base, "grid", grid_axes);
    submit_study(&f.a, body, id, sizeof(id));
    ck_assert_str_eq(wait_study(&f.a, id, "succeeded,failed", 60), "succeeded");
    get_study(&f.a, id, &r);
    ck_assert_int_eq((int)jnum(r.json, "counts/succeeded"), 12);
    ck_assert_int_eq((int)jnum(r.json, "points"), 12);
    ck_assert(jnum(r.json, "progress/fraction") == 1.0);
    ck_assert_ptr_nonnull(reply_header(&r, "ETag", etag, sizeof(etag)));
    reply_free(&r);
    /* a poller that names the ETag gets 304 while nothing changes */
    snprintf(hdr, sizeof(hdr), "If-None-Match: %s", etag);
    inm[0] = hdr;
    snprintf(path, sizeof(path), "/v1/studies/%s", id);
    api_call(&f.a, "GET", path, NULL, inm, &r);
    ck_assert_int_eq(r.status, 304);
    reply_free(&r);

    snprintf(path, sizeof(path), "/v1/studies/%s/results", id);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    pts = cJSON_GetObjectItem(r.json, "points");
    ck_assert_int_eq(cJSON_GetArraySize(pts), 12);
    for (k = 0; k < 12; k++) {
        double c, rpm, leak;

        p = cJSON_GetArrayItem(pts, k);
        ck_assert_int_eq((int)jnum(p, "point"), k);
        ck_assert_str_eq(jstr(p, "state"), "succeeded");
        /* the first axis varies slowest */
        c = cJSON_GetArrayItem(cJSON_GetObjectItem(p, "values"), 0)
                ->valuedouble;
        rpm = cJSON_GetArrayItem(cJSON_GetObjectItem(p, "values"), 1)
                  ->valuedouble;
        ck_assert(c == clearance[k / 4]);
        ck_assert(rpm == 1000.0 * (k % 4 + 1));
        leak = jnum(p, "figures/leakage_m3_s");
        ck_assert_msg(isfinite(leak) && leak != 0, "point %d: no leakage", k);
        /* the point is an ordinary job that names its study, and its
         * canonical case holds the point's values */
        snprintf(path, sizeof(path), "/v1/jobs/%s?include=case",
                 jstr(p, "job"));
        api_call(&f.a, "GET", path, NULL, NULL, &j);
        ck_assert_int_eq(j.status, 200);
        ck_assert_str_eq(jstr(j.json, "study/id"), id);
        ck_assert_int_eq((int)jnum(j.json, "study/point"), k);
        ck_assert(jnum(j.json, "case/machine/piston/clearance_m") == c);
        ck_assert(jnum(j.json, "case/state/spin_rpm") == rpm);
        reply_free(&j);
    }
    /* leakage grows with the clearance at every speed (h^3) */
    for (k = 0; k < 4; k++)
        ck_assert(
            fabs(jnum(cJSON_GetArrayItem(pts, 8 + k), "figures/leakage_m3_s")) >
            fabs(jnum(cJSON_GetArrayItem(pts, k), "figures/leakage_m3_s")));
    reply_free(&r);
    snprintf(path, sizeof(path), "/v1/jobs?study=%s&page_size=100", id);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "jobs")),
                     12);
    reply_free(&r);
    free(body);
    free(base);
    fixture_down(&f);
}
END_TEST

/* The error of r at pointer, or NULL. */
static const cJSON *error_at(const struct reply *r, const char *pointer)
{
    const cJSON *e;

    cJSON_ArrayForEach(e, cJSON_GetObjectItem(r->json, "errors"))
    {
        if (!strcmp(jstr(e, "pointer"), pointer))
            return e;
    }
    return NULL;
}

START_TEST(invalid_point_refuses_the_whole_study)
{
    struct harness_fixture f;
    struct reply r;
    char *base = example_case(0, 0, 0), *body;
    const cJSON *e;

    fixture_up(&f, (const char *const[]){"--workers", "1", "--max-study-points",
                                         "10", NULL});
    /* one clearance of three is negative: every point with it is bad */
    body = study_body("bad", base, NULL,
                      "[{\"pointer\": \"/machine/piston/clearance_m\", "
                      "\"values\": [8e-6, -1e-6, 12e-6]}, {\"pointer\": "
                      "\"/state/spin_rpm\", \"values\": [1000, 2000]}]");
    api_call(&f.a, "POST", "/v1/studies", body, NULL, &r);
    ck_assert_int_eq(r.status, 422);
    e = error_at(&r, "/axes/0/values/1");
    ck_assert_msg(e != NULL, "no error at the axis: %s", r.raw.body.data);
    /* point 2 is the first with it; its values and the field are named */
    ck_assert_msg(strstr(jstr(e, "detail"), "point 2 (clearance_m=-1e-06, "
                                            "spin_rpm=1000)") &&
                      strstr(jstr(e, "detail"), "/machine/piston/clearance_m"),
                  "%s", jstr(e, "detail"));
    /* one error, not one per point */
    ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "errors")),
                     1);
    reply_free(&r);
    free(body);
    /* nothing was stored */
    api_call(&f.a, "GET", "/v1/studies", NULL, NULL, &r);
    ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "studies")),
                     0);
    reply_free(&r);
    api_call(&f.a, "GET", "/v1/jobs", NULL, NULL, &r);
    ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "jobs")),
                     0);
    reply_free(&r);

    /* 12 points, more than --max-study-points 10 */
    body = study_body("big", base, NULL, grid_axes);
    api_call(&f.a, "POST", "/v1/studies", body, NULL, &r);
    ck_assert_int_eq(r.status, 422);
    ck_assert_ptr_nonnull(error_at(&r, "/axes"));
    reply_free(&r);
    free(body);
    /* a pointer that cannot be set, a range without a count, a list of
     * two lengths, a field the base does not have */
    body = study_body("axes", base, "list",
                      "[{\"pointer\": \"/name/x\", \"values\": [1, 2]}, "
                      "{\"pointer\": \"/state/spin_rpm\", \"range\": "
                      "{\"from\": 1, \"to\": 2}}]");
    api_call(&f.a, "POST", "/v1/studies", body, NULL, &r);
    ck_assert_int_eq(r.status, 422);
    ck_assert_ptr_nonnull(error_at(&r, "/axes/1/range/count"));
    reply_free(&r);
    free(body);
    body = study_body("set", base, NULL,
                      "[{\"pointer\": \"/name/x\", \"values\": [1, 2]}]");
    api_call(&f.a, "POST", "/v1/studies", body, NULL, &r);
    ck_assert_int_eq(r.status, 422);
    ck_assert_ptr_nonnull(error_at(&r, "/axes/0/pointer"));
    reply_free(&r);
    free(body);
    body = study_body("typo", base, NULL,
                      "[{\"pointer\": \"/state/spin_rmp\", \"values\": [1]}]");
    api_call(&f.a, "POST", "/v1/studies", body, NULL, &r);
    ck_assert_int_eq(r.status, 422);
    ck_assert_msg(error_at(&r, "/axes/0/values/0") != NULL, "%s",
                  r.raw.body.data);
    reply_free(&r);
    free(body);
    free(base);
    fixture_down(&f);
}
END_TEST

START_TEST(cancel_stops_the_points_not_finished)
{
    struct harness_fixture f;
    struct reply r;
    char *base = example_case(SLOW_NI, SLOW_NJ, 0), *body, id[64], path[128];
    int done;

    fixture_up(&f, (const char *const[]){"--workers", "1", NULL});
    body = study_body("slow", base, NULL,
                      "[{\"pointer\": \"/state/spin_rpm\", \"values\": [1000, "
                      "1500, 2000, 2500, 3000, 3500]}]");
    submit_study(&f.a, body, id, sizeof(id));
    ck_assert_str_eq(wait_study(&f.a, id, "running", 30), "running");
    snprintf(path, sizeof(path), "/v1/studies/%s:cancel", id);
    api_call(&f.a, "POST", path, NULL, NULL, &r);
    ck_assert_msg(r.status == 200 || r.status == 202, "%ld", r.status);
    ck_assert(jnum(r.json, "counts/cancelled") >= 4);
    reply_free(&r);
    ck_assert_str_eq(wait_study(&f.a, id, "cancelled", 30), "cancelled");
    get_study(&f.a, id, &r);
    done = (int)jnum(r.json, "counts/succeeded");
    ck_assert_int_eq((int)jnum(r.json, "counts/cancelled") + done, 6);
    ck_assert_msg(done <= 2, "%d points ran after the cancel", done);
    ck_assert_ptr_null(
        cJSON_GetObjectItem(cJSON_GetObjectItem(r.json, "links"), "cancel"));
    reply_free(&r);
    /* a cancel is idempotent */
    api_call(&f.a, "POST", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    reply_free(&r);
    free(body);
    free(base);
    fixture_down(&f);
}
END_TEST

/* Splits CSV line s (no quotes in it: the test's figures have none) at
 * commas into fields; returns how many. */
static int split_csv(char *s, char **field, int cap)
{
    int n = 0;

    while (n < cap) {
        field[n++] = s;
        s = strchr(s, ',');
        if (!s)
            break;
        *s++ = '\0';
    }
    return n;
}

START_TEST(csv_results_equal_the_json_ones)
{
    struct harness_fixture f;
    struct reply r, c;
    char *base = example_case(0, 0, 0), *body, id[64], path[128];
    const char *acc[] = {"Accept: text/csv", NULL};
    char *lines, *line, *save = NULL, *head[128], *cell[128];
    int nh, nc, row = 0, k;
    const cJSON *pts, *p;

    fixture_up(&f, (const char *const[]){"--workers", "2", NULL});
    body = study_body("csv", base, "list",
                      "[{\"pointer\": \"/state/spin_rpm\", \"values\": [1000, "
                      "2000, 3000]}, {\"pointer\": \"/machine/piston/"
                      "clearance_m\", \"values\": [9e-6, 1e-5, 1.1e-5]}]");
    submit_study(&f.a, body, id, sizeof(id));
    ck_assert_str_eq(wait_study(&f.a, id, "succeeded,failed", 60), "succeeded");
    snprintf(path, sizeof(path), "/v1/studies/%s/results", id);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    api_call(&f.a, "GET", path, NULL, acc, &c);
    ck_assert_int_eq(c.status, 200);
    ck_assert_msg(!strncmp(c.content_type, "text/csv", 8), "%s",
                  c.content_type);
    pts = cJSON_GetObjectItem(r.json, "points");
    lines = strdup(c.raw.body.data);
    line = strtok_r(lines, "\r\n", &save);
    nh = split_csv(line, head, 128);
    ck_assert_str_eq(head[3], "/state/spin_rpm");
    ck_assert_str_eq(head[4], "/machine/piston/clearance_m");
    while ((line = strtok_r(NULL, "\r\n", &save)) != NULL) {
        p = cJSON_GetArrayItem(pts, row);
        ck_assert_ptr_nonnull(p);
        nc = split_csv(line, cell, 128);
        ck_assert_int_eq(nc, nh);
        ck_assert_int_eq((int)strtol(cell[0], NULL, 10), row);
        ck_assert_str_eq(cell[1], jstr(p, "job"));
        ck_assert_str_eq(cell[2], jstr(p, "state"));
        for (k = 0; k < 2; k++)
            ck_assert(strtod(cell[3 + k], NULL) ==
                      cJSON_GetArrayItem(cJSON_GetObjectItem(p, "values"), k)
                          ->valuedouble);
        for (k = 5; k < nh - 2; k++) {
            const cJSON *v =
                cJSON_GetObjectItem(cJSON_GetObjectItem(p, "figures"), head[k]);

            ck_assert_msg(v != NULL, "no figure %s in JSON", head[k]);
            ck_assert_msg(strtod(cell[k], NULL) == v->valuedouble,
                          "%s: CSV %s, JSON %.17g", head[k], cell[k],
                          v->valuedouble);
        }
        row++;
    }
    ck_assert_int_eq(row, 3);
    free(lines);
    reply_free(&r);
    reply_free(&c);
    free(body);
    free(base);
    fixture_down(&f);
}
END_TEST

/* The status of one request with token. */
START_TEST(owners_cancel_and_delete_what_they_made)
{
    struct harness_fixture f;
    struct api alice;
    struct reply r;
    char a[96], b[96], admin[96], aid[32], sid[64], jid[64], did[64];
    char path[160], *slow = example_case(SLOW_NI, SLOW_NJ, 0), *body;
    const char *dbody = "{\"name\": \"d\", \"machine\": {\"pistons\": 9}}";
    const char *expiry[] = {"token",          "create", "--role",
                            "submit",         "--db",   NULL,
                            "--expires-in-s", "1",      NULL};
    char *expiring = NULL;

    memset(&f, 0, sizeof(f));
    tmpdir_make(&f.t);
    tmpdir_path(&f.t, "svc.db", f.d.db, sizeof(f.d.db));
    token_create(&f.d, "submit", a, sizeof(a));
    token_create(&f.d, "submit", b, sizeof(b));
    token_create(&f.d, "admin", admin, sizeof(admin));
    expiry[5] = f.d.db;
    ck_assert_int_eq(swashgap_run(expiry, &expiring), 0);
    expiring[strcspn(expiring, "\n")] = '\0';
    daemon_start(&f.d, &f.t,
                 (const char *const[]){"--auth", "on", "--workers", "0", NULL});
    api_open(&f.a, &f.d, admin);
    api_open(&alice, &f.d, a);
    snprintf(aid, sizeof(aid), "%.*s", (int)strcspn(a + 4, "_"), a + 4);

    body = study_body("alice's", slow, NULL,
                      "[{\"pointer\": \"/state/spin_rpm\", \"values\": [1000, "
                      "2000]}]");
    submit_study(&alice, body, sid, sizeof(sid));
    submit(&alice, slow, jid, sizeof(jid));
    api_call(&alice, "POST", "/v1/designs", dbody, NULL, &r);
    ck_assert_int_eq(r.status, 201);
    ck_assert_str_eq(jstr(r.json, "owner"), aid);
    snprintf(did, sizeof(did), "%s", jstr(r.json, "id"));
    reply_free(&r);
    get_study(&alice, sid, &r);
    ck_assert_str_eq(jstr(r.json, "owner"), aid);
    reply_free(&r);

    /* bob may read them, not cancel or delete them */
    snprintf(path, sizeof(path), "/v1/studies/%s:cancel", sid);
    ck_assert_int_eq(api_status(&f.d, b, "POST", path, NULL), 403);
    ck_assert_int_eq(api_status(&f.d, a, "POST", path, NULL), 200);
    snprintf(path, sizeof(path), "/v1/jobs/%s:cancel", jid);
    ck_assert_int_eq(api_status(&f.d, b, "POST", path, NULL), 403);
    ck_assert_int_eq(api_status(&f.d, admin, "POST", path, NULL), 200);
    snprintf(path, sizeof(path), "/v1/designs/%s", did);
    ck_assert_int_eq(api_status(&f.d, b, "GET", path, NULL), 200);
    ck_assert_int_eq(api_status(&f.d, b, "DELETE", path, NULL), 403);
    ck_assert_int_eq(api_status(&f.d, admin, "DELETE", path, NULL), 204);

    /* a bulk cancel by bob cancels only bob's jobs */
    submit(&alice, slow, jid, sizeof(jid));
    {
        struct api bob;

        api_open(&bob, &f.d, b);
        api_call(&bob, "POST", "/v1/jobs:cancel?state=queued", NULL, NULL, &r);
        ck_assert_int_eq(r.status, 200);
        ck_assert_int_eq((int)jnum(r.json, "cancelled"), 0);
        reply_free(&r);
        api_close(&bob);
    }
    ck_assert_str_eq(wait_state(&alice, jid, "queued", 1), "queued");

    /* lists by owner */
    snprintf(path, sizeof(path), "/v1/jobs?owner=%s", aid);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "jobs")),
                     4);
    reply_free(&r);
    api_call(&f.a, "GET", "/v1/jobs?owner=me", NULL, NULL, &r);
    ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "jobs")),
                     0);
    reply_free(&r);
    api_call(&alice, "GET", "/v1/studies?owner=me", NULL, NULL, &r);
    ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "studies")),
                     1);
    reply_free(&r);

    /* a token past its expiry is refused */
    ck_assert_int_eq(api_status(&f.d, expiring, "GET", "/v1/jobs", NULL), 200);
    usleep(1100000);
    ck_assert_int_eq(api_status(&f.d, expiring, "GET", "/v1/jobs", NULL), 401);
    free(expiring);
    api_close(&alice);
    free(body);
    free(slow);
    fixture_down(&f);
}
END_TEST

/* Claims the next job as worker w with token; its id into id ("" if
 * none came). */
static void claim(struct harness_fixture *f, const char *token, char *id,
                  size_t size)
{
    struct api w;
    struct reply r;

    api_open(&w, &f->d, token);
    api_call(&w, "POST", "/v1/worker/claim",
             "{\"worker\": \"w1\", \"wait_s\": 0}", NULL, &r);
    snprintf(id, size, "%s", r.status == 200 ? jstr(r.json, "job_id") : "");
    reply_free(&r);
    api_close(&w);
}

START_TEST(claims_interleave_a_study_with_single_jobs)
{
    struct harness_fixture f;
    struct reply r;
    char worker[96], *base = example_case(0, 0, 0), *body, sid[64];
    char single[2][64], got[8][64], path[128];
    const char *want[6];
    char point[4][64];
    int k;

    memset(&f, 0, sizeof(f));
    tmpdir_make(&f.t);
    tmpdir_path(&f.t, "svc.db", f.d.db, sizeof(f.d.db));
    token_create(&f.d, "worker", worker, sizeof(worker));
    daemon_start(&f.d, &f.t, (const char *const[]){"--workers", "0", NULL});
    api_open(&f.a, &f.d, NULL);
    /* a study of four points, then two single jobs */
    body = study_body("first", base, NULL,
                      "[{\"pointer\": \"/state/spin_rpm\", \"values\": [1000, "
                      "2000, 3000, 4000]}]");
    submit_study(&f.a, body, sid, sizeof(sid));
    submit(&f.a, base, single[0], sizeof(single[0]));
    submit(&f.a, base, single[1], sizeof(single[1]));
    snprintf(path, sizeof(path), "/v1/studies/%s/results", sid);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    for (k = 0; k < 4; k++)
        snprintf(
            point[k], sizeof(point[k]), "%s",
            jstr(cJSON_GetArrayItem(cJSON_GetObjectItem(r.json, "points"), k),
                 "job"));
    reply_free(&r);
    for (k = 0; k < 7; k++)
        claim(&f, worker, got[k], sizeof(got[k]));
    /* the study and the single jobs take turns: the study's first point
     * (older), a single job, the study, the other single job, then the
     * study alone; FIFO would have run all four points first */
    want[0] = point[0];
    want[1] = single[0];
    want[2] = point[1];
    want[3] = single[1];
    want[4] = point[2];
    want[5] = point[3];
    for (k = 0; k < 6; k++)
        ck_assert_msg(!strcmp(got[k], want[k]), "claim %d: %s, not %s", k,
                      got[k], want[k]);
    ck_assert_str_eq(got[6], "");
    free(body);
    free(base);
    fixture_down(&f);
}
END_TEST

START_TEST(study_survives_kill_9_of_the_daemon)
{
    struct harness_fixture f;
    struct reply r;
    struct store *s;
    struct store_migration migs[16];
    struct store_options so = {0};
    char *slow = example_case(SLOW_NI, SLOW_NJ, 0), *body, id[64], msg[256];

    fixture_up(&f, (const char *const[]){"--workers", "2", NULL});
    body = study_body("survivor", slow, NULL,
                      "[{\"pointer\": \"/state/spin_rpm\", \"values\": [1000, "
                      "2000, 3000, 4000, 5000]}]");
    submit_study(&f.a, body, id, sizeof(id));
    ck_assert_str_eq(wait_study(&f.a, id, "running", 30), "running");
    ck_assert_int_eq(daemon_signal(&f.d, SIGKILL, 10), -SIGKILL);
    api_close(&f.a);
    daemon_start(&f.d, &f.t, (const char *const[]){"--workers", "2", NULL});
    api_open(&f.a, &f.d, NULL);
    get_study(&f.a, id, &r);
    ck_assert_int_eq((int)jnum(r.json, "points"), 5);
    ck_assert_int_eq((int)(jnum(r.json, "counts/queued") +
                           jnum(r.json, "counts/running") +
                           jnum(r.json, "counts/succeeded")),
                     5);
    reply_free(&r);
    ck_assert_str_eq(wait_study(&f.a, id, "succeeded,failed", 120),
                     "succeeded");
    get_study(&f.a, id, &r);
    ck_assert_int_eq((int)jnum(r.json, "counts/succeeded"), 5);
    reply_free(&r);
    api_close(&f.a);
    ck_assert_int_eq(daemon_signal(&f.d, SIGTERM, 20), 0);
    so.n_migrations = (size_t)embed_migrations(migs, 16);
    so.migrations = migs;
    ck_assert_int_eq(store_open(f.d.db, &so, &s, msg, sizeof(msg)), STORE_OK);
    ck_assert_int_eq(store_integrity_check(s, msg, sizeof(msg)), STORE_OK);
    store_close(s);
    tmpdir_remove(&f.t);
    free(body);
    free(slow);
}
END_TEST

START_TEST(designs_show_their_jobs_studies_and_diffs)
{
    struct harness_fixture f;
    struct reply r;
    char did[64], sid[64], path[200], *machine, *body;
    const char *ifm[] = {"If-Match: \"1\"", NULL};
    const cJSON *ch;
    int found = 0;

    fixture_up(&f, (const char *const[]){"--workers", "1", NULL});
    machine = read_example("api/examples/gap-piston.json");
    {
        cJSON *c = cJSON_Parse(machine), *d = cJSON_CreateObject(), *m;
        char *t;

        m = cJSON_DetachItemFromObject(c, "machine");
        cJSON_AddStringToObject(d, "name", "75cc");
        cJSON_AddItemToObject(d, "machine", m);
        t = cJSON_PrintUnformatted(d);
        api_call(&f.a, "POST", "/v1/designs", t, NULL, &r);
        ck_assert_int_eq(r.status, 201);
        snprintf(did, sizeof(did), "%s", jstr(r.json, "id"));
        reply_free(&r);
        free(t);
        cJSON_ReplaceItemInObject(cJSON_GetObjectItem(m, "piston"),
                                  "clearance_m", cJSON_CreateNumber(12e-6));
        cJSON_ReplaceItemInObject(d, "name", cJSON_CreateString("75cc, 12"));
        t = cJSON_PrintUnformatted(d);
        snprintf(path, sizeof(path), "/v1/designs/%s", did);
        api_call(&f.a, "PUT", path, t, ifm, &r);
        ck_assert_int_eq(r.status, 200);
        reply_free(&r);
        free(t);
        /* a study on the design's latest revision */
        cJSON_Delete(d);
        cJSON_AddItemToObject(c, "design", cJSON_CreateString(did));
        t = cJSON_PrintUnformatted(c);
        body = study_body("on a design", t, NULL,
                          "[{\"pointer\": \"/state/spin_rpm\", \"values\": "
                          "[1000, 2000]}]");
        free(t);
        cJSON_Delete(c);
    }
    submit_study(&f.a, body, sid, sizeof(sid));
    get_study(&f.a, sid, &r);
    ck_assert_str_eq(jstr(r.json, "design/id"), did);
    ck_assert_int_eq((int)jnum(r.json, "design/revision"), 2);
    reply_free(&r);
    snprintf(path, sizeof(path), "/v1/designs/%s/studies", did);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "studies")),
                     1);
    reply_free(&r);
    snprintf(path, sizeof(path), "/v1/designs/%s/jobs", did);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "jobs")),
                     2);
    reply_free(&r);
    snprintf(path, sizeof(path), "/v1/designs/%s/diff?from=1&to=2", did);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    cJSON_ArrayForEach(ch, cJSON_GetObjectItem(r.json, "changes"))
    {
        if (!strcmp(jstr(ch, "pointer"), "/machine/piston/clearance_m")) {
            ck_assert(jnum(ch, "from") == 10e-6 && jnum(ch, "to") == 12e-6);
            found |= 1;
        } else if (!strcmp(jstr(ch, "pointer"), "/name")) {
            found |= 2;
        } else {
            ck_abort_msg("unexpected change at %s", jstr(ch, "pointer"));
        }
    }
    ck_assert_int_eq(found, 3);
    reply_free(&r);
    snprintf(path, sizeof(path), "/v1/designs/d_nope/jobs");
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 404);
    reply_free(&r);
    snprintf(path, sizeof(path), "/v1/designs/%s/diff?from=1&to=9", did);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 404);
    reply_free(&r);
    free(machine);
    free(body);
    fixture_down(&f);
}
END_TEST

Suite *studies_suite(void)
{
    Suite *s = suite_create("studies");
    TCase *tc = tcase_create("daemon");

    tcase_set_timeout(tc, 180);
    tcase_add_test(tc, grid_study_completes_in_point_order);
    tcase_add_test(tc, invalid_point_refuses_the_whole_study);
    tcase_add_test(tc, cancel_stops_the_points_not_finished);
    tcase_add_test(tc, csv_results_equal_the_json_ones);
    tcase_add_test(tc, owners_cancel_and_delete_what_they_made);
    tcase_add_test(tc, claims_interleave_a_study_with_single_jobs);
    tcase_add_test(tc, study_survives_kill_9_of_the_daemon);
    tcase_add_test(tc, designs_show_their_jobs_studies_and_diffs);
    suite_add_tcase(s, tc);
    return s;
}
