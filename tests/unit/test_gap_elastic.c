/*
 * test_gap_elastic.c: the slipper and block gaps with elastic faces
 * (gap_elastic.h): the coupled solve of the slipper's hydrostatic pad on a
 * soft face against a fine-grid reference, the block's coupled solve and
 * the shares of its load, the report of the coupling on the result, that
 * rigid faces give what they gave before, and the errors.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "solver/block_gap.h"
#include "solver/errors.h"
#include "solver/gap_elastic.h"
#include "solver/slipper_gap.h"
#include "suites.h"
#include "testutil.h"

/* The slipper's pad of test_slipper_gap.c, 10 um, at rest, fed from
 * 220 bar: a bronze slipper (110 GPa, 0.34) on a steel plate. */
static const struct slipper_geometry pad = {.pocket_radius_m = 0.009,
                                            .outer_radius_m = 0.013,
                                            .orifice_diameter_m = 1.0e-3,
                                            .orifice_length_m = 0.08};

static struct slipper_state pad_state(double h)
{
    struct slipper_state st = {0};

    st.h_m[0] = st.h_m[1] = st.h_m[2] = h;
    st.p_chamber_Pa = 220e5;
    st.T_chamber_C = st.T_case_C = 52.0;
    return st;
}

/* Coupled to 1e-11 m (1e-6 of the film, below the grid errors tested),
 * not the gaps' 1e-9 m. */
static void bronze_on_steel(struct gap_elastic_options *eo)
{
    gap_elastic_options_default(eo);
    eo->part.E_Pa = 110e9;
    eo->part.nu = 0.34;
    eo->coupling.tol_m = 1e-11;
}

static void pad_options(struct film_options *o)
{
    film_options_default(o);
    o->cavitation = FILM_CAV_NONE;
}

/* The pad on ni x nj, elastic (eo) or rigid (eo NULL). */
static void pad_solve(int ni, int nj, const struct gap_elastic_options *eo,
                      struct slipper_result *r, double *w_range)
{
    struct slipper_gap *g = slipper_gap_create(&pad, ni, nj);
    struct slipper_state st = pad_state(10e-6);
    struct film_options o;
    int rc;

    ck_assert_ptr_nonnull(g);
    pad_options(&o);
    rc = slipper_gap_set_elastic(g, eo);
    ck_assert_msg(rc == 0, "set_elastic: %s", slipper_gap_errmsg(g));
    rc = slipper_gap_solve(g, &st, &test_oil_const, &o, r);
    ck_assert_msg(rc == 0, "solve: %s", slipper_gap_errmsg(g));
    if (w_range) {
        const double *w = slipper_gap_deflection(g);
        int c;

        ck_assert_ptr_nonnull(w);
        w_range[0] = INFINITY;
        w_range[1] = -INFINITY;
        for (c = 0; c < ni * nj; c++) {
            w_range[0] = fmin(w_range[0], w[c]);
            w_range[1] = fmax(w_range[1], w[c]);
        }
    }
    slipper_gap_destroy(g);
}

START_TEST(slipper_soft_pad_against_fine_grid)
{
    /* The coupled pad on 16x8 and on the default 32x16 against the same
     * solve on 64x64. The faces bend the land open at the pocket
     * (+0.94 um) and shut at the rim (-0.83 um; the floating reference
     * takes out the mean plane: w has no mean): against the rigid pad the
     * load rises by 3.4 % and the leakage by 1.7 % (bounds 2 % and 1 %:
     * the test tells a coupled solve from none). Measured errors against
     * 64x64 on 16x8 and 32x16: load 3.7e-4 and 7.3e-5, leakage 5.4e-5 and
     * 1.6e-5 (bounds on 32x16 5e-4, 1e-4); the largest deflection 0.855,
     * 0.907, 0.944 um (its peak is at the pocket's edge, approached by
     * the first cell's centre: first order; bound 6 %). The report on
     * the result is the coupling's: converged (change <= 1e-11 m) in 4
     * film solves (bound 2..15), the deflection's range that of the
     * field. */
    struct gap_elastic_options eo;
    struct slipper_result rigid, coarse, mid, fine;
    double wc[2], wm[2], wf[2], eQ[2], eW[2];

    bronze_on_steel(&eo);
    pad_solve(32, 16, NULL, &rigid, NULL);
    ck_assert_int_eq(rigid.s.deflection_iterations, 0);
    pad_solve(16, 8, &eo, &coarse, wc);
    pad_solve(32, 16, &eo, &mid, wm);
    pad_solve(64, 64, &eo, &fine, wf);
    ck_assert_double_lt(wf[0], 0.0);
    ck_assert_double_gt(wf[1], 0.5e-6);
    ck_assert_double_gt(mid.Q_case_m3_s / rigid.Q_case_m3_s - 1.0, 0.01);
    ck_assert_double_gt(mid.F_z_N / rigid.F_z_N - 1.0, 0.02);
    eQ[0] = fabs(coarse.Q_case_m3_s / fine.Q_case_m3_s - 1.0);
    eQ[1] = fabs(mid.Q_case_m3_s / fine.Q_case_m3_s - 1.0);
    eW[0] = fabs(coarse.F_z_N / fine.F_z_N - 1.0);
    eW[1] = fabs(mid.F_z_N / fine.F_z_N - 1.0);
    ck_assert_double_le(eQ[1], 1e-4);
    ck_assert_double_le(eW[1], 5e-4);
    ck_assert_double_le(eQ[1], eQ[0]);
    ck_assert_double_le(eW[1], eW[0]);
    ck_assert_double_le(fabs(wm[1] - wf[1]), 0.06 * wf[1]);
    ck_assert_double_gt(wm[1], wc[1]);
    ck_assert_int_ge(mid.s.deflection_iterations, 2);
    ck_assert_int_le(mid.s.deflection_iterations, 15);
    ck_assert_double_le(mid.s.deflection_change_m, 1e-11);
    ck_assert_double_eq(mid.s.w_min_m, wm[0]);
    ck_assert_double_eq(mid.s.w_max_m, wm[1]);
}
END_TEST

