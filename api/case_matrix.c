/*
 * case_matrix.c: the checks of a block gap's finite-element influence
 * matrix (see case_matrix.h). Only the header's grid is read here, to
 * build the grid the file claims; every rule on the coefficients and on
 * the grid's match is the solver's (deflection_load_matrix()), whose
 * message is passed on as it is.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "case_matrix.h"
#include "case_model.h"
#include "solver/block_gap.h"
#include "solver/deflection.h"
#include "solver/errors.h"
#include "solver/gap_elastic.h"
#include "solver/grid.h"
#include "spec.h"

/* The header of the file format (solver/deflection.h): magic, kind, ni,
 * nj, reserved, radius; then the nj + 1 faces across. */
#define HEADER_BYTES 32

size_t case_matrix_max_bytes(void)
{
    return deflection_matrix_bytes(1, DEFLECTION_DENSE_MAX_CELLS);
}

char *case_matrix_json(const char *sha256_hex, size_t bytes,
                       const struct case_matrix_info *info)
{
    cJSON *o = cJSON_CreateObject(), *g;
    char href[128], *out = NULL;

    snprintf(href, sizeof(href), "/v1/influence-matrices/%s", sha256_hex);
    g = cJSON_AddObjectToObject(o, "grid");
    if (o && g && cJSON_AddStringToObject(o, "sha256", sha256_hex) &&
        cJSON_AddNumberToObject(o, "bytes", (double)bytes) &&
        cJSON_AddStringToObject(
            g, "kind", info->kind == GRID_POLAR ? "polar" : "unwrapped") &&
        cJSON_AddNumberToObject(g, "ni", info->ni) &&
        cJSON_AddNumberToObject(g, "nj", info->nj) &&
        cJSON_AddStringToObject(o, "href", href))
        out = cJSON_PrintUnformatted(o);
    cJSON_Delete(o);
    return out;
}

static uint32_t get_u32(const unsigned char *b)
{
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 |
           (uint32_t)b[3] << 24;
}

static double get_f64(const unsigned char *b)
{
    uint64_t u = 0;
    double v;
    int k;

    for (k = 7; k >= 0; k--)
        u = u << 8 | b[k];
    memcpy(&v, &u, sizeof(v));
    return v;
}

/* The grid the file's header describes into g (grid_free() it), after
 * the checks that keep a hostile header from a large allocation: the
 * cells within the dense bound, the length that of such a file. */
static int header_grid(const unsigned char *b, size_t len, struct grid *g,
                       struct case_matrix_info *info, char *msg, size_t cap)
{
    uint32_t kind, ni, nj;
    double *faces;
    size_t want, j;
    int rc;

    memset(g, 0, sizeof(*g));
    if (len < HEADER_BYTES || memcmp(b, DEFLECTION_MAGIC, 8) != 0) {
        snprintf(msg, cap, "influence matrix: %s",
                 len < HEADER_BYTES ? "shorter than its 32-byte header"
                                    : "not a " DEFLECTION_MAGIC
                                      " file (wrong magic)");
        return API_EINVALID;
    }
    kind = get_u32(b + 8);
    ni = get_u32(b + 12);
    nj = get_u32(b + 16);
    if (kind != GRID_UNWRAPPED && kind != GRID_POLAR) {
        snprintf(msg, cap,
                 "influence matrix: grid kind %u (0 unwrapped, 1 polar)",
                 (unsigned)kind);
        return API_EINVALID;
    }
    if (ni < 3 || nj < 1 || ni > DEFLECTION_DENSE_MAX_CELLS ||
        nj > DEFLECTION_DENSE_MAX_CELLS ||
        ni * nj > DEFLECTION_DENSE_MAX_CELLS) {
        snprintf(msg, cap,
                 "influence matrix: grid %ux%u; at least 3x1 and at most "
                 "%d cells",
                 (unsigned)ni, (unsigned)nj, DEFLECTION_DENSE_MAX_CELLS);
        return API_EINVALID;
    }
    want = deflection_matrix_bytes((int)ni, (int)nj);
    if (len != want) {
        snprintf(msg, cap,
                 "influence matrix: %zu bytes, a %ux%u grid's file has %zu",
                 len, (unsigned)ni, (unsigned)nj, want);
        return API_EINVALID;
    }
    faces = malloc((nj + 1) * sizeof(double));
    if (!faces)
        return API_ENOMEM;
    for (j = 0; j <= nj; j++)
        faces[j] = get_f64(b + HEADER_BYTES + 8 * j);
    rc = kind == GRID_POLAR
             ? grid_init_polar(g, (int)ni, (int)nj, faces)
             : grid_init_unwrapped(g, (int)ni, (int)nj, get_f64(b + 24), faces);
    free(faces);
    if (rc == SOLVER_ENOMEM)
        return API_ENOMEM;
    if (rc) {
        snprintf(msg, cap,
                 "influence matrix: its %ux%u grid is not a grid (faces "
                 "across not finite and increasing%s)",
                 (unsigned)ni, (unsigned)nj,
                 kind == GRID_UNWRAPPED ? ", or a radius not positive"
                                        : " from r >= 0");
        return API_EINVALID;
    }
    info->kind = (int)kind;
    info->ni = (int)ni;
    info->nj = (int)nj;
    return API_OK;
}

