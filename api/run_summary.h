/*
 * run_summary.h: the summary JSON of a gap or a cycle analysis
 * (docs/case-format.md, "Results"): every number of the result struct,
 * keyed by the struct member's name, which carries its unit; for a gap
 * the mass and energy balances; what the run cost; and the grids, so that
 * a client can draw the fields.
 */
#ifndef SWASHGAP_RUN_SUMMARY_H
#define SWASHGAP_RUN_SUMMARY_H

#include <cjson/cJSON.h>

#include "solver/cycle.h"
#include "solver/gap.h"

struct run_summary_gap {
    const char *name;   /* the case's name */
    int interface;      /* enum case_interface */
    const void *result; /* struct piston_result, slipper_result or
                           block_result, by interface (borrowed) */
    const struct gap_summary *s;
    const struct film *film; /* its grid (borrowed) */
    int pistons;             /* the block's bores */
    int thermal;             /* the energy balance is reported */
    int elastic;             /* elastic faces: the deflection's range in
                                result, its coupling in cost */
    double wall_time_s;
};

/* Builds the summary object of one gap solve. Returns it (the caller
 * deletes it) or NULL if out of memory. */
cJSON *run_summary_gap(const struct run_summary_gap *g);

struct run_summary_cycle {
    const char *name;                /* the case's name */
    const struct cycle_summary *sum; /* borrowed */
    const struct cycle_numerics *nu; /* what it ran with (borrowed) */
    const struct grid *grids[3];     /* piston, slipper, block (borrowed) */
    int steps_per_revolution;
    int elastic; /* elastic faces: the coupled film solves in cost */
};

/* Builds the summary object of a cycle: result (every number of struct
 * cycle_summary, the flows also in l/min, the revolutions), settling
 * (the protocol, whether the last revolution passed the settled
 * criterion, and its drift and squeeze per part), cost (per
 * part where the solver counts per part) and grid. Returns it (the caller
 * deletes it) or NULL if out of memory. */
cJSON *run_summary_cycle(const struct run_summary_cycle *c);

/* Adds to schemas (components/schemas of the OpenAPI document) the
 * schemas of both summaries, from the tables that write them: GapSummary
 * and CycleSummary, and the parts they refer to (GapResultPiston, ...,
 * GapGrid, CycleCost, ...). Every number carries the unit its key names
 * in its description. Returns 0 or API_ENOMEM. */
int run_summary_schemas(cJSON *schemas);

/* 1 if every number the summary of s reports is finite; else 0 with the
 * first key that is not in *key. */
int run_summary_cycle_finite(const struct cycle_summary *s, const char **key);

#endif
