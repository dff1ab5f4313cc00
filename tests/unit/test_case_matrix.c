/*
 * test_case_matrix.c: the block gap's and the slipper gap's influence
 * matrices in the case format (api/case_matrix.h), first the block's:
 * machine/deformation/block_matrix_sha256 absent
 * leaves the canonical case as it was, present it round-trips; its
 * spelling, its need of enabled and a case without the block gap are
 * errors at its pointer; the
 * resolver's answers (unknown, found on the case's grid, found on another
 * grid, unavailable); the checks of a file alone (a short or long file, a
 * wrong magic, a hostile header, faces that are no grid, a coefficient not
 * finite, a diagonal not positive); run_case() without the file, and a
 * cycle's check of it against its block grid before it starts. Then the
 * slipper's (slipper_matrix_sha256), by the same rules at its own
 * pointer: its spelling, enabled, a case without the slipper gap; the
 * resolver's file on the case's slipper grid with the pocket's column,
 * on another grid (both grids named), without the column (the solver's
 * reason); run_case() with and without it; a cycle that names both
 * checks each at its pointer. The files are the solver's own half-space
 * written by deflection_write_matrix().
 */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/case.h"
#include "api/case_matrix.h"
#include "api/case_model.h"
#include "api/run.h"
#include "solver/block_gap.h"
#include "solver/deflection.h"
#include "solver/gap_elastic.h"
#include "solver/slipper_gap.h"
#include "suites.h"
#include "testcase.h"
#include "testrepo.h"

#define HEX_A "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef"
#define HEX_B "fedcba9876543210fedcba9876543210fedcba9876543210fedcba9876543210"

/* test_case_block with the faces elastic on an ni x nj grid and, if hex
 * is not NULL, the matrix it names (JSON text, or NULL: none). */
static char *elastic_block(int ni, int nj, const char *hex)
{
    char grid[32];

    snprintf(grid, sizeof(grid), "[%d, %d]", ni, nj);
    return test_case_edit(
        test_case_block, "/machine/deformation", "{\"enabled\": true}",
        "/numerics", "{\"grid\": {}}", "/numerics/grid/block", grid,
        hex ? "/machine/deformation/block_matrix_sha256" : NULL, hex, NULL);
}

/* The built-in half-space file of part itf of case json
 * (case_matrix_halfspace()); *len bytes, malloc'd. */
static unsigned char *halfspace_of(const char *json, int itf, size_t *len)
{
    struct case_model *m = malloc(sizeof(*m));
    struct api_errors e;
    unsigned char *buf;

    ck_assert_ptr_nonnull(m);
    ck_assert_int_eq(case_model_parse(json, strlen(json), m, &e), API_OK);
    ck_assert_int_eq(case_matrix_halfspace(m, itf, &buf, len, &e), API_OK);
    free(m);
    return buf;
}

/* The half-space matrix file of the block gap of case json; *len bytes. */
static unsigned char *matrix_of(const char *json, size_t *len)
{
    return halfspace_of(json, CASE_BLOCK, len);
}

START_TEST(absent_leaves_the_case_as_it_was)
{
    char *plain = test_expect_valid(test_case_block);
    char *on = elastic_block(24, 9, NULL), *canonical = test_expect_valid(on);

    ck_assert_ptr_null(strstr(plain, "block_matrix_sha256"));
    ck_assert_ptr_null(strstr(canonical, "block_matrix_sha256"));
    free(plain);
    free(on);
    free(canonical);
}
END_TEST

START_TEST(present_round_trips)
{
    char *c = elastic_block(24, 9, "\"" HEX_A "\"");
    char *canonical = test_expect_valid(c), *again, hex[80];

    ck_assert_ptr_nonnull(
        strstr(canonical, "\"block_matrix_sha256\":\"" HEX_A "\""));
    again = test_expect_valid(canonical);
    ck_assert_str_eq(again, canonical);
    ck_assert_int_eq(case_matrix_named(canonical, strlen(canonical), CASE_BLOCK,
                                       hex, sizeof(hex)),
                     1);
    ck_assert_str_eq(hex, HEX_A);
    ck_assert_int_eq(case_matrix_named(test_case_block, strlen(test_case_block),
                                       CASE_BLOCK, hex, sizeof(hex)),
                     0);
    free(again);
    free(canonical);
    free(c);
}
END_TEST

