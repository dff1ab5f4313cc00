/*
 * block_matrix.c: the block gap's influence matrices of the integration
 * tests (see block_matrix.h).
 */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sqlite3.h>

#include "api/case_model.h"
#include "block_matrix.h"
#include "server/digest.h"
#include "solver/block_gap.h"
#include "solver/deflection.h"
#include "solver/gap_elastic.h"

cJSON *block_matrix_example(const char *rel, cJSON **deformation)
{
    char *text = read_example(rel);
    cJSON *c = cJSON_Parse(text);

    free(text);
    ck_assert_ptr_nonnull(c);
    if (deformation) {
        *deformation = cJSON_AddObjectToObject(
            cJSON_GetObjectItem(c, "machine"), "deformation");
        ck_assert_ptr_nonnull(*deformation);
        cJSON_AddTrueToObject(*deformation, "enabled");
    }
    return c;
}

char *block_matrix_print(cJSON *c)
{
    char *out = cJSON_PrintUnformatted(c);

    cJSON_Delete(c);
    ck_assert_ptr_nonnull(out);
    return out;
}

char *block_matrix_case(int ni, int nj, const char *sha256)
{
    cJSON *d, *c = block_matrix_example("api/examples/gap-block.json", &d), *g;

    if (sha256)
        cJSON_AddStringToObject(d, "block_matrix_sha256", sha256);
    g = cJSON_AddObjectToObject(cJSON_GetObjectItem(c, "numerics"), "grid");
    cJSON_AddItemToObject(g, "block",
                          cJSON_CreateIntArray((const int[]){ni, nj}, 2));
    return block_matrix_print(c);
}

struct case_model *block_matrix_model(const char *json)
{
    struct case_model *m = malloc(sizeof(*m));
    struct api_errors *e = malloc(sizeof(*e));

    ck_assert(m && e);
    ck_assert_int_eq(case_model_parse(json, strlen(json), m, e), API_OK);
    free(e);
    return m;
}

unsigned char *block_matrix_halfspace(const char *json, double factor,
                                      size_t *len)
{
    struct case_model *m = block_matrix_model(json);
    struct gap_elastic_options eo;
    struct block_geometry geo;
    struct block_state st;
    struct block_result res;
    struct film_options fo;
    struct fluid fl;
    struct block_gap *g;
    struct gap_elastic *el;
    unsigned char *buf, *K;
    size_t i, j, n;
    int ni, nj;

    case_model_block(m, &geo, &st);
    case_model_grid(m, CASE_BLOCK, &ni, &nj);
    case_model_fluid(m, &fl);
    case_model_film_options(m, &fo);
    ck_assert(case_model_elastic(m, CASE_BLOCK, &eo));
    g = block_gap_create(&geo, ni, nj);
    ck_assert_ptr_nonnull(g);
    ck_assert_int_eq(block_gap_set_elastic(g, &eo), 0);
    /* a solve sets each cell's share at the state */
    ck_assert_msg(block_gap_solve(g, &st, &fl, &fo, &res) == 0, "%s",
                  block_gap_errmsg(g));
    el = block_gap_elastic(g);
    n = (size_t)ni * (size_t)nj;
    *len = deflection_matrix_bytes(ni, nj, 0);
    buf = malloc(*len);
    ck_assert_ptr_nonnull(buf);
    ck_assert_int_eq(deflection_write_matrix(el->d, buf, *len), 0);
    K = buf + 32 + 8 * (size_t)(nj + 1);
    for (i = 0; i < n; i++) {
        for (j = 0; j < n; j++) {
            double k;

            memcpy(&k, K + 8 * (i * n + j), 8); /* little-endian host */
            k *= factor * el->share[j];
            memcpy(K + 8 * (i * n + j), &k, 8);
        }
    }
    block_gap_destroy(g);
    free(m);
    return buf;
}

long block_matrix_put(struct api *a, const void *data, size_t len,
                      const char *name, struct reply *r)
{
    char hex[DIGEST_SHA256_HEX], path[128];

    digest_sha256_hex(data, len, hex);
    snprintf(path, sizeof(path), "/v1/influence-matrices/%s",
             name ? name : hex);
    api_call_ct(a, "PUT", path, "application/octet-stream", data, len, NULL, r);
    return r->status;
}

