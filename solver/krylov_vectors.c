/*
 * krylov_vectors.c: compiled kernels for SPGMR's serial vectors (see
 * krylov_vectors.h for why). Each sum is accumulated element by element
 * in index order, as nvector_serial.c does, so that the results are its
 * own to the last bit.
 */
#include "krylov_vectors.h"

/* x . y, one sum in index order */
static realtype dot(N_Vector x, N_Vector y)
{
    const realtype *xd = NV_DATA_S(x), *yd = NV_DATA_S(y);
    sunindextype n = NV_LENGTH_S(x), j;
    realtype s = 0.0;

    for (j = 0; j < n; j++)
        s += xd[j] * yd[j];
    return s;
}

/* z = c x (SUNDIALS' copy where c = 1 and negation where c = -1 are this
 * product exactly) */
static void scale(realtype c, N_Vector x, N_Vector z)
{
    const realtype *xd = NV_DATA_S(x);
    realtype *zd = NV_DATA_S(z);
    sunindextype n = NV_LENGTH_S(x), j;

    for (j = 0; j < n; j++)
        zd[j] = c * xd[j];
}

/* d[i] = x . Y[i], four at a time: a pass over x feeds four sums */
static int dot_multi(int nvec, N_Vector x, N_Vector *Y, realtype *d)
{
    const realtype *xd = NV_DATA_S(x);
    sunindextype n = NV_LENGTH_S(x), j;
    int i = 0;

    for (; i + 4 <= nvec; i += 4) {
        const realtype *y0 = NV_DATA_S(Y[i]), *y1 = NV_DATA_S(Y[i + 1]);
        const realtype *y2 = NV_DATA_S(Y[i + 2]), *y3 = NV_DATA_S(Y[i + 3]);
        realtype s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;

        for (j = 0; j < n; j++) {
            realtype xj = xd[j];

            s0 += xj * y0[j];
            s1 += xj * y1[j];
            s2 += xj * y2[j];
            s3 += xj * y3[j];
        }
        d[i] = s0;
        d[i + 1] = s1;
        d[i + 2] = s2;
        d[i + 3] = s3;
    }
    for (; i < nvec; i++)
        d[i] = dot(x, Y[i]);
    return 0;
}

/* z = sum c[i] X[i], the terms added to each element in the order of i.
 * Two terms or fewer, or a z that is one of X[1..], go to SUNDIALS' own
 * (its special cases; an X[i] overwritten before it is read). */
static int linear_combination(int nvec, realtype *c, N_Vector *X, N_Vector z)
{
    realtype *zd = NV_DATA_S(z);
    sunindextype n = NV_LENGTH_S(z), j;
    int i;

    for (i = 1; i < nvec; i++)
        if (X[i] == z)
            break;
    if (nvec < 3 || i < nvec)
        return N_VLinearCombination_Serial(nvec, c, X, z);
    /* the first term, and with it the next two */
    {
        const realtype *x0 = NV_DATA_S(X[0]), *x1 = NV_DATA_S(X[1]);
        const realtype *x2 = NV_DATA_S(X[2]);
        realtype c0 = c[0], c1 = c[1], c2 = c[2];

        for (j = 0; j < n; j++) {
            realtype s = c0 * x0[j]; /* exact where c0 = 1, x0 = z */

            s += c1 * x1[j];
            s += c2 * x2[j];
            zd[j] = s;
        }
    }
    /* the rest four at a time: one pass over z for four terms */
    for (i = 3; i + 4 <= nvec; i += 4) {
        const realtype *x0 = NV_DATA_S(X[i]), *x1 = NV_DATA_S(X[i + 1]);
        const realtype *x2 = NV_DATA_S(X[i + 2]), *x3 = NV_DATA_S(X[i + 3]);
        realtype c0 = c[i], c1 = c[i + 1], c2 = c[i + 2], c3 = c[i + 3];

        for (j = 0; j < n; j++) {
            realtype s = zd[j];

            s += c0 * x0[j];
            s += c1 * x1[j];
            s += c2 * x2[j];
            s += c3 * x3[j];
            zd[j] = s;
        }
    }
    for (; i < nvec; i++) {
        const realtype *xi = NV_DATA_S(X[i]);
        realtype ci = c[i];

        for (j = 0; j < n; j++)
            zd[j] += ci * xi[j];
    }
    return 0;
}

int krylov_vectors_use(N_Vector v)
{
    if (!v || N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL ||
        N_VEnableFusedOps_Serial(v, SUNTRUE))
        return -1;
    v->ops->nvscale = scale;
    v->ops->nvdotprod = dot;
    v->ops->nvdotprodmulti = dot_multi;
    v->ops->nvlinearcombination = linear_combination;
    return 0;
}
