/*
 * test_chamber.c: chamber and port pressures (paper eq. 18) against closed
 * forms and balances: a closed chamber compressed from ODC, chambers
 * tracking wide-open ports, the Jacobian against finite differences, the
 * volume balance over a periodic revolution (delivered = ideal minus the
 * compressibility loss; leakage), motoring, the reference 75 cm^3 pump
 * (periodicity, pressure transitions, figures for docs/chamber.md), and
 * the error paths.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "solver/chamber.h"
#include "solver/errors.h"
#include "suites.h"
#include "testutil.h"

#define DEG           (M_PI / 180.0)
#define STEPS_PER_REV 720 /* output every 0.5 deg, as the cycle driver */

/* The reference pump (reference-75cc.md, docs/chamber.md): 75 cm^3,
 * 3000 rpm, 220 / 20 bar, 3 cm^3 dead volume, 0.1 l HP volume; 26 deg
 * kidneys over 35..44 mm, ports 15..165 and 195..345 deg, 10 deg grooves
 * of 1 mm^2, C_d 0.7, dp_t 0.1 bar; HLP 32 with constant K = 1.7 GPa. */
static struct chamber_config reference(void)
{
    struct chamber_config cfg = {0};

    ck_assert_int_eq(kinematics_init(&cfg.kin, 9, 39.35e-3, 17.0 * DEG, 1.0,
                                     3000.0 * 2.0 * M_PI / 60.0, 21e-3, 3e-6),
                     0);
    cfg.vp = (struct valve_plate){.kidney_rad = 26.0 * DEG,
                                  .r_inner_m = 35e-3,
                                  .r_outer_m = 44e-3,
                                  .hp_rad = {15.0 * DEG, 165.0 * DEG},
                                  .lp_rad = {195.0 * DEG, 345.0 * DEG},
                                  .groove_rad = 10.0 * DEG,
                                  .groove_area_m2 = 1e-6,
                                  .Cd = 0.7,
                                  .dp_transition_Pa = 1e4};
    cfg.fluid = test_oil_const;
    cfg.mode = CHAMBER_PUMP;
    cfg.p_high_Pa = 220e5;
    cfg.p_low_Pa = 20e5;
    cfg.V_hp_m3 = 1e-4;
    return cfg;
}

/* A valve plate of kidney (deg) and ports hp0..hp1, lp0..lp1 (deg),
 * without grooves. */
static void set_plate(struct chamber_config *cfg, double kidney, double hp0,
                      double hp1, double lp0, double lp1)
{
    cfg->vp.kidney_rad = kidney * DEG;
    cfg->vp.hp_rad[0] = hp0 * DEG;
    cfg->vp.hp_rad[1] = hp1 * DEG;
    cfg->vp.lp_rad[0] = lp0 * DEG;
    cfg->vp.lp_rad[1] = lp1 * DEG;
    cfg->vp.groove_rad = 0.0;
}

/* Ports line to line with the kidneys (no overlap, no grooves): no
 * chamber is ever closed, none joins both ports. */
static void line_to_line(struct chamber_config *cfg)
{
    set_plate(cfg, 26.0, 13.0, 167.0, 193.0, 347.0);
}

/* What a run of whole revolutions records, sampled every 0.5 deg. */
struct record {
    int z, revs;
    double *p;                     /* [rev][step][z] chamber pressures */
    double *php;                   /* [rev][step] port pressure */
    double *qload, *qout;          /* [rev][step] Q_load, -sum Q_hp */
    struct chamber_volumes vol[8]; /* at the start of each revolution */
    double comp[8]; /* sum_i int V_i / K dp_i from the start, likewise */
    long steps, rhs, jac, newton;
};

static double *rec_p(struct record *r, int rev, int k)
{
    return r->p + ((size_t)rev * STEPS_PER_REV + (size_t)k) * (size_t)r->z;
}

static void record_free(struct record *r)
{
    free(r->p);
    free(r->php);
    free(r->qload);
    free(r->qout);
}