void block_matrix_corrupt(const char *db, const char *sha256)
{
    static const char drop[] =
        "DROP TRIGGER IF EXISTS influence_matrices_immutable_u";
    static const char get[] =
        "SELECT data FROM influence_matrices WHERE sha256 = ?1";
    static const char put[] =
        "UPDATE influence_matrices SET data = ?2 WHERE sha256 = ?1";
    sqlite3 *c = NULL;
    sqlite3_stmt *st = NULL;
    unsigned char *data;
    int len;

    ck_assert_int_eq(sqlite3_open_v2(db, &c, SQLITE_OPEN_READWRITE, NULL),
                     SQLITE_OK);
    sqlite3_busy_timeout(c, 10000);
    ck_assert_int_eq(sqlite3_exec(c, drop, NULL, NULL, NULL), SQLITE_OK);
    ck_assert_int_eq(sqlite3_prepare_v2(c, get, -1, &st, NULL), SQLITE_OK);
    sqlite3_bind_text(st, 1, sha256, -1, SQLITE_STATIC);
    ck_assert_int_eq(sqlite3_step(st), SQLITE_ROW);
    len = sqlite3_column_bytes(st, 0);
    data = malloc((size_t)len);
    ck_assert_ptr_nonnull(data);
    memcpy(data, sqlite3_column_blob(st, 0), (size_t)len);
    sqlite3_finalize(st);
    /* the last coefficient's lowest byte: the header, which submission
     * reads, stays whole */
    data[len - 8] ^= 1;
    ck_assert_int_eq(sqlite3_prepare_v2(c, put, -1, &st, NULL), SQLITE_OK);
    sqlite3_bind_text(st, 1, sha256, -1, SQLITE_STATIC);
    sqlite3_bind_blob(st, 2, data, len, SQLITE_STATIC);
    ck_assert_int_eq(sqlite3_step(st), SQLITE_DONE);
    ck_assert_int_eq(sqlite3_changes(c), 1);
    sqlite3_finalize(st);
    sqlite3_close(c);
    free(data);
}

void block_matrix_corrupted_job(struct api *a, const char *db, int ni, int nj,
                                char *id, size_t cap)
{
    char hex[DIGEST_SHA256_HEX], path[128];
    char *plain = block_matrix_case(ni, nj, NULL), *named;
    unsigned char *K;
    struct reply r;
    const char *msg;
    size_t len;

    K = block_matrix_halfspace(plain, 1.0, &len);
    digest_sha256_hex(K, len, hex);
    ck_assert_int_eq(block_matrix_put(a, K, len, NULL, &r), 201);
    reply_free(&r);
    block_matrix_corrupt(db, hex);
    named = block_matrix_case(ni, nj, hex);
    submit(a, named, id, cap);
    ck_assert_str_eq(wait_state(a, id, "succeeded,failed", 120), "failed");
    snprintf(path, sizeof(path), "/v1/jobs/%s", id);
    api_call(a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    ck_assert_str_eq(jstr(r.json, "error/code"), "matrix_unavailable");
    msg = jstr(r.json, "error/message");
    ck_assert_msg(strstr(msg, hex) && strstr(msg, "whose SHA-256 is"),
                  "the job's error: %s", msg);
    reply_free(&r);
    free(named);
    free(plain);
    free(K);
}

cJSON *block_matrix_run_job(struct api *a, const char *case_json)
{
    char id[64];

    submit(a, case_json, id, sizeof(id));
    return block_matrix_job_result(a, id);
}

cJSON *block_matrix_job_result(struct api *a, const char *id)
{
    struct reply r;
    char path[128];
    cJSON *result;

    if (strcmp(wait_state(a, id, "succeeded,failed", 120), "succeeded")) {
        /* the job's own reason, not just its state */
        snprintf(path, sizeof(path), "/v1/jobs/%s", id);
        api_call(a, "GET", path, NULL, NULL, &r);
        ck_abort_msg("job %s failed: %s", id, r.raw.body.data);
    }
    snprintf(path, sizeof(path), "/v1/jobs/%s/result", id);
    api_call(a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    result = cJSON_Duplicate(
        cJSON_GetObjectItem(cJSON_GetObjectItem(r.json, "summary"), "result"),
        1);
    reply_free(&r);
    ck_assert_ptr_nonnull(result);
    return result;
}

void block_matrix_refused_at(struct api *a, const char *case_json,
                             const char *pointer, const char *const *want)
{
    const cJSON *err;
    struct reply r;
    const char *detail;

    api_call(a, "POST", "/v1/jobs", case_json, NULL, &r);
    ck_assert_msg(r.status == 422, "%ld %s", r.status, r.raw.body.data);
    err = cJSON_GetArrayItem(cJSON_GetObjectItem(r.json, "errors"), 0);
    detail = jstr(err, "detail");
    ck_assert_msg(!strcmp(jstr(err, "pointer"), pointer), "%s: %s",
                  jstr(err, "pointer"), detail);
    for (; *want; want++)
        ck_assert_msg(strstr(detail, *want), "'%s' not in '%s'", *want, detail);
    reply_free(&r);
}

double block_matrix_rel(double a, double b)
{
    return fabs(a - b) / fmax(fabs(a), fabs(b));
}

void block_matrix_assert_same(const cJSON *a, const cJSON *b, double tol,
                              const char *what_a, const char *what_b)
{
    static const char *const figures[] = {
        "F_z_N",        "M_x_Nm",       "M_y_Nm", "Q_case_m3_s",
        "Q_inner_m3_s", "Q_outer_m3_s", "M_T_Nm", "w_max_m"};
    size_t k;

    for (k = 0; k < sizeof(figures) / sizeof(figures[0]); k++) {
        double x = jnum(a, figures[k]), y = jnum(b, figures[k]);

        ck_assert_msg(isfinite(x) && isfinite(y) &&
                          block_matrix_rel(x, y) <= tol,
                      "%s: %s %.17g, %s %.17g (rel %.3g)", figures[k], what_a,
                      x, what_b, y, block_matrix_rel(x, y));
    }
}
