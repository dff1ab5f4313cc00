/*
 * test_deflection.c: the elastic deflection of a gap face (deflection.h,
 * halfspace.h) against the closed forms of the elastic half-space, its
 * influence matrix's symmetry and reciprocity, its grid convergence and
 * the finite-element matrix file (the film coupled to it:
 * test_deflection_couple.c).
 * Conventions: E' is the composite modulus, 1/E' = (1 - nu^2)/E for one
 * body on a rigid counterpart, so the (1 - nu^2) p a / E is
 * p a / E' here.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "solver/deflection.h"
#include "solver/errors.h"
#include "solver/film.h"
#include "suites.h"
#include "testutil.h"

#define E_PRIME 1e11 /* Pa: a steel face on a rigid counterpart */

/* ---- fixtures ---------------------------------------------------------- */

static struct deflection *halfspace(const struct grid *g,
                                    enum deflection_product pr)
{
    struct deflection *d = deflection_create(g);
    int rc;

    ck_assert_ptr_nonnull(d);
    rc = deflection_set_halfspace(d, E_PRIME, pr);
    ck_assert_msg(rc == 0, "set_halfspace: %s", deflection_errmsg(d));
    return d;
}

/* Complete elliptic integrals K(k), E(k) by the arithmetic-geometric mean
 * (modulus k, 0 <= k < 1): converges quadratically to round-off. */
static double elliptic(double k, double *K)
{
    double a = 1.0, b = sqrt(1.0 - k * k), c, s = 0.5 * k * k, p = 0.5;
    int it;

    for (it = 0; it < 40; it++) {
        double an = 0.5 * (a + b);

        c = 0.5 * (a - b);
        b = sqrt(a * b);
        a = an;
        p *= 2.0;
        s += p * c * c;
        if (fabs(c) < 1e-17)
            break;
    }
    *K = M_PI / (2.0 * a);
    return *K * (1.0 - s);
}

/* Deflection at radius r of a uniform pressure p on the circle of radius
 * a (Johnson, Contact Mechanics, 3.4): 4 p a E(r/a) / (pi E') inside,
 * 4 p r (E(a/r) - (1 - a^2/r^2) K(a/r)) / (pi E') outside. */
static double circle_w(double p, double a, double r)
{
    double K, E;

    if (r < a) {
        E = elliptic(r / a, &K);
        return 4.0 * p * a * E / (M_PI * E_PRIME);
    }
    E = elliptic(a / r, &K);
    return 4.0 * p * r * (E - (1.0 - a * a / (r * r)) * K) / (M_PI * E_PRIME);
}

/* Love's deflection at (x, y) of a uniform p on |x'| <= a, |y'| <= b, in
 * the logarithmic form of Johnson (3.25), not the form the solver uses. */
static double love_w(double p, double a, double b, double x, double y)
{
    double xp = x + a, xm = x - a, yp = y + b, ym = y - b;
    double rpp = hypot(xp, yp), rpm = hypot(xp, ym);
    double rmp = hypot(xm, yp), rmm = hypot(xm, ym);

    return p / (M_PI * E_PRIME) *
           (xp * log((yp + rpp) / (ym + rpm)) +
            yp * log((xp + rpp) / (xm + rmp)) +
            xm * log((ym + rmm) / (yp + rmp)) +
            ym * log((xm + rmm) / (xp + rpm)));
}

/* ---- the composite modulus -------------------------------------------- */

START_TEST(composite_modulus)
{
    /* Steel on steel: 1/E' = 2 (1 - 0.3^2) / 210 GPa = 115.4 GPa; on a
     * rigid plate E/(1 - nu^2) = 230.8 GPa; steel on bronze (110 GPa,
     * 0.34). Exact formulas: 1e-15 is round-off. */
    struct deflection_body steel = {210e9, 0.3}, bronze = {110e9, 0.34};
    struct deflection_body rigid = {INFINITY, 0.3}, bad;
    double E;

    ck_assert_int_eq(deflection_composite_modulus(&steel, &steel, &E), 0);
    ck_assert_rel(E, 210e9 / (2.0 * 0.91), 1e-15);
    ck_assert_int_eq(deflection_composite_modulus(&steel, NULL, &E), 0);
    ck_assert_rel(E, 210e9 / 0.91, 1e-15);
    ck_assert_int_eq(deflection_composite_modulus(&steel, &rigid, &E), 0);
    ck_assert_rel(E, 210e9 / 0.91, 1e-15);
    ck_assert_int_eq(deflection_composite_modulus(&steel, &bronze, &E), 0);
    ck_assert_rel(1.0 / E, 0.91 / 210e9 + (1.0 - 0.34 * 0.34) / 110e9, 1e-15);
    ck_assert_int_eq(deflection_composite_modulus(&rigid, NULL, &E),
                     SOLVER_EINVAL);
    bad = steel;
    bad.E_Pa = 0.0;
    ck_assert_int_eq(deflection_composite_modulus(&bad, &steel, &E),
                     SOLVER_EINVAL);
    bad = steel;
    bad.nu = 0.6;
    ck_assert_int_eq(deflection_composite_modulus(&steel, &bad, &E),
                     SOLVER_EINVAL);
    bad.nu = -1.0;
    ck_assert_int_eq(deflection_composite_modulus(&steel, &bad, &E),
                     SOLVER_EINVAL);
}
END_TEST

