/*
 * run_cycle.c: the cycle analysis of run_case() (run_int.h): the case
 * through case_model_cycle() into cycle_run(), and its result into the
 * summary, the series and the fields of a struct run_output.
 *
 * Progress: the driver reports after every output step; each report goes
 * to the run hook as a fraction in [FRACTION_START, FRACTION_END] and a
 * stage "revolution 3, 145 deg, periodicity 0.03" (the periodicity of
 * the revolution before, from the third on), and a stop request ends the
 * run with API_ESTOPPED. Failures: the driver's message (it names the
 * part, the revolution, the shaft angle and the reason) with the code's
 * name, as API_ESOLVE "solve_failed". Such a failure keeps what the run
 * computed up to it, marked partial (run.h): the series of every step of
 * every revolution, gathered from the progress reports (the driver hands
 * each step's values to them), and a summary that names the revolutions
 * run and the error; nothing else, so that no mean is taken over a
 * motion that did not settle. A result with a number that is not finite
 * is a failure too: the output never carries what the solver did not
 * converge to.
 * Grids: the summary gives each gap's grid like the gap analysis does. A
 * cycle keeps its gaps to itself, so the three gaps are built here on the
 * same geometry and grids, before the run (a geometry a gap refuses
 * stops the run before it starts), and destroyed after the summary.
 * Output order: one series per enum cycle_series member, in its order;
 * then for every field angle of the driver, the five quantities of the
 * piston, slipper and block gaps, as the driver lists them.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "case_model.h"
#include "run_int.h"
#include "run_summary.h"
#include "solver/body.h"
#include "solver/cycle.h"
#include "solver/errors.h"

#define FRACTION_START 0.02 /* after building the machine */
#define FRACTION_END   0.95 /* before collecting the results */

static const char *const gap_names[3] = {"piston", "slipper", "block"};

/* The gap a series belongs to ("": the whole machine). */
static const char *const series_gap[CS_COUNT] = {
    [CS_Q_SK] = "piston",   [CS_Q_SK_ALL] = "piston",
    [CS_E1] = "piston",     [CS_E2] = "piston",
    [CS_E3] = "piston",     [CS_E4] = "piston",
    [CS_F_TKX] = "piston",  [CS_F_TKY] = "piston",
    [CS_M_SK] = "piston",   [CS_H_MIN_K] = "piston",
    [CS_Q_SG] = "slipper",  [CS_Q_SG_ALL] = "slipper",
    [CS_HG1] = "slipper",   [CS_HG2] = "slipper",
    [CS_HG3] = "slipper",   [CS_F_TG] = "slipper",
    [CS_M_SG] = "slipper",  [CS_F_N] = "slipper",
    [CS_F_RET] = "slipper", [CS_H_MIN_G] = "slipper",
    [CS_Q_SB] = "block",    [CS_HB1] = "block",
    [CS_HB2] = "block",     [CS_HB3] = "block",
    [CS_M_SB] = "block",    [CS_H_MIN_B] = "block",
};

static const char *gap_name(int gap)
{
    return gap >= 0 && gap < 3 ? gap_names[gap] : "";
}

/* The three gaps of the cycle, for their grids. */
struct gaps {
    struct body *body[BODY_KINDS];
};

/* Every step the driver reported: its values, and the revolution and
 * angle as one number (revolution - 1 + angle / 360). */
struct history {
    size_t n, cap;
    float *v[CS_COUNT + 1];
    int revolutions;
    int nomem;
};

struct hook {
    struct run *r;
    int stopped; /* the run hook asked to stop */
    struct history h;
};

static void history_add(struct history *h, const struct cycle_progress *p)
{
    int q;

    if (h->nomem || !p->values)
        return;
    if (h->n == h->cap) {
        size_t cap = h->cap ? 2 * h->cap : 1024;

        for (q = 0; q <= CS_COUNT; q++) {
            float *g = realloc(h->v[q], cap * sizeof(float));

            if (!g) {
                h->nomem = 1;
                return;
            }
            h->v[q] = g;
        }
        h->cap = cap;
    }
    for (q = 0; q < CS_COUNT; q++)
        h->v[q][h->n] = (float)p->values[q];
    h->v[CS_COUNT][h->n] = (float)(p->revolution - 1 + p->phi_deg / 360.0);
    h->n++;
    h->revolutions = p->revolution;
}