/* Starts each chamber at the pressure of the port it opens to most, the
 * port at p_high, and runs revs revolutions. Chambers between 20 and 160
 * deg (wide open to the HP port) leak leak_hp each (0: no leakage), set
 * every step from the angle at its start, as a gap solve would. */
static void run(const struct chamber_config *cfg, int revs, double leak_hp,
                struct record *r)
{
    struct chamber *c = chamber_create(cfg);
    struct chamber_flows f;
    double p0[CHAMBER_MAX], p[CHAMBER_MAX], pa[CHAMBER_MAX], php;
    double leak[CHAMBER_MAX], comp = 0.0, omega_dt = 2.0 * M_PI / STEPS_PER_REV;
    double dt = omega_dt / cfg->kin.omega_rad_s;
    int z = cfg->kin.z, rev, k, i;
    size_t n = (size_t)revs * STEPS_PER_REV;

    ck_assert_ptr_nonnull(c);
    ck_assert_int_le(revs, 7);
    memset(r, 0, sizeof(*r));
    r->z = z;
    r->revs = revs;
    r->p = malloc(n * (size_t)z * sizeof(double));
    r->php = malloc(n * sizeof(double));
    r->qload = malloc(n * sizeof(double));
    r->qout = malloc(n * sizeof(double));
    ck_assert(r->p && r->php && r->qload && r->qout);
    for (i = 0; i < z; i++) {
        double a = kinematics_piston_angle(&cfg->kin, 0.0, i), ah, al;

        valve_plate_areas(&cfg->vp, a, &ah, &al);
        p0[i] = ah > al ? cfg->p_high_Pa : cfg->p_low_Pa;
    }
    ck_assert_int_eq(chamber_reset(c, 0.0, p0, cfg->p_high_Pa), 0);
    chamber_get_volumes(c, &r->vol[0]);
    memcpy(p, p0, sizeof(p0));
    for (rev = 0; rev < revs; rev++) {
        for (k = 0; k < STEPS_PER_REV; k++) {
            int step = rev * STEPS_PER_REV + k + 1, rc;
            double qout = 0.0;

            for (i = 0; i < z; i++) {
                double a = kinematics_piston_angle(&cfg->kin,
                                                   (step - 1) * omega_dt, i);

                leak[i] = a > 20.0 * DEG && a < 160.0 * DEG ? leak_hp : 0.0;
            }
            chamber_set_leakage(c, leak);
            memcpy(pa, p, sizeof(p));
            rc = chamber_advance(c, step * dt, p, &php);
            ck_assert_msg(rc == 0, "advance: %s", chamber_errmsg(c));
            chamber_get_flows(c, &f);
            memcpy(rec_p(r, rev, k), p, (size_t)z * sizeof(double));
            r->php[rev * STEPS_PER_REV + k] = php;
            for (i = 0; i < z; i++) {
                double phi = step * dt * cfg->kin.omega_rad_s;
                double Va = kinematics_volume(
                    &cfg->kin, kinematics_piston_angle(&cfg->kin, phi, i));
                double Vb = kinematics_volume(
                    &cfg->kin,
                    kinematics_piston_angle(&cfg->kin, phi - omega_dt, i));

                /* the trapezoid rule of the Stieltjes integral: V moves
                 * by 1e-5 of itself in a step, so it errs by less than
                 * 1e-5 of the pressure change times V */
                comp += 0.5 * (Va + Vb) * (p[i] - pa[i]) /
                        fluid_bulk_modulus(&cfg->fluid, 0.5 * (p[i] + pa[i]));
                qout -= f.Q_hp[i];
            }
            r->qload[rev * STEPS_PER_REV + k] = f.Q_load;
            r->qout[rev * STEPS_PER_REV + k] = qout;
        }
        chamber_get_volumes(c, &r->vol[rev + 1]);
        r->comp[rev + 1] = comp;
    }
    chamber_get_stats(c, &r->steps, &r->rhs, &r->jac, &r->newton);
    chamber_destroy(c);
}

