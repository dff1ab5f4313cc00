/*
 * testutil.h: shared fixtures of the unit tests: the reference fluid, a
 * polar grid of uniform rings, and relative-error assertions that print
 * both values.
 */
#ifndef SWASHGAP_TESTUTIL_H
#define SWASHGAP_TESTUTIL_H

#include <check.h>
#include <math.h>

#include "solver/fluid.h"
#include "solver/grid.h"

#define GRID_TEST_MAX_RINGS 1024

/* HLP 32 at 52 C with constant properties: the closed forms assume them. */
static const struct fluid test_oil_const = {.rho0_kg_m3 = 849.0,
                                            .mu0_Pa_s = 0.0167,
                                            .alpha_p_1_Pa = 0.0,
                                            .k_T_1_K = 0.0,
                                            .T0_C = 52.0,
                                            .K0_Pa = 1.7e9,
                                            .K1 = 0.0,
                                            .cp_J_kgK = 2000.0,
                                            .lambda_W_mK = 0.125};

/* The same oil with the reference case's pressure and temperature
 * dependence. */
static const struct fluid test_oil_hlp32 = {.rho0_kg_m3 = 849.0,
                                            .mu0_Pa_s = 0.0167,
                                            .alpha_p_1_Pa = 1.7e-8,
                                            .k_T_1_K = 0.036,
                                            .T0_C = 52.0,
                                            .K0_Pa = 1.7e9,
                                            .K1 = 0.0,
                                            .cp_J_kgK = 2000.0,
                                            .lambda_W_mK = 0.125};

/* g: ni x nj polar grid between radii r0 and r1, rings of equal width. */
static inline void test_polar_grid(struct grid *g, int ni, int nj, double r0,
                                   double r1)
{
    double r[GRID_TEST_MAX_RINGS + 1];

    ck_assert_int_le(nj, GRID_TEST_MAX_RINGS);
    grid_faces_uniform(r, nj, r0, r1);
    ck_assert_int_eq(grid_init_polar(g, ni, nj, r), 0);
}

/* |got/want - 1| <= tol, printing both numbers when it fails. */
#define ck_assert_rel(got, want, tol)                                          \
    do {                                                                       \
        double g_ = (got), w_ = (want);                                        \
        ck_assert_msg(fabs(g_ / w_ - 1.0) <= (tol),                            \
                      "%s = %.9g, want %.9g (rel. error %.3g > %.3g)", #got,   \
                      g_, w_, fabs(g_ / w_ - 1.0), (double)(tol));             \
    } while (0)

/* |got - want| <= tol. */
#define ck_assert_abs(got, want, tol)                                          \
    do {                                                                       \
        double g_ = (got), w_ = (want);                                        \
        ck_assert_msg(fabs(g_ - w_) <= (tol),                                  \
                      "%s = %.9g, want %.9g (error %.3g > %.3g)", #got, g_,    \
                      w_, fabs(g_ - w_), (double)(tol));                       \
    } while (0)

#endif