/* ---- closed forms -------------------------------------------------------- */

START_TEST(uniform_circle_on_polar_grid)
{
    /* A uniform pressure on r < a on a polar grid out to 2a with a face at
     * r = a: the load is exactly piecewise constant on the cells, so the
     * cell-centre deflections carry no discretisation error, only that of
     * the sector quadrature (closed form in r, graded Gauss in the angle,
     * to round-off): 1e-12 of the centre value leaves 4000 ulps for
     * summing 384 cells. Centre 2 p a / E' and edge 4 p a / (pi E') at
     * those points (deflection_point: the centre is a corner of every
     * inner cell, the edge lies on a face). Both products alike. */
    double a = 0.01, p = 1e7, w0 = 2.0 * p * a / E_PRIME;
    int ni = 24, nj = 16, pr, c;
    struct grid g;

    test_polar_grid(&g, ni, nj, 0.0, 2.0 * a);
    for (pr = 0; pr < 2; pr++) {
        struct deflection *d = halfspace(&g, (enum deflection_product)pr);
        double *pv = calloc((size_t)g.ni * g.nj, sizeof(double));
        double *w = malloc((size_t)g.ni * g.nj * sizeof(double)), wp;

        ck_assert_ptr_nonnull(pv);
        ck_assert_ptr_nonnull(w);
        for (c = 0; c < ni * nj / 2; c++)
            pv[c] = p;
        ck_assert_int_eq(deflection_apply(d, pv, NULL, 0.0, NULL, w), 0);
        for (c = 0; c < ni * nj; c++)
            ck_assert_abs(w[c], circle_w(p, a, g.s_c[c / ni]), 1e-12 * w0);
        ck_assert_int_eq(deflection_point(d, pv, NULL, 0.0, 0.3, 0.0, &wp), 0);
        ck_assert_rel(wp, w0, 1e-12);
        ck_assert_int_eq(deflection_point(d, pv, NULL, 0.0, 1.234, a, &wp), 0);
        ck_assert_rel(wp, 4.0 * p * a / (M_PI * E_PRIME), 1e-12);
        ck_assert_int_eq(deflection_point(d, pv, NULL, 0.0, 2.0, 1.37 * a, &wp),
                         0);
        ck_assert_rel(wp, circle_w(p, a, 1.37 * a), 1e-12);
        free(pv);
        free(w);
        deflection_destroy(d);
    }
    grid_free(&g);
}
END_TEST

START_TEST(circle_from_pocket_and_land)
{
    /* The same circle loaded as a pocket (an extra annulus load 0..0.4a,
     * outside the grid) and the land cells 0.4a..a of a grid out to 2a
     * (cells of 0.1a: r = a is a face):
     * the same closed form, 1e-12 (as above). The pressure is given
     * above a reference of 1 bar that must bend nothing. */
    double a = 0.01, p = 1e7, pref = 1e5, w0 = 2.0 * p * a / E_PRIME;
    int ni = 16, nj = 16, c, k;
    struct grid g;
    struct deflection *d;
    double pv[16 * 16], w[16 * 16], pe, wp;

    test_polar_grid(&g, ni, nj, 0.4 * a, 2.0 * a);
    d = halfspace(&g, DEFLECTION_PRODUCT_DFT);
    k = deflection_add_annulus(d, 0.0, 0.4 * a);
    ck_assert_int_eq(k, 0);
    for (c = 0; c < ni * nj; c++)
        pv[c] = pref + (g.s_c[c / ni] < a ? p : 0.0);
    pe = pref + p;
    ck_assert_int_eq(deflection_apply(d, pv, &pe, pref, NULL, w), 0);
    for (c = 0; c < ni * nj; c++)
        ck_assert_abs(w[c], circle_w(p, a, g.s_c[c / ni]), 1e-12 * w0);
    ck_assert_int_eq(deflection_point(d, pv, &pe, pref, 0.0, 0.0, &wp), 0);
    ck_assert_rel(wp, w0, 1e-12);
    /* extra loads need their pressure; an annulus needs a polar grid */
    ck_assert_int_eq(deflection_apply(d, pv, NULL, pref, NULL, w),
                     SOLVER_EINVAL);
    deflection_destroy(d);
    grid_free(&g);
}
END_TEST

