/*
 * bench_cost.c: the calibration of the cost estimate (api/case_cost.h)
 * against measured solve times (a benchmark: it prints figures and never
 * fails on speed).
 *
 * Each row runs one case through run_case(), as a worker does, and sets
 * the time it took beside the estimate the validator made of it. The
 * estimate bounds a run (a cycle over max_revolutions, a thermal gap over
 * max_iterations coupled iterations); the row compares the part of it the
 * run used: the estimate times revolutions run / max_revolutions, or
 * coupled iterations / max_iterations. The cases: the three example gaps
 * on grids from their defaults to the largest allowed, isothermal and
 * thermal; the reference cycle (api/examples/reference-75cc.json) with
 * coarse steps on grids up to 16 times finer, isothermal and thermal,
 * symmetric and full. A ratio measured / estimated near 1 means the
 * constants of case_cost.c describe this machine; the docs keep the
 * last run (docs/case-format.md, "Cost"). The time measured is the
 * process's CPU time around run_case() (one thread), which other work on
 * a shared machine disturbs far less than the wall clock; the wall time
 * is printed beside it.
 *   build/bench_cost [quick]   (quick: the small grids only)
 * Single-threaded: one core's figures.
 */
#include <math.h>
#include <stdio.h>
#include <time.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "api/case_cost.h"
#include "api/case_model.h"
#include "api/run.h"
#include "tests/unit/testrepo.h"

/* Sets the member at path ("numerics/grid/piston") of root to the JSON
 * value text, creating objects on the way. */
static void set(cJSON *root, const char *path, const char *value)
{
    char buf[128], *p = buf, *slash;
    cJSON *o = root, *next;

    snprintf(buf, sizeof(buf), "%s", path);
    while ((slash = strchr(p, '/')) != NULL) {
        *slash = '\0';
        next = cJSON_GetObjectItemCaseSensitive(o, p);
        if (!next)
            next = cJSON_AddObjectToObject(o, p);
        o = next;
        p = slash + 1;
    }
    cJSON_DeleteItemFromObjectCaseSensitive(o, p);
    cJSON_AddItemToObject(o, p, cJSON_Parse(value));
}

static double num(const cJSON *o, const char *a, const char *b)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, a);

    v = b ? cJSON_GetObjectItemCaseSensitive(v, b) : v;
    return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

static double cpu_s(void)
{
    struct timespec ts;

    if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts))
        return 0.0;
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

struct total {
    double log_sum;
    int n;
    double lo, hi;
};

/* Runs text; prints one row. */
static void row(const char *label, const char *text, struct total *t)
{
    struct case_model m;
    struct case_cost c;
    struct api_errors e;
    struct run_output out;
    struct run_error err;
    cJSON *sum;
    double est, wall, used, ratio, cpu;
    char what[96];
    int rc;

    if (case_model_parse(text, strlen(text), &m, &e) != API_OK) {
        printf("%-32s invalid: %s: %s\n", label, e.n ? e.e[0].pointer : "",
               e.n ? e.e[0].detail : e.detail);
        return;
    }
    est = case_cost_estimate(&m, &c);
    cpu = cpu_s();
    rc = run_case(text, strlen(text), NULL, &out, &err);
    cpu = cpu_s() - cpu;
    if (rc != API_OK) {
        printf("%-32s failed: %s\n", label, err.message);
        return;
    }
    sum = cJSON_Parse(out.summary_json);
    if (m.analysis == CASE_GAP) {
        wall = num(sum, "cost", "wall_time_s");
        used = m.numerics.thermal ? num(sum, "cost", "coupled_iterations") /
                                        m.numerics.max_iterations
                                  : 1.0;
        snprintf(what, sizeof(what), "%.0f it, %.0f fact",
                 num(sum, "cost", "coupled_iterations"),
                 num(sum, "cost", "factorizations"));
    } else {
        wall = num(sum, "cost", "wall_total_s");
        const cJSON *g = cJSON_GetObjectItemCaseSensitive(
            cJSON_GetObjectItemCaseSensitive(sum, "cost"), "gap_solves");
        double steps = num(sum, "cost", "steps");

        used = num(sum, "result", "revolutions") / m.numerics.max_revolutions;
        snprintf(
            what, sizeof(what), "%.0f rev, %.2f/%.2f/%.2f a step",
            num(sum, "result", "revolutions"), num(g, "piston", NULL) / steps,
            num(g, "slipper", NULL) / steps, num(g, "block", NULL) / steps);
    }
    ratio = cpu / (est * used);
    printf("%-32s %9.3g %9.3g %9.3g %9.3g %6.2f  %s\n", label, est, est * used,
           cpu, wall, ratio, what);
    fflush(stdout);
    t->log_sum += log(ratio);
    t->n++;
    t->lo = t->n == 1 ? ratio : fmin(t->lo, ratio);
    t->hi = t->n == 1 ? ratio : fmax(t->hi, ratio);
    cJSON_Delete(sum);
    run_output_free(&out);
}