static void history_free(struct history *h)
{
    int q;

    for (q = 0; q <= CS_COUNT; q++)
        free(h->v[q]);
    memset(h, 0, sizeof(*h));
}

static int on_progress(void *ctx, const struct cycle_progress *p)
{
    struct hook *k = ctx;
    double f = FRACTION_START + (FRACTION_END - FRACTION_START) * p->fraction;
    char stage[96];

    if (isfinite(p->residual))
        snprintf(stage, sizeof(stage),
                 "revolution %d, %.6g deg, periodicity %.2g", p->revolution,
                 p->phi_deg, p->residual);
    else
        snprintf(stage, sizeof(stage), "revolution %d, %.6g deg", p->revolution,
                 p->phi_deg);
    history_add(&k->h, p);
    if (run__progress(k->r, f, stage) == API_OK)
        return 0;
    k->stopped = 1;
    return 1;
}

static void gaps_destroy(struct gaps *g)
{
    int k;

    for (k = 0; k < BODY_KINDS; k++)
        body_destroy(g->body[k]);
}

/* The three gaps of the cycle, for their grids. */
static int gaps_create(struct run *r, const struct cycle_machine *mc,
                       const struct cycle_numerics *nu, struct gaps *g)
{
    const int *grid[BODY_KINDS] = {nu->grid_piston, nu->grid_slipper,
                                   nu->grid_block};
    union body_geometry geo[BODY_KINDS];
    int k;

    geo[BODY_PISTON].piston = mc->piston;
    geo[BODY_SLIPPER].slipper = mc->slipper;
    geo[BODY_BLOCK].block = mc->block;
    for (k = 0; k < BODY_KINDS; k++) {
        g->body[k] = body_create(k, &geo[k], grid[k][0], grid[k][1]);
        /* a validated case has a geometry every gap accepts */
        if (!g->body[k])
            return run__fail(r->err, API_ENOMEM, "no_memory",
                             "out of memory creating the %s gap",
                             body_kind_name(k));
    }
    return API_OK;
}

static int failed(struct run *r, const struct hook *k, int code,
                  const char *msg)
{
    if (!msg[0])
        msg = solver_strerror(code);
    if (code == SOLVER_ESTOPPED) {
        if (k->stopped)
            return API_ESTOPPED; /* r->err says why */
        return run__fail(r->err, API_ESTOPPED, "stopped", "%s", msg);
    }
    if (code == SOLVER_ENOMEM)
        return run__fail(r->err, API_ENOMEM, "no_memory", "cycle: %s", msg);
    return run__fail(r->err, API_ESOLVE, "solve_failed", "cycle: %s (%s)", msg,
                     solver_errname(code));
}

/* 1 if all n values are finite. */
static int all_finite(const float *v, size_t n)
{
    size_t k;

    for (k = 0; k < n; k++)
        if (!isfinite(v[k]))
            return 0;
    return 1;
}

/* Refuses an output with a value that is not finite: checked on the
 * floats, so that a double too large for a float is caught too. */
static int check_finite(struct run *r)
{
    const struct run_output *o = r->out;
    size_t k;

    for (k = 0; k < o->n_series; k++)
        if (!all_finite(o->series[k].data, o->series[k].n))
            return run__fail(r->err, API_ESOLVE, "solve_failed",
                             "cycle: the series %s is not finite everywhere",
                             o->series[k].quantity);
    for (k = 0; k < o->n_fields; k++)
        if (!all_finite(o->fields[k].data, o->fields[k].n))
            return run__fail(r->err, API_ESOLVE, "solve_failed",
                             "cycle: the %s gap's %s at %.6g deg is not "
                             "finite everywhere",
                             o->fields[k].gap, o->fields[k].quantity,
                             o->fields[k].angle_deg);
    return API_OK;
}

