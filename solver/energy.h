/*
 * energy.h: steady energy equation of one film, averaged across the film.
 *
 * Equation (paper eq. 8 with dT/dt = 0, averaged over the film height):
 *   rho cp (q . grad T) - div(lambda h grad T) = Phi - q_wall,
 *   Phi = h^3 |grad p|^2 / (12 mu) + theta mu |U_B - U_A|^2 / h   (eq. 9),
 *   q_wall = 12 lambda (T - T_wall) / h  when both walls are isothermal (a
 *   parabolic profile across the film), 0 when they are adiabatic.
 * Discretisation: finite volumes on the film's grid, convection upwind in
 * the non-conservative form (sum over inflow faces of rho cp |q| (T_c -
 * T_up)), which for a mass-conserving flow field is the conservative form
 * and for the Guembel model keeps the matrix an M-matrix; conduction only
 * between film cells (Peclet numbers across a boundary are large), fixed
 * regions at their own temperature, inflow through a boundary at its
 * temperature. Density is rho0: the film is incompressible (paper, note 1).
 * Units: W, m, deg C.
 */
#ifndef SWASHGAP_ENERGY_H
#define SWASHGAP_ENERGY_H

#include "film.h"

/* Builds the pattern of film f's temperature system and analyses it.
 * Returns NULL if out of memory or if KLU fails. */
struct energy *energy_create(const struct film *f);

/* Frees the handle; accepts NULL. */
void energy_destroy(struct energy *e);

/* Solves for f->T from the flows f->q_e, f->q_n and the dissipation f->phi
 * of the last Reynolds solve, then fills f->rep.energy. Returns 0,
 * SOLVER_ESINGULAR or SOLVER_ENUMERIC with the reason in f->errmsg. */
int energy_solve(struct energy *e, struct film *f, const struct fluid *fl,
                 const struct film_options *o);

/* The linear system's counters (sparse.h), borrowed. */
const struct sparse_stats *energy_stats(const struct energy *e);

/* Fills f->rep.energy from the current fields without solving. */
void energy_balance(struct film *f, const struct fluid *fl,
                    const struct film_options *o);

/* Fills f->rep.energy with the dissipation alone, the other terms zero
 * (not computed): what a solve without the energy equation reports (its
 * temperature field carries no heat it solved for), at a sum a cell
 * where the balance walks every face. A cycle's balances solve without
 * it (one temperature step a step) and use only the dissipation. */
void energy_dissipation(struct film *f);

#endif