/* Volume into the load during revolution rev. */
static double delivered(const struct record *r, int rev)
{
    return r->vol[rev + 1].V_load_m3 - r->vol[rev].V_load_m3;
}

static double mean_php(const struct record *r, int rev)
{
    double s = 0.0;

    for (int k = 0; k < STEPS_PER_REV; k++)
        s += r->php[rev * STEPS_PER_REV + k];
    return s / STEPS_PER_REV;
}

/* The chambers' volume balance over revolution rev: what enters from the
 * ports less what leaks is what compression stores, C = sum_i int V_i / K
 * dp_i (eq. 18 integrated; int dV_i = 0 over a revolution). The bound:
 * the sampled C errs by 1e-5 of itself; a revolution that is not quite
 * periodic stores V_max / K times its pressure change per chamber; and
 * the inflow is the difference of two volumes of about V_g, integrated
 * to rtol (1e-6) of themselves, whose errors largely cancel: 1e-7 V_g
 * (2.4e-8 V_g seen with K = 1.7e11). */
static void check_balance(const struct chamber_config *cfg, struct record *r,
                          int rev, double periodic_Pa)
{
    const struct chamber_volumes *a = &r->vol[rev], *b = &r->vol[rev + 1];
    double C = r->comp[rev + 1] - r->comp[rev];
    double in = (b->V_hp_m3 - a->V_hp_m3) + (b->V_lp_m3 - a->V_lp_m3) -
                (b->V_leak_m3 - a->V_leak_m3);
    double store = cfg->kin.z * kinematics_volume(&cfg->kin, 0.0) *
                   periodic_Pa / cfg->fluid.K0_Pa;

    ck_assert_abs(in, C,
                  1e-5 * fabs(C) + store +
                      1e-7 * kinematics_displacement(&cfg->kin));
}

/* Largest change of any pressure from revolution rev - 1 to rev. */
static double periodic_error(struct record *r, int rev)
{
    double e = 0.0;

    for (int k = 0; k < STEPS_PER_REV; k++) {
        const double *a = rec_p(r, rev - 1, k), *b = rec_p(r, rev, k);

        for (int i = 0; i < r->z; i++)
            e = fmax(e, fabs(a[i] - b[i]));
        e = fmax(e, fabs(r->php[rev * STEPS_PER_REV + k] -
                         r->php[(rev - 1) * STEPS_PER_REV + k]));
    }
    return e;
}

/* Compression of a closed chamber for K = K0 + K1 p:
 * dp = -K dV / V gives K(p) = K(p0) (V0 / V)^K1, or p0 + K0 ln(V0 / V). */
static double closed_form(const struct fluid *f, double p0, double V0, double V)
{
    if (f->K1 == 0.0)
        return p0 + f->K0_Pa * log(V0 / V);
    return ((f->K0_Pa + f->K1 * p0) * pow(V0 / V, f->K1) - f->K0_Pa) / f->K1;
}

