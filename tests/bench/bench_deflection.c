/*
 * bench_deflection.c: what the elastic deflection of a gap face costs (a
 * benchmark: it prints figures and never fails on speed).
 *
 * On the grids of the slipper (32x16, its default) and of the block
 * (48x18, the reference case's; 96x36, its default), taken from the gaps
 * themselves, it measures building the half-space influence matrix
 * (block-circulant kernel and its transform; and the dense n x n matrix)
 * and one product w = K p by either, interleaved in the same run with the
 * baseline: one isothermal gap solve at the reference state
 * (reference_states.h) on the same grid, which a coupled solve repeats
 * once per iteration. Medians of repeated runs; the memory each matrix
 * holds.
 *   build/bench_deflection [repeats]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "reference_states.h"
#include "solver/deflection.h"

#define E_PRIME 115e9 /* steel on steel, 1/E' = 2 (1 - 0.3^2) / 210 GPa */

static double now(void)
{
    struct timespec t;

    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;

    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof(double), cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* One gap on one grid: the gap handle and a solve of it. */
struct gap_case {
    const char *name;
    int ni, nj, is_block;
    struct slipper_gap *sg;
    struct block_gap *bg;
};

static const struct grid *case_grid(const struct gap_case *c)
{
    return c->is_block ? &block_gap_film(c->bg)->g
                       : &slipper_gap_film(c->sg)->g;
}

static int case_solve(struct gap_case *c, const struct film_options *o)
{
    struct fluid fl = ref_fluid;

    fl.alpha_p_1_Pa = 0.0;
    if (c->is_block) {
        struct block_state st = ref_block_state();
        struct block_result r;

        return block_gap_solve(c->bg, &st, &fl, o, &r);
    } else {
        struct slipper_result r;

        return slipper_gap_solve(c->sg, &ref_slipper_state, &fl, o, &r);
    }
}

static double time_build(const struct grid *g, enum deflection_product pr,
                         int reps, size_t *bytes)
{
    double *t = malloc((size_t)reps * sizeof(double)), m;
    int k;

    for (k = 0; k < reps; k++) {
        struct deflection *d = deflection_create(g);
        double t0 = now();

        if (!d || deflection_set_halfspace(d, E_PRIME, pr)) {
            deflection_destroy(d);
            free(t);
            return NAN;
        }
        t[k] = now() - t0;
        *bytes = deflection_bytes(d);
        deflection_destroy(d);
    }
    m = median(t, reps);
    free(t);
    return m;
}

static int run_case(struct gap_case *c, int reps)
{
    const struct grid *g = case_grid(c);
    int n = g->ni * g->nj, k, rc = 0;
    struct deflection *dft = deflection_create(g),
                      *dense = deflection_create(g);
    double *p = malloc((size_t)n * sizeof(double));
    double *w = malloc((size_t)n * sizeof(double));
    double *ts = malloc(3 * (size_t)reps * sizeof(double));
    double tb_dft, tb_dense;
    size_t b_dft = 0, b_dense = 0;
    struct film_options o;

    film_options_default(&o);
    o.want_unit = 1;
    o.warm_start = 1;
    if (!dft || !dense || !p || !w || !ts ||
        deflection_set_halfspace(dft, E_PRIME, DEFLECTION_PRODUCT_DFT) ||
        deflection_set_halfspace(dense, E_PRIME, DEFLECTION_PRODUCT_DENSE) ||
        case_solve(c, &o)) {
        rc = -1;
        goto out;
    }
    tb_dft = time_build(g, DEFLECTION_PRODUCT_DFT, 11, &b_dft);
    tb_dense = time_build(g, DEFLECTION_PRODUCT_DENSE, 5, &b_dense);
    for (k = 0; k < n; k++)
        p[k] = (c->is_block ? block_gap_film(c->bg) : slipper_gap_film(c->sg))
                   ->p[k];
    for (k = 0; k < reps; k++) {
        double t0 = now();

        rc |= case_solve(c, &o);
        ts[k] = now() - t0;
        t0 = now();
        rc |= deflection_apply(dft, p, NULL, 1e5, NULL, w);
        ts[reps + k] = now() - t0;
        t0 = now();
        rc |= deflection_apply(dense, p, NULL, 1e5, NULL, w);
        ts[2 * reps + k] = now() - t0;
    }
    if (rc)
        goto out;
    {
        double t_gap = median(ts, reps), t_dft = median(ts + reps, reps);
        double t_dense = median(ts + 2 * reps, reps);

        printf("  %-8s %3dx%-3d %5d %9.1f %9.1f %8.2f %8.1f %9.3f %9.3f "
               "%9.3f %6.2f %6.2f\n",
               c->name, g->ni, g->nj, n, 1e3 * tb_dft, 1e3 * tb_dense,
               b_dft / 1e6, b_dense / 1e6, 1e3 * t_dft, 1e3 * t_dense,
               1e3 * t_gap, t_dft / t_gap, t_dense / t_gap);
    }
out:
    deflection_destroy(dft);
    deflection_destroy(dense);
    free(p);
    free(w);
    free(ts);
    return rc;
}

int main(int argc, char **argv)
{
    struct gap_case cases[3] = {
        {"slipper", SLIPPER_GAP_DEFAULT_NI, SLIPPER_GAP_DEFAULT_NJ, 0, NULL,
         NULL},
        {"block", 48, 18, 1, NULL, NULL},
        {"block", BLOCK_GAP_DEFAULT_NI, BLOCK_GAP_DEFAULT_NJ, 1, NULL, NULL}};
    int reps = argc > 1 ? (int)strtol(argv[1], NULL, 10) : 0, k, rc = 0;

    printf("elastic deflection, half-space influence matrix (median of "
           "repeated runs; gap = one isothermal gap solve with its "
           "Jacobian, the baseline)\n");
    printf("  %-8s %7s %5s %9s %9s %8s %8s %9s %9s %9s %6s %6s\n", "gap",
           "grid", "cells", "build ms", "dense ms", "DFT MB", "dense MB",
           "K p ms", "dense ms", "gap ms", "Kp/gap", "dense/");
    for (k = 0; k < 3; k++) {
        struct gap_case *c = &cases[k];
        int n = c->ni * c->nj;
        int r = reps > 0 ? reps : (n < 1000 ? 101 : 31);

        if (c->is_block)
            c->bg = block_gap_create(&ref_block_geo, c->ni, c->nj);
        else
            c->sg = slipper_gap_create(&ref_slipper_geo, c->ni, c->nj);
        if ((!c->bg && !c->sg) || run_case(c, r)) {
            printf("  %s %dx%d failed\n", c->name, c->ni, c->nj);
            rc = 1;
        }
        block_gap_destroy(c->bg);
        slipper_gap_destroy(c->sg);
    }
    printf("  (build: kernel nj^2 (ni/2 + 1) sector integrals + its DFT; "
           "dense adds the n x n expansion;\n   K p: DFT around, "
           "nj ni^2 + nj^2 ni multiply-adds; dense n^2)\n");
    return rc;
}
