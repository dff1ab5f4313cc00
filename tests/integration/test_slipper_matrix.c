/*
 * test_slipper_matrix.c: the slipper gap's finite-element influence
 * matrix (machine/deformation/slipper_matrix_sha256) on the real daemon
 * (build/swashgap serve on a loopback port with a fresh database, a real
 * local worker) and through `swashgap solve --slipper-matrix`.
 *
 * The matrix uploaded is the solver's own half-space of the slipper gap
 * of api/examples/gap-slipper.json (32 x 16 cells, the default grid) with
 * the case's moduli, written by deflection_write_matrix() with its
 * pocket's column (deflection.h: byte 20 is 1). So the matrix makes the
 * same faces as the built-in half-space, and the two jobs must agree:
 * F_z, leakage and the deflection's range within 1e-6 relative (the
 * dense product against the Fourier one, then the same Newton steps;
 * the solver's own test measures 1e-9), and differ from the rigid job's
 * F_z by more than 1 % (3.4 % measured); the file with every
 * coefficient doubled (the faces at half the modulus) must deflect the
 * faces more (w_max above 1.5 times). The same file stored again (after
 * another) is 200 with its own grid and extra loads. Errors: a matrix of
 * another grid (422 at the slipper's pointer naming both grids), a file on the
 * slipper grid without the pocket's column (stored, with extra_loads 0
 * in its reply; refused by the case, naming the column). A cycle that
 * names a block matrix and a slipper matrix is accepted, both looked up
 * (a second cycle naming a slipper matrix that is not stored is
 * refused at the slipper's pointer), and one on small grids runs its two
 * revolutions (about 5 s each job) with each file on its part
 * (a_cycle_runs_on_both; the same cycle on a Slurm worker:
 * test_slurm.c). The files and the cycle are slipper_matrix.h's.
 * Every response is checked against api/openapi.json by the harness.
 */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "api/case_matrix.h"
#include "block_matrix.h"
#include "harness.h"
#include "slipper_matrix.h"
#include "server/digest.h"
#include "tests/unit/suites.h"
#include "tests/unit/testrepo.h"

#define NI 32 /* the slipper's default grid */
#define NJ 16

/* api/examples/gap-slipper.json with the faces elastic if elastic, on an
 * ni x nj grid, naming the slipper matrix sha256 (unless NULL). */
static char *slipper_case(int elastic, int ni, int nj, const char *sha256)
{
    cJSON *d = NULL, *c, *g;

    c = block_matrix_example("api/examples/gap-slipper.json",
                             elastic ? &d : NULL);
    if (elastic && sha256)
        cJSON_AddStringToObject(d, "slipper_matrix_sha256", sha256);
    g = cJSON_AddObjectToObject(cJSON_GetObjectItem(c, "numerics"), "grid");
    cJSON_AddItemToObject(g, "slipper",
                          cJSON_CreateIntArray((const int[]){ni, nj}, 2));
    return block_matrix_print(c);
}

/* a and b agree on F_z, leakage and the deflection's range within tol. */
static void assert_same(const cJSON *a, const cJSON *b, double tol)
{
    static const char *const figures[] = {"F_z_N", "Q_case_m3_s", "w_min_m",
                                          "w_max_m", "p_pocket_Pa"};
    double range = jnum(a, "w_max_m") - jnum(a, "w_min_m");
    size_t k;

    ck_assert(range > 0.0);
    for (k = 0; k < sizeof(figures) / sizeof(figures[0]); k++) {
        double x = jnum(a, figures[k]), y = jnum(b, figures[k]);
        /* the deflection's ends against its range (w_min may be near 0) */
        double scale = figures[k][0] == 'w' ? range : fabs(x);

        ck_assert_msg(isfinite(x) && isfinite(y) && fabs(x - y) <= tol * scale,
                      "%s: half-space %.17g, its matrix %.17g", figures[k], x,
                      y);
    }
}

