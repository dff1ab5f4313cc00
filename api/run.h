/*
 * run.h: running a validated case through the solver and collecting what
 * it produced.
 *
 * run_case() takes a canonical case (case_validate()), runs the analysis
 * it names and returns the summary as JSON text plus the numeric arrays:
 * series over shaft angle (rank 1) and fields over a gap's grid (rank 2).
 * Progress and cancellation go through one hook, so the solver needs no
 * threads, signals or I/O. Thread-safe: a run keeps all its state in its
 * own handles.
 */
#ifndef SWASHGAP_RUN_H
#define SWASHGAP_RUN_H

#include <stddef.h>

#include "case.h"

/* What the caller gives a run besides the case. */
struct run_hooks {
    /* Called now and then with the fraction done (0..1) and a short stage
     * text ("revolution 2, 145 deg"); returns nonzero to stop the run,
     * which then ends with API_ESTOPPED. May be NULL. */
    int (*progress)(void *ctx, double fraction, const char *stage);
    void *ctx;
    /* The influence matrix files the case names
     * (machine/deformation/block_matrix_sha256, slipper_matrix_sha256),
     * borrowed for the call; the caller has checked that their SHA-256
     * are the case's (api/ does not hash). NULL: a case that names one
     * fails with "bad_case". */
    const void *block_matrix;
    size_t block_matrix_bytes;
    const void *slipper_matrix;
    size_t slipper_matrix_bytes;
};

struct run_array {
    char gap[16];      /* "piston", "slipper", "block"; "" for series
                          of the whole machine */
    char quantity[48]; /* fields: "pressure", "film", "temperature",
                          "viscosity", "theta"; series: its name */
    char unit[16];     /* "Pa", "m", "degC", "Pa s", "1", ... */
    double angle_deg;  /* fields: shaft angle they belong to (0 for a
                          gap analysis) */
    int rank;          /* 1: series, 2: field */
    int shape[2];      /* rank 2: [nj, ni] = [across, around]; rank 1:
                          [n, 1] */
    size_t n;          /* number of values */
    float *data;       /* n values, row-major (around varies fastest) */
};

struct run_output {
    int partial;        /* 1: what a failed cycle computed up to its
                           failure (run_case() returned API_ESOLVE) */
    char *summary_json; /* JSON object: results, balances, cost, grids;
                           partial: {"partial": true, "revolutions_run",
                           "error", ...} */
    struct run_array *series;
    size_t n_series;
    struct run_array *fields;
    size_t n_fields;
};

struct run_error {
    const char *code;   /* "bad_case", "solve_failed", "stopped",
                           "no_memory" */
    char message[1024]; /* which gap, which angle, why */
};

/* Runs the canonical case json[0..len). Returns API_OK with out filled
 * (free it with run_output_free()), or API_EINVALID, API_ESOLVE,
 * API_ESTOPPED, API_ENOMEM with err filled and out empty; except that a
 * cycle that fails (API_ESOLVE) keeps what it computed: out->partial is
 * then 1, with a summary that says so and the series of every step of
 * every revolution it ran, in order (free it too). */
int run_case(const char *json, size_t len, const struct run_hooks *h,
             struct run_output *out, struct run_error *err);

/* Frees what run_case() put into o; accepts an empty or freed output. */
void run_output_free(struct run_output *o);

/* The whole output as one JSON document: the summary, and, if
 * with_arrays, every series and field with its shape and values (the
 * `swashgap solve` output). malloc'd; NULL if out of memory. */
char *run_output_json(const struct run_output *o, int with_arrays);

#endif