static char *read_example(const char *name)
{
    char rel[128], path[4096], *text;

    snprintf(rel, sizeof(rel), "api/examples/%s", name);
    if (test_repo_path(path, sizeof(path), rel) != 0)
        return NULL;
    text = test_read_file(path, NULL);
    if (!text)
        fprintf(stderr, "bench_cost: cannot read %s\n", path);
    return text;
}

static void gaps(int quick, struct total *t)
{
    static const char *const file[3] = {"gap-piston.json", "gap-slipper.json",
                                        "gap-block.json"};
    static const char *const name[3] = {"piston", "slipper", "block"};
    static const char *const grids[] = {"[32, 16]", "[64, 32]", "[128, 64]",
                                        "[256, 128]", "[512, 256]"};
    int k, g, thermal, n;

    for (k = 0; k < 3; k++) {
        char *base = read_example(file[k]);

        if (!base)
            continue;
        for (thermal = 0; thermal < 2; thermal++) {
            /* the largest grid takes a minute a solve: once, isothermal,
             * for the piston */
            n = quick ? 3 : k == 0 && !thermal ? 5 : 4;
            for (g = k == 2 ? 1 : 0; g < n; g++) {
                cJSON *c = cJSON_Parse(base);
                char path[64], label[80], *text;

                snprintf(path, sizeof(path), "numerics/grid/%s", name[k]);
                set(c, path, grids[g]);
                set(c, "numerics/thermal", thermal ? "true" : "false");
                set(c, "numerics/walls", "\"isothermal\"");
                text = cJSON_PrintUnformatted(c);
                snprintf(label, sizeof(label), "%s %s%s", name[k], grids[g],
                         thermal ? " thermal" : "");
                row(label, text, t);
                free(text);
                cJSON_Delete(c);
            }
        }
        free(base);
    }
}

#define S "\"symmetric\""

static void cycles(int quick, struct total *t)
{
    static const struct {
        const char *label, *grid, *step, *thermal, *parts;
    } runs[] = {
        {"cycle 2 deg", NULL, "2", "true", S},
        {"cycle 2 deg isothermal", NULL, "2", "false", S},
        {"cycle 1 deg", NULL, "1", "true", S},
        {"cycle 2 deg grids x4",
         "{\"piston\": [64, 32], \"slipper\": "
         "[64, 32], \"block\": [96, 36]}",
         "2", "true", S},
        {"cycle 5 deg full", NULL, "5", "true", "\"full\""},
        {"cycle 10 deg grids x16",
         "{\"piston\": [128, 64], \"slipper\": "
         "[128, 64], \"block\": [192, 72]}",
         "10", "false", S},
    };
    char *base = read_example("reference-75cc.json");
    size_t k, n = quick ? 2 : sizeof(runs) / sizeof(runs[0]);

    if (!base)
        return;
    for (k = 0; k < n; k++) {
        cJSON *c = cJSON_Parse(base);
        char *text;

        if (runs[k].grid)
            set(c, "numerics/grid", runs[k].grid);
        set(c, "numerics/step_deg", runs[k].step);
        set(c, "numerics/thermal", runs[k].thermal);
        set(c, "numerics/parts", runs[k].parts);
        /* any periodicity settles: the revolutions run are the fewest the
         * driver allows (docs/case-format.md), whatever the physics */
        set(c, "numerics/periodic_tolerance", "1");
        set(c, "numerics/revolutions", "2");
        set(c, "numerics/max_revolutions", "6");
        set(c, "numerics/fields_every_deg", "0");
        text = cJSON_PrintUnformatted(c);
        row(runs[k].label, text, t);
        free(text);
        cJSON_Delete(c);
    }
    free(base);
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && !strcmp(argv[1], "quick");
    struct total t = {0};

    printf("%-32s %9s %9s %9s %9s %6s\n", "case", "bound s", "est. s", "cpu s",
           "wall s", "ratio");
    gaps(quick, &t);
    cycles(quick, &t);
    if (t.n)
        printf("measured / estimated over %d runs: geometric mean %.2f, "
               "range %.2f to %.2f\n",
               t.n, exp(t.log_sum / t.n), t.lo, t.hi);
    return 0;
}
