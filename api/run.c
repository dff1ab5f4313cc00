/*
 * run.c: run_case(), the gap analysis, the field arrays both analyses
 * return, and the whole output as one JSON document (see run.h).
 *
 * The canonical case is parsed again (never trusted, never re-parsed by
 * hand: case_model.h gives the solver's structs) and its analysis run: a
 * cycle by run_cycle.c; a gap here: the named gap is built on the case's
 * grid, solved once, and its result encoded by run_summary.c; its fields
 * are copied out as floats, [nj, ni] row-major, before the gap is
 * destroyed. A solver failure is reported with the gap's own reason and
 * no numbers at all.
 *
 * Ownership: everything in a struct run_output belongs to it and is freed
 * by run_output_free(); summary_json comes from cJSON's allocator.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cjson/cJSON.h>

#include "case_matrix.h"
#include "case_model.h"
#include "run.h"
#include "run_int.h"
#include "run_summary.h"
#include "solver/body.h"
#include "solver/errors.h"

const char *const run__quantity[RUN_N_QUANTITIES] = {
    "pressure", "film", "temperature", "viscosity", "theta", "deflection"};
const char *const run__unit[RUN_N_QUANTITIES] = {"Pa",   "m", "degC",
                                                 "Pa s", "1", "m"};

int run__fail(struct run_error *e, int rc, const char *code, const char *fmt,
              ...)
{
    va_list ap;

    e->code = code;
    va_start(ap, fmt);
    vsnprintf(e->message, sizeof(e->message), fmt, ap);
    va_end(ap);
    return rc;
}

double run__now_s(void)
{
    struct timespec ts;

    if (clock_gettime(CLOCK_MONOTONIC, &ts))
        return 0.0;
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int run__progress(struct run *r, double fraction, const char *stage)
{
    if (!r->h || !r->h->progress)
        return API_OK;
    if (r->h->progress(r->h->ctx, fraction, stage))
        return run__fail(r->err, API_ESTOPPED, "stopped",
                         "stopped on request (%s)", stage);
    return API_OK;
}

/* ---- fields -------------------------------------------------------------- */

int run__field_array(struct run_array *a, const char *gap, int q,
                     double angle_deg, int ni, int nj)
{
    snprintf(a->gap, sizeof(a->gap), "%s", gap);
    snprintf(a->quantity, sizeof(a->quantity), "%s", run__quantity[q]);
    snprintf(a->unit, sizeof(a->unit), "%s", run__unit[q]);
    a->angle_deg = angle_deg;
    a->rank = 2;
    a->shape[0] = nj;
    a->shape[1] = ni;
    a->n = (size_t)ni * (size_t)nj;
    a->data = malloc(a->n * sizeof(float));
    return a->data ? API_OK : API_ENOMEM;
}

/* The film's fields and, for elastic faces, the deflection w. */
static int copy_fields(struct run *r, const char *gap, const struct film *f,
                       const double *w)
{
    const double *src[RUN_N_QUANTITIES] = {f->p,  f->h,     f->T,
                                           f->mu, f->theta, w};
    size_t c;
    int q, n = w ? RUN_N_QUANTITIES : RUN_N_QUANTITIES - 1;

    r->out->fields = calloc((size_t)n, sizeof(struct run_array));
    if (!r->out->fields)
        return API_ENOMEM;
    r->out->n_fields = (size_t)n;
    for (q = 0; q < n; q++) {
        struct run_array *a = &r->out->fields[q];

        if (run__field_array(a, gap, q, 0.0, f->g.ni, f->g.nj))
            return API_ENOMEM;
        for (c = 0; c < a->n; c++)
            a->data[c] = (float)src[q][c];
    }
    return API_OK;
}

/* ---- one gap ------------------------------------------------------------- */

/* Everything after a successful solve, while the gap (and its film) lives. */
static int finish(struct run *r, int interface, const void *res,
                  const struct gap_summary *s, const struct film *f,
                  const double *w)
{
    struct run_summary_gap g;
    cJSON *summary;
    int rc;

    g.wall_time_s = run__now_s() - r->t0_s;
    rc = run__progress(r, 0.9, "collecting the results");
    if (rc)
        return rc;
    g.name = r->m->name;
    g.interface = interface;
    g.result = res;
    g.s = s;
    g.film = f;
    g.pistons = r->m->machine.pistons;
    g.thermal = r->m->numerics.thermal;
    g.elastic = w != NULL;
    summary = run_summary_gap(&g);
    if (summary)
        r->out->summary_json = cJSON_PrintUnformatted(summary);
    cJSON_Delete(summary);
    if (!r->out->summary_json)
        return API_ENOMEM;
    return copy_fields(r, case_model_interface_name(interface), f, w);
}

