/*
 * dense.c: the LU of a small dense matrix (see dense.h).
 */
#include <math.h>

#include "dense.h"

int dense_lu(int n, int ld, double *A, int *piv, double min_pivot)
{
    int i, j, q;

    for (j = 0; j < n; j++) {
        int p = j;

        for (i = j + 1; i < n; i++)
            if (fabs(A[i * ld + j]) > fabs(A[p * ld + j]))
                p = i;
        if (!(fabs(A[p * ld + j]) > min_pivot) || !isfinite(A[p * ld + j]))
            return -1;
        piv[j] = p;
        for (q = 0; q < n && p != j; q++) {
            double t = A[j * ld + q];

            A[j * ld + q] = A[p * ld + q];
            A[p * ld + q] = t;
        }
        for (i = j + 1; i < n; i++) {
            double l = A[i * ld + j] /= A[j * ld + j];

            for (q = j + 1; q < n; q++)
                A[i * ld + q] -= l * A[j * ld + q];
        }
    }
    return 0;
}

void dense_lu_solve(int n, int ld, const double *A, const int *piv, double *b)
{
    int i, j;

    for (j = 0; j < n; j++) {
        double t = b[j];

        b[j] = b[piv[j]];
        b[piv[j]] = t;
    }
    for (j = 0; j < n; j++)
        for (i = j + 1; i < n; i++)
            b[i] -= A[i * ld + j] * b[j];
    for (j = n - 1; j >= 0; j--) {
        for (i = j + 1; i < n; i++)
            b[j] -= A[j * ld + i] * b[i];
        b[j] /= A[j * ld + j];
    }
}