START_TEST(uniform_rectangle_on_cartesian_grid)
{
    /* An unwrapped grid (R = 0.1 m, 64 x 20 cells of 9.8 x 2 mm) loaded
     * on 7 x 9 cells: every cell centre against Love's closed form in
     * Johnson's logarithmic form (an independent expression of the same
     * integral) and the exact centre and corner of the rectangle, where
     * Love gives 4 [a ln((b + r)/a) + b ln((a + r)/b)] p / (pi E') and
     * half of it. Targets up to 25 cells around from the rectangle, so
     * that every loaded cell is seen at its nearest image. Closed forms
     * both: 1e-12 of the centre value. */
    double R = 0.1, L = 0.04, p = 2e7;
    int ni = 64, nj = 20, i0 = 20, i1 = 27, j0 = 5, j1 = 14, i, j, pr;
    double s[21], pv[64 * 20], w[64 * 20];
    struct grid g;

    grid_faces_uniform(s, nj, 0.0, L);
    ck_assert_int_eq(grid_init_unwrapped(&g, ni, nj, R, s), 0);
    for (j = 0; j < nj; j++)
        for (i = 0; i < ni; i++)
            pv[j * ni + i] = (i >= i0 && i < i1 && j >= j0 && j < j1) ? p : 0;
    for (pr = 0; pr < 2; pr++) {
        struct deflection *d = halfspace(&g, (enum deflection_product)pr);
        double dx = R * g.dtheta, a = 0.5 * (i1 - i0) * dx;
        double b = 0.5 * (j1 - j0) * (L / nj), xc = i0 * dx + a, yc = s[j0] + b;
        double r = hypot(a, b), wc, wk, wp;

        wc = 4.0 * (a * log((b + r) / a) + b * log((a + r) / b)) * p /
             (M_PI * E_PRIME);
        ck_assert_int_eq(deflection_apply(d, pv, NULL, 0.0, NULL, w), 0);
        for (j = 0; j < nj; j++)
            for (i = 0; i < i1 + 25; i++)
                ck_assert_abs(
                    w[j * ni + i],
                    love_w(p, a, b, (i + 0.5) * dx - xc, g.s_c[j] - yc),
                    1e-12 * wc);
        ck_assert_int_eq(deflection_point(d, pv, NULL, 0.0, xc / R, yc, &wp),
                         0);
        ck_assert_rel(wp, wc, 1e-12);
        ck_assert_rel(w[9 * ni + 23], wc, 1e-12); /* the centre cell */
        wk = 0.5 * wc;
        ck_assert_int_eq(
            deflection_point(d, pv, NULL, 0.0, i0 * g.dtheta, s[j0], &wp), 0);
        ck_assert_rel(wp, wk, 1e-12);
        ck_assert_int_eq(
            deflection_point(d, pv, NULL, 0.0, i1 * g.dtheta, s[j1], &wp), 0);
        ck_assert_rel(wp, wk, 1e-12);
        deflection_destroy(d);
    }
    grid_free(&g);
}
END_TEST

/* ---- the matrix ------------------------------------------------------------
 */

START_TEST(symmetry_and_reciprocity)
{
    /* Maxwell-Betti: the deflection at cell i per unit force on cell j
     * equals that at j per unit force on i, K_ij / A_j = K_ji / A_i, i.e.
     * K_ij A_i = K_ji A_j (the form K_ij A_j = K_ji A_i holds only for
     * equal areas). With point values at the centres it is exact where
     * the grid is uniform (cartesian; one ring of a polar grid): 1e-14.
     * Between rings of a polar grid the centre (mid-radius, not the
     * centroid) breaks it at O(dr/r) for neighbours and O((h/dist)^2)
     * beyond: 1.2e-3 measured on 32x16, bound 2e-3; for pairs three
     * coarse cells or more apart it must fall by at least 2.5x per
     * refinement (measured 2.7x and 3.3x towards second order's 4). Every
     * coefficient of the half-space is positive. */
    double s[9], far[3] = {0, 0, 0}, all = 0.0, kmin = INFINITY;
    double asym = 0.0; /* where reciprocity is exact, relative */
    struct grid g;
    struct deflection *d;
    int i, j, l;

    /* Check's assertions write to a pipe each: the loops collect the
     * extremes and the assertions follow them */
    grid_faces_uniform(s, 8, 0.0, 0.04);
    ck_assert_int_eq(grid_init_unwrapped(&g, 12, 8, 0.0105, s), 0);
    d = halfspace(&g, DEFLECTION_PRODUCT_DFT);
    for (i = 0; i < g.ni * g.nj; i++)
        for (j = 0; j < g.ni * g.nj; j++) {
            double kij = deflection_coefficient(d, i, j);

            kmin = fmin(kmin, kij);
            asym = fmax(asym, fabs(kij - deflection_coefficient(d, j, i)) /
                                  deflection_coefficient(d, i, i));
        }
    deflection_destroy(d);
    grid_free(&g);
    for (l = 0; l < 3; l++) {
        int ni = 16 << l, nj = 8 << l, sc = 1 << l;

        test_polar_grid(&g, ni, nj, 0.009, 0.013);
        d = halfspace(&g, DEFLECTION_PRODUCT_DFT);
        for (i = 0; i < ni * nj; i++)
            for (j = 0; j < ni * nj; j++) {
                double x = deflection_coefficient(d, i, j) * g.area[i / ni];
                double y = deflection_coefficient(d, j, i) * g.area[j / ni];
                double e = fabs(x - y) / (0.5 * (x + y));
                int di = abs(i % ni - j % ni), dj = abs(i / ni - j / ni);

                kmin = fmin(kmin, x);
                if (i / ni == j / ni)
                    asym = fmax(asym, e);
                di = di > ni / 2 ? ni - di : di;
                if (l == 1)
                    all = fmax(all, e);
                if (di >= 3 * sc || dj >= 3 * sc)
                    far[l] = fmax(far[l], e);
            }
        deflection_destroy(d);
        grid_free(&g);
    }
    ck_assert_double_gt(kmin, 0.0);
    ck_assert_double_le(asym, 1e-14);
    ck_assert_double_le(all, 2e-3);
    ck_assert_double_ge(far[0] / far[1], 2.5);
    ck_assert_double_ge(far[1] / far[2], 2.5);
}
END_TEST