START_TEST(slipper_matrix_runs_as_the_halfspace)
{
    struct harness_fixture f;
    struct reply r;
    char hex[DIGEST_SHA256_HEX];
    char *rigid = slipper_case(0, NI, NJ, NULL);
    char *plain = slipper_case(1, NI, NJ, NULL), *named;
    unsigned char *K, *bare;
    size_t len, bare_len;
    cJSON *a, *b, *c, *d;

    fixture_up(&f, (const char *const[]){"--workers", "1", NULL});
    K = slipper_matrix_file(plain, 1, &len);
    digest_sha256_hex(K, len, hex);
    ck_assert_int_eq(block_matrix_put(&f.a, K, len, NULL, &r), 201);
    ck_assert_str_eq(jstr(r.json, "sha256"), hex);
    ck_assert_int_eq((int)jnum(r.json, "grid/ni"), NI);
    ck_assert_int_eq((int)jnum(r.json, "grid/nj"), NJ);
    ck_assert_str_eq(jstr(r.json, "grid/kind"), "polar");
    ck_assert_int_eq((int)jnum(r.json, "extra_loads"), 1);
    reply_free(&r);
    /* after another file (no extra load), the same file again (200,
     * stored already) says its own: the reply is the file's header, not
     * what the last upload left */
    bare = slipper_matrix_file(plain, 0, &bare_len);
    ck_assert_int_eq(block_matrix_put(&f.a, bare, bare_len, NULL, &r), 201);
    ck_assert_int_eq((int)jnum(r.json, "extra_loads"), 0);
    reply_free(&r);
    free(bare);
    ck_assert_int_eq(block_matrix_put(&f.a, K, len, NULL, &r), 200);
    ck_assert_int_eq((int)jnum(r.json, "extra_loads"), 1);
    ck_assert_int_eq((int)jnum(r.json, "grid/ni"), NI);
    reply_free(&r);
    named = slipper_case(1, NI, NJ, hex);
    a = block_matrix_run_job(&f.a, plain);
    b = block_matrix_run_job(&f.a, named);
    c = block_matrix_run_job(&f.a, rigid);
    assert_same(a, b, 1e-6);
    ck_assert_msg(block_matrix_rel(jnum(b, "F_z_N"), jnum(c, "F_z_N")) > 1e-2,
                  "F_z %.6g N with the matrix, %.6g N rigid", jnum(b, "F_z_N"),
                  jnum(c, "F_z_N"));
    ck_assert(jnum(b, "w_max_m") > 0.0);
    /* every coefficient doubled (the faces at half the modulus): the job
     * runs with the file, not with the half-space */
    slipper_matrix_scale(K, len, 2.0);
    digest_sha256_hex(K, len, hex);
    ck_assert_int_eq(block_matrix_put(&f.a, K, len, NULL, &r), 201);
    reply_free(&r);
    free(named);
    named = slipper_case(1, NI, NJ, hex);
    d = block_matrix_run_job(&f.a, named);
    ck_assert_msg(jnum(d, "w_max_m") > 1.5 * jnum(b, "w_max_m"),
                  "w_max %.6g m at half the modulus, %.6g m",
                  jnum(d, "w_max_m"), jnum(b, "w_max_m"));
    cJSON_Delete(a);
    cJSON_Delete(b);
    cJSON_Delete(c);
    cJSON_Delete(d);
    free(named);
    free(plain);
    free(rigid);
    free(K);
    fixture_down(&f);
}
END_TEST

/* The 422 of a submission of case_json at the slipper's pointer. */
static void refused_at_slipper(struct api *a, const char *case_json,
                               const char *const *want)
{
    block_matrix_refused_at(a, case_json, CASE_SLIPPER_MATRIX_POINTER, want);
}