START_TEST(bad_spellings_are_named)
{
    char upper[80], *c;

    snprintf(upper, sizeof(upper), "\"%.63sA\"", HEX_A);
    c = elastic_block(24, 9, upper);
    test_expect_error(c, CASE_MATRIX_POINTER, "lowercase hexadecimal");
    free(c);
    c = elastic_block(24, 9, "\"0123abcd\"");
    test_expect_error(c, CASE_MATRIX_POINTER, "64 to 64 characters");
    free(c);
    c = elastic_block(24, 9, "64");
    test_expect_error(c, CASE_MATRIX_POINTER, "must be a string");
    free(c);
    c = test_case_edit(test_case_block, "/machine/deformation",
                       "{\"block_matrix_sha256\": \"" HEX_A "\"}", NULL);
    test_expect_error(c, CASE_MATRIX_POINTER,
                      "needs "
                      "/machine/deformation/enabled "
                      "true");
    free(c);
    /* a slipper gap has no block faces: the matrix would be ignored, and
     * a worker would fetch it for nothing (or fail if it is not stored,
     * as nothing checked it at submission) */
    c = test_case_edit(
        test_case_slipper, "/machine/deformation",
        "{\"enabled\": true, \"block_matrix_sha256\": \"" HEX_A "\"}", NULL);
    test_expect_error(c, CASE_MATRIX_POINTER, "this is a slipper gap case");
    free(c);
}
END_TEST

/* A resolver that answers with what its context holds. */
struct fake {
    int rc;
    const void *data;
    size_t len;
    int calls;
    char asked[CASE_SHA256_HEX + 1];
};

static int fake_lookup(void *ctx, const char *sha256_hex, const void **data,
                       size_t *len, char *why, size_t cap)
{
    struct fake *f = ctx;

    (void)why;
    (void)cap;
    f->calls++;
    snprintf(f->asked, sizeof(f->asked), "%s", sha256_hex);
    *data = f->data;
    *len = f->len;
    return f->rc;
}

static int validate(const char *json, struct fake *f, struct api_errors *e)
{
    struct case_limits lim = {
        .max_seconds = 0, .matrix = fake_lookup, .matrix_ctx = f};
    char *canonical = NULL;
    int rc = case_validate_limited(json, strlen(json), &lim, &canonical, e);

    ck_assert(rc == API_OK || canonical == NULL);
    free(canonical);
    return rc;
}

START_TEST(the_resolver_decides)
{
    char *plain = elastic_block(24, 9, NULL), *named, *fine;
    char *fine_plain = elastic_block(48, 18, NULL);
    struct fake f = {0};
    struct api_errors e;
    size_t len;
    unsigned char *K = matrix_of(plain, &len);

    named = elastic_block(24, 9, "\"" HEX_A "\"");
    /* unknown: the default text at the pointer */
    f.rc = CASE_MATRIX_UNKNOWN;
    ck_assert_int_eq(validate(named, &f, &e), API_EINVALID);
    test_assert_error(&e, CASE_MATRIX_POINTER, "names no stored");
    ck_assert_str_eq(f.asked, HEX_A);
    /* found on the case's grid */
    f.rc = CASE_MATRIX_FOUND;
    f.data = K;
    f.len = len;
    ck_assert_int_eq(validate(named, &f, &e), API_OK);
    /* found, but the case's grid is another: both grids named */
    fine = elastic_block(48, 18, "\"" HEX_A "\"");
    ck_assert_int_eq(validate(fine, &f, &e), API_EINVALID);
    test_assert_error(&e, CASE_MATRIX_POINTER, "24x9");
    test_assert_error(&e, CASE_MATRIX_POINTER, "48x18");
    /* the store failed: not the case's fault */
    f.rc = API_EUNAVAILABLE;
    ck_assert_int_eq(validate(named, &f, &e), API_EUNAVAILABLE);
    /* a case without the field never asks */
    f.calls = 0;
    ck_assert_int_eq(validate(fine_plain, &f, &e), API_OK);
    ck_assert_int_eq(f.calls, 0);
    free(fine);
    free(fine_plain);
    free(named);
    free(plain);
    free(K);
}
END_TEST

