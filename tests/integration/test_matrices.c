/*
 * test_matrices.c: the block gap's finite-element influence matrix on the
 * real daemon (build/swashgap serve on a loopback port with a fresh
 * database, a real local worker) and through `swashgap solve`.
 *
 * The matrix uploaded is the solver's own half-space for the block grid
 * of api/examples/gap-block.json (48 x 18 cells) with the case's moduli,
 * each column scaled by its cell's load share (block_matrix.h). So the
 * matrix makes the same faces as the built-in half-space, and the
 * two jobs must agree to the coupling's rounding: forces, moments and
 * leakage within 1e-9 relative (the dense product against the DFT one,
 * then the same Newton steps; measured 1e-13 or less). The same matrix
 * doubled (the faces at half the modulus) must move the leakage by more
 * than 1 %. Errors: a body whose hash is not the path's (400), an
 * unknown name at submission (422 at the field's pointer), a matrix of
 * another grid (422 naming both), a truncated file (422), a body above
 * the largest matrix (413), a JSON body (415), an unknown matrix (404),
 * a database that cannot hold it (507), a third upload while two are in
 * progress (503); a second upload of the same bytes is 200 and stores
 * nothing new; a stored matrix corrupted on disk fails the job that
 * names it with matrix_unavailable.
 * Every response is checked against api/openapi.json by the harness.
 */
#include <arpa/inet.h>
#include <check.h>
#include <math.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "api/case_matrix.h"
#include "block_matrix.h"
#include "harness.h"
#include "server/digest.h"
#include "solver/deflection.h"
#include "tests/unit/suites.h"

#define NI 48
#define NJ 18

START_TEST(matrix_runs_as_the_halfspace)
{
    struct harness_fixture f;
    struct reply r;
    char hex[DIGEST_SHA256_HEX], soft_hex[DIGEST_SHA256_HEX], path[128];
    char *plain = block_matrix_case(NI, NJ, NULL), *named, *soft_case;
    unsigned char *K = NULL, *soft;
    size_t len, slen;
    cJSON *a, *b, *c;

    fixture_up(&f, (const char *const[]){"--workers", "1", NULL});
    K = block_matrix_halfspace(plain, 1.0, &len);
    ck_assert_uint_eq(len, deflection_matrix_bytes(NI, NJ, 0));
    digest_sha256_hex(K, len, hex);
    ck_assert_int_eq(block_matrix_put(&f.a, K, len, NULL, &r), 201);
    ck_assert_str_eq(jstr(r.json, "sha256"), hex);
    ck_assert_int_eq((int)jnum(r.json, "grid/ni"), NI);
    ck_assert_int_eq((int)jnum(r.json, "grid/nj"), NJ);
    ck_assert_str_eq(jstr(r.json, "grid/kind"), "polar");
    reply_free(&r);
    /* the same bytes again: 200, nothing new */
    ck_assert_int_eq(block_matrix_put(&f.a, K, len, NULL, &r), 200);
    reply_free(&r);
    /* the bytes come back as they went */
    snprintf(path, sizeof(path), "/v1/influence-matrices/%s", hex);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    ck_assert_uint_eq(r.raw.body.len, len);
    ck_assert(memcmp(r.raw.body.data, K, len) == 0);
    reply_free(&r);

    named = block_matrix_case(NI, NJ, hex);
    a = block_matrix_run_job(&f.a, plain);
    b = block_matrix_run_job(&f.a, named);
    block_matrix_assert_same(a, b, 1e-9, "half-space", "its matrix");
    /* the faces at half the modulus: a softer block leaks otherwise */
    soft = block_matrix_halfspace(plain, 2.0, &slen);
    digest_sha256_hex(soft, slen, soft_hex);
    ck_assert_int_eq(block_matrix_put(&f.a, soft, slen, NULL, &r), 201);
    reply_free(&r);
    soft_case = block_matrix_case(NI, NJ, soft_hex);
    c = block_matrix_run_job(&f.a, soft_case);
    ck_assert_msg(
        block_matrix_rel(jnum(a, "Q_case_m3_s"), jnum(c, "Q_case_m3_s")) > 1e-2,
        "leakage %.6g m3/s with the matrix, %.6g at half the "
        "modulus",
        jnum(a, "Q_case_m3_s"), jnum(c, "Q_case_m3_s"));
    ck_assert(jnum(c, "w_max_m") > 1.5 * jnum(a, "w_max_m"));
    cJSON_Delete(a);
    cJSON_Delete(b);
    cJSON_Delete(c);
    free(soft);
    free(soft_case);
    free(named);
    free(plain);
    free(K);
    fixture_down(&f);
}
END_TEST