START_TEST(slipper_matrix_errors)
{
    struct harness_fixture f;
    struct reply r;
    char hex[DIGEST_SHA256_HEX];
    char *coarse = slipper_case(1, 16, 8, NULL), *plain, *c;
    unsigned char *K;
    size_t len;

    fixture_up(&f, (const char *const[]){"--workers", "0", NULL});
    /* a matrix of another grid: stored, refused by the case, both grids
     * named */
    K = slipper_matrix_file(coarse, 1, &len);
    ck_assert_int_eq(block_matrix_put(&f.a, K, len, NULL, &r), 201);
    reply_free(&r);
    digest_sha256_hex(K, len, hex);
    free(K);
    c = slipper_case(1, NI, NJ, hex);
    refused_at_slipper(&f.a, c,
                       (const char *const[]){"16x8", "32 x 16 cells", NULL});
    free(c);
    /* the slipper's grid without the pocket's column: a file of its own
     * (no extra load, as a block's), refused by a slipper gap */
    plain = slipper_case(1, NI, NJ, NULL);
    K = slipper_matrix_file(plain, 0, &len);
    ck_assert_int_eq(block_matrix_put(&f.a, K, len, NULL, &r), 201);
    ck_assert_int_eq((int)jnum(r.json, "extra_loads"), 0);
    reply_free(&r);
    digest_sha256_hex(K, len, hex);
    free(K);
    c = slipper_case(1, NI, NJ, hex);
    refused_at_slipper(
        &f.a, c,
        (const char *const[]){"0 extra loads", "the pocket's column", NULL});
    free(c);
    /* not stored at all */
    hex[0] = hex[0] == 'a' ? 'b' : 'a';
    c = slipper_case(1, NI, NJ, hex);
    refused_at_slipper(&f.a, c, (const char *const[]){"PUT", NULL});
    free(c);
    free(plain);
    free(coarse);
    fixture_down(&f);
}
END_TEST

START_TEST(a_cycle_names_both)
{
    struct harness_fixture f;
    struct reply r;
    char bhex[DIGEST_SHA256_HEX], shex[DIGEST_SHA256_HEX], path[128];
    char *cycle = slipper_matrix_cycle_case(NULL, NULL), *c, id[64];
    unsigned char *KB, *KS;
    size_t lb, ls;

    fixture_up(&f, (const char *const[]){"--workers", "0", NULL});
    KB = slipper_matrix_block_file(cycle, 1.0, &lb);
    KS = slipper_matrix_file(cycle, 1, &ls);
    digest_sha256_hex(KB, lb, bhex);
    digest_sha256_hex(KS, ls, shex);
    ck_assert_int_eq(block_matrix_put(&f.a, KB, lb, NULL, &r), 201);
    reply_free(&r);
    /* the slipper's not stored yet: refused at its pointer */
    c = slipper_matrix_cycle_case(bhex, shex);
    refused_at_slipper(&f.a, c, (const char *const[]){"PUT", NULL});
    ck_assert_int_eq(block_matrix_put(&f.a, KS, ls, NULL, &r), 201);
    reply_free(&r);
    /* both stored and on the cycle's grids: accepted as it was sent */
    submit(&f.a, c, id, sizeof(id));
    snprintf(path, sizeof(path), "/v1/jobs/%s?include=case", id);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    ck_assert_str_eq(
        jstr(r.json, "case/machine/deformation/block_matrix_sha256"), bhex);
    ck_assert_str_eq(
        jstr(r.json, "case/machine/deformation/slipper_matrix_sha256"), shex);
    reply_free(&r);
    free(c);
    /* the two swapped: each checked against its own part */
    c = slipper_matrix_cycle_case(shex, bhex);
    api_call(&f.a, "POST", "/v1/jobs", c, NULL, &r);
    ck_assert_msg(r.status == 422, "%ld %s", r.status, r.raw.body.data);
    ck_assert_str_eq(
        jstr(cJSON_GetArrayItem(cJSON_GetObjectItem(r.json, "errors"), 0),
             "pointer"),
        CASE_MATRIX_POINTER);
    reply_free(&r);
    free(c);
    free(KB);
    free(KS);
    free(cycle);
    fixture_down(&f);
}
END_TEST