START_TEST(dft_product_is_the_dense_product)
{
    /* The block-circulant DFT product and the dense matrix product of the
     * same kernel, on two loads with every harmonic around: a smooth one
     * and a fixed pseudo-random one in [-1, 1] x 1e7 Pa. Both are sums
     * over the whole face with every product positive or of either sign
     * (terms cancel): round-off, 1e-13 of the largest deflection (the DFT
     * sums ni/2 + nj terms of a sum of up to ni, a few hundred roundings
     * of 1.1e-16). Grids: odd and even ni, both grid kinds, the smallest
     * ni (3 and 4: one sin term, the tables' padding widest), ni/2 + 1 a
     * multiple of 4 and not, ring counts that fill the product's blocks
     * of four rings and leave one to three over, the gaps' grids of the
     * elastic benchmark (16x6, 48x12) and the slipper's default. */
    static const int shapes[][3] = {
        {GRID_POLAR, 32, 16},    {GRID_POLAR, 15, 7},  {GRID_UNWRAPPED, 21, 6},
        {GRID_POLAR, 3, 1},      {GRID_POLAR, 4, 5},   {GRID_POLAR, 16, 6},
        {GRID_POLAR, 48, 12},    {GRID_POLAR, 14, 2},  {GRID_UNWRAPPED, 17, 3},
        {GRID_UNWRAPPED, 96, 9}, {GRID_POLAR, 23, 13}, {GRID_POLAR, 30, 4}};
    const int nshapes = (int)(sizeof(shapes) / sizeof(shapes[0]));
    unsigned seed = 12345u;
    int k, c, l;

    for (k = 0; k < nshapes; k++) {
        int ni = shapes[k][1], nj = shapes[k][2], n = ni * nj;
        double s[17];
        double *p = malloc((size_t)n * sizeof(double));
        double *w1 = malloc((size_t)n * sizeof(double));
        double *w2 = malloc((size_t)n * sizeof(double));
        struct grid g;
        struct deflection *d1, *d2;

        ck_assert(p && w1 && w2);
        grid_faces_uniform(s, nj, 0.0315, 0.0475);
        if (shapes[k][0] == GRID_POLAR)
            ck_assert_int_eq(grid_init_polar(&g, ni, nj, s), 0);
        else
            ck_assert_int_eq(grid_init_unwrapped(&g, ni, nj, 0.0105, s), 0);
        d1 = halfspace(&g, DEFLECTION_PRODUCT_DFT);
        d2 = halfspace(&g, DEFLECTION_PRODUCT_DENSE);
        for (l = 0; l < 2; l++) {
            double wmax = 0.0, err = 0.0;

            for (c = 0; c < n; c++) {
                double r;

                seed = seed * 1103515245u + 12345u;
                r = (double)(seed >> 8 & 0xffff) / 32767.5 - 1.0;
                if (l == 0)
                    p[c] = 1e7 * (1.0 + sin(0.7 * c) + 0.5 * cos(2.3 * c * c));
                else
                    p[c] = 1e5 + 1e7 * r;
            }
            ck_assert_int_eq(deflection_apply(d1, p, NULL, 1e5, NULL, w1), 0);
            ck_assert_int_eq(deflection_apply(d2, p, NULL, 1e5, NULL, w2), 0);
            for (c = 0; c < n; c++) {
                wmax = fmax(wmax, fabs(w2[c]));
                err = fmax(err, fabs(w1[c] - w2[c]));
            }
            ck_assert_msg(err <= 1e-13 * wmax,
                          "%dx%d, load %d: DFT - dense %g m, largest %g m", ni,
                          nj, l, err, wmax);
        }
        ck_assert_uint_gt(deflection_bytes(d2), deflection_bytes(d1));
        free(p);
        free(w1);
        free(w2);
        deflection_destroy(d1);
        deflection_destroy(d2);
        grid_free(&g);
    }
}
END_TEST

START_TEST(thermal_seam_adds)
{
    /* w_add (the seam for a thermal deflection) is added as given: the
     * product with it minus the product without is w_add to round-off. */
    struct grid g;
    struct deflection *d;
    double p[12 * 4], w1[12 * 4], w2[12 * 4], wa[12 * 4];
    int c;

    test_polar_grid(&g, 12, 4, 0.01, 0.02);
    d = halfspace(&g, DEFLECTION_PRODUCT_DFT);
    for (c = 0; c < 48; c++) {
        p[c] = 1e7 * (1 + c % 5);
        wa[c] = 1e-6 * cos(0.3 * c);
    }
    ck_assert_int_eq(deflection_apply(d, p, NULL, 0.0, NULL, w1), 0);
    ck_assert_int_eq(deflection_apply(d, p, NULL, 0.0, wa, w2), 0);
    for (c = 0; c < 48; c++)
        ck_assert_abs(w2[c] - w1[c], wa[c], 1e-20);
    deflection_destroy(d);
    grid_free(&g);
}
END_TEST