START_TEST(added_deflection_is_the_thermal_seam)
{
    /* A uniform added deflection of +1 um on the pad at 10 um is the pad
     * at 11 um: the film is h_rigid + w + w_add and the elastic w is
     * solved from the pressure of that film. Both coupled to 1e-11 m
     * (1e-6 of the film); bounds 1e-5. Removed, the pad is at 10 um
     * again. */
    struct slipper_gap *g = slipper_gap_create(&pad, 32, 16);
    struct slipper_state s10 = pad_state(10e-6), s11 = pad_state(11e-6);
    struct gap_elastic_options eo;
    struct slipper_result ra, rb, rc;
    struct film_options o;
    double add[32 * 16];
    int c;

    ck_assert_ptr_nonnull(g);
    pad_options(&o);
    bronze_on_steel(&eo);
    ck_assert_ptr_null(slipper_gap_elastic(g));
    ck_assert_int_eq(slipper_gap_set_elastic(g, &eo), 0);
    for (c = 0; c < 32 * 16; c++)
        add[c] = 1e-6;
    ck_assert_int_eq(slipper_gap_solve(g, &s11, &test_oil_const, &o, &ra), 0);
    ck_assert_int_eq(gap_elastic_set_added(slipper_gap_elastic(g), add), 0);
    ck_assert_int_eq(slipper_gap_solve(g, &s10, &test_oil_const, &o, &rb), 0);
    ck_assert_rel(rb.F_z_N, ra.F_z_N, 1e-5);
    ck_assert_rel(rb.Q_case_m3_s, ra.Q_case_m3_s, 1e-5);
    ck_assert_rel(rb.s.h_min_m, ra.s.h_min_m, 1e-5);
    ck_assert_int_eq(gap_elastic_set_added(slipper_gap_elastic(g), NULL), 0);
    ck_assert_int_eq(slipper_gap_solve(g, &s10, &test_oil_const, &o, &rc), 0);
    ck_assert_double_gt(fabs(rc.Q_case_m3_s / rb.Q_case_m3_s - 1.0), 0.1);
    slipper_gap_destroy(g);
}
END_TEST

START_TEST(rigid_faces_are_unchanged)
{
    /* A gap never made elastic and one made elastic and rigid again give
     * the same result to the bit, with no deflection. */
    struct slipper_gap *a = slipper_gap_create(&pad, 32, 16);
    struct slipper_gap *b = slipper_gap_create(&pad, 32, 16);
    struct slipper_state st = pad_state(10e-6);
    struct gap_elastic_options eo;
    struct slipper_result ra, rb;
    struct film_options o;

    ck_assert(a && b);
    pad_options(&o);
    bronze_on_steel(&eo);
    ck_assert_int_eq(slipper_gap_set_elastic(b, &eo), 0);
    ck_assert_ptr_nonnull(slipper_gap_deflection(b));
    ck_assert_int_eq(slipper_gap_set_elastic(b, NULL), 0);
    ck_assert_ptr_null(slipper_gap_deflection(b));
    ck_assert_int_eq(slipper_gap_solve(a, &st, &test_oil_const, &o, &ra), 0);
    ck_assert_int_eq(slipper_gap_solve(b, &st, &test_oil_const, &o, &rb), 0);
    ck_assert_double_eq(ra.F_z_N, rb.F_z_N);
    ck_assert_double_eq(ra.Q_case_m3_s, rb.Q_case_m3_s);
    ck_assert_double_eq(ra.p_pocket_Pa, rb.p_pocket_Pa);
    ck_assert_int_eq(rb.s.deflection_iterations, 0);
    slipper_gap_destroy(a);
    slipper_gap_destroy(b);
}
END_TEST

/* ---- the block ----------------------------------------------------------- */

static const double R[6] = {0.0315, 0.0350, 0.0440, 0.0475, 0.050, 0.056};

static struct block_geometry block_geometry(void)
{
    struct block_geometry g = {0};
    int k;

    g.pistons = 9;
    for (k = 0; k < 4; k++)
        g.r_seal_m[k] = R[k];
    g.r_bearing_m[0] = R[4];
    g.r_bearing_m[1] = R[5];
    g.kidney_angle_deg = 26.0;
    g.hp_port_deg[0] = 15.0;
    g.hp_port_deg[1] = 165.0;
    g.lp_port_deg[0] = 195.0;
    g.lp_port_deg[1] = 345.0;
    return g;
}

/* A pump's state: bores over the high-pressure port at 250 bar, the
 * others at 20 bar; the block at 5 um, tilted by 1 um; turning. (At 3 um
 * the steel half-spaces bend by +-1.6 um, half the film, and the
 * coupling does not converge: the film closes on the floor.) */
static struct block_state block_state(void)
{
    struct block_state st = {0};
    int k;