/* case_json with the slipper's and the swash plate's moduli times
 * factor (malloc'd). */
static char *slipper_moduli_times(const char *case_json, double factor)
{
    cJSON *c = cJSON_Parse(case_json), *d, *v;
    static const char *const keys[] = {"slipper_young_modulus_Pa",
                                       "swash_plate_young_modulus_Pa"};
    static const double dflt[] = {1.1e11, 2.1e11}; /* case-format.md */
    char *out;
    int k;

    ck_assert_ptr_nonnull(c);
    d = cJSON_GetObjectItem(cJSON_GetObjectItem(c, "machine"), "deformation");
    for (k = 0; k < 2; k++) {
        v = cJSON_GetObjectItem(d, keys[k]);
        double E = cJSON_IsNumber(v) ? v->valuedouble : dflt[k];

        cJSON_DeleteItemFromObject(d, keys[k]);
        cJSON_AddNumberToObject(d, keys[k], factor * E);
    }
    out = cJSON_PrintUnformatted(c);
    cJSON_Delete(c);
    ck_assert_ptr_nonnull(out);
    return out;
}

START_TEST(a_cycle_runs_on_both)
{
    /* A cycle naming both matrices runs on the worker, which fetches
     * both (without either run_case() refuses the job: "was not given
     * to the run"), and each file reaches its part: the slipper's is its
     * half-space at twice the moduli (every coefficient halved), so the
     * cycle gives the figures of the same cycle with the slipper's and
     * the plate's moduli doubled and the block's file alone, to what this
     * short cycle determines them: it is not settled, and a change of
     * 1e-10 in the slipper's modulus (the same cycle by the command line)
     * moves Q_SG by 5.4e-4, M_SB by 0.7 % and Q_SB by 6 %. Measured
     * between the two jobs: Q_SG 3.6e-4, M_SG 1.9e-4, M_SB 0.6 %, Q_SB
     * 8.2 %; held to 2e-3 (the slipper's and the piston's figures), 5 %
     * (M_SB) and 25 % (Q_SB). With the slipper at the case's moduli
     * (its file not used) Q_SG is 12.5 % more (5.70 against 4.99 l/min);
     * with the block's built-in half-space Q_SB is 0.43 l/min against
     * 0.11. The two files: slipper_matrix_cycle_files(). */
    static const double tol[SLIPPER_MATRIX_FIGURES] = {2e-3, 2e-3, 0.25,
                                                       2e-3, 2e-3, 0.05};
    struct harness_fixture f;
    struct slipper_matrix_files fs;
    char *plain = slipper_matrix_cycle_case(NULL, NULL), *block_only, *stiff;
    char *both;
    cJSON *a, *b;

    fixture_up(&f, (const char *const[]){"--workers", "1", NULL});
    slipper_matrix_cycle_files(&f.a, plain, &fs);
    block_only = slipper_matrix_cycle_case(fs.block_hex, NULL);
    stiff = slipper_moduli_times(block_only, 2.0);
    both = slipper_matrix_cycle_case(fs.block_hex, fs.slipper_hex);
    a = block_matrix_run_job(&f.a, stiff);
    b = block_matrix_run_job(&f.a, both);
    slipper_matrix_assert_cycle(a, b, tol, "the slipper's moduli doubled",
                                "its file halved");
    cJSON_Delete(a);
    cJSON_Delete(b);
    free(block_only);
    free(stiff);
    free(both);
    free(plain);
    slipper_matrix_files_free(&fs);
    fixture_down(&f);
}
END_TEST

