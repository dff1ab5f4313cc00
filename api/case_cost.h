/*
 * case_cost.h: what a valid case will cost to solve, estimated before it
 * runs, so that the validator can refuse a case that would hold a worker
 * for days (case_validate() with struct case_limits).
 *
 * The estimate is in seconds of solving on the machine the constants were
 * measured on (docs/case-format.md, "Cost", says how: build/bench_cost),
 * and it is a bound of what the case may take rather than a forecast:
 * a cycle is counted over max_revolutions, a thermal gap over
 * max_iterations coupled iterations. Its parts:
 *   one gap solve on n cells:   t(n) = T0 + A n^P seconds (sparse LU of a
 *                               2-D grid grows faster than n), times the
 *                               interface's factor (the slipper's orifice
 *                               and the block's lands cost more a cell);
 *   a gap analysis:             (thermal ? max_iterations * COUPLED
 *                               : ISOTHERMAL) solves;
 *   a cycle:                    max_revolutions * 360 / step_deg steps,
 *                               each body (piston and slipper 0, or all z
 *                               of each with parts "full", and the block)
 *                               solved STEP_SOLVES times a step, times
 *                               THERMAL with the energy equation.
 * Thread-safe, no allocation.
 */
#ifndef SWASHGAP_CASE_COST_H
#define SWASHGAP_CASE_COST_H

#include "case_model.h"

struct case_cost {
    double seconds;   /* the estimate */
    double solves[3]; /* gap solves, by interface (enum case_interface) */
    double solve_s[3];
    long cells[3]; /* of each grid */
    double steps;  /* a cycle: max_revolutions * steps a revolution */
    int bodies[3]; /* a cycle: bodies solved a step, by interface */
};

/* Estimates the cost of m, which case_model_parse() accepted, into *c.
 * Returns c->seconds. */
double case_cost_estimate(const struct case_model *m, struct case_cost *c);

/* One gap solve of interface on n cells, seconds. */
double case_cost_solve_s(int interface, long cells);

/* Checks m against max_s (> 0; 0 or less: no bound): returns 0, or adds
 * to err one error at "/numerics" that gives the estimate, the bound and
 * the fields to reduce, and returns -1. */
int case_cost_check(const struct case_model *m, double max_s,
                    struct api_errors *err);

#endif