    st.h_m[0] = 5e-6;
    st.h_m[1] = 4.5e-6;
    st.h_m[2] = 5.5e-6;
    st.omega_rad_s = 157.0;
    st.p_high_Pa = 250e5;
    st.p_low_Pa = 20e5;
    st.p_case_Pa = 1e5;
    for (k = 0; k < 9; k++) {
        double a = fmod(40.0 * k, 360.0);

        st.p_bore_Pa[k] = a > 15.0 && a < 165.0 ? 250e5 : 20e5;
        st.T_bore_C[k] = 52.0;
    }
    st.T_high_C = st.T_low_C = st.T_case_C = 52.0;
    return st;
}

START_TEST(block_coupled_solve)
{
    /* Steel block on a steel plate at a pump's state: the coupled solve
     * converges (to 1e-9 m in about 10 film solves), the faces bend by -1.6 to
     * +1.5 um (the high-pressure side open, the low-pressure side shut),
     * the leakage rises by 39 % and the load by 8 % (bounds 20 %, 3 %),
     * the report says what the coupling did. A
     * coupling allowed one film solve fails with ENOCONV naming the gap,
     * the count, the change and the film's peak pressure. */
    struct block_geometry geo = block_geometry();
    struct block_state st = block_state();
    struct block_gap *g = block_gap_create(&geo, 96, 36);
    struct gap_elastic_options eo;
    struct block_result rr, re;
    struct film_options o;
    const struct film *f;
    const double *w;
    double w_hp = 0.0, w_lp = 0.0;
    int rc, c;

    ck_assert_ptr_nonnull(g);
    film_options_default(&o);
    ck_assert_int_eq(block_gap_solve(g, &st, &test_oil_const, &o, &rr), 0);
    gap_elastic_options_default(&eo);
    ck_assert_int_eq(block_gap_set_elastic(g, &eo), 0);
    rc = block_gap_solve(g, &st, &test_oil_const, &o, &re);
    ck_assert_msg(rc == 0, "solve: %s", block_gap_errmsg(g));
    f = block_gap_film(g);
    w = block_gap_deflection(g);
    ck_assert_ptr_nonnull(w);
    for (c = 0; c < f->n; c++) {
        double th = grid_theta_c(&f->g, c % f->g.ni) * 180.0 / M_PI;

        ck_assert(isfinite(w[c]));
        if (th > 30.0 && th < 150.0)
            w_hp += w[c];
        else if (th > 210.0 && th < 330.0)
            w_lp += w[c];
    }
    ck_assert_double_gt(w_hp, w_lp);
    ck_assert_double_gt(re.s.w_max_m - re.s.w_min_m, 2e-6);
    ck_assert_double_gt(re.Q_case_m3_s / rr.Q_case_m3_s - 1.0, 0.2);
    ck_assert_double_gt(re.F_z_N / rr.F_z_N - 1.0, 0.03);
    ck_assert_int_ge(re.s.deflection_iterations, 2);
    ck_assert_double_le(re.s.deflection_change_m, GAP_ELASTIC_TOL_M);
    eo.coupling.max_iter = 1;
    ck_assert_int_eq(block_gap_set_elastic(g, &eo), 0);
    rc = block_gap_solve(g, &st, &test_oil_const, &o, &re);
    ck_assert_int_eq(rc, SOLVER_ENOCONV);
    ck_assert_ptr_nonnull(strstr(block_gap_errmsg(g), "block gap at"));
    ck_assert_ptr_nonnull(
        strstr(block_gap_errmsg(g), "did not converge in 1 film solves"));
    /* and where its film's pressure peaked: the film's highest, at the
     * cell it names */
    {
        const char *at = strstr(block_gap_errmsg(g), "pressure up to ");
        double peak, p_max = -INFINITY;
        int ci, cj;

        ck_assert_ptr_nonnull(at);
        ck_assert_int_eq(sscanf(at, "pressure up to %lf Pa at cell (%d, %d)",
                                &peak, &ci, &cj),
                         3);
        ck_assert(ci >= 0 && ci < f->g.ni && cj >= 0 && cj < f->g.nj);
        for (c = 0; c < f->n; c++)
            if (!f->region[c])
                p_max = fmax(p_max, f->p[c]);
        ck_assert_double_eq_tol(peak, p_max, 5e-3 * p_max); /* %.3g */
        ck_assert_double_eq_tol(f->p[cj * f->g.ni + ci], p_max, 1e-3 * p_max);
        ck_assert_double_gt(peak, st.p_high_Pa * 0.5);
    }
    block_gap_destroy(g);
}
END_TEST

/* The relative L2 distance of a from b (n values). */
static double rel_l2(const double *a, const double *b, int n)
{
    double num = 0.0, den = 0.0;
    int c;

    for (c = 0; c < n; c++) {
        num += (a[c] - b[c]) * (a[c] - b[c]);
        den += b[c] * b[c];
    }
    return sqrt(num / den);
}

/* Moves the solved film's face heights by eps h (1 + 0.5 cos theta) (a
 * smooth change, the faces' own scale), returns film_height_response()
 * in dp (n) and the film solved again there, minus the first, over one,
 * in fd: the two agree to second order in eps where the cavitation state
 * holds. */