START_TEST(solve_command_takes_the_slipper_file)
{
    struct tmpdir t;
    char file[600], case_path[600], hex[DIGEST_SHA256_HEX], *out = NULL;
    char *err = NULL, *plain = slipper_case(1, NI, NJ, NULL), *named;
    unsigned char *K;
    size_t len;
    FILE *fp;
    int rc;

    tmpdir_make(&t);
    K = slipper_matrix_file(plain, 1, &len);
    digest_sha256_hex(K, len, hex);
    tmpdir_path(&t, "slipper.sgdefl", file, sizeof(file));
    tmpdir_path(&t, "case.json", case_path, sizeof(case_path));
    fp = fopen(file, "wb");
    ck_assert(fp && fwrite(K, 1, len, fp) == len && fclose(fp) == 0);
    named = slipper_case(1, NI, NJ, hex);
    fp = fopen(case_path, "wb");
    ck_assert(fp && fputs(named, fp) >= 0 && fclose(fp) == 0);
    /* without the file: a bad case, naming the field and the option */
    rc = swashgap_run_err(
        (const char *const[]){"solve", case_path, "--no-fields", NULL}, &out,
        &err);
    ck_assert_int_eq(rc, 2);
    ck_assert_ptr_nonnull(strstr(err, CASE_SLIPPER_MATRIX_POINTER));
    ck_assert_ptr_nonnull(strstr(err, "--slipper-matrix"));
    free(out);
    free(err);
    /* given as the block's: the option the slipper's wants */
    rc = swashgap_run_err((const char *const[]){"solve", case_path,
                                                "--no-fields", "--block-matrix",
                                                file, NULL},
                          &out, &err);
    ck_assert_int_eq(rc, 2);
    ck_assert_msg(strstr(err, CASE_SLIPPER_MATRIX_POINTER) &&
                      strstr(err, "give its file with --slipper-matrix"),
                  "%s", err);
    free(out);
    free(err);
    /* with it: the result */
    rc = swashgap_run_err((const char *const[]){"solve", case_path,
                                                "--no-fields",
                                                "--slipper-matrix", file, NULL},
                          &out, &err);
    ck_assert_msg(rc == 0, "exit %d: %s", rc, err);
    ck_assert_ptr_nonnull(strstr(out, "\"w_max_m\""));
    free(out);
    free(err);
    rc = swashgap_run_err((const char *const[]){"solve", "--help", NULL}, &out,
                          &err);
    ck_assert_int_eq(rc, 0);
    ck_assert_ptr_nonnull(strstr(out, "--slipper-matrix FILE"));
    free(out);
    free(err);
    free(K);
    free(named);
    free(plain);
    tmpdir_remove(&t);
}
END_TEST

/* Writes text to path (fails the test if it cannot). */
static void put_text(const char *path, const char *text)
{
    FILE *fp = fopen(path, "wb");

    ck_assert(fp && fputs(text, fp) >= 0 && fclose(fp) == 0);
}

/* `swashgap matrix case --part part --out file`: the exit code, stderr
 * into *err (the caller frees it). */
static int matrix_command(const char *case_path, const char *part,
                          const char *file, char **err)
{
    char *out = NULL;
    int rc =
        swashgap_run_err((const char *const[]){"matrix", case_path, "--part",
                                               part, "--out", file, NULL},
                         &out, err);

    free(out);
    return rc;
}