START_TEST(floating_reference_removes_the_plane)
{
    /* With a floating reference the deflection (of a pseudo-random load on
     * the cells and a pocket, an annulus load) has no mean and no tilt:
     * its sums weighted by the cells' areas against 1, x and y vanish,
     * to round-off: 1e-13 of the same sums of |w| (2e-15 measured). What
     * it took away is a plane: a + b x + c y through three cells (solved
     * by Cramer's rule) gives the difference on every cell within 1e-13
     * of its largest value (3e-16 measured). Odd and even ni, ring counts
     * that do and do not fill the product's blocks of four. */
    static const int shapes[][2] = {{16, 6}, {15, 5}, {32, 16}};
    unsigned seed = 777u;
    int k, c;

    for (k = 0; k < 3; k++) {
        int ni = shapes[k][0], nj = shapes[k][1], n = ni * nj, j;
        double *p = malloc((size_t)n * sizeof(double));
        double *w = malloc((size_t)n * sizeof(double));
        double *wf = malloc((size_t)n * sizeof(double));
        double *x = malloc((size_t)n * sizeof(double));
        double *y = malloc((size_t)n * sizeof(double));
        double pe = 3e7, m[3] = {0, 0, 0}, ma[3] = {0, 0, 0};
        double dmax = 0.0, err = 0.0, det, a, b, cc;
        int t[3];
        struct grid g;
        struct deflection *d;

        ck_assert(p && w && wf && x && y);
        test_polar_grid(&g, ni, nj, 0.01, 0.02);
        d = halfspace(&g, DEFLECTION_PRODUCT_DFT);
        ck_assert_int_eq(deflection_add_annulus(d, 0.006, 0.01), 0);
        for (c = 0; c < n; c++) {
            double th = (c % ni + 0.5) * g.dtheta;

            seed = seed * 1103515245u + 12345u;
            p[c] = 1e5 + 2e7 * ((double)(seed >> 8 & 0xffff) / 65535.0);
            x[c] = g.s_c[c / ni] * cos(th);
            y[c] = g.s_c[c / ni] * sin(th);
        }
        ck_assert_int_eq(deflection_apply(d, p, &pe, 1e5, NULL, w), 0);
        ck_assert_int_eq(deflection_set_floating(d, 1), 0);
        ck_assert_int_eq(deflection_apply(d, p, &pe, 1e5, NULL, wf), 0);
        for (c = 0; c < n; c++) {
            double A = g.area[c / ni];

            m[0] += A * wf[c];
            m[1] += A * wf[c] * x[c];
            m[2] += A * wf[c] * y[c];
            ma[0] += A * fabs(wf[c]);
            ma[1] += A * fabs(wf[c] * x[c]);
            ma[2] += A * fabs(wf[c] * y[c]);
        }
        for (j = 0; j < 3; j++)
            ck_assert_msg(fabs(m[j]) <= 1e-13 * ma[j],
                          "%dx%d: moment %d %g of %g", ni, nj, j, m[j], ma[j]);
        /* the plane through the difference at three cells */
        t[0] = 0;
        t[1] = ni / 4;
        t[2] = (nj - 1) * ni + ni / 2;
        for (c = 0; c < n; c++) {
            w[c] -= wf[c];
            dmax = fmax(dmax, fabs(w[c]));
        }
        det = (x[t[1]] - x[t[0]]) * (y[t[2]] - y[t[0]]) -
              (x[t[2]] - x[t[0]]) * (y[t[1]] - y[t[0]]);
        b = ((w[t[1]] - w[t[0]]) * (y[t[2]] - y[t[0]]) -
             (w[t[2]] - w[t[0]]) * (y[t[1]] - y[t[0]])) /
            det;
        cc = ((x[t[1]] - x[t[0]]) * (w[t[2]] - w[t[0]]) -
              (x[t[2]] - x[t[0]]) * (w[t[1]] - w[t[0]])) /
             det;
        a = w[t[0]] - b * x[t[0]] - cc * y[t[0]];
        for (c = 0; c < n; c++)
            err = fmax(err, fabs(w[c] - (a + b * x[c] + cc * y[c])));
        ck_assert_msg(err <= 1e-13 * dmax, "%dx%d: off the plane by %g of %g",
                      ni, nj, err, dmax);
        ck_assert_double_gt(dmax, 0.0);
        free(p);
        free(w);
        free(wf);
        free(x);
        free(y);
        deflection_destroy(d);
        grid_free(&g);
    }
}
END_TEST