START_TEST(closed_chamber_follows_compression_law)
{
    struct chamber_config cfg = reference();
    double phis[] = {5.0, 10.0, 30.0, 60.0, 120.0};

    /* one piston, a 10 deg kidney, ports far from 0..125 deg: closed */
    ck_assert_int_eq(kinematics_init(&cfg.kin, 1, 39.35e-3, 17.0 * DEG, 1.0,
                                     cfg.kin.omega_rad_s, 21e-3, 3e-6),
                     0);
    set_plate(&cfg, 10.0, 140.0, 170.0, 200.0, 340.0);
    for (int var = 0; var < 4; var++) {
        struct chamber *c;
        double p0 = 20e5, p, php, V0 = kinematics_volume(&cfg.kin, 0.0);

        /* constant K and K1 = 11; default and tight tolerances */
        cfg.fluid.K1 = var % 2 ? 11.0 : 0.0;
        cfg.rtol = var < 2 ? 0.0 : 1e-8;
        cfg.atol_Pa = var < 2 ? 0.0 : 1e-3;
        c = chamber_create(&cfg);
        ck_assert_ptr_nonnull(c);
        ck_assert_int_eq(chamber_reset(c, 0.0, &p0, 220e5), 0);
        for (int j = 0; j < 5; j++) {
            double t = phis[j] * DEG / cfg.kin.omega_rad_s;
            double V = kinematics_volume(&cfg.kin, phis[j] * DEG);
            double want = closed_form(&cfg.fluid, p0, V0, V);
            struct chamber_flows f;

            ck_assert_int_eq(chamber_advance(c, t, &p, &php), 0);
            chamber_get_flows(c, &f);
            ck_assert(f.A_hp[0] == 0.0 && f.A_lp[0] == 0.0);
            /* defaults: near ODC, where p hardly moves, atol (1 Pa)
             * bounds the local error; the first steps leave tens of Pa,
             * carried along (and, with K1, amplified as K(p) / K(p0)):
             * 1e-4 of the rise (2e-5 seen). Tight tolerances converge to
             * the closed form: 1e-6 of p (3e-7 seen) */
            if (var < 2)
                ck_assert_abs(p, want, 1e-4 * (want - p0));
            else
                ck_assert_abs(p, want, 1e-6 * want);
        }
        chamber_destroy(c);
    }
}
END_TEST

START_TEST(open_chambers_track_their_port)
{
    struct chamber_config cfg = reference();
    struct record r;
    double Ak, rho, checked = 0;
    double dt = 2.0 * M_PI / STEPS_PER_REV / cfg.kin.omega_rad_s;

    /* 10 deg kidneys in 170 deg ports: most chambers wide open */
    set_plate(&cfg, 10.0, 5.0, 175.0, 185.0, 355.0);
    cfg.vp.dp_transition_Pa = 10.0;
    Ak = valve_plate_kidney_area(&cfg.vp);
    rho = fluid_density(&cfg.fluid, cfg.p_low_Pa);
    run(&cfg, 2, 0.0, &r);
    for (int k = 0; k < STEPS_PER_REV; k++) {
        double phi = (k + 1) * 2.0 * M_PI / STEPS_PER_REV;
        const double *p = rec_p(&r, 1, k);
        /* the port's rate by central differences of the samples (the
         * second revolution's first sample borrows the first's last) */
        double dphp_dt = (r.php[STEPS_PER_REV + (k + 1) % STEPS_PER_REV] -
                          r.php[STEPS_PER_REV + k - 1]) /
                         (2.0 * dt);

        for (int i = 0; i < 9; i++) {
            double a = kinematics_piston_angle(&cfg.kin, phi, i), ah, al;
            double q = -kinematics_dvolume_dt(&cfg.kin, a), drop, port;

            valve_plate_areas(&cfg.vp, a, &ah, &al);
            if (ah < (1.0 - 1e-9) * Ak && al < (1.0 - 1e-9) * Ak)
                continue;
            port = ah > al ? r.php[STEPS_PER_REV + k] : cfg.p_low_Pa;
            /* the chamber follows the port: what it stores as the port's
             * pressure moves does not leave (up to 15 % of the flow
             * where another chamber's backflow pulls the port down) */
            if (ah > al)
                q -= kinematics_volume(&cfg.kin, a) / cfg.fluid.K0_Pa * dphp_dt;
            /* quasi-steady: the flow q leaves through the kidney,
             * turbulent at dp >> dp_t */
            drop = 0.5 * rho * q * fabs(q) / (0.7 * 0.7 * Ak * Ak);
            /* neglected: the chamber's lag behind the port and the error
             * of the differenced rate, each below 5 % of the drop */
            ck_assert_abs(p[i] - port, drop, 0.05 * fabs(drop) + 100.0);
            checked++;
        }
    }
    ck_assert(checked > 5 * STEPS_PER_REV);
    record_free(&r);
}
END_TEST

