/*
 * case_matrix.c: the checks of the finite-element influence matrices of
 * the block gap and the slipper gap (see case_matrix.h). Every rule on
 * the file is the solver's: the grid its header claims
 * (deflection_matrix_grid()), its coefficients, its extra loads and the
 * grid's match (deflection_load_matrix() through the gap's
 * set_elastic), whose messages are passed on as they are. One table row
 * per part holds what differs: the field, its pointer, the gap's name.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "case_matrix.h"
#include "case_model.h"
#include "solver/body.h"
#include "solver/deflection.h"
#include "solver/errors.h"
#include "solver/gap_elastic.h"
#include "solver/grid.h"
#include "spec.h"

/* What differs between the parts. */
struct part {
    int itf;             /* CASE_BLOCK, CASE_SLIPPER */
    const char *key;     /* the field in machine/deformation */
    const char *pointer; /* its JSON pointer */
    /* the check against the case's gap refused the file: what it is
     * not, and what the gap's file has besides the grid */
    const char *not_fit, *also;
};

static const struct part parts[CASE_MATRIX_PARTS] = {
    {CASE_BLOCK, "block_matrix_sha256", CASE_MATRIX_POINTER,
     "is not this case's block grid", ""},
    {CASE_SLIPPER, "slipper_matrix_sha256", CASE_SLIPPER_MATRIX_POINTER,
     "is not for this case's slipper gap", ", with the pocket's column"},
};

static const struct part *part_of(int itf)
{
    return itf == CASE_SLIPPER ? &parts[1] : &parts[0];
}

int case_matrix_part(int k)
{
    return parts[k].itf;
}

const char *case_matrix_pointer(int itf)
{
    return part_of(itf)->pointer;
}

const char *case_matrix_sha256(const struct case_model *m, int itf)
{
    const struct case_deformation *d = &m->machine.deformation;

    if (itf == CASE_SLIPPER)
        return d->has_slipper_matrix_sha256 ? d->slipper_matrix_sha256 : NULL;
    return d->has_block_matrix_sha256 ? d->block_matrix_sha256 : NULL;
}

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
        cJSON_AddNumberToObject(o, "extra_loads", info->n_extra) &&
        cJSON_AddStringToObject(o, "href", href))
        out = cJSON_PrintUnformatted(o);
    cJSON_Delete(o);
    return out;
}

/* The header's grid into g and *info: API_OK (grid_free() g),
 * API_EINVALID with the reason in msg, or API_ENOMEM. */
static int read_header(const void *buf, size_t len, struct grid *g,
                       struct case_matrix_info *info, char *msg, size_t cap)
{
    int rc;

    msg[0] = '\0';
    memset(info, 0, sizeof(*info));
    rc = deflection_matrix_grid(buf, len, g, &info->n_extra, msg, cap);
    if (rc)
        return rc == SOLVER_ENOMEM ? API_ENOMEM : API_EINVALID;
    info->kind = (int)g->kind;
    info->ni = g->ni;
    info->nj = g->nj;
    return API_OK;
}

int case_matrix_describe(const void *buf, size_t len,
                         struct case_matrix_info *info, char *msg, size_t cap)
{
    struct grid g;
    int rc = read_header(buf, len, &g, info, msg, cap);

    if (rc == API_OK)
        grid_free(&g);
    return rc;
}

int case_matrix_check_file(const void *buf, size_t len,
                           struct case_matrix_info *info, char *msg, size_t cap)
{
    struct deflection *d;
    struct grid g;
    int rc;

    rc = read_header(buf, len, &g, info, msg, cap);
    if (rc)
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

static void check_field(const struct case_model *m, int itf,
                        struct api_errors *err)
{
    const char *hex = case_matrix_sha256(m, itf);
    const char *ptr = case_matrix_pointer(itf),
               *gap = case_model_interface_name(itf);