START_TEST(faces_interpolate_linear_fields)
{
    /* deflection_faces() is linear interpolation (and extrapolation at the
     * two boundaries): exact for a field linear in s, on a non-uniform
     * grid; around, the mean of the two cells. 1e-15 relative. */
    double r[6] = {0.01, 0.011, 0.013, 0.014, 0.017, 0.02};
    double w[8 * 5], we[8 * 5], wn[8 * 6];
    struct grid g;
    struct deflection *d;
    int i, j;

    ck_assert_int_eq(grid_init_polar(&g, 8, 5, r), 0);
    d = deflection_create(&g);
    ck_assert_ptr_nonnull(d);
    for (j = 0; j < 5; j++)
        for (i = 0; i < 8; i++)
            w[j * 8 + i] = 1e-6 * (1.0 + 30.0 * g.s_c[j] + 0.1 * i);
    deflection_faces(d, w, we, wn);
    for (j = 0; j <= 5; j++)
        for (i = 0; i < 8; i++)
            ck_assert_rel(wn[j * 8 + i], 1e-6 * (1.0 + 30.0 * r[j] + 0.1 * i),
                          1e-14);
    ck_assert_rel(we[2 * 8 + 3], 0.5 * (w[2 * 8 + 3] + w[2 * 8 + 4]), 1e-15);
    ck_assert_rel(we[2 * 8 + 7], 0.5 * (w[2 * 8 + 7] + w[2 * 8]), 1e-15);
    deflection_destroy(d);
    grid_free(&g);
}
END_TEST

START_TEST(grid_convergence)
{
    /* p = p0 (1 - r^2/a^2)^(3/2) on the disc r < a, sampled at the cell
     * centres: w = 3 pi p0 (8 a^4 - 8 a^2 r^2 + 3 r^4) / (64 a^3 E')
     * inside (the polynomial solution of Johnson 3.4 for n = 2, checked
     * against an independent quadrature of the ring kernel). The error of
     * piecewise-constant cells is second order: max error over the cell
     * centres, relative to the centre value, 2.6e-3, 6.7e-4, 1.7e-4 on
     * 8, 16, 32 rings (measured), observed order 1.96 and 1.98; accepted
     * 1.8..2.2, and the 32-ring error below 2.5e-4. The load is
     * axisymmetric, so the cells around do not matter (the sectors of a
     * ring add up to the ring exactly): 8 around. */
    double a = 0.01, p0 = 1e7, wref = 3.0 * M_PI * p0 * a / (8.0 * E_PRIME);
    double err[3];
    int l, c;

    for (l = 0; l < 3; l++) {
        int ni = 8, nj = 8 << l, n = ni * nj;
        double *p = malloc((size_t)n * sizeof(double));
        double *w = malloc((size_t)n * sizeof(double));
        struct grid g;
        struct deflection *d;

        ck_assert(p && w);
        test_polar_grid(&g, ni, nj, 0.0, a);
        d = halfspace(&g, DEFLECTION_PRODUCT_DFT);
        for (c = 0; c < n; c++) {
            double r = g.s_c[c / ni];

            p[c] = p0 * pow(1.0 - r * r / (a * a), 1.5);
        }
        ck_assert_int_eq(deflection_apply(d, p, NULL, 0.0, NULL, w), 0);
        err[l] = 0.0;
        for (c = 0; c < n; c++) {
            double r = g.s_c[c / ni];
            double ex =
                3.0 * M_PI * p0 *
                (8.0 * pow(a, 4) - 8.0 * a * a * r * r + 3.0 * pow(r, 4)) /
                (64.0 * a * a * a * E_PRIME);

            err[l] = fmax(err[l], fabs(w[c] - ex) / wref);
        }
        free(p);
        free(w);
        deflection_destroy(d);
        grid_free(&g);
    }
    for (l = 1; l < 3; l++) {
        double order = log2(err[l - 1] / err[l]);

        ck_assert_msg(order >= 1.8 && order <= 2.2,
                      "observed order %.3f (errors %.3g, %.3g)", order,
                      err[l - 1], err[l]);
    }
    ck_assert_double_le(err[2], 2.5e-4);
}
END_TEST

/* ---- the finite-element matrix file ------------------------------------- */

static unsigned char *matrix_file(const struct deflection *d, size_t *len)
{
    unsigned char *b;

    *len = deflection_matrix_bytes(16, 6, 0);
    b = malloc(*len);
    ck_assert_ptr_nonnull(b);
    ck_assert_int_eq(deflection_write_matrix(d, b, *len), 0);
    return b;
}

/* Loads buf into a handle on g and expects a refusal naming why. */
static void expect_refused(const struct grid *g, const void *buf, size_t len,
                           const char *why)
{
    struct deflection *d = deflection_create(g);

    ck_assert_ptr_nonnull(d);
    ck_assert_int_eq(deflection_load_matrix(d, buf, len), SOLVER_EINVAL);
    ck_assert_msg(strstr(deflection_errmsg(d), why) != NULL,
                  "message \"%s\" does not say \"%s\"", deflection_errmsg(d),
                  why);
    /* nothing loaded: a product is refused */
    ck_assert_double_eq(deflection_coefficient(d, 0, 0), 0.0);
    deflection_destroy(d);
}