static int solve_failed(struct run *r, const char *gap, int code,
                        const char *why)
{
    if (!why || !why[0])
        why = solver_strerror(code);
    if (code == SOLVER_ENOMEM)
        return run__fail(r->err, API_ENOMEM, "no_memory",
                         "out of memory solving the %s gap", gap);
    if (!strncmp(why, gap, strlen(gap)))
        return run__fail(r->err, API_ESOLVE, "solve_failed", "%s (%s)", why,
                         solver_errname(code));
    return run__fail(r->err, API_ESOLVE, "solve_failed", "%s gap: %s (%s)", gap,
                     why, solver_errname(code));
}

/* A gap create returns NULL for a geometry it rejects or when out of
 * memory; a validated case has a geometry every gap accepts. */
static int not_created(struct run *r, const char *gap, int ni, int nj)
{
    return run__fail(r->err, API_ENOMEM, "no_memory",
                     "out of memory creating the %s gap on %d x %d cells", gap,
                     ni, nj);
}

int run__matrix(struct run *r, int itf, struct gap_elastic_options *o)
{
    const struct run_hooks *h = r->h;
    const char *ptr = case_matrix_pointer(itf);
    const void *data = NULL;
    struct api_errors *ae;
    size_t len = 0;
    int rc;

    if (!case_matrix_used(r->m, itf))
        return API_OK;
    if (h) {
        data = itf == CASE_SLIPPER ? h->slipper_matrix : h->block_matrix;
        len = itf == CASE_SLIPPER ? h->slipper_matrix_bytes
                                  : h->block_matrix_bytes;
    }
    if (!data)
        return run__fail(r->err, API_EINVALID, "bad_case",
                         "%s: influence matrix %s was not given to the run",
                         ptr, case_matrix_sha256(r->m, itf));
    ae = malloc(sizeof(*ae));
    if (!ae)
        return run__fail(r->err, API_ENOMEM, "no_memory", "out of memory");
    rc = case_matrix_check_case(r->m, itf, data, len, ae);
    if (rc == API_EINVALID)
        run__fail(r->err, rc, "bad_case", "%s: %s", ae->e[0].pointer,
                  ae->e[0].detail);
    else if (rc != API_OK)
        run__fail(r->err, rc, "no_memory", "out of memory checking %s", ptr);
    free(ae);
    if (rc == API_OK) {
        o->matrix = data;
        o->matrix_bytes = len;
    }
    return rc;
}

/* The named gap as a body (solver/body.h), its geometry and prescribed
 * state from the case. */
static int run_gap(struct run *r)
{
    int itf = r->m->interface, ni, nj, rc;
    const char *name = case_model_interface_name(itf);
    union body_geometry geo;
    union body_state st;
    struct gap_elastic_options eo;
    enum body_kind kind;
    struct body *b;
    char stage[40];

    case_model_grid(r->m, itf, &ni, &nj);
    switch (itf) {
    case CASE_PISTON:
        kind = BODY_PISTON;
        case_model_piston(r->m, &geo.piston, &st.piston);
        break;
    case CASE_SLIPPER:
        kind = BODY_SLIPPER;
        case_model_slipper(r->m, &geo.slipper, &st.slipper);
        break;
    default:
        kind = BODY_BLOCK;
        case_model_block(r->m, &geo.block, &st.block);
        break;
    }
    b = body_create(kind, &geo, ni, nj);
    if (!b)
        return not_created(r, name, ni, nj);
    b->st = st;
    if (case_model_elastic(r->m, itf, &eo)) {
        rc = run__matrix(r, itf, &eo);
        if (rc != API_OK) {
            body_destroy(b);
            return rc;
        }
        rc = body_set_elastic(b, &eo);
        if (rc) {
            rc = solve_failed(r, name, rc, body_errmsg(b));
            body_destroy(b);
            return rc;
        }
    }
    snprintf(stage, sizeof(stage), "%s gap: solving", name);
    rc = run__progress(r, 0.1, stage);
    if (rc == API_OK) {
        rc = body_solve(b, &r->fl, &r->o);
        if (rc)
            rc = solve_failed(r, name, rc, body_errmsg(b));
        else
            rc = finish(r, itf, &b->res, body_summary(b), body_film(b),
                        body_deflection(b));
    }
    body_destroy(b);
    return rc;
}

/* ---- run_case ------------------------------------------------------------ */

static int invalid(struct run_error *e, int rc, const struct api_errors *ae)
{
    int more = ae->n - 1 + (ae->truncated ? 1 : 0);

    if (rc == API_ENOMEM)
        return run__fail(e, rc, "no_memory", "out of memory reading the case");
    if (ae->syntax)
        return run__fail(e, API_EINVALID, "bad_case",
                         "the case is not JSON: line %d, column %d: %s",
                         ae->line, ae->column, ae->detail);
    if (ae->n == 0)
        return run__fail(e, API_EINVALID, "bad_case", "the case is not valid");
    return run__fail(e, API_EINVALID, "bad_case", "%s: %s%s", ae->e[0].pointer,
                     ae->e[0].detail,
                     more > 0
                         ? (more > 1 || ae->truncated ? " (and more errors)"
                                                      : " (and 1 more error)")
                         : "");
}

