/*
 * sparse.c: pattern, slot maps and KLU calls of a film's linear systems
 * (see sparse.h).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dense.h"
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
    s->Ax_num = calloc((size_t)k, sizeof(double));
    s->work = malloc((size_t)(SPARSE_KRYLOV_MAXIT + 3) * (size_t)s->nu *
                     sizeof(double));
    if (!s->Ai || !s->Ax || !s->Ax_num || !s->work) {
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

/* The pattern by rows, for Gauss-Seidel and the row updates: built on
 * its first use. */
static int build_rows(struct sparse *s)
{
    int nu = s->nu, j, p, *fill;

    s->row_p = calloc((size_t)nu + 1, sizeof(int));
    s->row_slot = malloc((size_t)s->nnz * sizeof(int));
    s->row_col = malloc((size_t)s->nnz * sizeof(int));
    fill = calloc((size_t)nu, sizeof(int));
    if (!s->row_p || !s->row_slot || !s->row_col || !fill) {
        free(fill);
        free(s->row_p);
        free(s->row_slot);
        free(s->row_col);
        s->row_p = s->row_slot = s->row_col = NULL;
        return SOLVER_ENOMEM;
    }
    for (j = 0; j < nu; j++)
        for (p = s->Ap[j]; p < s->Ap[j + 1]; p++)
            s->row_p[s->Ai[p] + 1]++;
    for (j = 0; j < nu; j++)
        s->row_p[j + 1] += s->row_p[j];
    for (j = 0; j < nu; j++)
        for (p = s->Ap[j]; p < s->Ap[j + 1]; p++) {
            int r = s->Ai[p], q = s->row_p[r] + fill[r]++;

            s->row_slot[q] = p;
            s->row_col[q] = j;
        }
    /* each row's diagonal first, where Gauss-Seidel takes it from */
    for (j = 0; j < nu; j++)
        for (p = s->row_p[j]; p < s->row_p[j + 1]; p++)
            if (s->row_col[p] == j) {
                int q = s->row_p[j], slot = s->row_slot[p];

                s->row_slot[p] = s->row_slot[q];
                s->row_col[p] = s->row_col[q];
                s->row_slot[q] = slot;
                s->row_col[q] = j;
            }
    free(fill);
    return SOLVER_OK;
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
    free(s->Ax_num);
    free(s->work);
    free(s->pos_d);
    for (d = 0; d < GRID_NDIR; d++)
        free(s->pos[d]);
    free(s->pos_cL);
    free(s->pos_Lc);
    free(s->row_p);
    free(s->row_slot);
    free(s->row_col);
    free(s->rows_W);
    free(s->Ax_rows);
    free(s->rows_b);
    free(s->row_mark);
    free(s);
}

void sparse_stats_add(struct sparse_stats *to, const struct sparse_stats *from)
{
    to->factorizations += from->factorizations;
    to->reuses += from->reuses;
    to->krylov_solves += from->krylov_solves;
    to->krylov_iterations += from->krylov_iterations;
    to->krylov_fallbacks += from->krylov_fallbacks;
    to->row_updates += from->row_updates;
    to->row_update_solves += from->row_update_solves;
    to->row_update_fallbacks += from->row_update_fallbacks;
    to->gs_solves += from->gs_solves;
    to->gs_sweeps += from->gs_sweeps;
    to->gs_fallbacks += from->gs_fallbacks;
}

int sparse_factor_fresh(struct sparse *s, char *msg, size_t msz)
{
    size_t bytes = (size_t)s->nnz * sizeof(double);

    s->pending = 0;
    s->stale = 0;
    s->last_it = -1;
    s->nrows = 0;
    s->nrows_w = 0;
    if (s->num) {
        if (klu_refactor(s->Ap, s->Ai, s->Ax, s->sym, s->num, &s->common) &&
            klu_rcond(s->sym, s->num, &s->common) && s->common.rcond > 1e-12) {
            s->factorizations++;
            s->st.factorizations++;
            s->rcond = s->common.rcond;
            memcpy(s->Ax_num, s->Ax, bytes);
            return SOLVER_OK;
        }
        klu_free_numeric(&s->num, &s->common);
    }
    s->num = klu_factor(s->Ap, s->Ai, s->Ax, s->sym, &s->common);
    s->factorizations++;
    s->st.factorizations++;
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
    memcpy(s->Ax_num, s->Ax, bytes);
    return SOLVER_OK;
}

/* ---- row updates (sparse.h) ------------------------------------------ */