/* The driver records at the end of every output step, so an angle it
 * reports is a whole number of steps (360 / step_deg is whole: case_check.c)
 * carried with the round-off of omega t: 89.99999999999623, and the last
 * step at either side of 0. A client looks a field up by its angle, so
 * the output has the exact multiple, in (0, 360]. */
static double exact_angle(const struct run *r, double phi_deg)
{
    double step = r->m->numerics.step_deg;
    double a = fmod(step * nearbyint(phi_deg / step), 360.0);

    return a <= 0.0 ? a + 360.0 : a;
}

static int copy_series(struct run *r, const struct cycle_result *res)
{
    struct run_output *o = r->out;
    size_t n = (size_t)res->n, k;
    int s;

    o->series = calloc(CS_COUNT, sizeof(*o->series));
    if (!o->series)
        return API_ENOMEM;
    o->n_series = CS_COUNT;
    for (s = 0; s < CS_COUNT; s++) {
        struct run_array *a = &o->series[s];

        snprintf(a->gap, sizeof(a->gap), "%s",
                 series_gap[s] ? series_gap[s] : "");
        snprintf(a->quantity, sizeof(a->quantity), "%s", cycle_series_name(s));
        snprintf(a->unit, sizeof(a->unit), "%s", cycle_series_unit(s));
        a->rank = 1;
        a->shape[0] = res->n;
        a->shape[1] = 1;
        a->n = n;
        a->data = malloc(n * sizeof(float));
        if (!a->data)
            return API_ENOMEM;
        for (k = 0; k < n; k++)
            a->data[k] = (float)(s == CS_PHI ? exact_angle(r, res->series[s][k])
                                             : res->series[s][k]);
    }
    return API_OK;
}

static int copy_fields(struct run *r, const struct cycle_result *res)
{
    struct run_output *o = r->out;
    size_t f;
    int q;

    if (res->n_fields == 0)
        return API_OK;
    /* each field's quantities; the deflection only where a gap has it */
    o->fields = calloc(res->n_fields * RUN_N_QUANTITIES, sizeof(*o->fields));
    if (!o->fields)
        return API_ENOMEM;
    for (f = 0; f < res->n_fields; f++) {
        const struct cycle_field *d = &res->fields[f];
        const float *src[RUN_N_QUANTITIES] = {d->p,  d->h,     d->T,
                                              d->mu, d->theta, d->w};

        for (q = 0; q < RUN_N_QUANTITIES; q++) {
            struct run_array *a = &o->fields[o->n_fields];

            if (!src[q])
                continue;
            o->n_fields++;
            if (run__field_array(a, gap_name(d->gap), q,
                                 exact_angle(r, d->phi_deg), d->ni, d->nj))
                return API_ENOMEM;
            memcpy(a->data, src[q], a->n * sizeof(float));
        }
    }
    return API_OK;
}

/* Summary, series and fields of a successful run. */
static int collect(struct run *r, const struct cycle_result *res,
                   const struct cycle_numerics *nu, const struct gaps *g)
{
    struct run_summary_cycle c;
    const char *key = NULL;
    cJSON *summary;
    int rc, k;

    if (!run_summary_cycle_finite(&res->sum, &key))
        return run__fail(r->err, API_ESOLVE, "solve_failed",
                         "cycle: the summary's %s is not a finite number", key);
    rc = run__progress(r, FRACTION_END, "collecting the results");
    if (rc)
        return rc;
    c.name = r->m->name;
    c.sum = &res->sum;
    c.nu = nu;
    for (k = 0; k < BODY_KINDS; k++)
        c.grids[k] = &body_film(g->body[k])->g;
    c.steps_per_revolution = res->n;
    c.elastic = r->m->machine.deformation.enabled;
    summary = run_summary_cycle(&c);
    if (summary)
        r->out->summary_json = cJSON_PrintUnformatted(summary);
    cJSON_Delete(summary);
    if (!r->out->summary_json || copy_series(r, res) || copy_fields(r, res))
        return API_ENOMEM;
    return check_finite(r);
}

