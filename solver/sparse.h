/*
 * sparse.h: the fixed-pattern sparse system of one film, solved with KLU.
 *
 * Both the Reynolds and the energy equation of a film couple each cell to
 * its four neighbours (periodic around, bounded across) and, for a film
 * with a lumped south node, the cells of ring 0 to that node. The pattern
 * never changes, so it is built and analysed (klu_analyze: BTF + AMD)
 * once; each solve writes new values into Ax through the slot maps,
 * refactors on the pivot order of the last full factorisation and solves.
 * A matrix whose values are those of the last factorisation, bit for bit
 * (the same film solved again at other squeeze velocities: they enter
 * the right-hand side alone), keeps that factorisation.
 *
 * With krylov set, a changed matrix need not be factorised either: from
 * one solve to the next a film's matrix changes little (a few cells that
 * cavitate, the lumped node's linearisation, the viscosity of the next
 * coupled iteration, the next step's film heights), so the last LU is a
 * preconditioner under which GMRES (left-preconditioned, modified
 * Gram-Schmidt, no restart) converges in a few iterations: exactly in
 * k + 1 for a change of rank k. A solve that does not converge to
 * SPARSE_KRYLOV_TOL within SPARSE_KRYLOV_MAXIT falls back to a fresh
 * factorisation of the current matrix. The LU is renewed when it stops
 * paying: the next changed matrix is factorised once a GMRES on the old
 * LU took more than SPARSE_KRYLOV_REFRESH iterations, and several
 * right-hand sides on one matrix are solved by a factorisation when the
 * GMRES of its first took so many iterations that theirs would cost more
 * (an iteration about 1.5 LU solves, a factorisation about
 * SPARSE_FACTOR_COST: measured on the cycle's 512- and 864-cell films).
 *
 * Without krylov, a matrix that differs from the last factorised one in
 * a few rows (the cells an active-set iteration switches, the lumped
 * node's linearisation) is solved on that LU by the Woodbury identity:
 * A' = A + E D with E the unit columns of the k changed rows and D their
 * changes, so A'^-1 b = y - W C^-1 D y with y = A^-1 b, W = A^-1 E and
 * the k x k capacitance matrix C = I + D W. W costs an LU solve a row
 * and depends on the LU alone, so the columns of the rows of earlier
 * updates on the same LU are kept (the lumped node's row, changed at
 * every Newton iteration of a slipper, is solved for once); each
 * right-hand side costs one solve more and O(k nu). A factorisation
 * costs about SPARSE_FACTOR_COST solves, so k is held to
 * SPARSE_ROWS_MAX. The update is refused, and the matrix factorised,
 * when C's pivots say it is near singular; the solutions of the first
 * solve on an update are checked by their backward error row by row,
 * max_i |b - A'x|_i / (|A'_i| |x|_max + |b_i|) (|A'_i| the sum of row i's
 * magnitudes; componentwise in x it would not do, the correction
 * satisfying a changed row by cancellation), and one beyond
 * SPARSE_ROWS_BERR has them solved again on a fresh factorisation.
 * Unknown k < n is cell k; unknown n, if lumped, is the node.
 */
#ifndef SWASHGAP_SPARSE_H
#define SWASHGAP_SPARSE_H

#include <suitesparse/klu.h>

#include "grid.h"

/* GMRES on the last LU: relative residual, iterations per solve before
 * the fallback, iterations past which the LU is renewed; the cost of a
 * factorisation in LU solves. */
#define SPARSE_KRYLOV_TOL     1e-10
#define SPARSE_KRYLOV_MAXIT   12
#define SPARSE_KRYLOV_REFRESH 5
#define SPARSE_FACTOR_COST    15.0

/* Row updates of the last LU: at most SPARSE_ROWS_MAX changed rows; the
 * capacitance matrix's smallest pivot relative to its largest entry or
 * 1, and the row-wise backward error of a solution, beyond which the
 * matrix is factorised instead. */
#define SPARSE_ROWS_MAX   8
#define SPARSE_ROWS_PIVOT 1e-8
#define SPARSE_ROWS_BERR  1e-11

/* Gauss-Seidel (sparse_gauss_seidel()): the largest change of an unknown
 * in a sweep that counts as converged, relative to the largest unknown;
 * the symmetric sweeps allowed; after SPARSE_GS_PROBE sweeps, a
 * contraction that would need more than the sweeps left gives up. */
#define SPARSE_GS_TOL        1e-12
#define SPARSE_GS_MAX_SWEEPS 30
#define SPARSE_GS_PROBE      3

/* What a handle has done, cumulative. */
struct sparse_stats {
    long factorizations; /* numeric: refactor or full */
    long reuses;         /* matrices equal to the last factorised one */
    long krylov_solves;  /* right-hand sides solved by GMRES */
    long krylov_iterations;
    long krylov_fallbacks;     /* GMRES that did not converge: factorised */
    long row_updates;          /* matrices solved by a row update of the LU */
    long row_update_solves;    /* LU solves for their W (a row each) */
    long row_update_fallbacks; /* updates refused or inexact: factorised */
    long gs_solves;            /* systems solved by Gauss-Seidel */
    long gs_sweeps;            /* its symmetric sweeps, the given-up ones too */
    long gs_fallbacks;         /* Gauss-Seidel that gave up */
};

