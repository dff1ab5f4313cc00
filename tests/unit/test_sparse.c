/*
 * test_sparse.c: a film's linear system (solver/sparse.h) solved on an
 * older LU: GMRES converges in k + 1 iterations for a change of rank k and
 * in a few for a small change of every value, a matrix that changed too
 * much falls back to a fresh factorisation, an unchanged one keeps its
 * own; without krylov a few changed rows are solved on the old LU by a
 * row update (the answer a fresh LU's), and too many rows, a near
 * singular update or an inexact one are factorised; Gauss-Seidel meets
 * KLU on a dominant matrix without a factorisation
 * and gives up early on a barely dominant one; every answer is checked by
 * its residual against the matrix it was for.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "solver/errors.h"
#include "solver/grid.h"
#include "solver/sparse.h"
#include "suites.h"

/* A 24 x 8 polar grid's five-point matrix, diagonally dominant (the
 * missing neighbours of the edge rings count on the diagonal, as a
 * Dirichlet boundary's do), each value scaled by 1 + amp w with w a
 * fixed pseudo-random number in [-1, 1]. */
static void fill(struct sparse *s, double amp, unsigned seed)
{
    double w;
    int c, d;

    memset(s->Ax, 0, (size_t)s->nnz * sizeof(double));
    for (c = 0; c < s->n; c++) {
        for (d = 0; d < GRID_NDIR; d++) {
            seed = seed * 1103515245u + 12345u;
            w = (double)(seed >> 8 & 0xffff) / 32767.5 - 1.0;

            s->Ax[s->pos_d[c]] += 1.0 + amp * w;
            if (s->pos[d][c] >= 0)
                s->Ax[s->pos[d][c]] -= 1.0 - amp * w;
        }
        s->Ax[s->pos_d[c]] += 0.01;
    }
}

/* |A x - b| / |b| for the values in Ax. */
static double residual(const struct sparse *s, const double *x, const double *b)
{
    double *r = calloc((size_t)s->nu, sizeof(double)), rr = 0.0, bb = 0.0;
    int j, p;

    ck_assert_ptr_nonnull(r);
    for (j = 0; j < s->nu; j++)
        for (p = s->Ap[j]; p < s->Ap[j + 1]; p++)
            r[s->Ai[p]] += s->Ax[p] * x[j];
    for (j = 0; j < s->nu; j++) {
        rr += (r[j] - b[j]) * (r[j] - b[j]);
        bb += b[j] * b[j];
    }
    free(r);
    return sqrt(rr / bb);
}

/* Solves nrhs right-hand sides b_k(c) = 1 + c % (k + 2) and checks each
 * residual. */
static void solve_checked(struct sparse *s, int nrhs)
{
    size_t nu = (size_t)s->nu;
    double *b = malloc(nu * (size_t)nrhs * sizeof(double));
    double *x = malloc(nu * (size_t)nrhs * sizeof(double));
    int k, c;

    ck_assert(b && x);
    for (k = 0; k < nrhs; k++)
        for (c = 0; c < s->nu; c++)
            b[(size_t)k * nu + c] = 1.0 + c % (k + 2);
    memcpy(x, b, nu * (size_t)nrhs * sizeof(double));
    ck_assert_int_eq(sparse_solve(s, x, nrhs), SOLVER_OK);
    for (k = 0; k < nrhs; k++)
        ck_assert_double_lt(residual(s, x + (size_t)k * nu, b + (size_t)k * nu),
                            1e-9);
    free(b);
    free(x);
}

struct fixture {
    struct grid g;
    struct sparse *s;
};

static void setup(struct fixture *f)
{
    double r[9];
    char msg[128];

    grid_faces_uniform(r, 8, 0.009, 0.013);
    ck_assert_int_eq(grid_init_polar(&f->g, 24, 8, r), 0);
    f->s = sparse_create(&f->g, 0);
    ck_assert_ptr_nonnull(f->s);
    f->s->krylov = 1;
    fill(f->s, 0.0, 1);
    ck_assert_int_eq(sparse_factor(f->s, msg, sizeof(msg)), SOLVER_OK);
    ck_assert_int_eq(f->s->st.factorizations, 1);
    solve_checked(f->s, 1);
}

static void teardown(struct fixture *f)
{
    sparse_destroy(f->s);
    grid_free(&f->g);
}