START_TEST(jacobian_matches_finite_differences)
{
    struct chamber_config cfg = reference();
    struct chamber *c;
    double p[9], leak[9], f0[10], fp[10], fm[10], J[100];
    double t = 1.0 * DEG / cfg.kin.omega_rad_s;

    cfg.fluid.K1 = 11.0;
    c = chamber_create(&cfg);
    ck_assert_ptr_nonnull(c);
    /* at phi = 1 deg chamber 0 is in its groove; pressures spread over
     * the range, one within dp_t of the port (the laminar branch) */
    for (int i = 0; i < 9; i++) {
        p[i] = 20e5 + 200e5 * (0.5 + 0.5 * sin(1.7 * i));
        leak[i] = 1e-6 * i;
    }
    p[2] = 215e5 + 3e3;
    chamber_set_leakage(c, leak);
    ck_assert_int_eq(chamber_rates(c, t, p, 215e5, f0, J), 0);
    for (int j = 0; j < 10; j++) {
        double y[10], h = 1.0;

        /* h = 1 Pa: truncation (h / dp_t)^2 = 1e-8, rounding
         * 1e-16 |f| / h = 1e-5 Pa/s against entries >= 1e2 */
        memcpy(y, p, sizeof(p));
        y[9] = 215e5;
        y[j] += h;
        ck_assert_int_eq(chamber_rates(c, t, y, y[9], fp, NULL), 0);
        y[j] -= 2 * h;
        ck_assert_int_eq(chamber_rates(c, t, y, y[9], fm, NULL), 0);
        for (int i = 0; i < 10; i++) {
            double fd = (fp[i] - fm[i]) / (2 * h), scale = 0.0;

            for (int k = 0; k < 10; k++)
                scale = fmax(scale, fabs(J[i * 10 + k]));
            ck_assert_msg(fabs(J[i * 10 + j] - fd) <= 1e-6 * scale,
                          "J[%d][%d] = %.9g, finite differences %.9g", i, j,
                          J[i * 10 + j], fd);
        }
    }
    chamber_destroy(c);
}
END_TEST

/* First-order compressibility loss of a pump, as a fraction of V_g: each
 * chamber is filled to V_max at p_low and compressed to p_HP by backflow
 * from the port, so the port receives V_stroke - V_max dp / K. */
static double compression_loss(const struct chamber_config *cfg, double dp)
{
    double Vmax = kinematics_volume(&cfg->kin, 0.0);

    return cfg->kin.z * Vmax * dp / cfg->fluid.K0_Pa /
           kinematics_displacement(&cfg->kin);
}

START_TEST(delivered_is_ideal_minus_compression)
{
    struct chamber_config cfg = reference();

    line_to_line(&cfg);
    for (int var = 0; var < 2; var++) {
        struct record r;
        double Vg = kinematics_displacement(&cfg.kin), D, eps, hp_store;

        /* as oil, and 100 times stiffer (almost incompressible) */
        cfg.fluid.K0_Pa = var ? 1.7e11 : 1.7e9;
        run(&cfg, 3, 0.0, &r);
        ck_assert(periodic_error(&r, 2) < 1e-3 * 200e5);
        check_balance(&cfg, &r, 2, periodic_error(&r, 2));
        D = delivered(&r, 2);
        /* the HP port's balance holds to round-off: its volume change
         * is V_HP / K times its pressure change */
        hp_store =
            cfg.V_hp_m3 / cfg.fluid.K0_Pa *
            (r.php[3 * STEPS_PER_REV - 1] - r.php[2 * STEPS_PER_REV - 1]);
        ck_assert_abs(D + (r.vol[3].V_hp_m3 - r.vol[2].V_hp_m3), -hp_store,
                      1e-9 * Vg);
        /* delivered = V_g (1 - eps), eps the compressibility loss at the
         * mean port pressure; neglected: the port's pulsation during
         * delivery and the few degrees each transition takes (below 5 %
         * of eps at both stiffnesses) */
        eps = compression_loss(&cfg, mean_php(&r, 2) - cfg.p_low_Pa);
        ck_assert_abs((1.0 - D / Vg) / eps, 1.0, 0.05);
        if (var) /* and D -> V_g as K grows: the brief's ideal flow */
            ck_assert_abs(D / Vg, 1.0, 2e-4);
        record_free(&r);
    }
}
END_TEST