int case_matrix_check_file(const void *buf, size_t len,
                           struct case_matrix_info *info, char *msg, size_t cap)
{
    struct deflection *d;
    struct grid g;
    int rc;

    msg[0] = '\0';
    memset(info, 0, sizeof(*info));
    rc = header_grid(buf, len, &g, info, msg, cap);
    if (rc != API_OK)
        return rc;
    d = deflection_create(&g);
    grid_free(&g);
    if (!d)
        return API_ENOMEM;
    rc = deflection_load_matrix(d, buf, len);
    if (rc == SOLVER_ENOMEM)
        rc = API_ENOMEM;
    else if (rc) {
        snprintf(msg, cap, "%s", deflection_errmsg(d));
        rc = API_EINVALID;
    }
    deflection_destroy(d);
    return rc;
}

static int is_lower_hex(const char *s)
{
    for (; *s; s++)
        if (!((*s >= '0' && *s <= '9') || (*s >= 'a' && *s <= 'f')))
            return 0;
    return 1;
}

void case_matrix_check_field(const struct case_model *m, struct api_errors *err)
{
    const struct case_deformation *d = &m->machine.deformation;

    /* an empty value failed its length already */
    if (!d->has_block_matrix_sha256 || !d->block_matrix_sha256[0])
        return;
    if (!is_lower_hex(d->block_matrix_sha256))
        spec_error(err, CASE_MATRIX_POINTER,
                   "must be 64 lowercase hexadecimal digits (the SHA-256 "
                   "of the matrix file, as sha256sum prints it)");
    if (d->enabled == 0)
        spec_error(err, CASE_MATRIX_POINTER,
                   "needs /machine/deformation/enabled true: the matrix "
                   "is the block gap's elastic faces");
}

int case_matrix_used(const struct case_model *m)
{
    return m->machine.deformation.enabled == 1 &&
           m->machine.deformation.has_block_matrix_sha256 &&
           (m->analysis == CASE_CYCLE ||
            (m->analysis == CASE_GAP && m->interface == CASE_BLOCK));
}

static void one_error(struct api_errors *err, const char *detail)
{
    memset(err, 0, sizeof(*err));
    spec_error(err, CASE_MATRIX_POINTER, "%s", detail);
}

int case_matrix_check_case(const struct case_model *m, const void *buf,
                           size_t len, struct api_errors *err)
{
    struct gap_elastic_options eo;
    struct block_geometry geo;
    struct block_state st;
    struct block_gap *g;
    char detail[sizeof(err->e[0].detail)];
    int ni, nj, rc;

    case_model_block(m, &geo, &st);
    case_model_grid(m, CASE_BLOCK, &ni, &nj);
    g = block_gap_create(&geo, ni, nj);
    if (!g)
        return API_ENOMEM; /* a validated case's geometry is accepted */
    case_model_elastic(m, CASE_BLOCK, &eo);
    eo.matrix = buf;
    eo.matrix_bytes = len;
    rc = block_gap_set_elastic(g, &eo);
    if (rc == SOLVER_ENOMEM) {
        rc = API_ENOMEM;
    } else if (rc) {
        snprintf(detail, sizeof(detail),
                 "is not this case's block grid (%d x %d cells, polar): %s", ni,
                 nj, block_gap_errmsg(g));
        one_error(err, detail);
        rc = API_EINVALID;
    }
    block_gap_destroy(g);
    return rc;
}

int case_matrix_resolve(const struct case_model *m,
                        const struct case_limits *lim, struct api_errors *err)
{
    const struct case_deformation *d = &m->machine.deformation;
    const void *data = NULL;
    char why[sizeof(err->e[0].detail)] = "";
    size_t len = 0;
    int rc;

    if (!lim || !lim->matrix || !d->has_block_matrix_sha256)
        return API_OK;
    rc = lim->matrix(lim->matrix_ctx, d->block_matrix_sha256, &data, &len, why,
                     sizeof(why));
    if (rc == CASE_MATRIX_UNKNOWN) {
        one_error(err, why[0] ? why
                              : "names no stored influence matrix (upload "
                                "the file first: PUT "
                                "/v1/influence-matrices/{sha256})");
        return API_EINVALID;
    }
    if (rc != CASE_MATRIX_FOUND)
        return rc;
    return case_matrix_used(m) ? case_matrix_check_case(m, data, len, err)
                               : API_OK;
}

int case_matrix_named(const char *json, size_t len, char *hex, size_t cap)
{
    cJSON *doc = cJSON_ParseWithLength(json, len), *v;
    int named;

    v = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(
            cJSON_GetObjectItemCaseSensitive(doc, "machine"), "deformation"),
        "block_matrix_sha256");
    named = cJSON_IsString(v) && strlen(v->valuestring) == CASE_SHA256_HEX &&
            cap > CASE_SHA256_HEX;
    if (named)
        snprintf(hex, cap, "%s", v->valuestring);
    cJSON_Delete(doc);
    return named;
}
