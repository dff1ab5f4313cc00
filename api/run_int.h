/*
 * run_int.h: what the files of the run module share: run.c (run_case(),
 * the gap analysis, the output) and run_cycle.c (the cycle analysis).
 *
 * One struct run per call of run_case(): the hooks, the error and the
 * output of the caller (borrowed), the parsed case, and the fluid and film
 * options every analysis uses. A helper that fails fills r->err and
 * returns the API code, so a caller only passes the code on.
 */
#ifndef SWASHGAP_RUN_INT_H
#define SWASHGAP_RUN_INT_H

#include "case_model.h"
#include "run.h"

/* The quantities of a field, in this order in every output; the last,
 * the faces' deflection, only for elastic faces (machine/deformation). */
#define RUN_N_QUANTITIES 6
extern const char *const run__quantity[RUN_N_QUANTITIES]; /* "pressure".. */
extern const char *const run__unit[RUN_N_QUANTITIES];     /* "Pa".. */

struct run {
    const struct run_hooks *h;
    struct run_error *err;
    struct run_output *out;
    const struct case_model *m;
    struct fluid fl;
    struct film_options o;
    double t0_s;
};

/* Fills e (code, printf-style message) and returns rc. */
int run__fail(struct run_error *e, int rc, const char *code, const char *fmt,
              ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* Seconds on a monotonic clock. */
double run__now_s(void);

/* Reports progress through the hook; a stop request ends the run with
 * API_ESTOPPED and "stopped" in r->err. API_OK without a hook. */
int run__progress(struct run *r, double fraction, const char *stage);

/* Names array a as quantity q (index into run__quantity) of gap on an
 * ni x nj grid at angle_deg, rank 2, shape [nj, ni], and allocates its
 * ni * nj values (left to the caller). API_OK or API_ENOMEM (a->data
 * NULL). */
int run__field_array(struct run_array *a, const char *gap, int q,
                     double angle_deg, int ni, int nj);

/* Puts the hooks' influence matrix of part itf (CASE_BLOCK, CASE_SLIPPER)
 * into that gap's elastic faces o if the case names one and solves the
 * gap (case_matrix.h), checked against the case's grid of the gap.
 * API_OK, or API_EINVALID ("bad_case": none given, or not the case's
 * grid) or API_ENOMEM with r->err filled. */
int run__matrix(struct run *r, int itf, struct gap_elastic_options *o);

/* The cycle analysis of r->m (run_cycle.c): fills r->out or r->err. */
int run__cycle(struct run *r);

#endif