/* case_matrix_check_file() on buf refuses with a reason holding want. */
static void refused(const void *buf, size_t len, const char *want)
{
    struct case_matrix_info info;
    char msg[256];

    ck_assert_int_eq(case_matrix_check_file(buf, len, &info, msg, sizeof(msg)),
                     API_EINVALID);
    ck_assert_msg(strstr(msg, want), "'%s' not in '%s'", want, msg);
}

static void put_u32(unsigned char *b, unsigned v)
{
    b[0] = (unsigned char)v;
    b[1] = (unsigned char)(v >> 8);
    b[2] = (unsigned char)(v >> 16);
    b[3] = (unsigned char)(v >> 24);
}

START_TEST(a_file_alone)
{
    char *c = elastic_block(24, 9, NULL), msg[256];
    struct case_matrix_info info;
    size_t len, n = 24 * 9;
    unsigned char *K = matrix_of(c, &len), *bad = malloc(len);
    double v;

    ck_assert_uint_eq(CASE_MATRIX_MAX_BYTES, case_matrix_max_bytes());
    ck_assert_int_eq(case_matrix_check_file(K, len, &info, msg, sizeof(msg)),
                     API_OK);
    ck_assert_int_eq(info.kind, GRID_POLAR);
    ck_assert_int_eq(info.ni, 24);
    ck_assert_int_eq(info.nj, 9);
    refused(K, 20, "shorter than its 32-byte header");
    refused(K, len - 1,
            "bytes, the file of a 24x9 grid with 0 extra loads has");
    memcpy(bad, K, len);
    bad[0] = 'X';
    refused(bad, len, "wrong magic");
    /* a hostile header: refused before anything is allocated for it */
    memcpy(bad, K, len);
    put_u32(bad + 12, 100000);
    refused(bad, len, "at most 4096 cells");
    memcpy(bad, K, len);
    put_u32(bad + 8, 7);
    refused(bad, len, "grid kind 7");
    /* faces that are no grid: the second face below the first */
    memcpy(bad, K, len);
    v = -1.0;
    memcpy(bad + 32 + 8, &v, 8);
    refused(bad, len, "is not a grid");
    /* a coefficient not finite, a diagonal not positive */
    memcpy(bad, K, len);
    v = INFINITY;
    memcpy(bad + len - 8 * n, &v, 8);
    refused(bad, len, "not finite");
    memcpy(bad, K, len);
    v = -1e-12;
    memcpy(bad + 32 + 8 * 10 + 8 * (5 * n + 5), &v, 8);
    refused(bad, len, "K[5][5]");
    free(bad);
    free(K);
    free(c);
}
END_TEST

START_TEST(run_case_wants_the_file)
{
    char *named = elastic_block(24, 9, "\"" HEX_A "\""), *plain;
    char *canonical = test_expect_valid(named);
    struct run_output out;
    struct run_error err;
    struct run_hooks h = {0};
    unsigned char *K;
    size_t len;

    ck_assert_int_eq(run_case(canonical, strlen(canonical), NULL, &out, &err),
                     API_EINVALID);
    ck_assert_str_eq(err.code, "bad_case");
    ck_assert_ptr_nonnull(strstr(err.message, CASE_MATRIX_POINTER));
    /* given, it runs; deflection and all */
    plain = elastic_block(24, 9, NULL);
    K = matrix_of(plain, &len);
    h.block_matrix = K;
    h.block_matrix_bytes = len;
    ck_assert_msg(run_case(canonical, strlen(canonical), &h, &out, &err) ==
                      API_OK,
                  "%s", err.message);
    ck_assert_ptr_nonnull(strstr(out.summary_json, "\"w_max_m\""));
    run_output_free(&out);
    free(K);
    free(plain);
    free(canonical);
    free(named);
}
END_TEST