START_TEST(matrix_errors)
{
    struct harness_fixture f;
    struct reply r;
    char hex[DIGEST_SHA256_HEX], other_hex[DIGEST_SHA256_HEX], path[128];
    char *plain = block_matrix_case(NI, NJ, NULL),
         *coarse = block_matrix_case(24, 9, NULL);
    char *c, req[512], answer[4096];
    unsigned char *K, *other;
    size_t len, olen;
    long st;
    int n;

    fixture_up(&f, (const char *const[]){"--workers", "0", NULL});
    K = block_matrix_halfspace(plain, 1.0, &len);
    digest_sha256_hex(K, len, hex);
    /* the body is not what the path names */
    ck_assert_int_eq(block_matrix_put(&f.a, K, len - 8, hex, &r), 400);
    ck_assert_str_eq(jstr(r.json, "type"),
                     "urn:swashgap:problem:bad-parameter");
    reply_free(&r);
    /* nothing was stored under the name */
    snprintf(path, sizeof(path), "/v1/influence-matrices/%s", hex);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 404);
    reply_free(&r);
    /* a case naming it is refused at the field */
    c = block_matrix_case(NI, NJ, hex);
    block_matrix_refused_at(&f.a, c, CASE_MATRIX_POINTER,
                            (const char *const[]){"PUT", NULL});
    free(c);
    /* a truncated file under its own hash: the checker's reason */
    ck_assert_int_eq(block_matrix_put(&f.a, K, len - 8, NULL, &r), 422);
    ck_assert_ptr_nonnull(strstr(jstr(r.json, "detail"), "bytes"));
    reply_free(&r);
    /* a coefficient not finite */
    memcpy(K + len - 8, &(double){NAN}, 8);
    ck_assert_int_eq(block_matrix_put(&f.a, K, len, NULL, &r), 422);
    ck_assert_ptr_nonnull(strstr(jstr(r.json, "detail"), "not finite"));
    reply_free(&r);
    free(K);
    /* a matrix of another grid: stored, refused by the case, both grids
     * named */
    other = block_matrix_halfspace(coarse, 1.0, &olen);
    ck_assert_int_eq(block_matrix_put(&f.a, other, olen, NULL, &r), 201);
    reply_free(&r);
    digest_sha256_hex(other, olen, other_hex);
    c = block_matrix_case(NI, NJ, other_hex);
    block_matrix_refused_at(&f.a, c, CASE_MATRIX_POINTER,
                            (const char *const[]){"24x9", "48x18", NULL});
    free(c);
    /* a JSON body: 415 */
    snprintf(path, sizeof(path), "/v1/influence-matrices/%s", other_hex);
    api_call(&f.a, "PUT", path, "{}", NULL, &r);
    ck_assert_int_eq(r.status, 415);
    reply_free(&r);
    /* a name that is not a SHA-256 */
    api_call(&f.a, "GET", "/v1/influence-matrices/abc", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 400);
    reply_free(&r);
    /* a body above the largest matrix: 413 from its headers, unread */
    n = snprintf(req, sizeof(req),
                 "PUT /v1/influence-matrices/%s HTTP/1.1\r\nHost: x\r\n"
                 "Content-Type: application/octet-stream\r\n"
                 "Content-Length: %zu\r\n\r\n",
                 other_hex, (size_t)CASE_MATRIX_MAX_BYTES + 1);
    st = raw_request(&f.d, req, (size_t)n, answer, sizeof(answer));
    ck_assert_msg(st == 413, "%ld %s", st, answer);
    ck_assert_ptr_nonnull(strstr(answer, "urn:swashgap:problem:too-large"));
    free(other);
    free(plain);
    free(coarse);
    fixture_down(&f);
}
END_TEST