START_TEST(small_change_is_solved_on_the_old_lu)
{
    struct fixture f;
    char msg[128];

    setup(&f);
    /* one diagonal value changed (rank 1): two iterations */
    f.s->Ax[f.s->pos_d[37]] *= 3.0;
    ck_assert_int_eq(sparse_factor(f.s, msg, sizeof(msg)), SOLVER_OK);
    solve_checked(f.s, 1);
    ck_assert_int_eq(f.s->st.factorizations, 1);
    ck_assert_int_eq(f.s->st.krylov_solves, 1);
    ck_assert_int_eq(f.s->st.krylov_iterations, 2);
    /* every value 1 % off: still no factorisation, a few iterations; as
     * they are more than SPARSE_KRYLOV_REFRESH, the next changed matrix
     * gets a fresh LU */
    fill(f.s, 0.01, 7);
    ck_assert_int_eq(sparse_factor(f.s, msg, sizeof(msg)), SOLVER_OK);
    solve_checked(f.s, 1);
    ck_assert_int_eq(f.s->st.factorizations, 1);
    ck_assert_int_eq(f.s->st.krylov_solves, 2);
    ck_assert_int_le(f.s->st.krylov_iterations, 2 + 8);
    ck_assert_int_eq(f.s->st.krylov_fallbacks, 0);
    fill(f.s, 0.01, 9);
    ck_assert_int_eq(sparse_factor(f.s, msg, sizeof(msg)), SOLVER_OK);
    ck_assert_int_eq(f.s->st.factorizations,
                     f.s->st.krylov_iterations > 2 + SPARSE_KRYLOV_REFRESH ? 2
                                                                           : 1);
    solve_checked(f.s, 1);
    teardown(&f);
}
END_TEST

START_TEST(changed_too_much_falls_back_to_a_factorisation)
{
    struct fixture f;
    char msg[128];

    setup(&f);
    /* every value up to 90 % off: GMRES does not converge within its
     * iterations; the solve factorises and is exact all the same */
    fill(f.s, 0.9, 11);
    ck_assert_int_eq(sparse_factor(f.s, msg, sizeof(msg)), SOLVER_OK);
    ck_assert_int_eq(f.s->st.factorizations, 1);
    solve_checked(f.s, 3);
    ck_assert_int_eq(f.s->st.krylov_fallbacks, 1);
    ck_assert_int_eq(f.s->st.krylov_solves, 0);
    ck_assert_int_eq(f.s->st.factorizations, 2);
    /* the fresh LU is of this matrix: the next solve needs no GMRES */
    solve_checked(f.s, 1);
    ck_assert_int_eq(f.s->st.krylov_solves, 0);
    teardown(&f);
}
END_TEST

START_TEST(unchanged_matrix_keeps_its_lu)
{
    struct fixture f;
    char msg[128];

    setup(&f);
    f.s->krylov = 0;
    fill(f.s, 0.0, 1);
    ck_assert_int_eq(sparse_factor(f.s, msg, sizeof(msg)), SOLVER_OK);
    ck_assert_int_eq(f.s->st.reuses, 1);
    ck_assert_int_eq(f.s->st.factorizations, 1);
    solve_checked(f.s, 2);
    /* without krylov a matrix changed in every row is factorised at once */
    fill(f.s, 0.01, 7);
    ck_assert_int_eq(sparse_factor(f.s, msg, sizeof(msg)), SOLVER_OK);
    ck_assert_int_eq(f.s->st.factorizations, 2);
    solve_checked(f.s, 1);
    ck_assert_int_eq(f.s->st.krylov_solves, 0);
    teardown(&f);
}
END_TEST

/* Row c scaled by k (its diagonal only when diag_only). */
static void scale_row(struct sparse *s, int c, double k, int diag_only)
{
    int d;

    s->Ax[s->pos_d[c]] *= k;
    for (d = 0; d < GRID_NDIR && !diag_only; d++)
        if (s->pos[d][c] >= 0)
            s->Ax[s->pos[d][c]] *= k;
}

/* Row c made an identity row of value v, as a cell that cavitates. */
static void identity_row(struct sparse *s, int c, double v)
{
    int d;

    for (d = 0; d < GRID_NDIR; d++)
        if (s->pos[d][c] >= 0)
            s->Ax[s->pos[d][c]] = 0.0;
    s->Ax[s->pos_d[c]] = v;
}

