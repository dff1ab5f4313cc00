/*
 * test_grid.c: grid metrics add up to the exact geometry.
 */
#include <math.h>

#include "solver/errors.h"
#include "solver/grid.h"
#include "suites.h"

START_TEST(polar_areas_sum_to_annulus)
{
    struct grid g;
    double r[9], sum = 0.0;
    int j;

    grid_faces_uniform(r, 8, 0.009, 0.013);
    ck_assert_int_eq(grid_init_polar(&g, 24, 8, r), 0);
    for (j = 0; j < g.nj; j++)
        sum += g.area[j] * g.ni;
    ck_assert_double_eq_tol(sum, M_PI * (0.013 * 0.013 - 0.009 * 0.009), 1e-18);
    grid_free(&g);
}
END_TEST

START_TEST(unwrapped_area_and_neighbours)
{
    struct grid g;
    double z[5];

    grid_faces_uniform(z, 4, 0.0, 0.04);
    ck_assert_int_eq(grid_init_unwrapped(&g, 16, 4, 0.0105, z), 0);
    ck_assert_double_eq_tol(g.area[0] * 64, 2 * M_PI * 0.0105 * 0.04, 1e-15);
    ck_assert_int_eq(grid_neighbour(&g, 15, GRID_E), 0); /* periodic */
    ck_assert_int_eq(grid_neighbour(&g, 0, GRID_W), 15);
    ck_assert_int_eq(grid_neighbour(&g, 3, GRID_S), -1); /* boundary */
    ck_assert_int_eq(grid_neighbour(&g, 60, GRID_N), -1);
    ck_assert_int_eq(grid_neighbour(&g, 20, GRID_N), 36);
    grid_free(&g);
}
END_TEST

START_TEST(rejects_bad_shapes)
{
    struct grid g;
    double r[3] = {0.01, 0.005, 0.02};

    ck_assert_int_eq(grid_init_polar(&g, 24, 2, r), SOLVER_EINVAL);
    ck_assert_int_eq(grid_init_polar(&g, 2, 1, r), SOLVER_EINVAL);
    grid_free(&g); /* a failed init leaves nothing to free */
}
END_TEST

Suite *grid_suite(void)
{
    Suite *s = suite_create("grid");
    TCase *tc = tcase_create("metrics");

    tcase_add_test(tc, polar_areas_sum_to_annulus);
    tcase_add_test(tc, unwrapped_area_and_neighbours);
    tcase_add_test(tc, rejects_bad_shapes);
    suite_add_tcase(s, tc);
    return s;
}