    /* an empty value failed its length already */
    if (!hex || !hex[0])
        return;
    if (!is_lower_hex(hex))
        spec_error(err, ptr,
                   "must be 64 lowercase hexadecimal digits (the SHA-256 "
                   "of the matrix file, as sha256sum prints it)");
    if (m->machine.deformation.enabled == 0)
        spec_error(err, ptr,
                   "needs /machine/deformation/enabled true: the matrix "
                   "is the %s gap's elastic faces",
                   gap);
    else if (!case_model_deforms(m, itf))
        spec_error(err, ptr,
                   "is the %s gap's elastic faces, which "
                   "/machine/deformation/gaps leaves rigid: make it "
                   "\"both\" or \"%s\", or remove the matrix",
                   gap, gap);
    else if (!case_matrix_used(m, itf))
        spec_error(err, ptr,
                   "is the %s gap's elastic faces, which only a cycle "
                   "case or a gap case of interface %s has (this is a "
                   "%s gap case): remove it or change the case",
                   gap, gap, case_model_interface_name(m->interface));
}

void case_matrix_check_field(const struct case_model *m, struct api_errors *err)
{
    int k;

    for (k = 0; k < CASE_MATRIX_PARTS; k++)
        check_field(m, parts[k].itf, err);
}

/* Whether m solves the gap of part itf: a cycle, or a gap case of it. */
static int has_gap(const struct case_model *m, int itf)
{
    return m->analysis == CASE_CYCLE ||
           (m->analysis == CASE_GAP && m->interface == itf);
}

int case_matrix_used(const struct case_model *m, int itf)
{
    return case_model_deforms(m, itf) && case_matrix_sha256(m, itf) &&
           has_gap(m, itf);
}

static void one_error(struct api_errors *err, int itf, const char *detail)
{
    memset(err, 0, sizeof(*err));
    spec_error(err, case_matrix_pointer(itf), "%s", detail);
}

/* The body of part itf (CASE_BLOCK, CASE_SLIPPER) of m on its grid (*ni
 * x *nj cells), its faces made elastic by m's moduli or, if matrix, by
 * that file (*rc the solver's code of that); NULL only if out of memory:
 * a validated case's geometry is accepted. */
static struct body *part_body(const struct case_model *m, int itf,
                              const void *matrix, size_t len, int *ni, int *nj,
                              int *rc)
{
    struct gap_elastic_options eo;
    union body_geometry geo;
    union body_state st;
    struct body *b;

    if (itf == CASE_SLIPPER)
        case_model_slipper(m, &geo.slipper, &st.slipper);
    else
        case_model_block(m, &geo.block, &st.block);
    case_model_grid(m, itf, ni, nj);
    b = body_create(itf == CASE_SLIPPER ? BODY_SLIPPER : BODY_BLOCK, &geo, *ni,
                    *nj);
    if (!b)
        return NULL;
    case_model_elastic(m, itf, &eo);
    eo.matrix = matrix;
    eo.matrix_bytes = len;
    *rc = body_set_elastic(b, &eo);
    return b;
}

int case_matrix_check_case(const struct case_model *m, int itf, const void *buf,
                           size_t len, struct api_errors *err)
{
    char detail[sizeof(err->e[0].detail)];
    int ni, nj, rc;
    struct body *b = part_body(m, itf, buf, len, &ni, &nj, &rc);

    if (!b)
        return API_ENOMEM;
    if (rc == SOLVER_ENOMEM) {
        rc = API_ENOMEM;
    } else if (rc) {
        snprintf(detail, sizeof(detail), "%s (%d x %d cells, polar%s): %s",
                 part_of(itf)->not_fit, ni, nj, part_of(itf)->also,
                 body_errmsg(b));
        one_error(err, itf, detail);
        rc = API_EINVALID;
    }
    body_destroy(b);
    return rc;
}

static int resolve(const struct case_model *m, int itf,
                   const struct case_limits *lim, struct api_errors *err)
{
    const char *hex = case_matrix_sha256(m, itf);
    const void *data = NULL;
    char why[sizeof(err->e[0].detail)] = "";
    size_t len = 0;
    int rc;

    if (!hex)
        return API_OK;
    rc = lim->matrix(lim->matrix_ctx, hex, &data, &len, why, sizeof(why));
    if (rc == CASE_MATRIX_UNKNOWN) {
        one_error(err, itf,
                  why[0] ? why
                         : "names no stored influence matrix (upload "
                           "the file first: PUT "
                           "/v1/influence-matrices/{sha256})");
        return API_EINVALID;
    }
    if (rc != CASE_MATRIX_FOUND)
        return rc;
    return case_matrix_used(m, itf)
               ? case_matrix_check_case(m, itf, data, len, err)
               : API_OK;
}

int case_matrix_resolve(const struct case_model *m,
                        const struct case_limits *lim, struct api_errors *err)
{
    int k, rc = API_OK;

    if (!lim || !lim->matrix)
        return API_OK;
    for (k = 0; k < CASE_MATRIX_PARTS && rc == API_OK; k++)
        rc = resolve(m, parts[k].itf, lim, err);
    return rc;
}

int case_matrix_named(const char *json, size_t len, int itf, char *hex,
                      size_t cap)
{
    cJSON *doc = cJSON_ParseWithLength(json, len), *v;
    int named;

    v = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(
            cJSON_GetObjectItemCaseSensitive(doc, "machine"), "deformation"),
        part_of(itf)->key);
    named = cJSON_IsString(v) && strlen(v->valuestring) == CASE_SHA256_HEX &&
            cap > CASE_SHA256_HEX;
    if (named)
        snprintf(hex, cap, "%s", v->valuestring);
    cJSON_Delete(doc);
    return named;
}

int case_matrix_halfspace(const struct case_model *m, int itf,
                          unsigned char **out, size_t *len,
                          struct api_errors *err)
{
    struct gap_elastic_options eo;
    struct gap_elastic *el;
    struct body *b;
    int ni, nj, rc = API_ENOMEM, built;

    *out = NULL;
    *len = 0;
    memset(err, 0, sizeof(*err));
    if (!has_gap(m, itf)) {
        spec_error(err, "/interface",
                   "this %s gap case has no %s gap: a cycle case or a gap "
                   "case of interface %s has",
                   case_model_interface_name(m->interface),
                   case_model_interface_name(itf),
                   case_model_interface_name(itf));
        return API_EINVALID;
    }
    if (!case_model_elastic(m, itf, &eo)) {
        if (m->machine.deformation.enabled)
            spec_error(err, "/machine/deformation/gaps",
                       "leaves the %s gap rigid: it has no half-space to "
                       "write",
                       case_model_interface_name(itf));
        else
            spec_error(err, "/machine/deformation/enabled",
                       "must be true: the half-space is that of the faces' "
                       "moduli in machine/deformation");
        return API_EINVALID;
    }
    /* the built-in faces, whatever matrix the case names; a validated
     * case's moduli are accepted, so what fails here is memory */
    b = part_body(m, itf, NULL, 0, &ni, &nj, &built);
    el = b && built == SOLVER_OK ? body_elastic(b) : NULL;
    if (el) {
        *len = deflection_matrix_bytes(ni, nj, deflection_extra_loads(el->d));
        *out = *len ? malloc(*len) : NULL;
        if (*out && deflection_write_matrix(el->d, *out, *len) == SOLVER_OK) {
            rc = API_OK;
        } else {
            free(*out);
            *out = NULL;
            *len = 0;
        }
    }
    body_destroy(b);
    return rc;
}
