/*
 * reynolds.h: finite-volume Reynolds solver of one film, on KLU.
 *
 * Discretisation (cell-centred finite volumes on the grid of grid.h):
 *   every face carries q = G (p_c - p_nb) + C theta_up out of cell c, with
 *   the Poiseuille conductance G = h_f^3 / (12 mu_f) * len / dist (h_f the
 *   exact film height at the face, mu_f the mean of the two cell
 *   viscosities: the harmonic mean of the conductivity 1/mu) and the Couette
 *   flow C = U_f h_f len, upwinded in the film fraction only, so a full film
 *   keeps second order; each film cell balances sum(q) + A theta dh/dt = 0.
 *   A face to a boundary or a fixed-pressure region is a Dirichlet face at
 *   half the distance. Cells of a fixed region and cavitated cells of the
 *   Guembel model are identity rows, so the sparsity pattern never changes:
 *   it is built and analysed (klu_analyze) once, and each solve only
 *   refactors (klu_refactor) and solves.
 * Cavitation is a primal-dual active set on that fixed pattern:
 *   Guembel (Swift-Stieber, the converged state of clipping "negative
 *   pressures when they occur in the iteration", paper sec. 3): p >= p_cav,
 *   net outflow >= 0 in cavitated cells;
 *   JFO (Elrod-Adams): the unknown of a cavitated cell is theta instead of
 *   p; a pressurised cell with p < p_cav cavitates, a cavitated cell with
 *   theta > 1 fills again. Mass is conserved to round-off.
 * Piezoviscosity: with mu = mu_T exp(alpha_p p), the reduced pressure
 * q = (1 - exp(-alpha_p p)) / alpha_p makes the equation linear in q; the
 * unknowns are q, and p follows (linearly continued beyond the pressure
 * where fluid.h stops the Barus law). Only the temperature part mu_T couples to
 * the energy equation.
 * Unit responses: for the final active set the pressure is linear in the
 * squeeze velocities, so the same factorisation solves, with n_dof further
 * right-hand sides, the pressure per unit velocity of each degree of
 * freedom: the exact Jacobian of the film force for a Newton iteration.
 */
#ifndef SWASHGAP_REYNOLDS_H
#define SWASHGAP_REYNOLDS_H

#include "film.h"

/* Builds the fixed pattern of film f and runs the symbolic analysis.
 * Returns NULL if out of memory or if KLU refuses the pattern. */
struct reynolds *reynolds_create(const struct film *f);

/* Frees the handle; accepts NULL. */
void reynolds_destroy(struct reynolds *r);

/* Solves for f->p, f->theta, f->cav (and f->p_unit, f->p_lump_unit when
 * o->want_unit) with the viscosity mu_T(f->T) exp(alpha_p p) of fl,
 * exactly (reduced pressure), then sets f->mu = mu(p, T) and fills the
 * face flows, the flows into each boundary and region, the mass balance,
 * the dissipation f->phi and the shear f->tau_i, f->tau_j. Adds its iteration
 * and factorisation counts to f->rep. Returns 0, SOLVER_ESINGULAR,
 * SOLVER_ENOCONV (active set did not settle) or SOLVER_ENUMERIC, with the
 * reason in f->errmsg. */
int reynolds_solve(struct reynolds *r, struct film *f, const struct fluid *fl,
                   const struct film_options *o);

/* The first-order change of the last solve's pressure when the film
 * heights at the faces change by dh_e (n, east faces) and dh_n (nf, faces
 * across), at that solve's active set, temperature and squeeze velocities:
 * A dx = -(dR/dh) dh on its factorisation (one back-substitution), each
 * face's conductance going with h^3 and its Couette flow with h, then dp =
 * dp/dq dx (reduced pressure). It is the Jacobian of an
 * elastohydrodynamic coupling (gap_elastic.h): the film's change of
 * cavitation state is not in it, nor a JFO cavitated cell's film fraction
 * (exact for Guembel, half-Sommerfeld and none at a fixed active set).
 * Writes dp (n) and *dp_lump (0 without a lumped node) and, if dq is not
 * NULL, the change of the reduced-pressure solution (nu values, the
 * lumped node's last). Returns 0, SOLVER_ESINGULAR or SOLVER_ENUMERIC
 * (f->errmsg). */
int reynolds_height_response(struct reynolds *r, struct film *f,
                             const struct film_options *o, const double *dh_e,
                             const double *dh_n, double *dp, double *dp_lump,
                             double *dq);

/* The unit responses (f->p_unit, f->p_lump_unit) and film_predict()'s base
 * of the last reynolds_solve(), on its factorisation and solution: what
 * reynolds_solve() itself calls with o->want_unit, and what a solve made
 * without them (o->want_unit 0, o otherwise that solve's) gets after it,
 * the same values. A coupled solve (gap_elastic.h) asks for them of its
 * last film solve only.
 * Returns 0, SOLVER_ESINGULAR or SOLVER_ENUMERIC (f->errmsg). */
int reynolds_unit_responses(struct reynolds *r, struct film *f,
                            const struct film_options *o);

/* The linear system's counters (sparse.h), borrowed. */
const struct sparse_stats *reynolds_stats(const struct reynolds *r);

/* Benchmark hooks: the time of the linear algebra alone. After one
 * reynolds_solve(), reynolds_bench_refactor_solve() repeats exactly one
 * klu_refactor and one klu_solve of the matrix and right-hand side that
 * solve ended with. Returns 0 or SOLVER_ESINGULAR. */
int reynolds_bench_refactor_solve(struct reynolds *r);

/* Number of unknowns and stored non-zeros of the pattern. */
int reynolds_unknowns(const struct reynolds *r);
int reynolds_nonzeros(const struct reynolds *r);

#endif