static void height_response_and_difference(struct film *f,
                                           const struct fluid *fl,
                                           const struct film_options *o,
                                           double eps, double *dp, double *fd,
                                           double *lump)
{
    double *dh_e = calloc((size_t)f->n, sizeof(double));
    double *dh_n = calloc((size_t)f->nf, sizeof(double));
    double *p0 = calloc((size_t)f->n, sizeof(double)), p0_lump = f->p_lump;
    int c;

    ck_assert(dh_e && dh_n && p0);
    for (c = 0; c < f->n; c++)
        dh_e[c] = eps * f->h_e[c] *
                  (1.0 + 0.5 * cos(grid_theta_c(&f->g, c % f->g.ni)));
    for (c = 0; c < f->nf; c++)
        dh_n[c] = eps * f->h_n[c] *
                  (1.0 + 0.5 * cos(grid_theta_c(&f->g, c % f->g.ni)));
    memcpy(p0, f->p, (size_t)f->n * sizeof(double));
    ck_assert_int_eq(film_height_response(f, o, dh_e, dh_n, dp, &lump[0], NULL),
                     0);
    for (c = 0; c < f->n; c++)
        f->h_e[c] += dh_e[c];
    for (c = 0; c < f->nf; c++)
        f->h_n[c] += dh_n[c];
    ck_assert_msg(film_solve(f, fl, o) == 0, "%s", f->errmsg);
    for (c = 0; c < f->n; c++)
        fd[c] = f->p[c] - p0[c];
    lump[1] = f->p_lump - p0_lump;
    free(dh_e);
    free(dh_n);
    free(p0);
}

START_TEST(height_response_is_the_film_derivative)
{
    /* The Jacobian of the Newton coupling: the film's pressure response
     * to its face heights (film_height_response(), one back-substitution)
     * against the difference of two film solves 1e-6 of the film apart,
     * within 1e-4 (relative L2; the difference's own error is of order
     * 1e-6): the turning block with Guembel cavitation (its cells keep
     * their state), and the slipper's piezoviscous pad with its pocket
     * fed through the orifice (the lumped node, with the pocket's
     * pressure itself). */
    struct block_geometry geo = block_geometry();
    struct block_state st = block_state();
    struct block_gap *g = block_gap_create(&geo, 48, 18);
    struct slipper_gap *sg = slipper_gap_create(&pad, 32, 16);
    struct slipper_state ss = pad_state(10e-6);
    struct block_result rr;
    struct slipper_result sr;
    struct film_options o;
    struct film *f;
    double *dp, *fd, lump[2];

    ck_assert_ptr_nonnull(g);
    ck_assert_ptr_nonnull(sg);
    film_options_default(&o);
    ck_assert_int_eq(block_gap_solve(g, &st, &test_oil_hlp32, &o, &rr), 0);
    f = block_gap_film_mut(g);
    ck_assert_int_gt(f->rep.cavitated_cells, 0);
    dp = calloc((size_t)f->n, sizeof(double));
    fd = calloc((size_t)f->n, sizeof(double));
    ck_assert(dp && fd);
    height_response_and_difference(f, &test_oil_hlp32, &o, 1e-6, dp, fd, lump);
    ck_assert_double_lt(rel_l2(dp, fd, f->n), 1e-4);
    free(dp);
    free(fd);

    ss.h_m[1] = 9e-6; /* tilted: a hydrodynamic part in the pressure */
    ss.u_m_s[0] = 10.0;
    ck_assert_int_eq(slipper_gap_solve(sg, &ss, &test_oil_hlp32, &o, &sr), 0);
    f = slipper_gap_film_mut(sg);
    dp = calloc((size_t)f->n, sizeof(double));
    fd = calloc((size_t)f->n, sizeof(double));
    ck_assert(dp && fd);
    height_response_and_difference(f, &test_oil_hlp32, &o, 1e-6, dp, fd, lump);
    ck_assert_double_lt(rel_l2(dp, fd, f->n), 1e-4);
    ck_assert_double_lt(fabs(lump[0] - lump[1]), 1e-4 * fabs(lump[1]));
    ck_assert_double_gt(fabs(lump[1]), 0.0);
    free(dp);
    free(fd);
    block_gap_destroy(g);
    slipper_gap_destroy(sg);
}
END_TEST

START_TEST(newton_agrees_with_the_fixed_point)
{
    /* The coupled solve by Newton (the default) and by the relaxed fixed
     * point reach the same film, both to 1e-11 m: the deflections within
     * 1e-10 m (1e-4 of their range), load and leakage within 1e-6; Newton
     * with fewer film solves (at this steel block 5 against 10 or more). */
    struct block_geometry geo = block_geometry();
    struct block_state st = block_state();
    struct block_gap *gn = block_gap_create(&geo, 48, 18);
    struct block_gap *gf = block_gap_create(&geo, 48, 18);
    struct gap_elastic_options eo;
    struct block_result rn, rf;
    struct film_options o;
    const double *wn, *wf;
    double dw = 0.0;
    int c, n;

    ck_assert(gn && gf);
    film_options_default(&o);
    gap_elastic_options_default(&eo);
    eo.coupling.tol_m = 1e-11;
    ck_assert_int_eq(block_gap_set_elastic(gn, &eo), 0);
    eo.fixed_point = 1;
    ck_assert_int_eq(block_gap_set_elastic(gf, &eo), 0);
    ck_assert_msg(block_gap_solve(gn, &st, &test_oil_const, &o, &rn) == 0, "%s",
                  block_gap_errmsg(gn));
    ck_assert_msg(block_gap_solve(gf, &st, &test_oil_const, &o, &rf) == 0, "%s",
                  block_gap_errmsg(gf));
    wn = block_gap_deflection(gn);
    wf = block_gap_deflection(gf);
    n = block_gap_film(gn)->n;
    for (c = 0; c < n; c++)
        dw = fmax(dw, fabs(wn[c] - wf[c]));
    ck_assert_double_lt(dw, 1e-10);
    ck_assert_double_lt(fabs(rn.F_z_N / rf.F_z_N - 1.0), 1e-6);
    ck_assert_double_lt(fabs(rn.Q_case_m3_s / rf.Q_case_m3_s - 1.0), 1e-6);
    ck_assert_int_lt(rn.s.deflection_iterations, rf.s.deflection_iterations);
    block_gap_destroy(gn);
    block_gap_destroy(gf);
}
END_TEST