START_TEST(fe_matrix_round_trip)
{
    /* The half-space matrix written in the file format and loaded back on
     * the same grid: the same coefficients bit for bit (the format is
     * little-endian float64), so the same product. */
    struct grid g;
    struct deflection *d, *e;
    unsigned char *b;
    size_t len;
    double p[96], w1[96], w2[96];
    int c;

    test_polar_grid(&g, 16, 6, 0.0315, 0.0475);
    d = halfspace(&g, DEFLECTION_PRODUCT_DFT);
    b = matrix_file(d, &len);
    ck_assert_uint_eq(len, 32 + 8 * 7 + 8 * 96 * 96);
    ck_assert_int_eq(memcmp(b, "SGDEFL01", 8), 0);
    e = deflection_create(&g);
    ck_assert_ptr_nonnull(e);
    ck_assert_int_eq(deflection_load_matrix(e, b, len), 0);
    for (c = 0; c < 96 * 96; c++)
        ck_assert_double_eq(deflection_coefficient(e, c / 96, c % 96),
                            deflection_coefficient(d, c / 96, c % 96));
    for (c = 0; c < 96; c++)
        p[c] = 1e7 + 1e5 * c;
    ck_assert_int_eq(deflection_apply(d, p, NULL, 0.0, NULL, w1), 0);
    ck_assert_int_eq(deflection_apply(e, p, NULL, 0.0, NULL, w2), 0);
    for (c = 0; c < 96; c++)
        ck_assert_rel(w2[c], w1[c], 1e-14);
    /* a finite-element matrix has no point values or annulus loads */
    ck_assert_int_eq(deflection_add_annulus(e, 0.0, 0.03), SOLVER_EINVAL);
    ck_assert_int_eq(deflection_point(e, p, NULL, 0.0, 0.0, 0.04, w1),
                     SOLVER_EINVAL);
    free(b);
    deflection_destroy(d);
    deflection_destroy(e);
    grid_free(&g);
}
END_TEST

START_TEST(fe_matrix_carries_its_extra_loads)
{
    /* A slipper's file carries its pocket: the half-space with an annulus
     * load written and loaded back gives the same deflection under the
     * cells' and the annulus' pressure, the count at byte 20 and the
     * column after K; more than DEFLECTION_MAX_EXTRA is refused, and a
     * file cut at the column is one of another count. */
    struct grid g;
    struct deflection *d, *e;
    unsigned char *b;
    size_t len;
    double p[96], w1[96], w2[96], pe[1] = {2.2e7};
    int c;

    test_polar_grid(&g, 16, 6, 0.009, 0.013);
    d = halfspace(&g, DEFLECTION_PRODUCT_DFT);
    ck_assert_int_eq(deflection_add_annulus(d, 0.0, 0.009), 0);
    ck_assert_int_eq(deflection_extra_loads(d), 1);
    len = deflection_matrix_bytes(16, 6, 1);
    ck_assert_uint_eq(len, 32 + 8 * 7 + 8 * 96 * 96 + 8 * 96);
    ck_assert_uint_eq(deflection_matrix_bytes(16, 6, DEFLECTION_MAX_EXTRA + 1),
                      0);
    b = malloc(len);
    ck_assert_ptr_nonnull(b);
    /* too small a buffer for the column: refused, not cut */
    ck_assert_int_eq(deflection_write_matrix(d, b, len - 8), SOLVER_EINVAL);
    ck_assert_int_eq(deflection_write_matrix(d, b, len), 0);
    ck_assert_int_eq(b[20], 1);
    e = deflection_create(&g);
    ck_assert_ptr_nonnull(e);
    ck_assert_int_eq(deflection_load_matrix(e, b, len), 0);
    ck_assert_int_eq(deflection_extra_loads(e), 1);
    for (c = 0; c < 96; c++)
        p[c] = 2e6 + 1e5 * c;
    ck_assert_int_eq(deflection_apply(d, p, pe, 1e5, NULL, w1), 0);
    ck_assert_int_eq(deflection_apply(e, p, pe, 1e5, NULL, w2), 0);
    for (c = 0; c < 96; c++)
        ck_assert_rel(w2[c], w1[c], 1e-13);
    /* the pocket's share is most of it: without its pressure (p_ref) the
     * deflection is another */
    pe[0] = 1e5;
    ck_assert_int_eq(deflection_apply(e, p, pe, 1e5, NULL, w2), 0);
    ck_assert_double_gt(fabs(w1[0] - w2[0]), 0.1 * fabs(w1[0]));
    /* the extra load needs its pressure */
    ck_assert_int_eq(deflection_apply(e, p, NULL, 1e5, NULL, w2),
                     SOLVER_EINVAL);
    expect_refused(&g, b, len - 8 * 96,
                   "bytes, the file of a 16x6 grid with 1 extra loads has");
    b[20] = DEFLECTION_MAX_EXTRA + 1;
    expect_refused(&g, b, len, "5 extra loads (the uint32 at byte 20)");
    b[20] = 1;
    memcpy(b + len - 8, &(double){NAN}, 8);
    expect_refused(&g, b, len, "extra load 0 is not finite at cell 95");
    free(b);
    deflection_destroy(d);
    deflection_destroy(e);
    grid_free(&g);
}
END_TEST