START_TEST(leakage_lowers_delivery_by_the_leaked_volume)
{
    struct chamber_config cfg = reference();
    struct record a, b;
    double La, Lb, dD, corr;

    line_to_line(&cfg);
    /* 1e-5 m^3/s (0.6 l/min) out of each chamber joined to the HP port */
    run(&cfg, 3, 0.0, &a);
    run(&cfg, 3, 1e-5, &b);
    check_balance(&cfg, &a, 2, periodic_error(&a, 2));
    check_balance(&cfg, &b, 2, periodic_error(&b, 2));
    La = a.vol[3].V_leak_m3 - a.vol[2].V_leak_m3;
    Lb = b.vol[3].V_leak_m3 - b.vol[2].V_leak_m3;
    ck_assert_double_eq(La, 0.0);
    ck_assert(Lb > 0.005 * kinematics_displacement(&cfg.kin));
    dD = delivered(&a, 2) - delivered(&b, 2);
    /* less flow lowers the port pressure, and with it the compression
     * loss: the delivered volume falls by the leaked volume less that
     * change (3 % of it here) */
    corr = (compression_loss(&cfg, mean_php(&a, 2) - cfg.p_low_Pa) -
            compression_loss(&cfg, mean_php(&b, 2) - cfg.p_low_Pa)) *
           kinematics_displacement(&cfg.kin);
    ck_assert(corr > 0.0);
    /* what the first-order correction leaves: 10 % of it (1.5 % seen) */
    ck_assert_abs(dD, Lb - corr, 0.1 * corr);
    record_free(&a);
    record_free(&b);
}
END_TEST

/* The chamber's angle of piston i at step k. */
static double step_angle(int k, int i)
{
    double a = (k + 1) * 360.0 / STEPS_PER_REV + i * 40.0;

    return fmod(a, 360.0);
}