/* The relative L2 error of the change of pressure film_predict()
 * gives at +ddq of the block's dh1 against a coupled solve's. */
static double prediction_error(struct block_gap *g,
                               const struct block_state *st,
                               const struct film_options *o, double ddq1)
{
    struct block_state s2 = *st;
    struct block_result r;
    struct film *f = block_gap_film_mut(g);
    double ddq[3] = {ddq1, 0.0, 0.0}, *dpv, *dps, err;
    int i;

    dpv = malloc((size_t)f->n * sizeof(double));
    dps = malloc((size_t)f->n * sizeof(double));
    ck_assert(dpv && dps);
    ck_assert_int_eq(block_gap_solve(g, st, &test_oil_const, o, &r), 0);
    ck_assert_int_eq(film_predict(f, ddq), 1);
    for (i = 0; i < f->n; i++) {
        dpv[i] = f->pv[i] - f->p[i];
        dps[i] = -f->p[i];
    }
    s2.dh_m_s[0] += ddq1;
    ck_assert_int_eq(block_gap_solve(g, &s2, &test_oil_const, o, &r), 0);
    for (i = 0; i < f->n; i++)
        dps[i] += f->p[i];
    err = rel_l2(dpv, dps, f->n);
    free(dpv);
    free(dps);
    return err;
}

/* The relative L2 error of column k of the block's force Jacobian r0->jac
 * (d(F_z, M_x, M_y)/d(dh_k)) against central differences of two solves at
 * +-dv of that squeeze velocity. */
static double jacobian_column_error(struct block_gap *g,
                                    const struct block_state *st,
                                    const struct film_options *o,
                                    const struct block_result *r0, int k,
                                    double dv)
{
    struct block_state s2 = *st;
    struct block_result rp, rm;
    double fd[3], norm = 0.0, err = 0.0;
    int i;

    s2.dh_m_s[k] = st->dh_m_s[k] + dv;
    ck_assert_int_eq(block_gap_solve(g, &s2, &test_oil_const, o, &rp), 0);
    s2.dh_m_s[k] = st->dh_m_s[k] - dv;
    ck_assert_int_eq(block_gap_solve(g, &s2, &test_oil_const, o, &rm), 0);
    fd[0] = (rp.F_z_N - rm.F_z_N) / (2.0 * dv);
    fd[1] = (rp.M_x_Nm - rm.M_x_Nm) / (2.0 * dv);
    fd[2] = (rp.M_y_Nm - rm.M_y_Nm) / (2.0 * dv);
    for (i = 0; i < 3; i++) {
        norm += fd[i] * fd[i];
        err += (r0->jac[i][k] - fd[i]) * (r0->jac[i][k] - fd[i]);
    }
    return sqrt(err / norm);
}

START_TEST(coupled_jacobian_is_the_coupled_derivative)
{
    /* The block's force Jacobian d(F_z, M_x, M_y)/d(dh1..dh3) on elastic
     * faces (1e11 Pa each, 5 um) is that of the coupled film (a squeeze
     * moves the pressure, which bends the faces, which moves it again):
     * against central differences of two coupled solves at +-3e-6 m/s of
     * each squeeze velocity, within 1e-3 of the column's norm (the rigid
     * film's Jacobian at the same deflection, without the correction, is
     * 4 % off the first column). Without cavitation: its switching cells
     * put kinks into a difference (the rigid film's own Jacobian is then
     * 17 % off one at 1e-4 m/s). */
    struct block_geometry geo = block_geometry();
    struct block_state st = block_state();
    struct block_gap *g = block_gap_create(&geo, 48, 18);
    struct gap_elastic_options eo;
    struct block_result r0;
    struct film_options o;
    double dv = 3e-6;
    int k;

    ck_assert_ptr_nonnull(g);
    film_options_default(&o);
    o.cavitation = FILM_CAV_NONE;
    gap_elastic_options_default(&eo);
    eo.coupling.tol_m = 1e-12;
    eo.part.E_Pa = eo.counter.E_Pa = 1e11;
    ck_assert_int_eq(block_gap_set_elastic(g, &eo), 0);
    ck_assert_int_eq(block_gap_solve(g, &st, &test_oil_const, &o, &r0), 0);
    /* strongly coupled (the correction moves the unit responses' fields by
     * 53 %, the Jacobian's first column by 4 %): every solve corrects */
    ck_assert_double_gt(block_gap_elastic(g)->unit_ratio, GAP_ELASTIC_WEAK);
    for (k = 0; k < 3; k++) {
        double err = jacobian_column_error(g, &st, &o, &r0, k, dv);

        ck_assert_msg(err < 1e-3, "column %d: relative error %g", k, err);
    }
    /* film_predict()'s base is the coupled film's too: the change of
     * pressure it predicts at +3e-6 and +0.75e-6 m/s of dh1 against that
     * of coupled solves there (relative L2): within 2e-2 and falling as
     * the step, to less than 0.35 of it at a quarter of the step (the
     * film is not linear in the squeeze once its faces bend; measured
     * 0.96 % and 0.25 %). A prediction without the bending misses it by
     * as much at any step. */
    {
        double err[2];
        int q;

        for (q = 0; q < 2; q++)
            err[q] = prediction_error(g, &st, &o, q ? 0.25 * dv : dv);
        ck_assert_double_lt(err[0], 2e-2);
        ck_assert_double_lt(err[1], 0.35 * err[0]);
    }
    block_gap_destroy(g);
}
END_TEST

