/*
 * cycle_settle.c: when the cycle has settled, and what happens between
 * revolutions (cycle_int.h).
 *
 * A revolution counts as settled when three things hold:
 *   - periodicity: the film heights and each gap's mean losses repeat
 *     those of the revolution before within periodic_tol (heights
 *     relative to the piston clearance and to the plane bodies' mean
 *     films, losses relative to the machine's totals);
 *   - no drift: the mean film of each body that has one (the slipper's
 *     and the block's mean height, relative to itself) changes by less
 *     than drift_tol over the revolution;
 *   - no creep: the squeeze force of the revolution's mean motion, the
 *     mean film Jacobian times the mean squeeze velocities (J dq, in the
 *     body's force components), is below squeeze_tol of its mean load. A
 *     body whose film thins steadily carries part of its load by that
 *     squeeze: it can look periodic to 2 % and still be far from where
 *     it would float. (The mean of J dq itself is not zero over a
 *     periodic motion: a film squeezed at high pressure and released at
 *     low pressure carries load by squeeze in every revolution.)
 * A piston has no mean film to creep in: its clearance fixes it, and its
 * eccentricities repeat or not, which the periodicity tests. Its drift
 * (of its mean eccentricity, relative to the clearance) and squeeze are
 * reported with the others but do not decide.
 * Speed-up: the block's film, two micrometres thick over wide lands,
 * settles over tens of revolutions under its squeeze; while it does, its
 * mean squeeze velocity is taken block_speedup times (the mean film where
 * a revolution's squeeze sums to zero is the same; the tilt, driven z
 * times a revolution, is left alone), until the motion repeats; then the
 * true dynamics run for at least revolutions_min more revolutions, and
 * only those can be settled. The paper's protocol (sec. 6.3) runs
 * revolutions_min true revolutions from the initial films with neither
 * speed-up nor averaging, and reports whether they settled instead of
 * going on.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <arkode/arkode_erkstep.h>

#include "cycle_int.h"
#include "errors.h"

void cycle__settle_init(struct cyc *c)
{
    struct cycle_settle *s = &c->set;
    int k;

    s->resid = s->resid_prev = INFINITY;
    s->what = CS_PHI;
    s->speedup =
        c->nu->block_speedup > 1.0 && c->nu->protocol == CYCLE_PROTOCOL_SETTLED
            ? c->nu->block_speedup
            : 1.0;
    for (k = 0; k < BODY_KINDS; k++)
        s->drift[k] = s->squeeze[k] = INFINITY;
}

/* Periodicity: the largest change between this revolution and the last
 * (see the file's header); s->what is the series that changes most. */
static double periodic_residual(struct cyc *c)
{
    static const int pos[] = {CS_E1,  CS_E2,  CS_E3,  CS_E4,  CS_HG1,
                              CS_HG2, CS_HG3, CS_HB1, CS_HB2, CS_HB3};
    static const int leak[] = {CS_Q_SK_ALL, CS_Q_SG_ALL, CS_Q_SB};
    static const int torque[] = {CS_M_SK, CS_M_SG, CS_M_SB};
    double *const *s0 = c->rec.ser[0], *const *s1 = c->rec.ser[1];
    double r = 0.0, Q = 0.0, M = 0.0, d;
    size_t q;
    int k, n = c->n;

    c->set.what = CS_PHI;
    for (q = 0; q < 3; q++) {
        Q += fabs(cycle__mean(s0[leak[q]], n));
        M += fabs(cycle__mean(s0[torque[q]], n));
    }
    for (q = 0; q < sizeof(pos) / sizeof(pos[0]); q++) {
        const double *a = s0[pos[q]], *b = s1[pos[q]];
        double scale = pos[q] < CS_HG1 ? c->m->piston.clearance_m
                                       : fabs(cycle__mean(a, n));

        for (k = 0; k < n; k++) {
            d = fabs(a[k] - b[k]) / scale;
            if (d > r) {
                r = d;
                c->set.what = pos[q];
            }
        }
    }
    for (q = 0; q < 3; q++) {
        d = fabs(cycle__mean(s0[leak[q]], n) - cycle__mean(s1[leak[q]], n)) / Q;
        if (Q > 0.0 && d > r) {
            r = d;
            c->set.what = leak[q];
        }
        d = fabs(cycle__mean(s0[torque[q]], n) -
                 cycle__mean(s1[torque[q]], n)) /
            M;
        if (M > 0.0 && d > r) {
            r = d;
            c->set.what = torque[q];
        }
    }
    return r;
}