/* The rows of the update: those whose W is kept (s->rows[0..nrows_w))
 * and after them those in which Ax now differs from Ax_num. Returns
 * their number, or -1 when there would be more than SPARSE_ROWS_MAX. */
static int changed_rows(struct sparse *s)
{
    int p, k = s->nrows_w, i;

    for (i = 0; i < k; i++)
        s->row_mark[s->rows[i]] = 1;
    for (p = 0; p < s->nnz; p++) {
        int r = s->Ai[p];

        if (s->Ax[p] == s->Ax_num[p] || s->row_mark[r])
            continue;
        if (k == SPARSE_ROWS_MAX) {
            k = -1;
            break;
        }
        s->row_mark[r] = 1;
        s->rows[k++] = r;
    }
    for (i = 0; i < (k < 0 ? SPARSE_ROWS_MAX : k); i++)
        s->row_mark[s->rows[i]] = 0;
    return k;
}

/* sum over the changed row r's entries of its change times y */
static double row_change_dot(const struct sparse *s, int r, const double *y)
{
    double d = 0.0;
    int q;

    for (q = s->row_p[r]; q < s->row_p[r + 1]; q++) {
        int slot = s->row_slot[q];

        d += (s->Ax_rows[slot] - s->Ax_num[slot]) * y[s->row_col[q]];
    }
    return d;
}

/* The row update of Ax on the LU of Ax_num (sparse.h): 0, or -1 when it
 * is refused (more rows than SPARSE_ROWS_MAX, a near singular
 * capacitance matrix, no memory), the caller factorising instead. W's
 * columns depend on the LU alone, so those of earlier updates on it are
 * kept and only a new row's is solved for; a row whose values went back
 * to the LU's is a row of the identity in C. */
static int row_update(struct sparse *s)
{
    size_t nu = (size_t)s->nu;
    int k, i, j, nw = s->nrows_w;
    double big = 1.0;

    s->nrows = 0;
    if (!s->rows_W) {
        s->rows_W = malloc(SPARSE_ROWS_MAX * nu * sizeof(double));
        s->Ax_rows = malloc((size_t)s->nnz * sizeof(double));
        s->row_mark = calloc(nu, 1);
        if (!s->rows_W || !s->Ax_rows || !s->row_mark) {
            free(s->rows_W);
            free(s->Ax_rows);
            free(s->row_mark);
            s->rows_W = s->Ax_rows = NULL;
            s->row_mark = NULL;
            return -1;
        }
    }
    if (!s->row_p && build_rows(s))
        return -1;
    k = changed_rows(s);
    if (k < 0)
        return -1;
    if (k > nw) {
        double *W = s->rows_W + (size_t)nw * nu;

        memset(W, 0, (size_t)(k - nw) * nu * sizeof(double));
        for (i = nw; i < k; i++)
            W[(size_t)(i - nw) * nu + (size_t)s->rows[i]] = 1.0;
        if (!klu_solve(s->sym, s->num, s->nu, k - nw, W, &s->common))
            return -1;
        s->nrows_w = k;
        s->st.row_update_solves += k - nw;
    }
    memcpy(s->Ax_rows, s->Ax, (size_t)s->nnz * sizeof(double));
    s->nrows = k;
    for (i = 0; i < k; i++)
        for (j = 0; j < k; j++) {
            s->rows_C[i][j] =
                (i == j) +
                row_change_dot(s, s->rows[i], s->rows_W + (size_t)j * nu);
            big = fmax(big, fabs(s->rows_C[i][j]));
        }
    /* refused where a pivot of C's LU is below SPARSE_ROWS_PIVOT of its
     * largest entry or of the identity's 1 (C = I + D W: a pivot far
     * below both is the cancellation of a near singular update) */
    if (!isfinite(big) || dense_lu(k, SPARSE_ROWS_MAX, &s->rows_C[0][0],
                                   s->rows_piv, SPARSE_ROWS_PIVOT * big)) {
        s->nrows = 0;
        s->st.row_update_fallbacks++;
        return -1;
    }
    s->rows_checked = 0;
    s->st.row_updates++;
    return 0;
}

/* y -= W C^-1 D y: the solution of the updated matrix from y = A^-1 b. */
static void row_correct(const struct sparse *s, double *y)
{
    double t[SPARSE_ROWS_MAX];
    size_t nu = (size_t)s->nu, c;
    int i;

    for (i = 0; i < s->nrows; i++)
        t[i] = row_change_dot(s, s->rows[i], y);
    dense_lu_solve(s->nrows, SPARSE_ROWS_MAX, &s->rows_C[0][0], s->rows_piv, t);
    for (i = 0; i < s->nrows; i++) {
        const double *w = s->rows_W + (size_t)i * nu;

        for (c = 0; c < nu; c++)
            y[c] -= t[i] * w[c];
    }
}

