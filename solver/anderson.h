/*
 * anderson.h: Anderson acceleration of a fixed-point iteration x = G(x).
 *
 * Walker & Ni (2011), "Anderson acceleration for fixed-point iterations":
 * with the residuals f_k = G(x_k) - x_k of the last m iterates, the next
 * iterate is x_{k+1} = G(x_k) - dG gamma, gamma minimising
 * |f_k - dF gamma|_2 (dF, dG: differences of successive residuals and
 * images). Used on log(viscosity) for the Reynolds / energy / viscosity
 * coupling, where a plain or damped fixed point stalls in films with
 * closed streamlines. Safeguard: when the residual grows past ten times
 * the best one seen, the history is dropped and the step is a damped plain
 * one. All state lives in the handle.
 */
#ifndef SWASHGAP_ANDERSON_H
#define SWASHGAP_ANDERSON_H

#include <stddef.h>

#define ANDERSON_MAX_DEPTH 8

/* Creates an accelerator for vectors of n values with depth m (1..8).
 * Returns NULL if out of memory. */
struct anderson *anderson_create(size_t n, int m);

/* Frees it; accepts NULL. */
void anderson_destroy(struct anderson *a);

/* Forgets the history (a new fixed-point problem). */
void anderson_reset(struct anderson *a);

/* Given the iterate x and its image g = G(x), writes the next iterate into
 * x (in place). Returns the max-norm of g - x before the update. */
double anderson_step(struct anderson *a, double *x, const double *g);

#endif