void cycle__settle_sample(struct cyc *c)
{
    struct cycle_settle *s = &c->set;
    const int ib[BODY_KINDS] = {0, c->np, 2 * c->np};
    double force[BODY_MAX_DOF], jac[BODY_MAX_DOF * BODY_MAX_DOF];
    int k, i, n;

    for (k = 0; k < BODY_KINDS; k++) {
        struct body *b = c->body[ib[k]];
        const double *F = c->F_ext[ib[k]], *dq = body_velocity(b);

        n = b->n_dof;
        body_force(b, force, jac);
        for (i = 0; i < n * n; i++)
            s->J_sum[k][i] += jac[i];
        for (i = 0; i < n; i++)
            s->dq_sum[k][i] += dq[i];
        /* the forces: the piston's lateral (F_x, F_y), the plane bodies'
         * F_z */
        s->load_sum[k] += n == 4 ? hypot(F[0], F[1]) : fabs(F[0]);
    }
    s->samples++;
}

/* Drift and squeeze of each body kind over the revolution just ended;
 * the sums start again. */
static void drift_and_squeeze(struct cyc *c)
{
    static const int mean_h[BODY_KINDS] = {H_MEAN_K, H_MEAN_G, H_MEAN_B};
    double *const *h0 = c->rec.hist[0], *const *h1 = c->rec.hist[1];
    struct cycle_settle *s = &c->set;
    int k, i, j, n = c->n;

    for (k = 0; k < BODY_KINDS; k++) {
        int nd = body_kind_dof(k), nf = nd - 2;
        double m0 = cycle__mean(h0[mean_h[k]], n);
        double scale = k == BODY_PISTON ? c->m->piston.clearance_m : m0;
        double L = s->samples ? s->load_sum[k] / s->samples : 0.0, F2 = 0.0;

        s->drift[k] = c->rec.have_prev
                          ? fabs(m0 - cycle__mean(h1[mean_h[k]], n)) / scale
                          : INFINITY;
        /* J_mean dq_mean in the force components (the first nf rows) */
        for (i = 0; i < nf && s->samples; i++) {
            double Fi = 0.0;

            for (j = 0; j < nd; j++)
                Fi += s->J_sum[k][i * nd + j] * s->dq_sum[k][j];
            Fi /= (double)s->samples * s->samples;
            F2 += Fi * Fi;
        }
        s->squeeze[k] = L > 0.0 ? sqrt(F2) / L : 0.0;
    }
    memset(s->J_sum, 0, sizeof(s->J_sum));
    memset(s->dq_sum, 0, sizeof(s->dq_sum));
    memset(s->load_sum, 0, sizeof(s->load_sum));
    s->samples = 0;
}

/* Which settled test fails first (-1: none), and its message. */
static int unsettled(const struct cyc *c, char *why, size_t wsz)
{
    const struct cycle_numerics *nu = c->nu;
    int k;

    if (!(c->set.resid < nu->periodic_tol)) {
        snprintf(why, wsz,
                 "the gap heights and losses still change by %.3g between "
                 "revolutions, most in %s (tolerance %.3g)",
                 c->set.resid, cycle_series_name(c->set.what),
                 nu->periodic_tol);
        return 0;
    }
    for (k = BODY_SLIPPER; k < BODY_KINDS; k++) {
        if (!(c->set.drift[k] < nu->drift_tol)) {
            snprintf(why, wsz,
                     "the %s's mean film still drifts by %.3g %% a "
                     "revolution (tolerance %.3g %%)",
                     body_kind_name(k), 100.0 * c->set.drift[k],
                     100.0 * nu->drift_tol);
            return 1;
        }
        if (!(c->set.squeeze[k] < nu->squeeze_tol)) {
            snprintf(why, wsz,
                     "the %s still creeps: its squeeze carries %.3g %% of "
                     "its load over a revolution (tolerance %.3g %%)",
                     body_kind_name(k), 100.0 * c->set.squeeze[k],
                     100.0 * nu->squeeze_tol);
            return 1;
        }
    }
    why[0] = '\0';
    return -1;
}

int cycle__settle_revolution(struct cyc *c, char *msg, size_t msz)
{
    const struct cycle_numerics *nu = c->nu;
    struct cycle_settle *s = &c->set;
    char why[256];
    int paper = nu->protocol == CYCLE_PROTOCOL_PAPER;

    if (s->speedup == 1.0)
        s->final_revs++;
    if (c->rev > 1) {
        s->resid_prev = s->resid;
        s->resid = periodic_residual(c);
    }
    drift_and_squeeze(c);
    if (paper)
        return c->rev >= nu->revolutions_min;
    if (s->speedup != 1.0 &&
        (s->resid < nu->periodic_tol || c->rev >= nu->revolutions_max / 2)) {
        /* the block's mean film has settled: from here on its true
         * dynamics, and the revolutions that count */
        s->speedup = 1.0;
        s->final_revs = 0;
        s->resid = s->resid_prev = INFINITY;
    } else if (s->speedup == 1.0 && s->final_revs >= nu->revolutions_min &&
               unsettled(c, why, sizeof(why)) < 0) {
        return 1;
    }
    if (c->rev >= nu->revolutions_max) {
        if (s->speedup != 1.0 || s->final_revs < 1)
            snprintf(why, sizeof(why), "the block's speed-up never ended");
        else
            unsettled(c, why, sizeof(why));
        snprintf(msg, msz, "the motion did not settle in %d revolutions: %s",
                 c->rev, why);
        return SOLVER_ENOCONV;
    }
    return 0;
}

