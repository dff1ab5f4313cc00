/*
 * sparse.c: pattern, slot maps and KLU calls of a film's linear systems
 * (see sparse.h).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "sparse.h"

struct entry {
    int row, col, *slot;
};

static int entry_cmp(const void *a, const void *b)
{
    const struct entry *x = a, *y = b;

    if (x->col != y->col)
        return x->col < y->col ? -1 : 1;
    return (x->row > y->row) - (x->row < y->row);
}

/* Lists every (row, column) of the pattern with the slot map it fills,
 * sorts them by column and builds the CSC arrays. */
static int build_pattern(struct sparse *s)
{
    int n = s->n, ni = s->ni, k = 0, c, d, col;
    size_t cap = 5 * (size_t)n + (s->lumped ? 2 * (size_t)ni + 1 : 0);
    struct entry *e = malloc(cap * sizeof(*e));

    if (!e)
        return SOLVER_ENOMEM;
    for (c = 0; c < n; c++) {
        e[k++] = (struct entry){c, c, &s->pos_d[c]};
        for (d = 0; d < GRID_NDIR; d++) {
            int nb = grid_neighbour(s->g, c, d);

            s->pos[d][c] = -1;
            if (nb >= 0)
                e[k++] = (struct entry){c, nb, &s->pos[d][c]};
        }
    }
    if (s->lumped) {
        e[k++] = (struct entry){n, n, &s->pos_LL};
        for (c = 0; c < ni; c++) {
            e[k++] = (struct entry){c, n, &s->pos_cL[c]};
            e[k++] = (struct entry){n, c, &s->pos_Lc[c]};
        }
    }
    qsort(e, (size_t)k, sizeof(*e), entry_cmp);
    s->nnz = k;
    s->Ai = malloc((size_t)k * sizeof(int));
    s->Ax = calloc((size_t)k, sizeof(double));
    if (!s->Ai || !s->Ax) {
        free(e);
        return SOLVER_ENOMEM;
    }
    col = 0;
    s->Ap[0] = 0;
    for (c = 0; c < k; c++) {
        while (col < e[c].col)
            s->Ap[++col] = c;
        s->Ai[c] = e[c].row;
        *e[c].slot = c;
    }
    while (col < s->nu)
        s->Ap[++col] = k;
    free(e);
    return SOLVER_OK;
}

struct sparse *sparse_create(const struct grid *g, int lumped)
{
    struct sparse *s = calloc(1, sizeof(*s));
    int d;

    if (!s)
        return NULL;
    s->g = g;
    s->ni = g->ni;
    s->nj = g->nj;
    s->n = g->ni * g->nj;
    s->lumped = lumped;
    s->nu = s->n + (lumped ? 1 : 0);
    s->Ap = malloc((size_t)(s->nu + 1) * sizeof(int));
    s->pos_d = malloc((size_t)s->n * sizeof(int));
    for (d = 0; d < GRID_NDIR; d++)
        s->pos[d] = malloc((size_t)s->n * sizeof(int));
    s->pos_cL = malloc((size_t)s->ni * sizeof(int));
    s->pos_Lc = malloc((size_t)s->ni * sizeof(int));
    if (!s->Ap || !s->pos_d || !s->pos[0] || !s->pos[1] || !s->pos[2] ||
        !s->pos[3] || !s->pos_cL || !s->pos_Lc)
        goto fail;
    if (build_pattern(s))
        goto fail;
    if (!klu_defaults(&s->common))
        goto fail;
    s->sym = klu_analyze(s->nu, s->Ap, s->Ai, &s->common);
    if (!s->sym)
        goto fail;
    return s;
fail:
    sparse_destroy(s);
    return NULL;
}

void sparse_destroy(struct sparse *s)
{
    int d;

    if (!s)
        return;
    if (s->num)
        klu_free_numeric(&s->num, &s->common);
    if (s->sym)
        klu_free_symbolic(&s->sym, &s->common);
    free(s->Ap);
    free(s->Ai);
    free(s->Ax);
    free(s->pos_d);
    for (d = 0; d < GRID_NDIR; d++)
        free(s->pos[d]);
    free(s->pos_cL);
    free(s->pos_Lc);
    free(s);
}

int sparse_factor(struct sparse *s, char *msg, size_t msz)
{
    if (s->num) {
        if (klu_refactor(s->Ap, s->Ai, s->Ax, s->sym, s->num, &s->common) &&
            klu_rcond(s->sym, s->num, &s->common) && s->common.rcond > 1e-12) {
            s->factorizations++;
            s->rcond = s->common.rcond;
            return SOLVER_OK;
        }
        klu_free_numeric(&s->num, &s->common);
    }
    s->num = klu_factor(s->Ap, s->Ai, s->Ax, s->sym, &s->common);
    s->factorizations++;
    s->full_factorizations++;
    if (!s->num || !klu_rcond(s->sym, s->num, &s->common) ||
        s->common.rcond < 1e-15) {
        snprintf(msg, msz, "matrix is singular (KLU status %d, rcond %.3g)",
                 s->common.status, s->common.rcond);
        if (s->num)
            klu_free_numeric(&s->num, &s->common);
        return SOLVER_ESINGULAR;
    }
    s->rcond = s->common.rcond;
    return SOLVER_OK;
}

int sparse_solve(struct sparse *s, double *b, int nrhs)
{
    if (!s->num || !klu_solve(s->sym, s->num, s->nu, nrhs, b, &s->common))
        return SOLVER_ESINGULAR;
    return SOLVER_OK;
}

int sparse_bench_refactor_solve(struct sparse *s, double *b)
{
    if (!s->num ||
        !klu_refactor(s->Ap, s->Ai, s->Ax, s->sym, s->num, &s->common) ||
        !klu_solve(s->sym, s->num, s->nu, 1, b, &s->common))
        return SOLVER_ESINGULAR;
    return SOLVER_OK;
}