/* max_i |b - A x|_i / (|A_i| |x|_max + |b_i|) for the updated matrix,
 * |A_i| the sum of row i's magnitudes (infinite if not finite): the
 * backward error of x normwise in x, row by row. Componentwise in x it
 * would not do: the Woodbury correction satisfies a changed row by
 * cancellation, at the round-off of y rather than of x. */
static double backward_error(const struct sparse *s, const double *b,
                             const double *x)
{
    double *res = s->work, *mag = s->work + s->nu, w = 0.0, xmax = 0.0;
    int i, j, p;

    for (i = 0; i < s->nu; i++) {
        res[i] = b[i];
        mag[i] = 0.0;
        xmax = fmax(xmax, fabs(x[i]));
    }
    for (j = 0; j < s->nu; j++)
        for (p = s->Ap[j]; p < s->Ap[j + 1]; p++) {
            res[s->Ai[p]] -= s->Ax_rows[p] * x[j];
            mag[s->Ai[p]] += fabs(s->Ax_rows[p]);
        }
    for (i = 0; i < s->nu; i++) {
        double d = mag[i] * xmax + fabs(b[i]);
        double e = d > 0.0 ? fabs(res[i]) / d : fabs(res[i]);

        if (!isfinite(e))
            return INFINITY;
        w = fmax(w, e);
    }
    return w;
}

/* The right-hand sides on the row update in use. Those of the first
 * solve on an update are checked by their backward error (later ones
 * share its W and C); one beyond SPARSE_ROWS_BERR has them all solved
 * again on a fresh factorisation. */
static int solve_rows(struct sparse *s, double *b, int nrhs)
{
    size_t nu = (size_t)s->nu, sz = (size_t)nrhs * nu * sizeof(double);
    int r, check = !s->rows_checked;
    char msg[128];

    if (check && nrhs > s->rows_b_cap) {
        double *nb = realloc(s->rows_b, sz);

        if (!nb)
            return SOLVER_ENOMEM;
        s->rows_b = nb;
        s->rows_b_cap = nrhs;
    }
    if (check)
        memcpy(s->rows_b, b, sz);
    if (!klu_solve(s->sym, s->num, s->nu, nrhs, b, &s->common))
        return SOLVER_ESINGULAR;
    for (r = 0; r < nrhs; r++)
        row_correct(s, b + (size_t)r * nu);
    if (!check)
        return SOLVER_OK;
    s->rows_checked = 1;
    for (r = 0; r < nrhs; r++)
        if (!(backward_error(s, s->rows_b + (size_t)r * nu,
                             b + (size_t)r * nu) <= SPARSE_ROWS_BERR))
            break;
    if (r == nrhs)
        return SOLVER_OK;
    s->st.row_update_fallbacks++;
    if (sparse_factor_fresh(s, msg, sizeof(msg)))
        return SOLVER_ESINGULAR;
    memcpy(b, s->rows_b, sz);
    if (!klu_solve(s->sym, s->num, s->nu, nrhs, b, &s->common))
        return SOLVER_ESINGULAR;
    return SOLVER_OK;
}

int sparse_factor(struct sparse *s, char *msg, size_t msz)
{
    size_t bytes = (size_t)s->nnz * sizeof(double);

    if (s->num && memcmp(s->Ax, s->Ax_num, bytes) == 0) {
        s->pending = 0;
        s->nrows = 0;
        s->st.reuses++;
        return SOLVER_OK;
    }
    if (s->num && s->nrows > 0 && memcmp(s->Ax, s->Ax_rows, bytes) == 0) {
        s->st.reuses++;
        return SOLVER_OK;
    }
    if (s->num && !s->krylov && row_update(s) == 0)
        return SOLVER_OK;
    if (s->num && s->krylov && !s->stale) {
        s->pending = 1;
        s->last_it = -1;
        return SOLVER_OK;
    }
    return sparse_factor_fresh(s, msg, msz);
}