/* The largest difference between the solutions of nrhs right-hand sides
 * on the LU in use and on a fresh factorisation of the same matrix,
 * relative to the largest unknown; each residual is checked too. */
static double against_fresh_lu(struct sparse *s, int nrhs)
{
    size_t nu = (size_t)s->nu, sz = nu * (size_t)nrhs * sizeof(double);
    double *b = malloc(sz), *x = malloc(sz), *xf = malloc(sz);
    double big = 0.0, err = 0.0;
    char msg[128];
    size_t k;

    ck_assert(b && x && xf);
    for (k = 0; k < nu * (size_t)nrhs; k++)
        b[k] = 1.0 + (double)(k % nu % (k / nu + 2));
    memcpy(x, b, sz);
    ck_assert_int_eq(sparse_solve(s, x, nrhs), SOLVER_OK);
    for (k = 0; k < (size_t)nrhs; k++)
        ck_assert_double_lt(residual(s, x + k * nu, b + k * nu), 1e-12);
    ck_assert_int_eq(sparse_factor_fresh(s, msg, sizeof(msg)), SOLVER_OK);
    memcpy(xf, b, sz);
    ck_assert_int_eq(sparse_solve(s, xf, nrhs), SOLVER_OK);
    for (k = 0; k < nu * (size_t)nrhs; k++) {
        big = fmax(big, fabs(xf[k]));
        err = fmax(err, fabs(x[k] - xf[k]));
    }
    free(b);
    free(x);
    free(xf);
    return err / big;
}

START_TEST(few_changed_rows_are_solved_on_the_old_lu)
{
    /* without krylov: three cells that cavitate (identity rows), then the
     * diagonal of a fourth (the lumped node's linearisation), then the
     * first cell back to its row. No factorisation; W solved for once a
     * row; each answer that of a fresh LU to round-off */
    struct fixture f;
    char msg[128];
    double v37;
    struct sparse_stats st;

    setup(&f);
    f.s->krylov = 0;
    v37 = f.s->Ax[f.s->pos_d[37]];
    identity_row(f.s, 37, 3.0);
    identity_row(f.s, 38, 3.0);
    identity_row(f.s, 100, 3.0);
    ck_assert_int_eq(sparse_factor(f.s, msg, sizeof(msg)), SOLVER_OK);
    ck_assert_int_eq(f.s->st.factorizations, 1);
    ck_assert_int_eq(f.s->st.row_updates, 1);
    ck_assert_int_eq(f.s->st.row_update_solves, 3);
    solve_checked(f.s, 3);
    /* the same matrix again: the update is kept */
    ck_assert_int_eq(sparse_factor(f.s, msg, sizeof(msg)), SOLVER_OK);
    ck_assert_int_eq(f.s->st.row_updates, 1);
    ck_assert_int_eq(f.s->st.reuses, 1);
    scale_row(f.s, 150, 1.5, 1);
    ck_assert_int_eq(sparse_factor(f.s, msg, sizeof(msg)), SOLVER_OK);
    ck_assert_int_eq(f.s->st.row_updates, 2);
    ck_assert_int_eq(f.s->st.row_update_solves, 4);
    solve_checked(f.s, 2);
    fill(f.s, 0.0, 1);
    identity_row(f.s, 38, 3.0);
    identity_row(f.s, 100, 3.0);
    scale_row(f.s, 150, 1.5, 1);
    ck_assert_double_eq(f.s->Ax[f.s->pos_d[37]], v37);
    ck_assert_int_eq(sparse_factor(f.s, msg, sizeof(msg)), SOLVER_OK);
    ck_assert_int_eq(f.s->st.row_updates, 3);
    ck_assert_int_eq(f.s->st.row_update_solves, 4);
    ck_assert_int_eq(f.s->st.factorizations, 1);
    st = f.s->st;
    ck_assert_double_lt(against_fresh_lu(f.s, 3), 1e-13);
    ck_assert_int_eq(st.row_update_fallbacks, 0);
    teardown(&f);
}
END_TEST

