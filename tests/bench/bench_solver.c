/*
 * bench_solver.c: what a gap solve costs (a benchmark: it prints figures
 * and never fails on speed).
 *
 * For the piston gap at the reference state (reference_states.h) on
 * 64x32, 128x64 and 256x128 cells it measures, interleaved in the same run
 * so that the machine's noise hits both alike:
 *   - one isothermal gap solve (film heights, one Reynolds assembly,
 *     refactorisation and solve, cavitation check, flows, shear and
 *     dissipation, integration of the results), with and without the four
 *     unit-squeeze right-hand sides of the Jacobian;
 *   - one bare klu_refactor + klu_solve of the same matrix;
 * and prints their medians, the ratio solve / bare (goal: at most 1.5),
 * and how the time grows with the cell count (exponent of t ~ n^a). Then
 * the time of one thermal solve (Reynolds + energy + viscosity to 1e-6)
 * with isothermal and with adiabatic walls.
 *   build/bench_solver [repeats]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "reference_states.h"
#include "solver/reynolds.h"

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

/* The reference oil without its pressure dependence: isothermal and
 * constant viscosity make one gap solve exactly one Reynolds solve. */
static struct fluid iso_fluid(void)
{
    struct fluid f = ref_fluid;

    f.alpha_p_1_Pa = 0.0;
    return f;
}

struct timing {
    int ni, nj;
    double solve, solve_jac, bare;
};

static int time_grid(int ni, int nj, int reps, struct timing *t)
{
    struct piston_gap *g = piston_gap_create(&ref_piston_geo, ni, nj);
    struct fluid fl = iso_fluid();
    struct film_options o, oj;
    struct piston_result r;
    struct piston_state st[2];
    double *ts = malloc(3 * (size_t)reps * sizeof(double));
    int k, rc = 0;

    if (!g || !ts) {
        free(ts);
        piston_gap_destroy(g);
        return -1;
    }
    film_options_default(&o);
    o.want_unit = 0;
    o.warm_start = 1;
    oj = o;
    oj.want_unit = 1;
    /* warm-up: the first solve also finds the active set */
    if (piston_gap_solve(g, &ref_piston_state, &fl, &o, &r)) {
        fprintf(stderr, "%s\n", piston_gap_errmsg(g));
        rc = -1;
        goto out;
    }
    /* the solves alternate between the state and one 1e-9 off it:
     * the same work and active set, but a matrix that differs from the
     * last, so each solve refactorises (an unchanged matrix keeps its LU,
     * sparse.h: the same state again would time no factorisation) */
    st[0] = st[1] = ref_piston_state;
    for (k = 0; k < 4; k++)
        st[1].e_m[k] *= 1.0 + 1e-9;
    for (k = 0; k < reps; k++) {
        double t0 = now();

        rc |= piston_gap_solve(g, &st[0], &fl, &o, &r);
        ts[k] = now() - t0;
        t0 = now();
        rc |= reynolds_bench_refactor_solve(piston_gap_film(g)->reynolds);
        ts[reps + k] = now() - t0;
        t0 = now();
        rc |= piston_gap_solve(g, &st[1], &fl, &oj, &r);
        ts[2 * reps + k] = now() - t0;
    }
    t->ni = ni;
    t->nj = nj;
    t->solve = median(ts, reps);
    t->bare = median(ts + reps, reps);
    t->solve_jac = median(ts + 2 * reps, reps);
out:
    free(ts);
    piston_gap_destroy(g);
    return rc;
}

static void time_thermal(int ni, int nj, enum film_walls walls)
{
    struct piston_gap *g = piston_gap_create(&ref_piston_geo, ni, nj);
    struct film_options o;
    struct piston_result r;
    double t0, best = INFINITY;
    int k, rc = 0;

    film_options_default(&o);
    o.thermal = 1;
    o.walls = walls;
    o.wall_T_C = 52.0;
    for (k = 0; k < 5 && g; k++) {
        t0 = now();
        rc = piston_gap_solve(g, &ref_piston_state, &ref_fluid, &o, &r);
        if (now() - t0 < best)
            best = now() - t0;
    }
    if (!g || rc) {
        printf("  thermal %dx%d %s: failed: %s\n", ni, nj,
               walls ? "isothermal walls" : "adiabatic walls",
               g ? piston_gap_errmsg(g) : "create");
    } else {
        printf("  thermal %dx%d, %-16s %8.2f ms  (%d coupled iterations, "
               "T max %.1f C)\n",
               ni, nj, walls ? "isothermal walls" : "adiabatic walls",
               1e3 * best, r.s.rep.iterations, r.s.T_max_C);
    }
    piston_gap_destroy(g);
}

int main(int argc, char **argv)
{
    static const int grids[][2] = {{64, 32}, {128, 64}, {256, 128}};
    int reps = argc > 1 ? (int)strtol(argv[1], NULL, 10) : 0, k;
    struct timing t[3];

    printf("piston gap at the reference state, isothermal, Guembel "
           "(median of repeated solves)\n");
    printf("  %9s %7s %12s %12s %12s %8s %8s\n", "grid", "cells", "solve ms",
           "+jac ms", "bare KLU ms", "ratio", "growth");
    for (k = 0; k < 3; k++) {
        int n = grids[k][0] * grids[k][1];
        int r = reps > 0 ? reps : (n < 5000 ? 201 : (n < 20000 ? 61 : 15));

        if (time_grid(grids[k][0], grids[k][1], r, &t[k])) {
            printf("  %dx%d failed\n", grids[k][0], grids[k][1]);
            return 1;
        }
        printf("  %4dx%-4d %7d %12.3f %12.3f %12.3f %8.2f", t[k].ni, t[k].nj, n,
               1e3 * t[k].solve, 1e3 * t[k].solve_jac, 1e3 * t[k].bare,
               t[k].solve / t[k].bare);
        if (k > 0)
            printf(" %8s", "");
        printf("\n");
        if (k > 0)
            printf("  %31s time ~ cells^%.2f from the grid above\n", "",
                   log(t[k].solve / t[k - 1].solve) / log(4.0));
    }
    printf("  (ratio = solve / bare KLU refactor + solve of the same matrix; "
           "goal <= 1.5)\n\none thermal solve (best of 5):\n");
    time_thermal(64, 32, FILM_WALLS_ISOTHERMAL);
    time_thermal(64, 32, FILM_WALLS_ADIABATIC);
    time_thermal(PISTON_GAP_DEFAULT_NI, PISTON_GAP_DEFAULT_NJ,
                 FILM_WALLS_ISOTHERMAL);
    return 0;
}