START_TEST(fe_matrix_on_another_grid_is_refused)
{
    /* Each way a file can belong to another grid, or not be one, is
     * refused with a message that names it. */
    struct grid g, other;
    struct deflection *d;
    unsigned char *b, keep[8];
    double s[7], nan_ = NAN, neg = -1e-12;
    size_t len, off;

    test_polar_grid(&g, 16, 6, 0.0315, 0.0475);
    d = halfspace(&g, DEFLECTION_PRODUCT_DFT);
    b = matrix_file(d, &len);
    test_polar_grid(&other, 16, 7, 0.0315, 0.0475);
    expect_refused(&other, b, len, "grid 16x6, the gap's grid is 16x7");
    grid_free(&other);
    test_polar_grid(&other, 17, 6, 0.0315, 0.0475);
    expect_refused(&other, b, len, "grid 16x6, the gap's grid is 17x6");
    grid_free(&other);
    grid_faces_uniform(s, 6, 0.0315, 0.0475);
    s[6] = 0.048;
    ck_assert_int_eq(grid_init_polar(&other, 16, 6, s), 0);
    expect_refused(&other, b, len, "face 6 across at 0.0475 m, the gap's at");
    grid_free(&other);
    grid_faces_uniform(s, 6, 0.0315, 0.0475);
    ck_assert_int_eq(grid_init_unwrapped(&other, 16, 6, 0.0105, s), 0);
    expect_refused(&other, b, len, "grid kind 1");
    grid_free(&other);
    expect_refused(&g, b, len - 8,
                   "bytes, the file of a 16x6 grid with 0 extra loads has");
    expect_refused(&g, b, 20, "shorter than its header");
    b[0] = 'X';
    expect_refused(&g, b, len, "wrong magic");
    b[0] = 'S';
    off = 32 + 8 * 7 + 8 * (5 * 96 + 7);
    memcpy(keep, b + off, 8);
    memcpy(b + off, &nan_, 8); /* this machine is little-endian (x86) */
    expect_refused(&g, b, len, "K[5][7] is not finite");
    memcpy(b + off, keep, 8);
    off = 32 + 8 * 7 + 8 * (3 * 96 + 3);
    memcpy(b + off, &neg, 8);
    expect_refused(&g, b, len, "K[3][3] = -1e-12 m/Pa is not positive");
    free(b);
    /* an unwrapped grid's file carries its radius */
    {
        struct deflection *u;
        size_t ulen = deflection_matrix_bytes(16, 6, 0);
        unsigned char *ub = malloc(ulen);

        ck_assert_ptr_nonnull(ub);
        ck_assert_int_eq(grid_init_unwrapped(&other, 16, 6, 0.0105, s), 0);
        u = halfspace(&other, DEFLECTION_PRODUCT_DENSE);
        ck_assert_int_eq(deflection_write_matrix(u, ub, ulen), 0);
        grid_free(&other);
        ck_assert_int_eq(grid_init_unwrapped(&other, 16, 6, 0.011, s), 0);
        expect_refused(&other, ub, ulen, "radius 0.0105 m, the gap's is 0.011");
        grid_free(&other);
        deflection_destroy(u);
        free(ub);
    }
    deflection_destroy(d);
    grid_free(&g);
}
END_TEST

START_TEST(bad_matrix_requests_are_refused)
{
    /* E' not positive; a dense matrix above the cap; no matrix at all. */
    struct grid g;
    struct deflection *d;
    double p[96 * 48] = {0}, w[96 * 48];

    test_polar_grid(&g, 96, 48, 0.03, 0.05); /* 4608 cells > 4096 */
    d = deflection_create(&g);
    ck_assert_ptr_nonnull(d);
    ck_assert_int_eq(deflection_apply(d, p, NULL, 0.0, NULL, w), SOLVER_EINVAL);
    ck_assert_int_eq(deflection_set_halfspace(d, -1.0, DEFLECTION_PRODUCT_DFT),
                     SOLVER_EINVAL);
    ck_assert_int_eq(
        deflection_set_halfspace(d, 1e11, DEFLECTION_PRODUCT_DENSE),
        SOLVER_EINVAL);
    ck_assert_ptr_nonnull(strstr(deflection_errmsg(d), "above 4096"));
    ck_assert_int_eq(deflection_set_halfspace(d, 1e11, DEFLECTION_PRODUCT_DFT),
                     0);
    ck_assert_int_eq(deflection_add_annulus(d, 0.02, 0.01), SOLVER_EINVAL);
    deflection_destroy(d);
    grid_free(&g);
}
END_TEST

Suite *deflection_suite(void)
{
    Suite *s = suite_create("deflection");
    TCase *tc = tcase_create("deflection");

    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, composite_modulus);
    tcase_add_test(tc, uniform_circle_on_polar_grid);
    tcase_add_test(tc, circle_from_pocket_and_land);
    tcase_add_test(tc, uniform_rectangle_on_cartesian_grid);
    tcase_add_test(tc, symmetry_and_reciprocity);
    tcase_add_test(tc, dft_product_is_the_dense_product);
    tcase_add_test(tc, thermal_seam_adds);
    tcase_add_test(tc, floating_reference_removes_the_plane);
    tcase_add_test(tc, faces_interpolate_linear_fields);
    tcase_add_test(tc, grid_convergence);
    tcase_add_test(tc, fe_matrix_round_trip);
    tcase_add_test(tc, fe_matrix_carries_its_extra_loads);
    tcase_add_test(tc, fe_matrix_on_another_grid_is_refused);
    tcase_add_test(tc, bad_matrix_requests_are_refused);
    suite_add_tcase(s, tc);
    return s;
}
