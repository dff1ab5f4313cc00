/*
 * test_web.c: how the real daemon serves the results page (server/
 * routes_web.c): the page and its files with their media types, ETags and
 * 304s, unknown files as 404 problems, and the page open to anyone while
 * the API behind it still wants its token. What the page does is tested in
 * the browser (tests/browser/); every response here is also checked
 * against api/openapi.json.
 */
#include <check.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "openapi_check.h"
#include "tests/unit/suites.h"

/* One request of the page's: like api_call(), which checks only /v1/
 * answers against the document, but every documented path is checked
 * here (the page's are), and any other answer must be a problem. */
static void call(struct api *a, const char *method, const char *path,
                 const char *const *headers, struct reply *r)
{
    struct client_request q = {.method = method, .path = path};
    char msg[512];
    const char *body;
    int rc;

    memset(r, 0, sizeof(*r));
    q.headers = headers;
    q.timeout_ms = 30000;
    if (!strcmp(method, "POST")) {
        q.body = "{}";
        q.len = 2;
    }
    rc = client_do(a->c, &q, &r->raw);
    ck_assert_msg(rc == 0, "%s %s: %s", method, path, r->raw.error);
    r->status = r->raw.status;
    if (!client_header(&r->raw, "Content-Type", r->content_type,
                       sizeof(r->content_type)))
        r->content_type[0] = '\0';
    body = r->raw.body.data ? r->raw.body.data : "";
    if (openapi_template(a->doc, path) && r->status != 405)
        rc = openapi_check(a->doc, method, path, r->status, r->content_type,
                           body, r->raw.body.len, msg, sizeof(msg));
    else
        rc = openapi_check_schema(a->doc, "Problem", body, msg, sizeof(msg));
    ck_assert_msg(rc == 0, "OpenAPI: %s; body %.200s", msg, body);
    if (strstr(r->content_type, "json"))
        r->json = cJSON_ParseWithLength(body, r->raw.body.len);
}

/* GET path; checks the status and that the media type starts with ct;
 * returns the ETag (static buffer, "" if none). */
static const char *get_file(struct api *a, const char *path, long status,
                            const char *ct, const char *const *headers,
                            struct reply *r)
{
    static char etag[64];

    call(a, "GET", path, headers, r);
    ck_assert_msg(r->status == status, "GET %s: %ld, wanted %ld", path,
                  r->status, status);
    if (ct)
        ck_assert_msg(!strncmp(r->content_type, ct, strlen(ct)),
                      "GET %s: media type '%s', wanted '%s'", path,
                      r->content_type, ct);
    if (!reply_header(r, "ETag", etag, sizeof(etag)))
        etag[0] = '\0';
    return etag;
}

START_TEST(page_and_files_are_served)
{
    struct harness_fixture f;
    struct reply r;
    char etag[64], inm[96], cc[64];
    char *example = read_example("api/examples/reference-75cc.json");
    const char *h[2] = {inm, NULL};

    fixture_up(&f, (const char *const[]){"--workers", "0", NULL});
    snprintf(etag, sizeof(etag), "%s",
             get_file(&f.a, "/", 200, "text/html", NULL, &r));
    ck_assert_msg(strstr(r.raw.body.data, "<main id=\"view\""),
                  "GET / is not the page");
    ck_assert_msg(etag[0] == '"', "GET / has no strong ETag: '%s'", etag);
    ck_assert_ptr_nonnull(reply_header(&r, "Cache-Control", cc, sizeof(cc)));
    ck_assert_str_eq(cc, "no-cache");
    reply_free(&r);

    /* a browser that has the page revalidates it for nothing */
    snprintf(inm, sizeof(inm), "If-None-Match: %s", etag);
    get_file(&f.a, "/", 304, NULL, h, &r);
    ck_assert_uint_eq(r.raw.body.len, 0);
    reply_free(&r);

    get_file(&f.a, "/ui/main.js", 200, "text/javascript", NULL, &r);
    ck_assert_msg(strstr(r.raw.body.data, "import"), "main.js is empty");
    reply_free(&r);
    get_file(&f.a, "/ui/app.css", 200, "text/css", NULL, &r);
    reply_free(&r);
    /* the libraries, copied from node_modules and built in */
    get_file(&f.a, "/ui/vendor/uPlot.esm.js", 200, "text/javascript", NULL, &r);
    ck_assert_uint_gt(r.raw.body.len, 10000);
    reply_free(&r);
    get_file(&f.a, "/ui/vendor/d3-scale-chromatic.min.js", 200,
             "text/javascript", NULL, &r);
    reply_free(&r);
    /* the example cases, byte for byte */
    get_file(&f.a, "/ui/examples/reference-75cc.json", 200, "application/json",
             NULL, &r);
    ck_assert_str_eq(r.raw.body.data, example);
    reply_free(&r);

    /* only what was built in: anything else is a 404 problem */
    get_file(&f.a, "/ui/nope.js", 404, "application/problem+json", NULL, &r);
    ck_assert_str_eq(jstr(r.json, "type"), "urn:swashgap:problem:not-found");
    reply_free(&r);
    get_file(&f.a, "/ui/vendor/index.html", 404, "application/problem+json",
             NULL, &r);
    reply_free(&r);
    get_file(&f.a, "/ui/examples/..", 404, "application/problem+json", NULL,
             &r);
    reply_free(&r);
    get_file(&f.a, "/ui/a/b/c.js", 404, "application/problem+json", NULL, &r);
    reply_free(&r);
    call(&f.a, "POST", "/", NULL, &r);
    ck_assert_int_eq(r.status, 405);
    reply_free(&r);

    free(example);
    fixture_down(&f);
}
END_TEST

START_TEST(page_is_open_while_the_api_wants_a_token)
{
    struct harness_fixture f;
    struct reply r;

    fixture_up(&f,
               (const char *const[]){"--auth", "on", "--workers", "0", NULL});
    get_file(&f.a, "/", 200, "text/html", NULL, &r);
    reply_free(&r);
    get_file(&f.a, "/ui/api.js", 200, "text/javascript", NULL, &r);
    reply_free(&r);
    /* the data is not: the page must send the user's token */
    api_call(&f.a, "GET", "/v1/jobs", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 401);
    reply_free(&r);
    api_call(&f.a, "GET", "/v1/jobs/j_x/events", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 401);
    reply_free(&r);
    fixture_down(&f);
}
END_TEST

Suite *web_suite(void)
{
    Suite *s = suite_create("web");
    TCase *tc = tcase_create("daemon");

    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, page_and_files_are_served);
    tcase_add_test(tc, page_is_open_while_the_api_wants_a_token);
    suite_add_tcase(s, tc);
    return s;
}