int run_case(const char *json, size_t len, const struct run_hooks *h,
             struct run_output *out, struct run_error *err)
{
    struct api_errors *ae = malloc(sizeof(*ae));
    struct case_model *m = malloc(sizeof(*m));
    struct run r;
    int rc;

    memset(out, 0, sizeof(*out));
    memset(err, 0, sizeof(*err));
    err->code = "";
    if (!ae || !m) {
        rc = run__fail(err, API_ENOMEM, "no_memory", "out of memory");
        goto out;
    }
    memset(&r, 0, sizeof(r));
    r.h = h;
    r.err = err;
    r.out = out;
    r.m = m;
    r.t0_s = run__now_s();
    rc = case_model_parse(json, len, m, ae);
    if (rc) {
        rc = invalid(err, rc, ae);
        goto out;
    }
    rc = run__progress(&r, 0.0,
                       m->analysis == CASE_CYCLE ? "building the machine"
                                                 : "building the gap");
    if (rc)
        goto out;
    case_model_fluid(m, &r.fl);
    case_model_film_options(m, &r.o);
    rc = m->analysis == CASE_CYCLE ? run__cycle(&r) : run_gap(&r);
    if (rc == API_ENOMEM && !err->code[0])
        run__fail(err, rc, "no_memory", "out of memory collecting the results");
    /* The run is complete: a stop request now changes nothing. */
    if (rc == API_OK && h && h->progress)
        h->progress(h->ctx, 1.0, "done");
out:
    if (rc && !(rc == API_ESOLVE && out->partial))
        run_output_free(out);
    free(ae);
    free(m);
    return rc;
}

void run_output_free(struct run_output *o)
{
    size_t k;

    if (!o)
        return;
    cJSON_free(o->summary_json);
    for (k = 0; k < o->n_series && o->series; k++)
        free(o->series[k].data);
    for (k = 0; k < o->n_fields && o->fields; k++)
        free(o->fields[k].data);
    free(o->series);
    free(o->fields);
    memset(o, 0, sizeof(*o));
}

/* ---- the whole output as JSON -------------------------------------------- */

/* The values as one JSON array text, 9 significant digits (a float
 * round-trips), null for a value that is not finite. */
static cJSON *data_json(const struct run_array *a)
{
    size_t cap = a->n * 18 + 3, used = 0, k;
    char *buf = malloc(cap);
    cJSON *raw;

    if (!buf)
        return NULL;
    buf[used++] = '[';
    for (k = 0; k < a->n; k++) {
        if (k)
            buf[used++] = ',';
        if (isfinite(a->data[k]))
            used += (size_t)snprintf(buf + used, cap - used, "%.9g",
                                     (double)a->data[k]);
        else
            used += (size_t)snprintf(buf + used, cap - used, "null");
    }
    buf[used++] = ']';
    buf[used] = '\0';
    raw = cJSON_CreateRaw(buf);
    free(buf);
    return raw;
}

/* Adds item to obj under key, or deletes it; 0 or -1. */
static int put(cJSON *obj, const char *key, cJSON *item)
{
    if (item && cJSON_AddItemToObject(obj, key, item))
        return 0;
    cJSON_Delete(item);
    return -1;
}

static cJSON *array_json(const struct run_array *a)
{
    cJSON *o = cJSON_CreateObject();
    int shape[2] = {a->shape[0], a->shape[1]};

    if (!o || !cJSON_AddStringToObject(o, "gap", a->gap) ||
        !cJSON_AddStringToObject(o, "quantity", a->quantity) ||
        !cJSON_AddStringToObject(o, "unit", a->unit) ||
        !cJSON_AddNumberToObject(o, "angle_deg", a->angle_deg) ||
        put(o, "shape", cJSON_CreateIntArray(shape, a->rank == 2 ? 2 : 1)) ||
        put(o, "data", data_json(a))) {
        cJSON_Delete(o);
        return NULL;
    }
    return o;
}

static int add_arrays(cJSON *root, const char *key, const struct run_array *a,
                      size_t n)
{
    cJSON *list = cJSON_CreateArray();
    size_t k;

    if (put(root, key, list))
        return API_ENOMEM;
    for (k = 0; k < n; k++) {
        cJSON *item = array_json(&a[k]);

        if (!item || !cJSON_AddItemToArray(list, item)) {
            cJSON_Delete(item);
            return API_ENOMEM;
        }
    }
    return API_OK;
}

char *run_output_json(const struct run_output *o, int with_arrays)
{
    cJSON *root =
        o->summary_json ? cJSON_Parse(o->summary_json) : cJSON_CreateObject();
    char *text = NULL;

    if (!root)
        return NULL;
    if (with_arrays && (add_arrays(root, "series", o->series, o->n_series) ||
                        add_arrays(root, "fields", o->fields, o->n_fields)))
        goto out;
    text = cJSON_PrintUnformatted(root);
out:
    cJSON_Delete(root);
    return text;
}