int cycle_settled(const struct cycle_summary *s,
                  const struct cycle_numerics *nu)
{
    int k;

    if (!(s->periodic_residual < nu->periodic_tol))
        return 0;
    for (k = BODY_SLIPPER; k < BODY_KINDS; k++)
        if (!(s->drift[k] < nu->drift_tol) ||
            !(s->squeeze[k] < nu->squeeze_tol))
            return 0;
    return 1;
}

/* The test rig's pressure control: the load (or supply) orifice is
 * throttled so that the port's mean pressure over the revolution becomes
 * the operating p_high (at a fixed flow dp ~ 1/A^2). */
static void control_pressure(struct cyc *c)
{
    double mean_p = cycle__mean(c->rec.ser[1][CS_P_HP], c->n), far, want;
    double A = chamber_load_area(c->ch);

    far = c->op->mode == CHAMBER_PUMP
              ? c->op->p_low_Pa
              : 2.0 * c->op->p_high_Pa - c->op->p_low_Pa;
    want = fabs(c->op->p_high_Pa - far);
    if (fabs(mean_p - far) > 0.0 && want > 0.0)
        chamber_set_load_area(c->ch, A * sqrt(fabs(mean_p - far) / want));
}

/* Between revolutions: the pressure control; while the motion is not
 * periodic, the two-revolution average of the positions; and the next
 * revolution's first stage at the state reached.
 * Why the average: a piston spinning in its bore and the block turning on
 * its plate carry the journal bearing's half-speed whirl, a weakly damped
 * mode that turns half a turn each revolution and so flips sign from one
 * revolution to the next; the mean of two consecutive end states cancels
 * it, where plain revolutions would take tens to let it die out.
 * Why until the tolerance itself: stopped at three times it (as it was
 * until 2026-12-18), the whirl of the reference's pistons on coarse grids
 * (16 x 8, 2 degree steps) held the residual at 2.98 times it for 30
 * revolutions (e1, 0.0595 against 0.02) and no such run settled, whatever
 * its block did. A motion that repeats is its own mean, so the average
 * leaves a settled one alone. The paper's protocol does without. */
int cycle__settle_next(struct cyc *c, double t, char *msg, size_t msz)
{
    struct cycle_settle *s = &c->set;
    double *y = N_VGetArrayPointer(c->ode.y);
    int nv = (int)N_VGetLength(c->ode.y), k, rc;

    control_pressure(c);
    if (c->rev >= 2 && c->rev % 2 == 0 && s->resid > c->nu->periodic_tol) {
        /* the paper's protocol leaves the block alone: only the pistons
         * lose their start-up whirl */
        int last = c->nu->protocol == CYCLE_PROTOCOL_PAPER ? c->off[c->np] : nv;

        for (k = 0; k < last; k++) {
            double natural = y[k];

            y[k] = 0.5 * (y[k] + s->y_end[k]);
            s->y_end[k] = natural;
        }
        for (; k < nv; k++)
            s->y_end[k] = y[k];
        rc = cycle__restart(c, t);
        if (rc) {
            snprintf(msg, msz, "ARKODE: cannot restart the positions");
            return rc;
        }
        s->restarts++;
    } else {
        memcpy(s->y_end, y, (size_t)nv * sizeof(double));
    }
    rc = cycle__evaluate(c, t, y);
    if (rc)
        snprintf(msg, msz, "%s", c->msg);
    return rc;
}

/* The progress of revolution c->rev, done of it: the revolutions run over
 * those expected. While the residual falls, the revolutions left are
 * those its decay rate needs to reach the tolerance (plus the counted
 * ones still to come while the block is sped up); before it has a rate,
 * the minimum. Bounded by revolutions_max, never decreasing, and below 1
 * until the run ends: a progress bar, not a promise. */
double cycle__settle_progress(struct cyc *c, double done)
{
    const struct cycle_numerics *nu = c->nu;
    struct cycle_settle *s = &c->set;
    double ran = c->rev - 1 + done, left = nu->revolutions_min, f;

    if (nu->protocol == CYCLE_PROTOCOL_PAPER) {
        left = fmax(done, nu->revolutions_min - (c->rev - 1));
    } else if (isfinite(s->resid) && isfinite(s->resid_prev) &&
               s->resid < s->resid_prev && s->resid > nu->periodic_tol) {
        left = log(nu->periodic_tol / s->resid) / log(s->resid / s->resid_prev);
        if (s->speedup != 1.0)
            left += nu->revolutions_min;
    } else if (s->speedup == 1.0) {
        left = fmax(1.0, nu->revolutions_min - s->final_revs);
    }
    left = fmin(left, fmax(1.0, nu->revolutions_max - (c->rev - 1)));
    f = fmin(0.99, ran / (c->rev - 1 + fmax(left, done)));
    if (f > s->fraction)
        s->fraction = f;
    return s->fraction;
}