/* A cycle takes the block's matrix as a block gap does: checked against
 * the cycle's block grid before the first step. */
START_TEST(a_cycle_checks_it_before_it_starts)
{
    char path[4096], *text, *named, *canonical, *plain;
    struct run_output out;
    struct run_error err;
    struct run_hooks h = {0};
    unsigned char *K;
    size_t len;

    ck_assert_int_eq(
        test_repo_path(path, sizeof(path), "api/examples/reference-75cc.json"),
        0);
    text = test_read_file(path, &len);
    ck_assert_ptr_nonnull(text);
    named = test_case_edit(text, "/machine/deformation",
                           "{\"enabled\": true, \"block_matrix_sha256\": "
                           "\"" HEX_A "\"}",
                           NULL);
    canonical = test_expect_valid(named);
    ck_assert_int_eq(run_case(canonical, strlen(canonical), NULL, &out, &err),
                     API_EINVALID);
    ck_assert_ptr_nonnull(strstr(err.message, "was not given"));
    /* a 24 x 9 block's matrix for the cycle's own block grid */
    plain = elastic_block(24, 9, NULL);
    K = matrix_of(plain, &len);
    h.block_matrix = K;
    h.block_matrix_bytes = len;
    ck_assert_int_eq(run_case(canonical, strlen(canonical), &h, &out, &err),
                     API_EINVALID);
    ck_assert_str_eq(err.code, "bad_case");
    ck_assert_msg(strstr(err.message, "24x9"), "%s", err.message);
    free(K);
    free(plain);
    free(canonical);
    free(named);
    free(text);
}
END_TEST

/* test_case_slipper with the faces elastic on an ni x nj grid and, if hex
 * is not NULL, the slipper matrix it names (JSON text). */
static char *elastic_slipper(int ni, int nj, const char *hex)
{
    char grid[32];

    snprintf(grid, sizeof(grid), "[%d, %d]", ni, nj);
    return test_case_edit(
        test_case_slipper, "/machine/deformation", "{\"enabled\": true}",
        "/numerics", "{\"grid\": {}}", "/numerics/grid/slipper", grid,
        hex ? "/machine/deformation/slipper_matrix_sha256" : NULL, hex, NULL);
}

/* The half-space matrix file of the slipper gap of case json, with its
 * pocket's column, or without it if !pocket (then a file of 0 extra
 * loads, as a block's); *len bytes. */
static unsigned char *slipper_matrix_of(const char *json, int pocket,
                                        size_t *len)
{
    unsigned char *buf = halfspace_of(json, CASE_SLIPPER, len);
    struct case_matrix_info info;
    char msg[256];

    ck_assert_int_eq(case_matrix_describe(buf, *len, &info, msg, sizeof(msg)),
                     API_OK);
    ck_assert_int_eq(info.n_extra, 1);
    if (!pocket) { /* the header says 0, the file is K alone */
        buf[20] = 0;
        *len -= 8 * (size_t)info.ni * (size_t)info.nj;
    }
    return buf;
}

