/*
 * sparse.h: the fixed-pattern sparse system of one film, solved with KLU.
 *
 * Both the Reynolds and the energy equation of a film couple each cell to
 * its four neighbours (periodic around, bounded across) and, for a film
 * with a lumped south node, the cells of ring 0 to that node. The pattern
 * never changes, so it is built and analysed (klu_analyze: BTF + AMD)
 * once; each solve writes new values into Ax through the slot maps,
 * refactors on the pivot order of the last full factorisation and solves.
 * Unknown k < n is cell k; unknown n, if lumped, is the node.
 */
#ifndef SWASHGAP_SPARSE_H
#define SWASHGAP_SPARSE_H

#include <suitesparse/klu.h>

#include "grid.h"

struct sparse {
    const struct grid *g; /* borrowed: the film's grid */
    int n, ni, nj, nu, nnz, lumped;
    int *Ap, *Ai;
    double *Ax;
    int *pos[GRID_NDIR]; /* n: slot of (c, neighbour in dir); -1 none */
    int *pos_d;          /* n: slot of (c, c) */
    int *pos_cL;         /* ni: slot of (c, node), ring-0 cells */
    int *pos_Lc;         /* ni: slot of (node, c) */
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

/* Numeric factorisation of the values in Ax: klu_refactor on the previous
 * pivot order when that succeeds with rcond > 1e-12, otherwise a full
 * klu_factor with pivoting. Returns 0 or SOLVER_ESINGULAR, with the KLU
 * status and rcond written into msg (size msz). */
int sparse_factor(struct sparse *s, char *msg, size_t msz);

/* Solves in place for nrhs right-hand sides stored one after another in
 * b (nu each). Returns 0 or SOLVER_ESINGULAR. */
int sparse_solve(struct sparse *s, double *b, int nrhs);

/* Exactly one klu_refactor and one klu_solve, for the benchmark that
 * measures the linear algebra alone. */
int sparse_bench_refactor_solve(struct sparse *s, double *b);

#endif