START_TEST(fixed_point_steps_skipped_where_they_do_not_contract)
{
    /* The steel block from its rigid start: the first fixed-point step
     * does not contract (the coupling is too strong for it), so the next
     * GAP_ELASTIC_FP_SKIP solves start with Newton. At a moved state
     * (the film 4 % thicker) such a solve converges to what a fresh gap,
     * whose first solve takes the steps, converges to: within 1e-4 of
     * the load and the leakage (both to the coupling's 1e-9 m). Faces
     * ten times stiffer contract: nothing is skipped. */
    struct block_geometry geo = block_geometry();
    struct block_state st = block_state(), moved = st;
    struct block_gap *g = block_gap_create(&geo, 48, 18);
    struct block_gap *fresh = block_gap_create(&geo, 48, 18);
    struct gap_elastic_options eo;
    struct block_result r, rf;
    struct film_options o;
    struct gap_elastic *e;
    int k;

    ck_assert_ptr_nonnull(g);
    ck_assert_ptr_nonnull(fresh);
    for (k = 0; k < 3; k++)
        moved.h_m[k] *= 1.04;
    film_options_default(&o);
    gap_elastic_options_default(&eo);
    ck_assert_int_eq(block_gap_set_elastic(g, &eo), 0);
    ck_assert_int_eq(block_gap_set_elastic(fresh, &eo), 0);
    e = block_gap_elastic(g);
    ck_assert_int_eq(block_gap_solve(g, &st, &test_oil_const, &o, &r), 0);
    ck_assert_int_eq(e->fp_skip, GAP_ELASTIC_FP_SKIP);
    ck_assert_int_eq(block_gap_solve(g, &moved, &test_oil_const, &o, &r), 0);
    ck_assert_int_eq(e->fp_skip, GAP_ELASTIC_FP_SKIP - 1);
    ck_assert_int_eq(block_gap_solve(fresh, &moved, &test_oil_const, &o, &rf),
                     0);
    ck_assert_double_eq_tol(r.F_z_N, rf.F_z_N, 1e-4 * fabs(rf.F_z_N));
    ck_assert_double_eq_tol(r.Q_case_m3_s, rf.Q_case_m3_s,
                            1e-4 * fabs(rf.Q_case_m3_s));
    block_gap_destroy(fresh);
    block_gap_destroy(g);

    g = block_gap_create(&geo, 48, 18);
    ck_assert_ptr_nonnull(g);
    eo.part.E_Pa = eo.counter.E_Pa = 2.1e12;
    ck_assert_int_eq(block_gap_set_elastic(g, &eo), 0);
    e = block_gap_elastic(g);
    ck_assert_int_eq(block_gap_solve(g, &st, &test_oil_const, &o, &r), 0);
    ck_assert_int_eq(block_gap_solve(g, &moved, &test_oil_const, &o, &r), 0);
    ck_assert_int_eq(e->fp_skip, 0);
    block_gap_destroy(g);
}
END_TEST

START_TEST(weak_coupling_keeps_the_rigid_responses)
{
    /* The same block on faces ten times stiffer (1e12 Pa): the first
     * solve measures the unit responses' coupled correction below
     * GAP_ELASTIC_WEAK, so the next GAP_ELASTIC_WEAK_REFRESH - 1 solves
     * keep the rigid faces' responses, whose Jacobian is then within
     * GAP_ELASTIC_WEAK of central differences of solves (the balance's
     * Newton with it contracts by 20 a step at least); the solve after
     * them measures it again. The differences are of solves that keep
     * the rigid responses too: those are the film's, the deflection
     * coupled to 1e-12 m, whatever the Jacobian. */
    struct block_geometry geo = block_geometry();
    struct block_state st = block_state();
    struct block_gap *g = block_gap_create(&geo, 48, 18);
    struct gap_elastic_options eo;
    struct block_result r0;
    struct film_options o;
    struct gap_elastic *e;
    double dv = 3e-6, worst = 0.0;
    int k;

    ck_assert_ptr_nonnull(g);
    film_options_default(&o);
    o.cavitation = FILM_CAV_NONE;
    gap_elastic_options_default(&eo);
    eo.coupling.tol_m = 1e-12;
    eo.part.E_Pa = eo.counter.E_Pa = 1e12;
    ck_assert_int_eq(block_gap_set_elastic(g, &eo), 0);
    e = block_gap_elastic(g);
    ck_assert_int_eq(block_gap_solve(g, &st, &test_oil_const, &o, &r0), 0);
    ck_assert_int_eq(e->unit_exact, 1);
    ck_assert_double_gt(e->unit_ratio, 1e-4); /* the faces do bend */
    ck_assert_double_lt(e->unit_ratio, GAP_ELASTIC_WEAK);
    /* a solve that keeps the rigid responses, at the same state */
    ck_assert_int_eq(block_gap_solve(g, &st, &test_oil_const, &o, &r0), 0);
    ck_assert_int_eq(e->unit_exact, 1);
    for (k = 0; k < 3; k++)
        worst = fmax(worst, jacobian_column_error(g, &st, &o, &r0, k, dv));
    /* measured: the fields' correction 2.9 %, the Jacobian 0.29 % off */
    ck_assert_double_lt(worst, GAP_ELASTIC_WEAK);
    /* 1 + 1 + 6 solves so far; the eighth after the measurement measures
     * again */
    ck_assert_int_eq(e->unit_exact, 1);
    ck_assert_int_eq(block_gap_solve(g, &st, &test_oil_const, &o, &r0), 0);
    ck_assert_int_eq(e->unit_exact, 2);
    block_gap_destroy(g);
}
END_TEST

