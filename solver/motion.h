/*
 * motion.h: the force balance of a body floating on its film (paper
 * sec. 5, eq. 27-31).
 *
 * Inertia across the film is negligible against the film forces (eq. 28),
 * so at each instant the squeeze velocities dq of the body (de1..de4 of a
 * piston, dh1..dh3 of a slipper or the block) are those for which
 *   f(dq) = F_film(q, dq) + F_contact(q) + F_ext = 0        (eq. 29)
 * in the body's force and moment components. f is solved by Newton with
 * the exact Jacobian dF_film/d(dq) of the gap's unit responses, damped by
 * 1/2^j until |f| falls (eq. 30, 31). Trial points are predicted from the
 * last gap solve where its cavitation state holds (film_predict()), so
 * most iterations need no solve. Integrating dq in time gives the
 * position q; that is the cycle driver's job.
 * Convergence: every component of f (moments divided by the body's
 * length) within tol of the largest component of the load, plus 1 N.
 */
#ifndef SWASHGAP_MOTION_H
#define SWASHGAP_MOTION_H

#include <stddef.h>

#include "body.h"

struct motion_options {
    double tol;       /* relative residual of the force balance */
    int max_iter;     /* Newton iterations */
    int max_halvings; /* damping steps 1/2^j per iteration */
    int confirm;      /* solve the gap at the solution when it was only
                         predicted (film_predict()); without, the result
                         is that of the last real solve */
};

struct motion_stats {
    int iterations;  /* Newton iterations */
    int solves;      /* gap solves */
    int predictions; /* film evaluations predicted without a solve */
    int halvings;    /* damping steps taken */
    double residual; /* final scaled residual */
    int gap_failed;  /* the error came from a gap solve */
};

/* Defaults: tol 1e-6, 30 iterations, 12 halvings, confirm. */
void motion_options_default(struct motion_options *o);

/* The balance's measure of a residual f (n_dof force components) under
 * the load F_ext: its largest component (moments over the body's length)
 * relative to the largest of the load, plus 1 N. */
double motion_residual(const struct body *b, const double *f,
                       const double *F_ext);

/* Solves the body's balance for its squeeze velocities (body_velocity():
 * in, the first guess; out, the solution) at its positions, with F_ext
 * the external load in the body's force components (body.h). b->res holds
 * the gap's result at the solution (with mo->confirm; else that of the
 * last real solve); stats what it took. Returns 0, SOLVER_ENOCONV (with
 * the residual and iteration in msg), SOLVER_ESINGULAR (a Jacobian that
 * cannot be inverted) or the gap's own error (its reason in msg). */
int motion_solve(struct body *b, const double *F_ext, const struct fluid *fl,
                 const struct film_options *o, const struct motion_options *mo,
                 struct motion_stats *stats, char *msg, size_t msz);

#endif
