/*
 * case_matrix.c: the checks of a block gap's finite-element influence
 * matrix (see case_matrix.h). Every rule on the file is the solver's:
 * the grid its header claims (deflection_matrix_grid()), its
 * coefficients and the grid's match (deflection_load_matrix()), whose
 * messages are passed on as they are.
 */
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

size_t case_matrix_max_bytes(void)
{
    return deflection_matrix_bytes(1, DEFLECTION_DENSE_MAX_CELLS,
                                   DEFLECTION_MAX_EXTRA);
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

int case_matrix_check_file(const void *buf, size_t len,
                           struct case_matrix_info *info, char *msg, size_t cap)
{
    struct deflection *d;
    struct grid g;
    int rc;

    msg[0] = '\0';
    memset(info, 0, sizeof(*info));
    rc = deflection_matrix_grid(buf, len, &g, &info->n_extra, msg, cap);
    if (rc)
        return rc == SOLVER_ENOMEM ? API_ENOMEM : API_EINVALID;
    info->kind = (int)g.kind;
    info->ni = g.ni;
    info->nj = g.nj;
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
    else if (!case_matrix_used(m))
        spec_error(err, CASE_MATRIX_POINTER,
                   "is the block gap's elastic faces, which only a cycle "
                   "case or a gap case of interface block has (this is a "
                   "%s gap case): remove it or change the case",
                   case_model_interface_name(m->interface));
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