START_TEST(many_changed_rows_are_factorised)
{
    struct fixture f;
    char msg[128];
    int k;

    setup(&f);
    f.s->krylov = 0;
    for (k = 0; k <= SPARSE_ROWS_MAX; k++)
        identity_row(f.s, 10 + 7 * k, 3.0);
    ck_assert_int_eq(sparse_factor(f.s, msg, sizeof(msg)), SOLVER_OK);
    ck_assert_int_eq(f.s->st.factorizations, 2);
    ck_assert_int_eq(f.s->st.row_updates, 0);
    solve_checked(f.s, 1);
    /* from the new LU, one row more is an update again, of one row */
    identity_row(f.s, 5, 3.0);
    ck_assert_int_eq(sparse_factor(f.s, msg, sizeof(msg)), SOLVER_OK);
    ck_assert_int_eq(f.s->st.factorizations, 2);
    ck_assert_int_eq(f.s->st.row_updates, 1);
    ck_assert_int_eq(f.s->st.row_update_solves, 1);
    solve_checked(f.s, 1);
    teardown(&f);
}
END_TEST

/* Row c and its right-hand side scaled by k, which leaves the solution
 * as it was: the largest difference of the solution after, through
 * sparse_factor() and sparse_solve(), from the one before, relative to
 * the largest unknown. */
static double scaled_row_error(struct sparse *s, int c, double k)
{
    double *x0 = malloc((size_t)s->nu * sizeof(double));
    double *x1 = malloc((size_t)s->nu * sizeof(double));
    double big = 0.0, err = 0.0;
    char msg[128];
    int q;

    ck_assert(x0 && x1);
    for (q = 0; q < s->nu; q++)
        x0[q] = x1[q] = 1.0 + q % 3;
    x1[c] *= k;
    ck_assert_int_eq(sparse_solve(s, x0, 1), SOLVER_OK);
    scale_row(s, c, k, 0);
    ck_assert_int_eq(sparse_factor(s, msg, sizeof(msg)), SOLVER_OK);
    ck_assert_int_eq(sparse_solve(s, x1, 1), SOLVER_OK);
    for (q = 0; q < s->nu; q++) {
        big = fmax(big, fabs(x0[q]));
        err = fmax(err, fabs(x1[q] - x0[q]));
    }
    free(x0);
    free(x1);
    return err / big;
}

START_TEST(near_singular_update_is_factorised)
{
    /* a row scaled by 1e-10: the capacitance matrix is 1e-10, below
     * SPARSE_ROWS_PIVOT, where the update would lose ten digits, so it is
     * refused; KLU's row scaling takes it in its stride */
    struct fixture f;
    char msg[128];

    setup(&f);
    f.s->krylov = 0;
    ck_assert_double_lt(scaled_row_error(f.s, 60, 1e-10), 1e-12);
    ck_assert_int_eq(f.s->st.row_update_fallbacks, 1);
    ck_assert_int_eq(f.s->st.row_updates, 0);
    ck_assert_int_eq(f.s->st.factorizations, 2);
    /* a zero row: singular, which the fresh factorisation reports */
    identity_row(f.s, 61, 0.0);
    ck_assert_int_eq(sparse_factor(f.s, msg, sizeof(msg)), SOLVER_ESINGULAR);
    ck_assert_int_eq(f.s->st.row_update_fallbacks, 2);
    ck_assert_ptr_nonnull(strstr(msg, "singular"));
    teardown(&f);
}
END_TEST

START_TEST(inexact_update_is_solved_again_on_a_fresh_lu)
{
    /* a row scaled by 1e-7: C's pivot passes SPARSE_ROWS_PIVOT, but the
     * correction cancels to about 1e-9 of the solution, beyond
     * SPARSE_ROWS_BERR, so the update is made, its solve found inexact
     * and done again on a factorisation (measured: the check fails from
     * 1e-6 down, passes at 1e-5) */
    struct fixture f;

    setup(&f);
    f.s->krylov = 0;
    ck_assert_double_lt(scaled_row_error(f.s, 60, 1e-7), 1e-12);
    ck_assert_int_eq(f.s->st.row_updates, 1);
    ck_assert_int_eq(f.s->st.row_update_fallbacks, 1);
    ck_assert_int_eq(f.s->st.factorizations, 2);
    teardown(&f);
}
END_TEST