START_TEST(slipper_field_is_checked)
{
    char upper[80], hex[80], *c, *canonical;

    /* present, it round-trips, and a worker finds it as the slipper's */
    c = elastic_slipper(16, 8, "\"" HEX_A "\"");
    canonical = test_expect_valid(c);
    ck_assert_ptr_nonnull(
        strstr(canonical, "\"slipper_matrix_sha256\":\"" HEX_A "\""));
    ck_assert_int_eq(case_matrix_named(canonical, strlen(canonical),
                                       CASE_SLIPPER, hex, sizeof(hex)),
                     1);
    ck_assert_str_eq(hex, HEX_A);
    ck_assert_int_eq(case_matrix_named(canonical, strlen(canonical), CASE_BLOCK,
                                       hex, sizeof(hex)),
                     0);
    free(canonical);
    free(c);
    snprintf(upper, sizeof(upper), "\"%.63sA\"", HEX_A);
    c = elastic_slipper(16, 8, upper);
    test_expect_error(c, CASE_SLIPPER_MATRIX_POINTER, "lowercase hexadecimal");
    free(c);
    c = elastic_slipper(16, 8, "\"0123abcd\"");
    test_expect_error(c, CASE_SLIPPER_MATRIX_POINTER, "64 to 64 characters");
    free(c);
    c = test_case_edit(test_case_slipper, "/machine/deformation",
                       "{\"slipper_matrix_sha256\": \"" HEX_A "\"}", NULL);
    test_expect_error(c, CASE_SLIPPER_MATRIX_POINTER,
                      "needs /machine/deformation/enabled true: the matrix "
                      "is the slipper gap's elastic faces");
    free(c);
    /* machine.deformation.gaps leaves the slipper rigid: no faces to
     * replace */
    c = test_case_edit(test_case_slipper, "/machine/deformation",
                       "{\"enabled\": true, \"gaps\": \"block\", "
                       "\"slipper_matrix_sha256\": \"" HEX_A "\"}",
                       NULL);
    test_expect_error(c, CASE_SLIPPER_MATRIX_POINTER,
                      "/machine/deformation/gaps leaves rigid");
    free(c);
    /* a block gap or a piston gap has no slipper faces */
    c = test_case_edit(
        test_case_block, "/machine/deformation",
        "{\"enabled\": true, \"slipper_matrix_sha256\": \"" HEX_A "\"}", NULL);
    test_expect_error(c, CASE_SLIPPER_MATRIX_POINTER,
                      "a gap case of interface slipper has (this is a block "
                      "gap case)");
    free(c);
    c = test_case_edit(
        test_case_piston, "/machine/deformation",
        "{\"enabled\": true, \"slipper_matrix_sha256\": \"" HEX_A "\"}", NULL);
    test_expect_error(c, CASE_SLIPPER_MATRIX_POINTER,
                      "this is a piston gap case");
    free(c);
}
END_TEST

START_TEST(slipper_resolver_checks_grid_and_pocket)
{
    char *plain = elastic_slipper(16, 8, NULL), *named, *other;
    struct fake f = {0};
    struct api_errors e;
    size_t len, len0;
    unsigned char *K = slipper_matrix_of(plain, 1, &len);
    unsigned char *K0 = slipper_matrix_of(plain, 0, &len0);

    named = elastic_slipper(16, 8, "\"" HEX_A "\"");
    f.rc = CASE_MATRIX_UNKNOWN;
    ck_assert_int_eq(validate(named, &f, &e), API_EINVALID);
    test_assert_error(&e, CASE_SLIPPER_MATRIX_POINTER, "names no stored");
    ck_assert_str_eq(f.asked, HEX_A);
    /* the case's grid and the pocket's column */
    f.rc = CASE_MATRIX_FOUND;
    f.data = K;
    f.len = len;
    ck_assert_int_eq(validate(named, &f, &e), API_OK);
    /* another grid: both named */
    other = elastic_slipper(32, 16, "\"" HEX_A "\"");
    ck_assert_int_eq(validate(other, &f, &e), API_EINVALID);
    test_assert_error(&e, CASE_SLIPPER_MATRIX_POINTER,
                      "is not for this case's slipper gap (32 x 16 cells");
    test_assert_error(&e, CASE_SLIPPER_MATRIX_POINTER, "16x8");
    test_assert_error(&e, CASE_SLIPPER_MATRIX_POINTER, "32x16");
    /* the slipper grid without the pocket's column: the solver's reason */
    f.data = K0;
    f.len = len0;
    ck_assert_int_eq(validate(named, &f, &e), API_EINVALID);
    test_assert_error(&e, CASE_SLIPPER_MATRIX_POINTER,
                      "0 extra loads (the uint32 at byte 20), this gap has 1: "
                      "the pocket's column");
    free(other);
    free(named);
    free(plain);
    free(K);
    free(K0);
}
END_TEST