START_TEST(a_sliding_dished_slipper_tilts)
{
    /* Why the reference pump with its slippers elastic stops
     * (docs/validation.md): the pocket pressure dishes the land, and the
     * land sliding over the plate makes a wedge, so the untilted elastic
     * slipper carries a moment about the axis across its sliding, which
     * the rigid one does not (its film is parallel). The moment vanishes
     * without sliding and turns with the sliding direction (the grid's
     * 32 cells around map onto themselves by a quarter turn). Measured:
     * 1.39 N m on 8,330 N at 12.4 m/s. */
    struct slipper_gap *gr = slipper_gap_create(&pad, 32, 16);
    struct slipper_gap *ge = slipper_gap_create(&pad, 32, 16);
    struct gap_elastic_options eo;
    struct slipper_result r;
    struct film_options o;
    double m[3][2], scale = 0.0;
    int q;

    ck_assert(gr && ge);
    film_options_default(&o);
    gap_elastic_options_default(&eo);
    eo.part.E_Pa = 110e9;
    eo.part.nu = 0.34;
    ck_assert_int_eq(slipper_gap_set_elastic(ge, &eo), 0);
    for (q = 0; q < 3; q++) {
        struct slipper_state st = pad_state(10e-6);

        st.u_m_s[0] = q == 1 ? 12.4 : 0.0;
        st.u_m_s[1] = q == 2 ? 12.4 : 0.0;
        ck_assert_msg(slipper_gap_solve(gr, &st, &test_oil_const, &o, &r) == 0,
                      "rigid: %s", slipper_gap_errmsg(gr));
        scale = fmax(scale, r.F_z_N * pad.outer_radius_m);
        ck_assert_double_lt(hypot(r.M_x_Nm, r.M_y_Nm),
                            1e-9 * r.F_z_N * pad.outer_radius_m);
        ck_assert_msg(slipper_gap_solve(ge, &st, &test_oil_const, &o, &r) == 0,
                      "elastic: %s", slipper_gap_errmsg(ge));
        m[q][0] = r.M_x_Nm;
        m[q][1] = r.M_y_Nm;
    }
    /* at rest: no moment; sliding along y: about x only; along x: the
     * same moment a quarter turn on */
    ck_assert_double_lt(hypot(m[0][0], m[0][1]), 1e-6 * scale);
    ck_assert_double_gt(fabs(m[2][0]), 5e-3 * scale);
    ck_assert_double_lt(fabs(m[2][1]), 1e-6 * scale);
    ck_assert_double_lt(fabs(m[1][0]), 1e-6 * scale);
    ck_assert_double_lt(fabs(m[1][1] + m[2][0]), 1e-3 * fabs(m[2][0]));
    slipper_gap_destroy(gr);
    slipper_gap_destroy(ge);
}
END_TEST

/* The matrix file of g's elastic faces (its half-space, with the
 * pocket's column for a slipper), n_extra the extra loads it must have;
 * *len its bytes. malloc'd. */
static unsigned char *faces_file(struct gap_elastic *el, int ni, int nj,
                                 int n_extra, size_t *len)
{
    unsigned char *b;

    ck_assert_ptr_nonnull(el);
    ck_assert_int_eq(deflection_extra_loads(el->d), n_extra);
    *len = deflection_matrix_bytes(ni, nj, n_extra);
    b = malloc(*len);
    ck_assert_ptr_nonnull(b);
    ck_assert_int_eq(deflection_write_matrix(el->d, b, *len), 0);
    return b;
}