/* y = A x for the values in Ax (column by column). */
static void matvec(const struct sparse *s, const double *x, double *y)
{
    int j, p;

    memset(y, 0, (size_t)s->nu * sizeof(double));
    for (j = 0; j < s->nu; j++) {
        double xj = x[j];

        if (xj == 0.0)
            continue;
        for (p = s->Ap[j]; p < s->Ap[j + 1]; p++)
            y[s->Ai[p]] += s->Ax[p] * xj;
    }
}

static double dot(int n, const double *a, const double *b)
{
    double d = 0.0;
    int i;

    for (i = 0; i < n; i++)
        d += a[i] * b[i];
    return d;
}

/* GMRES for A x = b, left-preconditioned by the LU in num (M^-1 A x =
 * M^-1 b), from x = 0, to SPARSE_KRYLOV_TOL of |M^-1 b|: with M near A,
 * the preconditioned residual measures the error of x itself, row scale
 * aside (a film's rows differ by orders of magnitude, so the plain
 * residual would not). b is overwritten with x. Returns the iterations
 * taken, or -1 when it did not converge within SPARSE_KRYLOV_MAXIT (b is
 * then garbage). */
static int gmres(struct sparse *s, double *b)
{
    enum { M = SPARSE_KRYLOV_MAXIT };
    int nu = s->nu, k, i, it = -1;
    double *V = s->work, *z = V + (size_t)(M + 1) * (size_t)nu;
    double H[M + 1][M], cs[M], sn[M], g[M + 1], beta;

    memcpy(V, b, (size_t)nu * sizeof(double));
    if (!klu_solve(s->sym, s->num, nu, 1, V, &s->common))
        return -1;
    beta = sqrt(dot(nu, V, V));
    if (beta == 0.0) {
        memset(b, 0, (size_t)nu * sizeof(double));
        return 0;
    }
    if (!isfinite(beta))
        return -1;
    for (i = 0; i < nu; i++)
        V[i] /= beta;
    memset(g, 0, sizeof(g));
    g[0] = beta;
    for (k = 0; k < M; k++) {
        double *w = V + (size_t)(k + 1) * (size_t)nu, hn, den;

        matvec(s, V + (size_t)k * (size_t)nu, w);
        if (!klu_solve(s->sym, s->num, nu, 1, w, &s->common))
            return -1;
        for (i = 0; i <= k; i++) {
            const double *vi = V + (size_t)i * (size_t)nu;
            double h = dot(nu, w, vi);
            int q;

            H[i][k] = h;
            for (q = 0; q < nu; q++)
                w[q] -= h * vi[q];
        }
        hn = sqrt(dot(nu, w, w));
        if (!isfinite(hn))
            return -1;
        H[k + 1][k] = hn;
        if (hn > 0.0)
            for (i = 0; i < nu; i++)
                w[i] /= hn;
        for (i = 0; i < k; i++) {
            double t = cs[i] * H[i][k] + sn[i] * H[i + 1][k];

            H[i + 1][k] = -sn[i] * H[i][k] + cs[i] * H[i + 1][k];
            H[i][k] = t;
        }
        den = hypot(H[k][k], H[k + 1][k]);
        if (!(den > 0.0))
            return -1;
        cs[k] = H[k][k] / den;
        sn[k] = H[k + 1][k] / den;
        H[k][k] = den;
        H[k + 1][k] = 0.0;
        g[k + 1] = -sn[k] * g[k];
        g[k] = cs[k] * g[k];
        if (fabs(g[k + 1]) <= SPARSE_KRYLOV_TOL * beta || hn == 0.0) {
            it = k + 1;
            break;
        }
    }
    if (it < 0)
        return -1;
    /* H y = g, x = V y */
    for (i = it - 1; i >= 0; i--) {
        int q;

        for (q = i + 1; q < it; q++)
            g[i] -= H[i][q] * g[q];
        g[i] /= H[i][i];
    }
    memset(z, 0, (size_t)nu * sizeof(double));
    for (i = 0; i < it; i++) {
        const double *vi = V + (size_t)i * (size_t)nu;
        int q;

        for (q = 0; q < nu; q++)
            z[q] += g[i] * vi[q];
    }
    for (i = 0; i < nu; i++)
        if (!isfinite(z[i]))
            return -1;
    memcpy(b, z, (size_t)nu * sizeof(double));
    return it;
}

/* The right-hand sides of a pending matrix: GMRES each, unless the last
 * one's iterations say a factorisation is cheaper for those left. A
 * GMRES that fails is the fallback: the matrix is factorised and what is
 * left solved directly. Returns 0, or how many right-hand sides are left
 * for a direct solve after a factorisation (-1 if that failed). */
