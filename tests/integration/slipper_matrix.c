/*
 * slipper_matrix.c: the slipper gap's influence matrices and the cycle
 * that names both parts' files, of the integration tests (see
 * slipper_matrix.h).
 */
#include <check.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "api/case_matrix.h"
#include "api/case_model.h"
#include "block_matrix.h"
#include "slipper_matrix.h"
#include "solver/deflection.h"
#include "solver/gap_elastic.h"
#include "solver/slipper_gap.h"

char *slipper_matrix_cycle_case(const char *block_hex, const char *slipper_hex)
{
    cJSON *d, *c, *g, *nu;

    c = block_matrix_example("api/examples/reference-75cc.json", &d);
    if (block_hex)
        cJSON_AddStringToObject(d, "block_matrix_sha256", block_hex);
    if (slipper_hex)
        cJSON_AddStringToObject(d, "slipper_matrix_sha256", slipper_hex);
    nu = cJSON_GetObjectItem(c, "numerics");
    g = cJSON_GetObjectItem(nu, "grid");
    cJSON_ReplaceItemInObject(g, "block",
                              cJSON_CreateIntArray((const int[]){24, 9}, 2));
    cJSON_ReplaceItemInObject(g, "slipper",
                              cJSON_CreateIntArray((const int[]){16, 8}, 2));
    cJSON_ReplaceItemInObject(g, "piston",
                              cJSON_CreateIntArray((const int[]){16, 8}, 2));
    cJSON_ReplaceItemInObject(nu, "step_deg", cJSON_CreateNumber(2));
    cJSON_ReplaceItemInObject(nu, "fields_every_deg", cJSON_CreateNumber(20));
    cJSON_ReplaceItemInObject(nu, "revolutions", cJSON_CreateNumber(2));
    cJSON_ReplaceItemInObject(nu, "thermal", cJSON_CreateFalse());
    cJSON_ReplaceItemInObject(cJSON_GetObjectItem(c, "fluid"), "alpha_p_1_Pa",
                              cJSON_CreateNumber(0));
    return block_matrix_print(c);
}

void slipper_matrix_scale(unsigned char *buf, size_t len, double factor)
{
    uint32_t nj;
    size_t k;

    memcpy(&nj, buf + 16, 4); /* deflection.h: the header, little-endian */
    for (k = 32 + 8 * ((size_t)nj + 1); k < len; k += 8) {
        double v;

        memcpy(&v, buf + k, 8);
        v *= factor;
        memcpy(buf + k, &v, 8);
    }
}

unsigned char *slipper_matrix_file(const char *json, int pocket, size_t *len)
{
    struct case_model *m = block_matrix_model(json);
    struct gap_elastic_options eo;
    struct slipper_geometry geo;
    struct slipper_state st;
    struct slipper_gap *g;
    unsigned char *buf;
    int ni, nj;

    case_model_slipper(m, &geo, &st);
    case_model_grid(m, CASE_SLIPPER, &ni, &nj);
    ck_assert(case_model_elastic(m, CASE_SLIPPER, &eo));
    g = slipper_gap_create(&geo, ni, nj);
    ck_assert_ptr_nonnull(g);
    ck_assert_int_eq(slipper_gap_set_elastic(g, &eo), 0);
    ck_assert_int_eq(deflection_extra_loads(slipper_gap_elastic(g)->d), 1);
    *len = deflection_matrix_bytes(ni, nj, 1);
    buf = malloc(*len);
    ck_assert_ptr_nonnull(buf);
    ck_assert_int_eq(
        deflection_write_matrix(slipper_gap_elastic(g)->d, buf, *len), 0);
    if (!pocket) {
        buf[20] = 0;
        *len -= 8 * (size_t)ni * (size_t)nj;
    }
    slipper_gap_destroy(g);
    free(m);
    return buf;
}

unsigned char *slipper_matrix_block_file(const char *json, double factor,
                                         size_t *len)
{
    struct case_model *m = block_matrix_model(json);
    struct api_errors *e = malloc(sizeof(*e));
    unsigned char *buf;

    ck_assert_ptr_nonnull(e);
    ck_assert_int_eq(case_matrix_halfspace(m, CASE_BLOCK, &buf, len, e),
                     API_OK);
    slipper_matrix_scale(buf, *len, factor);
    free(m);
    free(e);
    return buf;
}

void slipper_matrix_cycle_files(struct api *a, const char *json,
                                struct slipper_matrix_files *fs)
{
    struct reply r;

    fs->block = slipper_matrix_block_file(json, 0.5, &fs->block_len);
    fs->slipper = slipper_matrix_file(json, 1, &fs->slipper_len);
    slipper_matrix_scale(fs->slipper, fs->slipper_len, 0.5);
    digest_sha256_hex(fs->block, fs->block_len, fs->block_hex);
    digest_sha256_hex(fs->slipper, fs->slipper_len, fs->slipper_hex);
    ck_assert_int_eq(block_matrix_put(a, fs->block, fs->block_len, NULL, &r),
                     201);
    reply_free(&r);
    ck_assert_int_eq(
        block_matrix_put(a, fs->slipper, fs->slipper_len, NULL, &r), 201);
    reply_free(&r);
}

void slipper_matrix_files_free(struct slipper_matrix_files *fs)
{
    free(fs->block);
    free(fs->slipper);
    fs->block = fs->slipper = NULL;
}

void slipper_matrix_assert_cycle(const cJSON *a, const cJSON *b,
                                 const double tol[SLIPPER_MATRIX_FIGURES],
                                 const char *what_a, const char *what_b)
{
    static const char *const six[SLIPPER_MATRIX_FIGURES] = {
        "Q_SK_l_min", "Q_SG_l_min", "Q_SB_l_min",
        "M_SK_Nm",    "M_SG_Nm",    "M_SB_Nm"};
    size_t k;

    for (k = 0; k < SLIPPER_MATRIX_FIGURES; k++) {
        double x = jnum(a, six[k]), y = jnum(b, six[k]);

        ck_assert_msg(isfinite(x) && isfinite(y) &&
                          block_matrix_rel(x, y) <= tol[k],
                      "%s: %s %.17g, %s %.17g (rel %.3g)", six[k], what_a, x,
                      what_b, y, block_matrix_rel(x, y));
    }
}