START_TEST(matrix_command_writes_the_halfspace)
{
    /* `swashgap matrix` writes each part's built-in half-space: the
     * slipper's the bytes the solver's own writer makes of its gap (with
     * the pocket's column: slipper_matrix_file()), the block's those of
     * case_matrix_halfspace(); and it says its size, grid, extra loads
     * and name; a case
     * without deformation, a part without elastic faces, a gap case of
     * another part or no --out is a usage error that leaves no file. */
    struct tmpdir t;
    char case_path[600], file[600], tmp[620], hex[DIGEST_SHA256_HEX];
    char *slipper = slipper_case(1, 16, 8, NULL),
         *rigid = slipper_case(0, 16, 8, NULL);
    char *cycle = slipper_matrix_cycle_case(NULL, NULL), *err = NULL, *got;
    unsigned char *want;
    size_t want_len, got_len;
    int rc;

    tmpdir_make(&t);
    tmpdir_path(&t, "case.json", case_path, sizeof(case_path));
    tmpdir_path(&t, "faces.sgdefl", file, sizeof(file));
    snprintf(tmp, sizeof(tmp), "%s.tmp", file);
    /* the slipper of a slipper gap case */
    put_text(case_path, slipper);
    rc = matrix_command(case_path, "slipper", file, &err);
    ck_assert_msg(rc == 0, "exit %d: %s", rc, err);
    want = slipper_matrix_file(slipper, 1, &want_len);
    got = test_read_file(file, &got_len);
    ck_assert_ptr_nonnull(got);
    ck_assert_uint_eq(got_len, want_len);
    ck_assert_int_eq(memcmp(got, want, want_len), 0);
    digest_sha256_hex(want, want_len, hex);
    ck_assert_msg(strstr(err, hex) &&
                      strstr(err, "16x8 cells, 1 extra load;") &&
                      strstr(err, "slipper_matrix_sha256"),
                  "stderr: %s", err);
    ck_assert_int_ne(access(tmp, F_OK), 0);
    free(err);
    free(got);
    free(want);
    /* the block of a cycle case: no extra load */
    put_text(case_path, cycle);
    rc = matrix_command(case_path, "block", file, &err);
    ck_assert_msg(rc == 0, "exit %d: %s", rc, err);
    want = slipper_matrix_block_file(cycle, 1.0, &want_len);
    got = test_read_file(file, &got_len);
    ck_assert_ptr_nonnull(got);
    ck_assert_uint_eq(got_len, want_len);
    ck_assert_int_eq(memcmp(got, want, want_len), 0);
    ck_assert_msg(strstr(err, "24x9 cells, 0 extra loads;"), "stderr: %s", err);
    free(err);
    free(got);
    free(want);
    /* errors: exit 2 and the file stays as it was (or is not made) */
    remove(file);
    put_text(case_path, rigid);
    rc = matrix_command(case_path, "slipper", file, &err);
    ck_assert_int_eq(rc, 2);
    ck_assert_msg(strstr(err, "/machine/deformation/enabled: must be true"),
                  "stderr: %s", err);
    free(err);
    put_text(case_path, slipper);
    rc = matrix_command(case_path, "piston", file, &err);
    ck_assert_int_eq(rc, 2);
    ck_assert_msg(strstr(err, "block or slipper"), "stderr: %s", err);
    free(err);
    rc = matrix_command(case_path, "block", file, &err);
    ck_assert_int_eq(rc, 2);
    ck_assert_msg(strstr(err, "/interface: this slipper gap case has no "
                              "block gap"),
                  "stderr: %s", err);
    free(err);
    rc = swashgap_run_err(
        (const char *const[]){"matrix", case_path, "--part", "slipper", NULL},
        &got, &err);
    ck_assert_int_eq(rc, 2);
    ck_assert_msg(strstr(err, "--out FILE is needed"), "stderr: %s", err);
    free(got);
    free(err);
    ck_assert_int_ne(access(file, F_OK), 0);
    ck_assert_int_ne(access(tmp, F_OK), 0);
    free(slipper);
    free(rigid);
    free(cycle);
    tmpdir_remove(&t);
}
END_TEST

Suite *slipper_matrix_suite(void)
{
    Suite *s = suite_create("slipper_matrix");
    TCase *tc = tcase_create("slipper_matrix");

    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, slipper_matrix_runs_as_the_halfspace);
    tcase_add_test(tc, slipper_matrix_errors);
    tcase_add_test(tc, a_cycle_names_both);
    tcase_add_test(tc, a_cycle_runs_on_both);
    tcase_add_test(tc, solve_command_takes_the_slipper_file);
    tcase_add_test(tc, matrix_command_writes_the_halfspace);
    suite_add_tcase(s, tc);
    return s;
}