struct sparse {
    const struct grid *g; /* borrowed: the film's grid */
    int n, ni, nj, nu, nnz, lumped;
    int *Ap, *Ai;
    double *Ax;
    double *Ax_num; /* the values the factorisation in num is of */
    int krylov;     /* a changed matrix may be solved on the last LU */
    int pending;    /* Ax is not what num factorises: solve by GMRES */
    int last_it;    /* iterations of the last GMRES (-1: none yet on Ax) */
    int stale;      /* the last LU stopped paying: factorise the next */
    double *work;   /* GMRES: MAXIT + 1 basis vectors, z, a copy of b */
    /* the row update in use (nrows > 0): Ax_rows differs from Ax_num in
     * rows[], W = A^-1 E (nu x nrows, E the unit columns of those rows),
     * C = I + D W (D the rows' changes) as its LU with row pivots */
    int nrows, rows[SPARSE_ROWS_MAX], rows_piv[SPARSE_ROWS_MAX];
    int nrows_w;      /* W's columns kept for the LU: rows[0..nrows_w) */
    int rows_checked; /* the update's backward error was checked */
    double rows_C[SPARSE_ROWS_MAX][SPARSE_ROWS_MAX];
    double *rows_W, *Ax_rows, *rows_b; /* rows_b: rows_b_cap right-hand sides */
    int rows_b_cap;
    unsigned char *row_mark; /* nu: scratch of the changed-row scan */
    struct sparse_stats st;
    int *pos[GRID_NDIR]; /* n: slot of (c, neighbour in dir); -1 none */
    int *pos_d;          /* n: slot of (c, c) */
    int *pos_cL;         /* ni: slot of (c, node), ring-0 cells */
    int *row_p, *row_slot, *row_col; /* the pattern by rows (nu + 1, nnz),
                                        each row's diagonal first */
    int *pos_Lc;                     /* ni: slot of (node, c) */
    int pos_LL;
    int factorizations;      /* numeric factorisations done so far */
    int full_factorizations; /* of which with pivoting (klu_factor) */
    double rcond;            /* KLU's estimate after the last one */
    klu_symbolic *sym;
    klu_numeric *num;
    klu_common common;
};

/* Builds the pattern of grid g (borrowed: it must outlive the handle;
 * with a lumped south node if lumped) and analyses it. Returns NULL if out of
 * memory or if KLU fails. */
struct sparse *sparse_create(const struct grid *g, int lumped);

/* Frees everything; accepts NULL. */
void sparse_destroy(struct sparse *s);

/* Adds the counts of from to those of to. */
void sparse_stats_add(struct sparse_stats *to, const struct sparse_stats *from);

/* Makes the values in Ax the system's: nothing when they are those of
 * the last factorisation or of the row update in use (a reuse); without
 * krylov, a row update when at most SPARSE_ROWS_MAX rows changed; with
 * krylov and a last LU still within its budget, nothing (the solves go
 * through GMRES);
 * otherwise klu_refactor on the previous pivot order when that succeeds
 * with rcond > 1e-12, else a full klu_factor with pivoting. Returns 0 or
 * SOLVER_ESINGULAR, with the KLU status and rcond written into msg (size
 * msz). */
int sparse_factor(struct sparse *s, char *msg, size_t msz);

/* Factorises Ax now (as sparse_factor does without krylov): the
 * fallback, callable on its own. */
int sparse_factor_fresh(struct sparse *s, char *msg, size_t msz);

/* Solves in place for nrhs right-hand sides stored one after another in
 * b (nu each): by KLU, with the row update in use, or by GMRES on the
 * last LU (either falling back to a fresh factorisation, see above).
 * Returns 0, SOLVER_ESINGULAR, or SOLVER_ENOMEM. */
int sparse_solve(struct sparse *s, double *b, int nrhs);

/* Solves A x = b for the values in Ax by symmetric Gauss-Seidel sweeps
 * (forward, then backward) from x, which holds the first guess and on
 * success the solution: converged when no unknown changes in a sweep by
 * more than SPARSE_GS_TOL of the largest. For an M-matrix that is
 * strictly diagonally dominant, as a film's energy system with its walls
 * held (energy.h), the error then is of that order too. Returns the
 * sweeps taken, or -1 when it gave up (not converged in
 * SPARSE_GS_MAX_SWEEPS, a contraction too slow to get there, a zero or
 * non-finite diagonal; x is then garbage): the caller factorises. Without
 * KLU: no factorisation is made or used. */
int sparse_gauss_seidel(struct sparse *s, const double *b, double *x);

/* Exactly one klu_refactor and one klu_solve, for the benchmark that
 * measures the linear algebra alone. */
int sparse_bench_refactor_solve(struct sparse *s, double *b);

#endif