START_TEST(slipper_matrix_is_its_half_space)
{
    /* A finite-element matrix of the slipper gap carries the pocket's
     * column (deflection.h): the soft pad's own half-space written as one
     * and given back as the slipper's matrix makes the same coupled pad
     * (the dense product against the Fourier one: 1e-9 relative on load,
     * leakage and deflection, the coupling's tolerance 1e-11 m of a 10 um
     * film), not the rigid one; the same file without its column (a
     * block's kind of file) is refused, naming the pocket. */
    struct slipper_gap *h = slipper_gap_create(&pad, 16, 8);
    struct gap_elastic_options eo;
    struct slipper_result rh, rm, rr;
    unsigned char *b;
    double wh[2], wm[2];
    size_t len;
    int rc;

    ck_assert_ptr_nonnull(h);
    bronze_on_steel(&eo);
    ck_assert_int_eq(slipper_gap_set_elastic(h, &eo), 0);
    b = faces_file(slipper_gap_elastic(h), 16, 8, 1, &len);
    slipper_gap_destroy(h);
    pad_solve(16, 8, &eo, &rh, wh);
    eo.matrix = b;
    eo.matrix_bytes = len;
    pad_solve(16, 8, &eo, &rm, wm);
    pad_solve(16, 8, NULL, &rr, NULL);
    ck_assert_rel(rm.F_z_N, rh.F_z_N, 1e-9);
    ck_assert_rel(rm.Q_case_m3_s, rh.Q_case_m3_s, 1e-9);
    ck_assert_rel(rm.p_pocket_Pa, rh.p_pocket_Pa, 1e-9);
    ck_assert_double_le(fabs(wm[0] - wh[0]), 1e-9 * wh[1]);
    ck_assert_double_le(fabs(wm[1] - wh[1]), 1e-9 * wh[1]);
    ck_assert_double_gt(fabs(rm.F_z_N / rr.F_z_N - 1.0), 0.02);
    /* without the column: the header says 0, the file is K alone */
    h = slipper_gap_create(&pad, 16, 8);
    ck_assert_ptr_nonnull(h);
    b[20] = 0;
    eo.matrix_bytes = len - 8 * 16 * 8;
    rc = slipper_gap_set_elastic(h, &eo);
    ck_assert_int_eq(rc, SOLVER_EINVAL);
    ck_assert_msg(strstr(slipper_gap_errmsg(h),
                         "0 extra loads (the uint32 at byte 20), this gap "
                         "has 1: the pocket's column") != NULL,
                  "message: %s", slipper_gap_errmsg(h));
    ck_assert_ptr_null(slipper_gap_deflection(h));
    slipper_gap_destroy(h);
    free(b);
}
END_TEST

START_TEST(bad_faces_are_refused)
{
    /* Two rigid parts, a ratio out of range: EINVAL naming the moduli and
     * ratios, and the faces stay as they were; a block's matrix with a
     * column for a pocket it does not have: refused, naming the count. */
    struct slipper_gap *g = slipper_gap_create(&pad, 16, 8);
    struct gap_elastic_options eo;
    unsigned char *buf;
    size_t len;

    ck_assert_ptr_nonnull(g);
    gap_elastic_options_default(&eo);
    eo.part.E_Pa = eo.counter.E_Pa = INFINITY;
    ck_assert_int_eq(slipper_gap_set_elastic(g, &eo), SOLVER_EINVAL);
    ck_assert_ptr_nonnull(strstr(slipper_gap_errmsg(g), "not both"));
    ck_assert_ptr_null(slipper_gap_deflection(g));
    gap_elastic_options_default(&eo);
    eo.counter.nu = 0.7;
    ck_assert_int_eq(slipper_gap_set_elastic(g, &eo), SOLVER_EINVAL);
    ck_assert_ptr_nonnull(strstr(slipper_gap_errmsg(g), "0.7"));
    slipper_gap_destroy(g);
    {
        /* the block's own half-space file with a column added and
         * counted at byte 20: the block has no pocket */
        struct block_geometry geo = block_geometry();
        struct block_gap *bg = block_gap_create(&geo, 48, 12);
        unsigned char *b1;

        ck_assert_ptr_nonnull(bg);
        gap_elastic_options_default(&eo);
        ck_assert_int_eq(block_gap_set_elastic(bg, &eo), 0);
        buf = faces_file(block_gap_elastic(bg), 48, 12, 0, &len);
        b1 = calloc(1, len + 8 * 48 * 12);
        ck_assert_ptr_nonnull(b1);
        memcpy(b1, buf, len);
        b1[20] = 1;
        eo.matrix = b1;
        eo.matrix_bytes = len + 8 * 48 * 12;
        ck_assert_int_eq(block_gap_set_elastic(bg, &eo), SOLVER_EINVAL);
        ck_assert_msg(strstr(block_gap_errmsg(bg),
                             "1 extra loads (the uint32 at byte 20), this "
                             "gap has 0") != NULL,
                      "message: %s", block_gap_errmsg(bg));
        /* the faces stay as they were: the half-space's */
        ck_assert_ptr_nonnull(block_gap_elastic(bg));
        block_gap_destroy(bg);
        free(buf);
        free(b1);
    }
}
END_TEST

Suite *gap_elastic_suite(void)
{
    Suite *s = suite_create("gap_elastic");
    TCase *tc = tcase_create("core");

    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, slipper_soft_pad_against_fine_grid);
    tcase_add_test(tc, added_deflection_is_the_thermal_seam);
    tcase_add_test(tc, rigid_faces_are_unchanged);
    tcase_add_test(tc, block_coupled_solve);
    tcase_add_test(tc, height_response_is_the_film_derivative);
    tcase_add_test(tc, newton_agrees_with_the_fixed_point);
    tcase_add_test(tc, coupled_jacobian_is_the_coupled_derivative);
    tcase_add_test(tc, fixed_point_steps_skipped_where_they_do_not_contract);
    tcase_add_test(tc, weak_coupling_keeps_the_rigid_responses);
    tcase_add_test(tc, a_sliding_dished_slipper_tilts);
    tcase_add_test(tc, slipper_matrix_is_its_half_space);
    tcase_add_test(tc, bad_faces_are_refused);
    suite_add_tcase(s, tc);
    return s;
}
