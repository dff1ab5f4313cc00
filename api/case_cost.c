/*
 * case_cost.c: the estimate of a case's solve time (see case_cost.h).
 *
 * The constants come from build/bench_cost (tests/bench/bench_cost.c),
 * which runs gap and cycle cases over a range of grids, steps and options
 * and prints measured against estimated time; docs/case-format.md keeps
 * the last calibration. They describe one core of the 2-core machine the
 * project is built on; a faster machine only makes the bound generous.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "case_cost.h"
#include "solver/gap_elastic.h"
#include "spec.h"

/* One factorisation and solve of a gap on n cells, as a gap solve does
 * it: t(n) = COST_T0_S + COST_A_S n^COST_P (the sparse LU of a 2-D grid
 * grows faster than n; the fixed part is the assembly and the integrals
 * of a small grid). The same for the three gaps, within 20 %. */
#define COST_T0_S 1.0e-3
#define COST_A_S  5.6e-9
#define COST_P    1.75

/* A gap analysis: the isothermal solve factorises about
 * COST_FACT * (n / 2048)^COST_FACT_P times (the cavitation's active set
 * takes more iterations on a finer grid), at least COST_FACT_MIN; each
 * coupled iteration of a thermal one costs COST_COUPLED times the LU
 * part (Reynolds refactored with the new viscosity, and the energy
 * equation). */
#define COST_FACT     4.0
#define COST_FACT_P   0.3
#define COST_FACT_MIN 3.0
#define COST_COUPLED  5.0

/* A cycle: gap solves of each body a step (piston, slipper, block), warm
 * started from the step before, times 1 + step_deg / COST_STEP_DEG (a
 * longer step takes more Newton iterations); each solve's LU part times
 * max(1, (n / COST_CYCLE_N0)^COST_CYCLE_P) (the active set takes more
 * iterations on a finer grid), and COST_THERMAL times more with the
 * energy equation. */
static const double cost_step_solves[3] = {4.5, 2.5, 4.0};
#define COST_STEP_DEG 10.0
#define COST_CYCLE_N0 1024.0
#define COST_CYCLE_P  0.5
#define COST_THERMAL  3.5

/* Elastic faces (machine.deformation): a gap analysis of the slipper or
 * the block is counted over the coupled solve's most film solves
 * (GAP_ELASTIC_MAX_ITER, as a thermal gap over its max_iterations); a
 * cycle's slipper and block solves cost COST_ELASTIC_CYCLE times a rigid
 * one: an upper bound (build/bench_elastic when it was set: 4.6 for the
 * block, 5.3 for the slipper; since the weak-coupling rule a block solve
 * costs 1.7 rigid ones on the gentle case, 4.1 on a steel block;
 * docs/benchmarks.md). The reference's own bronze-faced block is coupled
 * harder: 9.6 rigid solves a solve (4.9 against 0.51 ms, 2026-12-18), so
 * the factor alone does not bound it; the estimate's rigid solve does
 * the rest (1.8 ms isothermal at its 48 x 18 cells against 0.51 ms
 * measured: the elastic solve's 5.5 ms isothermal and 4.9 ms thermal
 * against 8.9 and 18.5 ms estimated). */
#define COST_ELASTIC_CYCLE 5.0

static double lu_s(long cells)
{
    return COST_A_S * pow((double)cells, COST_P);
}

double case_cost_solve_s(int interface, long cells)
{
    (void)interface;
    return COST_T0_S + lu_s(cells);
}

static long cells_of(const int g[2])
{
    return g[0] > 0 && g[1] > 0 ? (long)g[0] * g[1] : 0;
}