/* What a failed run computed, as its partial output (run.h); a
 * failure to build it leaves the output empty, the error as it was. */
static void keep_partial(struct run *r, struct hook *k)
{
    struct run_output *o = r->out;
    cJSON *s = cJSON_CreateObject(), *e;
    size_t q;

    if (!s || k->h.nomem || k->h.n == 0) {
        cJSON_Delete(s);
        return;
    }
    e = cJSON_CreateObject();
    if (!cJSON_AddStringToObject(s, "name", r->m->name) ||
        !cJSON_AddStringToObject(s, "analysis", "cycle") ||
        !cJSON_AddTrueToObject(s, "partial") ||
        !cJSON_AddNumberToObject(s, "revolutions_run", k->h.revolutions) ||
        !cJSON_AddNumberToObject(s, "steps", (double)k->h.n) || !e ||
        !cJSON_AddStringToObject(e, "code", r->err->code) ||
        !cJSON_AddStringToObject(e, "message", r->err->message) ||
        !cJSON_AddItemToObject(s, "error", e)) {
        if (e && !cJSON_GetObjectItemCaseSensitive(s, "error"))
            cJSON_Delete(e);
        cJSON_Delete(s);
        return;
    }
    o->summary_json = cJSON_PrintUnformatted(s);
    cJSON_Delete(s);
    o->series = calloc(CS_COUNT + 1, sizeof(*o->series));
    if (!o->summary_json || !o->series) {
        run_output_free(o);
        return;
    }
    o->n_series = CS_COUNT + 1;
    for (q = 0; q <= CS_COUNT; q++) {
        struct run_array *a = &o->series[q];

        snprintf(a->gap, sizeof(a->gap), "%s",
                 q < CS_COUNT && series_gap[q] ? series_gap[q] : "");
        snprintf(a->quantity, sizeof(a->quantity), "%s",
                 q < CS_COUNT ? cycle_series_name((int)q) : "revolutions");
        snprintf(a->unit, sizeof(a->unit), "%s",
                 q < CS_COUNT ? cycle_series_unit((int)q) : "1");
        a->rank = 1;
        a->shape[0] = (int)k->h.n;
        a->shape[1] = 1;
        a->n = k->h.n;
        a->data = k->h.v[q];
        k->h.v[q] = NULL;
    }
    o->partial = 1;
}

int run__cycle(struct run *r)
{
    struct cycle_machine mc;
    struct cycle_operating op;
    struct cycle_numerics nu;
    struct cycle_result res;
    struct gaps g = {{NULL, NULL, NULL}};
    struct hook k;
    char msg[sizeof(r->err->message)];
    int rc, code;

    memset(&res, 0, sizeof(res));
    memset(&k, 0, sizeof(k));
    k.r = r;
    case_model_cycle(r->m, &mc, &op, &nu);
    rc = run__matrix(r, CASE_BLOCK, &mc.block_elastic);
    if (rc == API_OK)
        rc = run__matrix(r, CASE_SLIPPER, &mc.slipper_elastic);
    if (rc)
        goto out;
    rc = gaps_create(r, &mc, &nu, &g);
    if (rc)
        goto out;
    rc = run__progress(r, FRACTION_START, "starting the cycle");
    if (rc)
        goto out;
    msg[0] = '\0';
    code = cycle_run(&mc, &op, &r->fl, &nu, on_progress, &k, &res, msg,
                     sizeof(msg));
    rc = code ? failed(r, &k, code, msg) : collect(r, &res, &nu, &g);
    if (rc == API_ESOLVE && code)
        keep_partial(r, &k);
out:
    history_free(&k.h);
    cycle_result_free(&res);
    gaps_destroy(&g);
    return rc;
}