static int solve_pending(struct sparse *s, double *b, int nrhs)
{
    double *copy = s->work + (size_t)(SPARSE_KRYLOV_MAXIT + 2) * s->nu;
    size_t sz = (size_t)s->nu * sizeof(double);
    char msg[128];
    int r;

    for (r = 0; r < nrhs; r++) {
        double *br = b + (size_t)r * (size_t)s->nu;
        int left = nrhs - r, it;

        if (s->last_it >= 0 &&
            left * 1.5 * (s->last_it + 1) > SPARSE_FACTOR_COST + left)
            return sparse_factor_fresh(s, msg, sizeof(msg)) ? -1 : r;
        memcpy(copy, br, sz);
        it = gmres(s, br);
        if (it < 0) {
            memcpy(br, copy, sz);
            s->st.krylov_fallbacks++;
            return sparse_factor_fresh(s, msg, sizeof(msg)) ? -1 : r;
        }
        s->st.krylov_solves++;
        s->st.krylov_iterations += it;
        s->last_it = it;
        if (it > SPARSE_KRYLOV_REFRESH)
            s->stale = 1;
    }
    return nrhs;
}

int sparse_solve(struct sparse *s, double *b, int nrhs)
{
    int done = 0;

    if (!s->num)
        return SOLVER_ESINGULAR;
    if (s->nrows > 0)
        return solve_rows(s, b, nrhs);
    if (s->pending) {
        done = solve_pending(s, b, nrhs);
        if (done < 0)
            return SOLVER_ESINGULAR;
        if (done == nrhs)
            return SOLVER_OK;
    }
    if (!klu_solve(s->sym, s->num, s->nu, nrhs - done,
                   b + (size_t)done * (size_t)s->nu, &s->common))
        return SOLVER_ESINGULAR;
    return SOLVER_OK;
}

/* One Gauss-Seidel pass over the rows from r0 by dr: the largest change
 * of an unknown, or NAN for a zero or non-finite diagonal. */
static double gs_pass(const struct sparse *s, const double *b, double *x,
                      int r0, int dr)
{
    double change = 0.0;
    int r, q;

    for (r = r0; r >= 0 && r < s->nu; r += dr) {
        double sum = b[r], d = s->Ax[s->row_slot[s->row_p[r]]], xr;

        for (q = s->row_p[r] + 1; q < s->row_p[r + 1]; q++)
            sum -= s->Ax[s->row_slot[q]] * x[s->row_col[q]];
        xr = sum / d;
        if (!(d != 0.0) || !isfinite(xr))
            return NAN;
        /* not fmax(): a libm call per row; a NaN in x is replaced by
         * the finite xr, and the backward pass measures it */
        if (fabs(xr - x[r]) > change)
            change = fabs(xr - x[r]);
        x[r] = xr;
    }
    return change;
}

int sparse_gauss_seidel(struct sparse *s, const double *b, double *x)
{
    double last = INFINITY;
    int it, k;

    if (!s->row_p && build_rows(s))
        return -1;
    s->st.gs_solves++;
    for (it = 1; it <= SPARSE_GS_MAX_SWEEPS; it++) {
        double change, scale = 0.0, rate;

        /* the larger change of the two passes, NaN if either failed
         * (fmax() would drop a NaN) */
        change = gs_pass(s, b, x, 0, 1);
        if (!isnan(change)) {
            double back = gs_pass(s, b, x, s->nu - 1, -1);

            if (isnan(back) || back > change)
                change = back;
        }
        s->st.gs_sweeps++;
        if (isnan(change))
            break;
        for (k = 0; k < s->nu; k++)
            if (fabs(x[k]) > scale)
                scale = fabs(x[k]);
        if (change <= SPARSE_GS_TOL * scale)
            return it;
        /* the sweeps still needed at the contraction seen so far */
        rate = change / last;
        last = change;
        if (it >= SPARSE_GS_PROBE &&
            (!(rate < 1.0) || log(SPARSE_GS_TOL * scale / change) / log(rate) >
                                  SPARSE_GS_MAX_SWEEPS - it))
            break;
    }
    s->st.gs_fallbacks++;
    return -1;
}

int sparse_bench_refactor_solve(struct sparse *s, double *b)
{
    if (!s->num ||
        !klu_refactor(s->Ap, s->Ai, s->Ax, s->sym, s->num, &s->common) ||
        !klu_solve(s->sym, s->num, s->nu, 1, b, &s->common))
        return SOLVER_ESINGULAR;
    return SOLVER_OK;
}