START_TEST(gauss_seidel_meets_klu_where_the_matrix_is_dominant)
{
    /* a diagonal twice the neighbours' sum (an energy system with its
     * walls held is dominant so, and more where convection leads):
     * sweeps from zero to the solution KLU gives, within SPARSE_GS_TOL of
     * the largest unknown, no factorisation */
    struct fixture f;
    double *b, *x, *xk, big = 0.0, err = 0.0;
    long nf;
    int c, it;
    char msg[128];

    setup(&f);
    f.s->krylov = 0;
    fill(f.s, 0.1, 5);
    for (c = 0; c < f.s->n; c++)
        f.s->Ax[f.s->pos_d[c]] += 4.0;
    b = malloc((size_t)f.s->nu * sizeof(double));
    x = calloc((size_t)f.s->nu, sizeof(double));
    xk = malloc((size_t)f.s->nu * sizeof(double));
    ck_assert(b && x && xk);
    for (c = 0; c < f.s->nu; c++)
        b[c] = xk[c] = 50.0 + c % 7;
    nf = f.s->st.factorizations;
    it = sparse_gauss_seidel(f.s, b, x);
    ck_assert_int_gt(it, 0);
    ck_assert_int_le(it, SPARSE_GS_MAX_SWEEPS);
    ck_assert_int_eq(f.s->st.factorizations, nf);
    ck_assert_int_eq(f.s->st.gs_solves, 1);
    ck_assert_int_eq(f.s->st.gs_sweeps, it);
    ck_assert_int_eq(f.s->st.gs_fallbacks, 0);
    ck_assert_double_lt(residual(f.s, x, b), 1e-11);
    ck_assert_int_eq(sparse_factor(f.s, msg, sizeof(msg)), SOLVER_OK);
    ck_assert_int_eq(sparse_solve(f.s, xk, 1), SOLVER_OK);
    for (c = 0; c < f.s->nu; c++) {
        big = fmax(big, fabs(xk[c]));
        err = fmax(err, fabs(x[c] - xk[c]));
    }
    ck_assert_msg(err <= 10.0 * SPARSE_GS_TOL * big,
                  "Gauss-Seidel %.3g from KLU's (largest %.3g) in %d sweeps",
                  err, big, it);
    free(b);
    free(x);
    free(xk);
    teardown(&f);
}
END_TEST

START_TEST(gauss_seidel_gives_up_early_where_it_would_crawl)
{
    /* the fixture's matrix is dominant by 0.01 in 4: a sweep contracts the
     * error by about 0.99, thousands of sweeps to the tolerance, so it
     * gives up once it has seen the contraction, and says so */
    struct fixture f;
    double *b, *x;
    int c;

    setup(&f);
    b = malloc((size_t)f.s->nu * sizeof(double));
    x = calloc((size_t)f.s->nu, sizeof(double));
    ck_assert(b && x);
    for (c = 0; c < f.s->nu; c++)
        b[c] = 1.0 + c % 3;
    ck_assert_int_eq(sparse_gauss_seidel(f.s, b, x), -1);
    ck_assert_int_eq(f.s->st.gs_fallbacks, 1);
    ck_assert_int_le(f.s->st.gs_sweeps, SPARSE_GS_PROBE + 1);
    free(b);
    free(x);
    teardown(&f);
}
END_TEST

Suite *sparse_suite(void)
{
    Suite *s = suite_create("sparse");
    TCase *tc = tcase_create("krylov");

    tcase_add_test(tc, small_change_is_solved_on_the_old_lu);
    tcase_add_test(tc, changed_too_much_falls_back_to_a_factorisation);
    tcase_add_test(tc, unchanged_matrix_keeps_its_lu);
    suite_add_tcase(s, tc);
    tc = tcase_create("row_update");
    tcase_add_test(tc, few_changed_rows_are_solved_on_the_old_lu);
    tcase_add_test(tc, many_changed_rows_are_factorised);
    tcase_add_test(tc, near_singular_update_is_factorised);
    tcase_add_test(tc, inexact_update_is_solved_again_on_a_fresh_lu);
    suite_add_tcase(s, tc);
    tc = tcase_create("gauss_seidel");
    tcase_add_test(tc, gauss_seidel_meets_klu_where_the_matrix_is_dominant);
    tcase_add_test(tc, gauss_seidel_gives_up_early_where_it_would_crawl);
    suite_add_tcase(s, tc);
    return s;
}
