/*
 * grid_study.c: grid convergence of the three gaps at their reference
 * states (reference_states.h), with the default numerics (Guembel,
 * piezoviscous oil, isothermal). For each gap it solves on grids that
 * double in both directions and prints force, moment and leakage, their
 * difference from the finest grid, and the observed order of convergence
 * p = log2(|q_h - q_h/2| / |q_h/2 - q_h/4|). The default grids of
 * docs/verification.md were chosen from its output: the coarsest grid
 * whose force, moments and leakage lie within 1 % of the finest.
 *   build/grid_study [piston|slipper|block]
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "reference_states.h"

#define NQ 3

struct row {
    int ni, nj;
    double q[NQ];
};

static void print_table(const char *gap, const char *names[NQ],
                        const struct row *r, int n)
{
    int k, m;

    printf("\n%s gap\n%10s", gap, "grid");
    for (m = 0; m < NQ; m++)
        printf(" %14s %8s", names[m], "vs fine");
    printf("\n");
    for (k = 0; k < n; k++) {
        char g[32];

        snprintf(g, sizeof(g), "%dx%d", r[k].ni, r[k].nj);
        printf("%10s", g);
        for (m = 0; m < NQ; m++)
            printf(" %14.6g %7.3f%%", r[k].q[m],
                   100.0 * (r[k].q[m] / r[n - 1].q[m] - 1.0));
        printf("\n");
    }
    printf("%10s", "order");
    for (m = 0; m < NQ; m++) {
        double a = r[n - 3].q[m] - r[n - 2].q[m];
        double b = r[n - 2].q[m] - r[n - 1].q[m];

        printf(" %14.2f %8s", log2(fabs(a / b)), "");
    }
    printf("\n");
}

static void study_piston(void)
{
    static const int grids[][2] = {{16, 8},   {32, 16},   {64, 32},
                                   {128, 64}, {256, 128}, {512, 256}};
    const char *names[NQ] = {"|F| N", "|M| Nm", "Q_case m3/s"};
    struct row r[6];
    struct film_options o;
    int k;

    film_options_default(&o);
    for (k = 0; k < 6; k++) {
        struct piston_gap *g =
            piston_gap_create(&ref_piston_geo, grids[k][0], grids[k][1]);
        struct piston_result res;

        if (!g ||
            piston_gap_solve(g, &ref_piston_state, &ref_fluid, &o, &res)) {
            fprintf(stderr, "piston %dx%d failed: %s\n", grids[k][0],
                    grids[k][1], g ? piston_gap_errmsg(g) : "create");
            return;
        }
        r[k] = (struct row){grids[k][0],
                            grids[k][1],
                            {hypot(res.F_x_N, res.F_y_N),
                             hypot(res.M_x_Nm, res.M_y_Nm), res.Q_case_m3_s}};
        piston_gap_destroy(g);
    }
    print_table("piston", names, r, 6);
}

static void study_slipper(void)
{
    static const int grids[][2] = {{12, 6},  {24, 12},  {48, 24},
                                   {96, 48}, {192, 96}, {384, 192}};
    const char *names[NQ] = {"F_z N", "|M| Nm", "Q_case m3/s"};
    struct row r[6];
    struct film_options o;
    int k;

    film_options_default(&o);
    for (k = 0; k < 6; k++) {
        struct slipper_gap *g =
            slipper_gap_create(&ref_slipper_geo, grids[k][0], grids[k][1]);
        struct slipper_result res;

        if (!g ||
            slipper_gap_solve(g, &ref_slipper_state, &ref_fluid, &o, &res)) {
            fprintf(stderr, "slipper %dx%d failed: %s\n", grids[k][0],
                    grids[k][1], g ? slipper_gap_errmsg(g) : "create");
            return;
        }
        r[k] = (struct row){
            grids[k][0],
            grids[k][1],
            {res.F_z_N, hypot(res.M_x_Nm, res.M_y_Nm), res.Q_case_m3_s}};
        slipper_gap_destroy(g);
    }
    print_table("slipper", names, r, 6);
}

static void study_block(void)
{
    static const int grids[][2] = {
        {72, 9}, {144, 18}, {288, 36}, {576, 72}, {1152, 144}};
    const char *names[NQ] = {"F_z N", "|M| Nm", "Q_case m3/s"};
    struct block_state st = ref_block_state();
    struct row r[5];
    struct film_options o;
    int k;

    film_options_default(&o);
    for (k = 0; k < 5; k++) {
        struct block_gap *g =
            block_gap_create(&ref_block_geo, grids[k][0], grids[k][1]);
        struct block_result res;

        if (!g || block_gap_solve(g, &st, &ref_fluid, &o, &res)) {
            fprintf(stderr, "block %dx%d failed: %s\n", grids[k][0],
                    grids[k][1], g ? block_gap_errmsg(g) : "create");
            return;
        }
        r[k] = (struct row){
            grids[k][0],
            grids[k][1],
            {res.F_z_N, hypot(res.M_x_Nm, res.M_y_Nm), res.Q_case_m3_s}};
        block_gap_destroy(g);
    }
    print_table("block", names, r, 5);
}

int main(int argc, char **argv)
{
    const char *which = argc > 1 ? argv[1] : "all";

    if (!strcmp(which, "all") || !strcmp(which, "piston"))
        study_piston();
    if (!strcmp(which, "all") || !strcmp(which, "slipper"))
        study_slipper();
    if (!strcmp(which, "all") || !strcmp(which, "block"))
        study_block();
    return 0;
}