double case_cost_estimate(const struct case_model *m, struct case_cost *c)
{
    const struct case_numerics *n = &m->numerics;
    const int *grid[3] = {n->grid.piston, n->grid.slipper, n->grid.block};
    int k, z = m->machine.pistons;

    memset(c, 0, sizeof(*c));
    for (k = 0; k < 3; k++) {
        c->cells[k] = cells_of(grid[k]);
        c->solve_s[k] = case_cost_solve_s(k, c->cells[k]);
    }
    if (m->analysis == CASE_GAP) {
        k = m->interface;
        if (k < 0 || k > 2)
            return 0.0;
        if (n->thermal) {
            c->solves[k] = n->max_iterations;
            c->seconds = n->max_iterations *
                         (COST_T0_S + COST_COUPLED * lu_s(c->cells[k]));
        } else {
            c->solves[k] =
                fmax(COST_FACT_MIN,
                     COST_FACT * pow(c->cells[k] / 2048.0, COST_FACT_P));
            c->seconds = c->solves[k] * c->solve_s[k];
        }
        if (case_model_deforms(m, k)) {
            c->solves[k] *= GAP_ELASTIC_MAX_ITER;
            c->seconds *= GAP_ELASTIC_MAX_ITER;
        }
        return c->seconds;
    }
    c->steps = (double)n->max_revolutions * nearbyint(360.0 / n->step_deg);
    c->bodies[0] = c->bodies[1] = n->parts == CASE_FULL ? z : 1;
    c->bodies[2] = 1;
    for (k = 0; k < 3; k++) {
        double lu = lu_s(c->cells[k]) *
                    fmax(1.0, pow(c->cells[k] / COST_CYCLE_N0, COST_CYCLE_P));

        c->solve_s[k] = COST_T0_S + (n->thermal ? COST_THERMAL : 1.0) * lu;
        if (case_model_deforms(m, k))
            c->solve_s[k] *= COST_ELASTIC_CYCLE;
        c->solves[k] = c->steps * c->bodies[k] * cost_step_solves[k] *
                       (1.0 + n->step_deg / COST_STEP_DEG);
        c->seconds += c->solves[k] * c->solve_s[k];
    }
    return c->seconds;
}

/* "3.6e+04 s (10 hours)" */
static void duration(char *buf, size_t size, double s)
{
    static const struct {
        double s;
        const char *unit;
    } units[] = {{365.25 * 86400, "years"},
                 {86400, "days"},
                 {3600, "hours"},
                 {60, "minutes"}};
    char num[32];
    size_t k;

    spec_format_number(num, sizeof(num), s);
    for (k = 0; k < sizeof(units) / sizeof(units[0]); k++) {
        if (s >= 2 * units[k].s) {
            snprintf(buf, size, "%s s (%.0f %s)", num, s / units[k].s,
                     units[k].unit);
            return;
        }
    }
    snprintf(buf, size, "%s s", num);
}

static const char *const gap_name[3] = {"piston", "slipper", "block"};

/* The gap whose grid costs the cycle most. */
static int dearest(const struct case_cost *c)
{
    int k, best = 0;

    for (k = 1; k < 3; k++)
        if (c->solves[k] * c->solve_s[k] > c->solves[best] * c->solve_s[best])
            best = k;
    return best;
}

int case_cost_check(const struct case_model *m, double max_s,
                    struct api_errors *err)
{
    const struct case_numerics *n = &m->numerics;
    struct case_cost c;
    char est[64], bound[64], ptr[48];
    int k;

    if (!(max_s > 0) || case_cost_estimate(m, &c) <= max_s)
        return 0;
    duration(est, sizeof(est), c.seconds);
    duration(bound, sizeof(bound), max_s);
    if (m->analysis == CASE_GAP) {
        k = m->interface;
        snprintf(ptr, sizeof(ptr), "/numerics/grid/%s", gap_name[k]);
        if (n->thermal) {
            spec_error(err, "/numerics/max_iterations",
                       "the %s gap is estimated at %s of solving over up to "
                       "%d coupled iterations, above the bound of %s "
                       "(--max-case-seconds): reduce this or the grid",
                       gap_name[k], est, n->max_iterations, bound);
            spec_error(err, ptr,
                       "%ld cells: a coarser grid makes each iteration "
                       "cheaper",
                       c.cells[k]);
        } else {
            spec_error(err, ptr,
                       "the %s gap is estimated at %s of solving on %ld "
                       "cells, above the bound of %s (--max-case-seconds): "
                       "coarsen it",
                       gap_name[k], est, c.cells[k], bound);
        }
        return -1;
    }
    spec_error(err, "/numerics/max_revolutions",
               "the cycle is estimated at %s of solving over up to %d "
               "revolutions, above the bound of %s (--max-case-seconds): "
               "reduce this, the steps or the grids",
               est, n->max_revolutions, bound);
    spec_error(err, "/numerics/step_deg",
               "makes %.0f steps a revolution: a larger step makes fewer",
               nearbyint(360.0 / n->step_deg));
    k = dearest(&c);
    snprintf(ptr, sizeof(ptr), "/numerics/grid/%s", gap_name[k]);
    spec_error(err, ptr,
               "%ld cells, the grid that costs the most: a coarser one makes "
               "each step cheaper",
               c.cells[k]);
    if (n->parts == CASE_FULL)
        spec_error(err, "/numerics/parts",
                   "\"full\" solves all %d pistons and slippers; \"symmetric\" "
                   "solves one of each",
                   m->machine.pistons);
    return -1;
}
