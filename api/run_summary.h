/*
 * run_summary.h: the summary JSON of a gap analysis (docs/case-format.md,
 * "Results"): every number of the gap's result struct, keyed by the
 * struct member's name, which carries its unit; the mass and energy
 * balances; what the solve cost; and the grid, so that a client can draw
 * the fields.
 */
#ifndef SWASHGAP_RUN_SUMMARY_H
#define SWASHGAP_RUN_SUMMARY_H

#include <cjson/cJSON.h>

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
    double wall_time_s;
};

/* Builds the summary object of one gap solve. Returns it (the caller
 * deletes it) or NULL if out of memory. */
cJSON *run_summary_gap(const struct run_summary_gap *g);

#endif