/* A 6 MB matrix into a database limited to 1 MiB: 507 with Retry-After,
 * nothing half stored, the daemon serving on; a small one still fits. */
START_TEST(a_full_database_is_507)
{
    struct harness_fixture f;
    struct reply r;
    char *plain = block_matrix_case(NI, NJ, NULL),
         *coarse = block_matrix_case(16, 9, NULL);
    char hex[DIGEST_SHA256_HEX], path[128], v[16];
    unsigned char *K, *small;
    size_t len, slen;

    fixture_up(
        &f, (const char *const[]){"--workers", "0", "--max-db-mb", "1", NULL});
    K = block_matrix_halfspace(plain, 1.0, &len);
    digest_sha256_hex(K, len, hex);
    ck_assert_int_eq(block_matrix_put(&f.a, K, len, NULL, &r), 507);
    ck_assert_str_eq(jstr(r.json, "type"),
                     "urn:swashgap:problem:insufficient-storage");
    ck_assert_ptr_nonnull(reply_header(&r, "Retry-After", v, sizeof(v)));
    reply_free(&r);
    snprintf(path, sizeof(path), "/v1/influence-matrices/%s", hex);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 404);
    reply_free(&r);
    small = block_matrix_halfspace(coarse, 1.0, &slen);
    ck_assert_int_eq(block_matrix_put(&f.a, small, slen, NULL, &r), 201);
    reply_free(&r);
    api_call(&f.a, "GET", "/v1/health", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    reply_free(&r);
    free(small);
    free(K);
    free(coarse);
    free(plain);
    fixture_down(&f);
}
END_TEST

/* A connection that announces a matrix of len bytes under name and sends
 * none of it yet. */
static int hold_upload(const struct daemon *d, const char *name, size_t len)
{
    char req[512];
    int fd = daemon_connect(d, 0), n;

    n = snprintf(req, sizeof(req),
                 "PUT /v1/influence-matrices/%s HTTP/1.1\r\nHost: x\r\n"
                 "Content-Type: application/octet-stream\r\n"
                 "Content-Length: %zu\r\n\r\n",
                 name, len);
    ck_assert(send(fd, req, (size_t)n, 0) == n);
    return fd;
}

/* Two uploads whose bodies are still coming hold the two places for
 * binary bodies: a third is 503 with Retry-After before its body is
 * read; once they end, it goes in. */
START_TEST(two_uploads_at_a_time)
{
    struct harness_fixture f;
    struct reply r;
    char *plain = block_matrix_case(NI, NJ, NULL), hex[DIGEST_SHA256_HEX],
         v[16];
    unsigned char *K;
    size_t len;
    int a, b, k;
    long st = 0;

    fixture_up(&f, (const char *const[]){"--workers", "0", NULL});
    K = block_matrix_halfspace(plain, 1.0, &len);
    digest_sha256_hex(K, len, hex);
    a = hold_upload(&f.d, hex, len);
    b = hold_upload(&f.d, hex, len);
    /* until the daemon has read both requests' headers a place may still
     * be free (the upload then stores it: 201, then 200) */
    for (k = 0; k < 100 && st != 503; k++) {
        st = block_matrix_put(&f.a, K, len, NULL, &r);
        if (st == 503) {
            ck_assert_str_eq(jstr(r.json, "type"),
                             "urn:swashgap:problem:unavailable");
            ck_assert_ptr_nonnull(
                reply_header(&r, "Retry-After", v, sizeof(v)));
        }
        reply_free(&r);
        usleep(20000);
    }
    ck_assert_int_eq(st, 503);
    close(a);
    close(b);
    for (k = 0; k < 100 && st == 503; k++) {
        usleep(20000);
        st = block_matrix_put(&f.a, K, len, NULL, &r);
        reply_free(&r);
    }
    ck_assert_msg(st == 201 || st == 200, "%ld", st);
    free(K);
    free(plain);
    fixture_down(&f);
}
END_TEST