START_TEST(reference_pump)
{
    struct chamber_config cfg = reference();
    struct record r;
    double Vg = kinematics_displacement(&cfg.kin), rev_s, D, per, over = 0.0;
    double under = 0.0, qmin = HUGE_VAL, qmax = -HUGE_VAL, omin = HUGE_VAL;
    double omax = -HUGE_VAL, hmin = HUGE_VAL, hmax = -HUGE_VAL;

    rev_s = 2.0 * M_PI / cfg.kin.omega_rad_s;
    run(&cfg, 3, 0.0, &r);
    /* periodic after two revolutions: below 0.1 % of dp */
    per = periodic_error(&r, 2);
    ck_assert_msg(per < 1e-3 * 200e5, "periodic to %g Pa", per);
    for (int k = 0; k < STEPS_PER_REV; k++) {
        const double *p = rec_p(&r, 2, k);
        double php = r.php[2 * STEPS_PER_REV + k];

        hmin = fmin(hmin, php);
        hmax = fmax(hmax, php);
        qmin = fmin(qmin, r.qload[2 * STEPS_PER_REV + k]);
        qmax = fmax(qmax, r.qload[2 * STEPS_PER_REV + k]);
        omin = fmin(omin, r.qout[2 * STEPS_PER_REV + k]);
        omax = fmax(omax, r.qout[2 * STEPS_PER_REV + k]);
        for (int i = 0; i < 9; i++) {
            double a = step_angle(k, i);

            /* low before the HP groove (5 deg) and after the LP groove
             * has opened wide (190 deg), within 2 bar of p_low */
            if (a >= 200.0 && a <= 350.0)
                ck_assert_abs(p[i], 20e5, 2e5);
            /* at the port's pressure once the kidney is open (from 8 deg)
             * until it closes (172 deg), within 2 bar */
            if (a >= 8.0 && a <= 172.0)
                ck_assert_abs(p[i], php, 2e5);
            over = fmax(over, p[i] - php);
            under = fmax(under, cfg.p_low_Pa - p[i]);
        }
    }
    /* over- and undershoot: no chamber more than 1 % of dp above the port
     * or below p_low */
    ck_assert_msg(over < 2e5, "overshoot %g Pa", over);
    ck_assert_msg(under < 2e5, "undershoot %g Pa", under);
    D = delivered(&r, 2);
    printf("chamber reference pump (3 revolutions at 0.5 deg): mean outlet "
           "flow %.2f l/min (ideal %.2f, %.3f %%); load flow ripple "
           "%.2f %%, pump outlet (into the port) %.1f..%.1f l/min; p_HP "
           "%.2f..%.2f bar; overshoot over p_HP %.2f bar, undershoot "
           "below p_low %.2f bar; periodic to %.3g bar\n",
           D / rev_s * 6e4, Vg / rev_s * 6e4, 100.0 * (D / Vg - 1.0),
           100.0 * (qmax - qmin) / (D / rev_s), omin * 6e4, omax * 6e4,
           hmin / 1e5, hmax / 1e5, over / 1e5, under / 1e5, per / 1e5);
    printf("chamber reference pump CVODE: %ld steps (%.0f per revolution), "
           "%ld RHS, %ld Jacobians, %ld Newton iterations\n",
           r.steps, r.steps / 3.0, r.rhs, r.jac, r.newton);
    ck_assert(r.steps > 0 && r.jac > 0 && r.newton >= r.steps);
    record_free(&r);
}
END_TEST

START_TEST(motoring)
{
    struct chamber_config cfg = reference();
    struct record r;
    double Vg = kinematics_displacement(&cfg.kin), D, dp, want;

    /* the same arcs swapped: HP over the growing stroke pi..2 pi */
    cfg.mode = CHAMBER_MOTOR;
    cfg.vp.hp_rad[0] = 195.0 * DEG;
    cfg.vp.hp_rad[1] = 345.0 * DEG;
    cfg.vp.lp_rad[0] = 15.0 * DEG;
    cfg.vp.lp_rad[1] = 165.0 * DEG;
    run(&cfg, 3, 0.0, &r);
    ck_assert(periodic_error(&r, 2) < 1e-3 * 200e5);
    for (int k = 0; k < STEPS_PER_REV; k++) {
        const double *p = rec_p(&r, 2, k);

        for (int i = 0; i < 9; i++) {
            double a = step_angle(k, i);

            if (a >= 200.0 && a <= 340.0)
                ck_assert(p[i] > 190e5);
            if (a >= 20.0 && a <= 160.0)
                ck_assert_abs(p[i], 20e5, 2e5);
        }
    }
    /* the supply feeds the port: Q_load < 0, and the port sits near
     * p_high */
    D = delivered(&r, 2);
    dp = mean_php(&r, 2) - cfg.p_low_Pa;
    ck_assert_abs(dp, 200e5, 10e5);
    /* the motor takes V_g plus what compresses its dead volume at IDC:
     * z V_dead dp / K (first order, within 10 % of that term) */
    want = Vg * (1.0 + 9 * 3e-6 * dp / cfg.fluid.K0_Pa / Vg);
    ck_assert(D < 0.0);
    ck_assert_abs(-D, want, 0.1 * (want - Vg));
    record_free(&r);
}
END_TEST

