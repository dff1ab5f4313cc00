/*
 * test_krylov_vectors.c: the compiled vector kernels (krylov_vectors.h)
 * give SUNDIALS' own results bit for bit: each kernel against
 * nvector_serial.c's on lengths and counts that leave every remainder of
 * the four-at-a-time loops, with the aliasing SPGMR uses; and a whole
 * GMRES solve, iterations and solution, with and without them.
 */
#include <string.h>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_spgmr.h>

#include "solver/krylov_vectors.h"
#include "suites.h"
#include "testutil.h"

#define MAXV 11

/* Reproducible values in (-1, 1) with every bit of the mantissa used. */
static double next(unsigned long *s)
{
    *s = *s * 6364136223846793005UL + 1442695040888963407UL;
    return (double)(*s >> 11) / (double)(1UL << 52) - 1.0;
}

static void fill(N_Vector v, unsigned long *s)
{
    sunindextype j;

    for (j = 0; j < NV_LENGTH_S(v); j++)
        NV_Ith_S(v, j) = next(s);
}

static int same(N_Vector a, N_Vector b)
{
    return !memcmp(NV_DATA_S(a), NV_DATA_S(b),
                   (size_t)NV_LENGTH_S(a) * sizeof(double));
}

START_TEST(kernels_are_sundials_own_bit_for_bit)
{
    static const sunindextype lengths[] = {1, 3, 4, 7, 576};
    SUNContext ctx;
    unsigned long seed = 12345;
    size_t l;

    ck_assert_int_eq(SUNContext_Create(NULL, &ctx), 0);
    for (l = 0; l < sizeof(lengths) / sizeof(lengths[0]); l++) {
        N_Vector ours = N_VNew_Serial(lengths[l], ctx), x[MAXV], z, zref;
        double c[MAXV], d[MAXV], dref[MAXV];
        int nvec, i;

        ck_assert_ptr_nonnull(ours);
        ck_assert_int_eq(krylov_vectors_use(ours), 0);
        for (i = 0; i < MAXV; i++) {
            x[i] = N_VClone(ours); /* a clone carries the kernels */
            fill(x[i], &seed);
            c[i] = next(&seed);
        }
        z = N_VClone(ours);
        zref = N_VNew_Serial(lengths[l], ctx);
        for (nvec = 1; nvec <= MAXV; nvec++) {
            int alias;

            N_VDotProdMulti(nvec, x[0], x, d);
            N_VDotProdMulti_Serial(nvec, x[0], x, dref);
            ck_assert_msg(!memcmp(d, dref, (size_t)nvec * sizeof(double)),
                          "dot products: n %ld, %d vectors", (long)lengths[l],
                          nvec);
            ck_assert(N_VDotProd(x[1], x[2]) == N_VDotProd_Serial(x[1], x[2]));
            /* z apart; z as the first term with weight 1 and another; z as
             * a later term (SUNDIALS' own then) */
            for (alias = 0; alias < 4; alias++) {
                N_Vector xo[MAXV], xr[MAXV];
                double cc[MAXV];
                int at = alias == 3 ? nvec - 1 : 0;

                memcpy(xo, x, sizeof(xo));
                memcpy(xr, x, sizeof(xr));
                memcpy(cc, c, sizeof(cc));
                if (alias == 1)
                    cc[0] = 1.0;
                fill(z, &seed);
                N_VScale_Serial(1.0, z, zref);
                if (alias) {
                    xo[at] = z;
                    xr[at] = zref;
                }
                N_VLinearCombination(nvec, cc, xo, z);
                N_VLinearCombination_Serial(nvec, cc, xr, zref);
                ck_assert_msg(same(z, zref),
                              "linear combination: n %ld, %d vectors, "
                              "alias %d",
                              (long)lengths[l], nvec, alias);
            }
        }
        for (i = -1; i <= 1; i++) {
            N_VScale(i == 0 ? 0.37 : (double)i, x[3], z);
            N_VScale_Serial(i == 0 ? 0.37 : (double)i, x[3], zref);
            ck_assert(same(z, zref));
        }
        for (i = 0; i < MAXV; i++)
            N_VDestroy(x[i]);
        N_VDestroy(z);
        N_VDestroy(zref);
        N_VDestroy(ours);
    }
    SUNContext_Free(&ctx);
}
END_TEST

/* A nonsymmetric tridiagonal operator with a skew part, as the film's
 * transport gives the coupled operator: z = (2 + 0.1 i/n) v_i - 1.3
 * v_(i-1) - 0.4 v_(i+1). */
static int tridiagonal(void *data, N_Vector v, N_Vector z)
{
    const double *vv = NV_DATA_S(v);
    double *zz = NV_DATA_S(z);
    sunindextype n = NV_LENGTH_S(v), i;

    (void)data;
    for (i = 0; i < n; i++)
        zz[i] = (2.0 + 0.1 * (double)i / (double)n) * vv[i] -
                (i > 0 ? 1.3 * vv[i - 1] : 0.0) -
                (i + 1 < n ? 0.4 * vv[i + 1] : 0.0);
    return 0;
}

/* One unpreconditioned SPGMR solve with classical Gram-Schmidt on n = 301
 * from x = 0; fast: with the kernels. */
static int gmres(SUNContext ctx, int fast, N_Vector x)
{
    N_Vector b = N_VNew_Serial(NV_LENGTH_S(x), ctx);
    SUNLinearSolver ls;
    unsigned long seed = 99;
    int iters;

    ck_assert_ptr_nonnull(b);
    if (fast)
        ck_assert_int_eq(krylov_vectors_use(b), 0);
    else
        ck_assert_int_eq(N_VEnableFusedOps_Serial(b, SUNTRUE), 0);
    fill(b, &seed);
    ls = SUNLinSol_SPGMR(b, SUN_PREC_NONE, 80, ctx);
    ck_assert_ptr_nonnull(ls);
    ck_assert_int_eq(SUNLinSol_SPGMRSetGSType(ls, SUN_CLASSICAL_GS), 0);
    ck_assert_int_eq(SUNLinSolSetATimes(ls, NULL, tridiagonal), 0);
    ck_assert_int_eq(SUNLinSolInitialize(ls), 0);
    N_VConst(0.0, x);
    ck_assert_int_eq(SUNLinSolSolve(ls, NULL, x, b, 1e-6), 0);
    iters = SUNLinSolNumIters(ls);
    SUNLinSolFree(ls);
    N_VDestroy(b);
    return iters;
}

START_TEST(gmres_solve_is_the_same_with_them)
{
    SUNContext ctx;
    N_Vector x, xref;
    int it, itref;

    ck_assert_int_eq(SUNContext_Create(NULL, &ctx), 0);
    x = N_VNew_Serial(301, ctx);
    xref = N_VNew_Serial(301, ctx);
    it = gmres(ctx, 1, x);
    itref = gmres(ctx, 0, xref);
    ck_assert_int_eq(it, itref);
    ck_assert_int_gt(it, 10); /* enough of a basis to orthogonalise */
    ck_assert(same(x, xref));
    N_VDestroy(x);
    N_VDestroy(xref);
    SUNContext_Free(&ctx);
}
END_TEST

Suite *krylov_vectors_suite(void)
{
    Suite *s = suite_create("krylov_vectors");
    TCase *tc = tcase_create("core");

    tcase_add_test(tc, kernels_are_sundials_own_bit_for_bit);
    tcase_add_test(tc, gmres_solve_is_the_same_with_them);
    suite_add_tcase(s, tc);
    return s;
}
