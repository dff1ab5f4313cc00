/*
 * cycle_guess.c: the first guesses of the fast stepping's balances
 * (cycle_int.h).
 *
 * Every balance starts its Newton from a guess of the squeeze velocities
 * and solves the gap there first; when that guess is within the balance's
 * tolerance, the solve is the only one (no prediction to confirm). The
 * fast stepping (cycle.h) solves one balance an output step, at t1 and
 * the Euler positions y0 + dt f0; left to itself it would start from the
 * last solved velocities f0, a whole step off. The history says more:
 *   f0 (the last solved); 2 f0 - f0', linear in the step ends;
 *   3 f0 - 3 f0' + f0'', quadratic
 * (f0, f0', f0'': the last three step ends). Which of them lands closest
 * differs by body and by phase of the motion (a slipper on its retainer,
 * the piston's whirl), so each body keeps for each candidate a running
 * mean of the log of the residual that candidate would have started from,
 * the film's Jacobian at the solution times its distance to the solution,
 * and starts from the best.
 * The guesses move the start of a Newton only, never its tolerance: the
 * balance's solution is the same to that tolerance.
 * The history holds step ends of fast steps or careful ones alike; a
 * fast step's balance joins it only when the step is accepted
 * (cycle__guess_commit()); an evaluation outside the steps (the start, an
 * averaging between revolutions) moves the positions and begins the
 * history again.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cycle_int.h"
#include "errors.h"

/* weight of the newest residual in each candidate's running mean */
#define GUESS_WEIGHT 0.25

static int nv_of(const struct cyc *c)
{
    return c->off[c->nbody - 1] + cycle__block(c)->n_dof;
}

int cycle__guess_init(struct cyc *c)
{
    struct cycle_guess *g = &c->guess;
    size_t nv = (size_t)nv_of(c);
    int k;

    for (k = 0; k < 3; k++)
        g->end[k] = calloc(nv, sizeof(double));
    g->next = calloc(nv, sizeof(double));
    g->cand = calloc(nv * CYCLE_GUESS_CANDS, sizeof(double));
    g->score = calloc((size_t)c->nbody * CYCLE_GUESS_CANDS, sizeof(double));
    g->have = calloc((size_t)c->nbody, sizeof(*g->have));
    if (!g->end[0] || !g->end[1] || !g->end[2] || !g->next || !g->cand ||
        !g->score || !g->have)
        return SOLVER_ENOMEM;
    return SOLVER_OK;
}

void cycle__guess_free(struct cyc *c)
{
    struct cycle_guess *g = &c->guess;
    int k;

    for (k = 0; k < 3; k++)
        free(g->end[k]);
    free(g->next);
    free(g->cand);
    free(g->score);
    free(g->have);
}

/* The candidates of body ib's balance into g->cand (CYCLE_GUESS_CANDS x
 * its dof), from dq (the last solved velocities); returns the mask of
 * those the history allows. */
static unsigned candidates(struct cyc *c, int ib, const double *dq)
{
    struct cycle_guess *g = &c->guess;
    size_t off = (size_t)c->off[ib];
    int n = c->body[ib]->n_dof, k;
    const double *e0 = g->end[0] + off, *e1 = g->end[1] + off;
    const double *e2 = g->end[2] + off;
    double *x = g->cand + off * CYCLE_GUESS_CANDS;

    for (k = 0; k < n; k++) {
        x[k] = dq[k];
        x[n + k] = 2.0 * e0[k] - e1[k];
        x[2 * n + k] = 3.0 * e0[k] - 3.0 * e1[k] + e2[k];
    }
    return g->hist >= 3 ? 7u : 3u;
}

int cycle__guess(struct cyc *c, int ib, double *dq)
{
    struct cycle_guess *g = &c->guess;
    const double *sc = g->score + (size_t)ib * CYCLE_GUESS_CANDS;
    unsigned have;
    int n = c->body[ib]->n_dof, best = 0, k;

    g->have[ib] = 0;
    if (g->at != CYCLE_GUESS_STAGE || g->hist < 2)
        return 0;
    have = candidates(c, ib, dq);
    g->have[ib] = have;
    for (k = 1; k < CYCLE_GUESS_CANDS; k++)
        if ((have >> k & 1) && sc[k] < sc[best])
            best = k;
    memcpy(dq, g->cand + (size_t)c->off[ib] * CYCLE_GUESS_CANDS + best * n,
           (size_t)n * sizeof(double));
    return best != 0;
}

void cycle__guess_solved(struct cyc *c, int ib)
{
    struct cycle_guess *g = &c->guess;
    struct body *b = c->body[ib];
    size_t off = (size_t)c->off[ib], sz = (size_t)b->n_dof * sizeof(double);
    const double *dq = body_velocity(b);
    double force[BODY_MAX_DOF], jac[BODY_MAX_DOF * BODY_MAX_DOF];
    double *sc = g->score + (size_t)ib * CYCLE_GUESS_CANDS;
    int n = b->n_dof, i, k, q;

    if (g->have[ib]) {
        body_force(b, force, jac);
        for (q = 0; q < CYCLE_GUESS_CANDS; q++) {
            const double *x = g->cand + off * CYCLE_GUESS_CANDS + q * n;
            double f[BODY_MAX_DOF];

            if (!(g->have[ib] >> q & 1))
                continue;
            for (i = 0; i < n; i++) {
                f[i] = 0.0;
                for (k = 0; k < n; k++)
                    f[i] += jac[i * n + k] * (x[k] - dq[k]);
            }
            sc[q] += GUESS_WEIGHT *
                     (log10(fmax(motion_residual(b, f, c->F_ext[ib]), 1e-12)) -
                      sc[q]);
        }
    }
    if (g->at != CYCLE_GUESS_NONE)
        memcpy(g->next + off, dq, sz);
}

void cycle__guess_commit(struct cyc *c)
{
    struct cycle_guess *g = &c->guess;
    size_t sz = (size_t)nv_of(c) * sizeof(double);
    double *oldest = g->end[2];

    g->end[2] = g->end[1];
    g->end[1] = g->end[0];
    g->end[0] = oldest;
    memcpy(g->end[0], g->next, sz);
    g->hist++;
}

void cycle__guess_done(struct cyc *c, int full)
{
    struct cycle_guess *g = &c->guess;

    if (g->at == CYCLE_GUESS_END)
        cycle__guess_commit(c);
    else if (g->at == CYCLE_GUESS_NONE && full)
        g->hist = 0;
}