START_TEST(slipper_run_case_wants_the_file)
{
    char *named = elastic_slipper(16, 8, "\"" HEX_A "\""), *plain;
    char *canonical = test_expect_valid(named);
    struct run_output out;
    struct run_error err;
    struct run_hooks h = {0};
    unsigned char *K;
    size_t len;

    plain = elastic_slipper(16, 8, NULL);
    K = slipper_matrix_of(plain, 1, &len);
    /* the block's place is not the slipper's */
    h.block_matrix = K;
    h.block_matrix_bytes = len;
    ck_assert_int_eq(run_case(canonical, strlen(canonical), &h, &out, &err),
                     API_EINVALID);
    ck_assert_str_eq(err.code, "bad_case");
    ck_assert_msg(strstr(err.message, CASE_SLIPPER_MATRIX_POINTER) &&
                      strstr(err.message, "was not given"),
                  "%s", err.message);
    memset(&h, 0, sizeof(h));
    h.slipper_matrix = K;
    h.slipper_matrix_bytes = len;
    ck_assert_msg(run_case(canonical, strlen(canonical), &h, &out, &err) ==
                      API_OK,
                  "%s", err.message);
    ck_assert_ptr_nonnull(strstr(out.summary_json, "\"w_max_m\""));
    run_output_free(&out);
    free(K);
    free(plain);
    free(canonical);
    free(named);
}
END_TEST

/* A resolver that knows two names: HEX_A the block's file, HEX_B the
 * slipper's. */
struct two {
    const void *block, *slipper;
    size_t block_len, slipper_len;
};

static int two_lookup(void *ctx, const char *sha256_hex, const void **data,
                      size_t *len, char *why, size_t cap)
{
    struct two *t = ctx;

    (void)why;
    (void)cap;
    if (!strcmp(sha256_hex, HEX_A)) {
        *data = t->block;
        *len = t->block_len;
    } else {
        *data = t->slipper;
        *len = t->slipper_len;
    }
    return CASE_MATRIX_FOUND;
}

/* A cycle that names both has each checked at its own pointer, at
 * submission and again by run_case() before the first step: the block's
 * on the cycle's block grid passes, a slipper's of another grid is
 * refused naming both grids. */
START_TEST(a_cycle_checks_both)
{
    char path[4096], *text, *named, *canonical = NULL, *small;
    struct two t;
    struct case_limits lim = {.matrix = two_lookup, .matrix_ctx = &t};
    struct api_errors e;
    struct run_output out;
    struct run_error err;
    struct run_hooks h = {0};
    unsigned char *KB, *KS;
    size_t lb, ls;

    ck_assert_int_eq(
        test_repo_path(path, sizeof(path), "api/examples/reference-75cc.json"),
        0);
    text = test_read_file(path, &lb);
    ck_assert_ptr_nonnull(text);
    named = test_case_edit(text, "/machine/deformation",
                           "{\"enabled\": true, \"block_matrix_sha256\": "
                           "\"" HEX_A "\", \"slipper_matrix_sha256\": "
                           "\"" HEX_B "\"}",
                           NULL);
    KB = matrix_of(named, &lb); /* the cycle's own block grid */
    small = elastic_slipper(16, 8, NULL);
    KS = slipper_matrix_of(small, 1, &ls);
    t.block = KB;
    t.block_len = lb;
    t.slipper = KS;
    t.slipper_len = ls;
    ck_assert_int_eq(
        case_validate_limited(named, strlen(named), &lim, &canonical, &e),
        API_EINVALID);
    ck_assert_int_eq(e.n, 1);
    test_assert_error(&e, CASE_SLIPPER_MATRIX_POINTER, "16x8");
    test_assert_error(&e, CASE_SLIPPER_MATRIX_POINTER, "32 x 16 cells");
    /* without a resolver it is accepted; the run checks both */
    canonical = test_expect_valid(named);
    h.block_matrix = KB;
    h.block_matrix_bytes = lb;
    ck_assert_int_eq(run_case(canonical, strlen(canonical), &h, &out, &err),
                     API_EINVALID);
    ck_assert_msg(strstr(err.message, CASE_SLIPPER_MATRIX_POINTER) &&
                      strstr(err.message, "was not given"),
                  "%s", err.message);
    h.slipper_matrix = KS;
    h.slipper_matrix_bytes = ls;
    ck_assert_int_eq(run_case(canonical, strlen(canonical), &h, &out, &err),
                     API_EINVALID);
    ck_assert_str_eq(err.code, "bad_case");
    ck_assert_msg(strstr(err.message, CASE_SLIPPER_MATRIX_POINTER) &&
                      strstr(err.message, "16x8"),
                  "%s", err.message);
    free(KB);
    free(KS);
    free(small);
    free(canonical);
    free(named);
    free(text);
}
END_TEST

