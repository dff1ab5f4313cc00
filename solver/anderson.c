/*
 * anderson.c: Anderson acceleration (see anderson.h). The least-squares
 * problem has at most ANDERSON_MAX_DEPTH unknowns: it is solved through
 * its normal equations with a small Tikhonov term, by Cholesky.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "anderson.h"

struct anderson {
    size_t n;
    int m, k;    /* depth, differences stored */
    int head;    /* ring-buffer slot of the next difference */
    double best; /* smallest residual norm seen */
    double *f_prev, *g_prev;
    double *dF, *dG; /* m x n, ring buffers */
    int have_prev;
};

struct anderson *anderson_create(size_t n, int m)
{
    struct anderson *a;

    if (m < 1 || m > ANDERSON_MAX_DEPTH)
        return NULL;
    a = calloc(1, sizeof(*a));
    if (!a)
        return NULL;
    a->n = n;
    a->m = m;
    a->f_prev = malloc((n ? n : 1) * sizeof(double));
    a->g_prev = malloc((n ? n : 1) * sizeof(double));
    a->dF = malloc((size_t)m * (n ? n : 1) * sizeof(double));
    a->dG = malloc((size_t)m * (n ? n : 1) * sizeof(double));
    if (!a->f_prev || !a->g_prev || !a->dF || !a->dG) {
        anderson_destroy(a);
        return NULL;
    }
    anderson_reset(a);
    return a;
}

void anderson_destroy(struct anderson *a)
{
    if (!a)
        return;
    free(a->f_prev);
    free(a->g_prev);
    free(a->dF);
    free(a->dG);
    free(a);
}

void anderson_reset(struct anderson *a)
{
    a->k = 0;
    a->head = 0;
    a->have_prev = 0;
    a->best = INFINITY;
}

/* Solves the k x k symmetric positive system A y = b by Cholesky (in
 * place); returns -1 if it is not positive definite. */
static int cholesky_solve(double *A, double *b, int k)
{
    int i, j, l;

    for (j = 0; j < k; j++) {
        double d = A[j * k + j];

        for (l = 0; l < j; l++)
            d -= A[j * k + l] * A[j * k + l];
        if (!(d > 0.0))
            return -1;
        A[j * k + j] = sqrt(d);
        for (i = j + 1; i < k; i++) {
            double s = A[i * k + j];

            for (l = 0; l < j; l++)
                s -= A[i * k + l] * A[j * k + l];
            A[i * k + j] = s / A[j * k + j];
        }
    }
    for (i = 0; i < k; i++) {
        for (l = 0; l < i; l++)
            b[i] -= A[i * k + l] * b[l];
        b[i] /= A[i * k + i];
    }
    for (i = k - 1; i >= 0; i--) {
        for (l = i + 1; l < k; l++)
            b[i] -= A[l * k + i] * b[l];
        b[i] /= A[i * k + i];
    }
    return 0;
}

double anderson_step(struct anderson *a, double *x, const double *g)
{
    size_t n = a->n, q;
    double fmax = 0.0, fnorm = 0.0;
    double A[ANDERSON_MAX_DEPTH * ANDERSON_MAX_DEPTH], b[ANDERSON_MAX_DEPTH];
    int i, j, k;

    for (q = 0; q < n; q++) {
        double fq = g[q] - x[q];

        fmax = fmax > fabs(fq) ? fmax : fabs(fq);
        fnorm += fq * fq;
    }
    fnorm = sqrt(fnorm);
    if (fnorm > 10.0 * a->best) {
        /* the acceleration went astray: restart with a damped plain step */
        anderson_reset(a);
        for (q = 0; q < n; q++)
            x[q] += 0.5 * (g[q] - x[q]);
        return fmax;
    }
    if (fnorm < a->best)
        a->best = fnorm;
    if (a->have_prev) {
        double *df = a->dF + (size_t)a->head * n;
        double *dg = a->dG + (size_t)a->head * n;

        for (q = 0; q < n; q++) {
            df[q] = (g[q] - x[q]) - a->f_prev[q];
            dg[q] = g[q] - a->g_prev[q];
        }
        a->head = (a->head + 1) % a->m;
        if (a->k < a->m)
            a->k++;
    }
    for (q = 0; q < n; q++) {
        a->f_prev[q] = g[q] - x[q];
        a->g_prev[q] = g[q];
    }
    a->have_prev = 1;
    k = a->k;
    if (k > 0) {
        double trace = 0.0;

        for (i = 0; i < k; i++) {
            const double *fi = a->dF + (size_t)i * n;

            b[i] = 0.0;
            for (q = 0; q < n; q++)
                b[i] += fi[q] * a->f_prev[q];
            for (j = 0; j <= i; j++) {
                const double *fj = a->dF + (size_t)j * n;
                double s = 0.0;

                for (q = 0; q < n; q++)
                    s += fi[q] * fj[q];
                A[i * k + j] = A[j * k + i] = s;
            }
            trace += A[i * k + i];
        }
        for (i = 0; i < k; i++)
            A[i * k + i] += 1e-10 * trace / k;
        if (cholesky_solve(A, b, k) == 0) {
            for (q = 0; q < n; q++) {
                double xq = g[q];

                for (i = 0; i < k; i++)
                    xq -= b[i] * a->dG[(size_t)i * n + q];
                x[q] = xq;
            }
            return fmax;
        }
        anderson_reset(a);
    }
    memcpy(x, g, n * sizeof(double));
    return fmax;
}