START_TEST(invalid_configurations_and_failures)
{
    struct chamber_config cfg = reference(), bad;
    struct chamber *c;
    double p[9], php, leak[9];
    long st, rhs, jac, nw;

    ck_assert_ptr_null(chamber_create(NULL));
    bad = cfg;
    bad.kin.z = CHAMBER_MAX + 1;
    ck_assert_ptr_null(chamber_create(&bad));
    bad = cfg;
    bad.p_high_Pa = bad.p_low_Pa;
    ck_assert_ptr_null(chamber_create(&bad));
    bad = cfg; /* a motor with the pump's plate */
    bad.mode = CHAMBER_MOTOR;
    ck_assert_ptr_null(chamber_create(&bad));
    bad = cfg;
    bad.vp.dp_transition_Pa = 0.0;
    ck_assert_ptr_null(chamber_create(&bad));
    bad = cfg;
    bad.V_hp_m3 = 0.0;
    ck_assert_ptr_null(chamber_create(&bad));
    chamber_destroy(NULL);

    c = chamber_create(&cfg);
    ck_assert_ptr_nonnull(c);
    /* the load orifice passes the ideal mean flow at p_high - p_low */
    ck_assert_rel(valve_plate_flow(&cfg.vp, chamber_load_area(c), 220e5, 20e5,
                                   fluid_density(&cfg.fluid, 20e5), NULL),
                  kinematics_displacement(&cfg.kin) * 50.0, 1e-12);
    for (int i = 0; i < 9; i++)
        p[i] = 20e5;
    ck_assert_int_eq(chamber_reset(c, 0.0, p, 220e5), 0);
    ck_assert_int_eq(chamber_advance(c, 1e-4, p, &php), 0);
    ck_assert_str_eq(chamber_errmsg(c), "");
    /* backwards in time */
    ck_assert_int_eq(chamber_advance(c, 0.5e-4, p, &php), SOLVER_EINVAL);
    ck_assert(strstr(chamber_errmsg(c), "before") != NULL);
    /* the same time: the same state */
    ck_assert_int_eq(chamber_advance(c, 1e-4, p, &php), 0);
    /* a leakage that is not a number: CVODE gives up, and says so */
    for (int i = 0; i < 9; i++)
        leak[i] = NAN;
    chamber_set_leakage(c, leak);
    {
        int rc = chamber_advance(c, 2e-4, p, &php);

        ck_assert_msg(rc == SOLVER_ENUMERIC || rc == SOLVER_ENOCONV, "rc = %d",
                      rc);
        ck_assert_msg(strstr(chamber_errmsg(c), "CV_") &&
                          strstr(chamber_errmsg(c), "deg"),
                      "message: %s", chamber_errmsg(c));
    }
    p[0] = NAN;
    ck_assert_int_eq(chamber_reset(c, 0.0, p, 220e5), SOLVER_EINVAL);
    /* a reset brings it back, with fresh counters */
    for (int i = 0; i < 9; i++) {
        p[i] = 20e5;
        leak[i] = 0.0;
    }
    chamber_set_leakage(c, leak);
    ck_assert_int_eq(chamber_reset(c, 0.0, p, 220e5), 0);
    chamber_get_stats(c, &st, &rhs, &jac, &nw);
    ck_assert(st == 0 && rhs == 0 && jac == 0 && nw == 0);
    ck_assert_int_eq(chamber_advance(c, 2e-4, p, &php), 0);
    chamber_get_stats(c, &st, &rhs, &jac, &nw);
    ck_assert(st > 0 && rhs > 0 && jac > 0 && nw > 0);
    chamber_destroy(c);
}
END_TEST

Suite *chamber_suite(void)
{
    Suite *s = suite_create("chamber");
    TCase *tc = tcase_create("pressures");

    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, closed_chamber_follows_compression_law);
    tcase_add_test(tc, open_chambers_track_their_port);
    tcase_add_test(tc, jacobian_matches_finite_differences);
    tcase_add_test(tc, delivered_is_ideal_minus_compression);
    tcase_add_test(tc, leakage_lowers_delivery_by_the_leaked_volume);
    tcase_add_test(tc, reference_pump);
    tcase_add_test(tc, motoring);
    tcase_add_test(tc, invalid_configurations_and_failures);
    suite_add_tcase(s, tc);
    return s;
}