START_TEST(describe_reads_the_header_alone)
{
    /* case_matrix_describe(), what a second PUT of a stored file answers
     * with: the grid and the extra loads of the header, as the full check
     * finds them, without reading the coefficients (a NaN among them
     * stays unseen; the stored file was checked when it came); a header
     * that is not one is refused as the check refuses it. */
    char *json = elastic_slipper(16, 8, NULL), msg[256], msg2[256];
    struct case_matrix_info a, b;
    unsigned char *K;
    size_t len;
    double nan_ = NAN;
    int pocket;

    for (pocket = 0; pocket < 2; pocket++) {
        K = slipper_matrix_of(json, pocket, &len);
        ck_assert_int_eq(case_matrix_describe(K, len, &a, msg, sizeof(msg)),
                         API_OK);
        ck_assert_int_eq(case_matrix_check_file(K, len, &b, msg, sizeof(msg)),
                         API_OK);
        ck_assert_int_eq(a.kind, GRID_POLAR);
        ck_assert_int_eq(a.ni, 16);
        ck_assert_int_eq(a.nj, 8);
        ck_assert_int_eq(a.n_extra, pocket);
        ck_assert_mem_eq(&a, &b, sizeof(a));
        memcpy(K + len - 8, &nan_, 8); /* little-endian host */
        ck_assert_int_eq(case_matrix_describe(K, len, &a, msg, sizeof(msg)),
                         API_OK);
        ck_assert_int_eq(a.n_extra, pocket);
        ck_assert_int_eq(case_matrix_check_file(K, len, &b, msg, sizeof(msg)),
                         API_EINVALID);
        ck_assert_int_eq(case_matrix_describe(K, len - 8, &a, msg, sizeof(msg)),
                         API_EINVALID);
        ck_assert_int_eq(
            case_matrix_check_file(K, len - 8, &b, msg2, sizeof(msg2)),
            API_EINVALID);
        ck_assert_str_eq(msg, msg2);
        ck_assert_ptr_nonnull(strstr(msg, "extra loads has"));
        free(K);
    }
    free(json);
}
END_TEST

Suite *case_matrix_suite(void)
{
    Suite *s = suite_create("case_matrix");
    TCase *tc = tcase_create("case_matrix");

    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, absent_leaves_the_case_as_it_was);
    tcase_add_test(tc, present_round_trips);
    tcase_add_test(tc, bad_spellings_are_named);
    tcase_add_test(tc, the_resolver_decides);
    tcase_add_test(tc, a_file_alone);
    tcase_add_test(tc, describe_reads_the_header_alone);
    tcase_add_test(tc, run_case_wants_the_file);
    tcase_add_test(tc, a_cycle_checks_it_before_it_starts);
    tcase_add_test(tc, slipper_field_is_checked);
    tcase_add_test(tc, slipper_resolver_checks_grid_and_pocket);
    tcase_add_test(tc, slipper_run_case_wants_the_file);
    tcase_add_test(tc, a_cycle_checks_both);
    suite_add_tcase(s, tc);
    return s;
}