/* A stored matrix whose bytes went bad on disk: the job that names it
 * fails with the reason, and the daemon, its queue and its other jobs go
 * on (a plain case runs after it). */
START_TEST(a_matrix_corrupted_on_disk_fails_its_job)
{
    struct harness_fixture f;
    char id[64], *plain = block_matrix_case(NI, NJ, NULL);
    cJSON *after;

    fixture_up(&f, (const char *const[]){"--workers", "1", NULL});
    block_matrix_corrupted_job(&f.a, f.d.db, NI, NJ, id, sizeof(id));
    after = block_matrix_run_job(&f.a, plain);
    ck_assert(jnum(after, "Q_case_m3_s") > 0.0);
    cJSON_Delete(after);
    free(plain);
    fixture_down(&f);
}
END_TEST

START_TEST(solve_command_takes_the_file)
{
    struct tmpdir t;
    char file[600], case_path[600], hex[DIGEST_SHA256_HEX], *out = NULL;
    char *err = NULL, *plain = block_matrix_case(NI, NJ, NULL), *named;
    unsigned char *K;
    size_t len;
    FILE *fp;
    int rc;

    tmpdir_make(&t);
    K = block_matrix_halfspace(plain, 1.0, &len);
    digest_sha256_hex(K, len, hex);
    tmpdir_path(&t, "block.sgdefl", file, sizeof(file));
    tmpdir_path(&t, "case.json", case_path, sizeof(case_path));
    fp = fopen(file, "wb");
    ck_assert(fp && fwrite(K, 1, len, fp) == len && fclose(fp) == 0);
    named = block_matrix_case(NI, NJ, hex);
    fp = fopen(case_path, "wb");
    ck_assert(fp && fputs(named, fp) >= 0 && fclose(fp) == 0);
    /* without the file: a bad case, naming the field and the option */
    rc = swashgap_run_err(
        (const char *const[]){"solve", case_path, "--no-fields", NULL}, &out,
        &err);
    ck_assert_int_eq(rc, 2);
    ck_assert_ptr_nonnull(strstr(err, CASE_MATRIX_POINTER));
    ck_assert_ptr_nonnull(strstr(err, "--block-matrix"));
    free(out);
    free(err);
    /* with it: the result */
    rc = swashgap_run_err((const char *const[]){"solve", case_path,
                                                "--no-fields", "--block-matrix",
                                                file, NULL},
                          &out, &err);
    ck_assert_msg(rc == 0, "exit %d: %s", rc, err);
    ck_assert_ptr_nonnull(strstr(out, "\"w_max_m\""));
    free(out);
    free(err);
    /* another file than the case names: refused, both hashes named */
    K[len - 1] ^= 1;
    fp = fopen(file, "wb");
    ck_assert(fp && fwrite(K, 1, len, fp) == len && fclose(fp) == 0);
    rc = swashgap_run_err(
        (const char *const[]){"solve", case_path, "--block-matrix", file, NULL},
        &out, &err);
    ck_assert_int_eq(rc, 2);
    ck_assert_ptr_nonnull(strstr(err, hex));
    free(out);
    free(err);
    free(K);
    free(named);
    free(plain);
    tmpdir_remove(&t);
}
END_TEST

Suite *matrices_suite(void)
{
    Suite *s = suite_create("matrices");
    TCase *tc = tcase_create("matrices");

    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, matrix_runs_as_the_halfspace);
    tcase_add_test(tc, matrix_errors);
    tcase_add_test(tc, a_full_database_is_507);
    tcase_add_test(tc, two_uploads_at_a_time);
    tcase_add_test(tc, a_matrix_corrupted_on_disk_fails_its_job);
    tcase_add_test(tc, solve_command_takes_the_file);
    suite_add_tcase(s, tc);
    return s;
}
