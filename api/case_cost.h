/*
 * case_cost.h: what a valid case will cost to solve, estimated before it
 * runs, so that the validator can refuse a case that would hold a worker
 * for days (case_validate() with struct case_limits).
 *
 * The estimate is in seconds of solving on the machine the constants were
 * measured on (docs/case-format.md, "Cost", says how: build/bench_cost),
 * and it is a bound of what the case may take rather than a forecast:
 * a cycle is counted over max_revolutions, a thermal gap over
 * max_iterations coupled iterations. Its parts (case_cost.c has the
 * constants):
 *   one gap solve on n cells:   t(n) = T0 + A n^P seconds, the LU part
 *                               A n^P growing faster than n;
 *   a gap analysis:             isothermal, F(n) = 4 (n / 2048)^0.3 (at
 *                               least 3) solves; thermal, max_iterations
 *                               coupled iterations of T0 + 5 A n^P each;
 *   a cycle:                    max_revolutions * 360 / step_deg steps,
 *                               each body (piston and slipper 0, or all z
 *                               of each with parts "full", and the block)
 *                               solved (4.5, 2.5, 4) (1 + step_deg / 10)
 *                               times a step, at T0 + f A n^P a solve,
 *                               f = max(1, sqrt(n / 1024)), 3.5 times f
 *                               with the energy equation.
 * Thread-safe, no allocation.
 */
#ifndef SWASHGAP_CASE_COST_H
#define SWASHGAP_CASE_COST_H

#include "case_model.h"

struct case_cost {
    double seconds;    /* the estimate */
    double solves[3];  /* gap solves (a thermal gap: coupled iterations), by
                          interface (enum case_interface) */
    double solve_s[3]; /* seconds of one of them */
    long cells[3];     /* of each grid */
    double steps;      /* a cycle: max_revolutions * steps a revolution */
    int bodies[3];     /* a cycle: bodies solved a step, by interface */
};

/* Estimates the cost of m, which case_model_parse() accepted, into *c.
 * Returns c->seconds. */
double case_cost_estimate(const struct case_model *m, struct case_cost *c);

/* One isothermal gap solve of interface on n cells, seconds. */
double case_cost_solve_s(int interface, long cells);

/* Checks m against max_s (> 0; 0 or less: no bound): returns 0, or adds
 * to err one error at "/numerics" that gives the estimate, the bound and
 * the fields to reduce, and returns -1. */
int case_cost_check(const struct case_model *m, double max_s,
                    struct api_errors *err);

#endif
