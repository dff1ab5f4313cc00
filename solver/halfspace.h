/*
 * halfspace.h: the integrals of the Boussinesq kernel of the elastic
 * half-space over the cells of the gap grids (deflection.h uses them).
 *
 * A pressure p(x') on the surface of an elastic half-space moves the
 * surface along the normal by (Boussinesq, Love 1929)
 *   w(x) = 1/(pi E') * integral p(x') / |x - x'| dA',
 *   1/E' = (1 - nu^2)/E for one body (deflection.h adds two bodies).
 * For a uniform pressure on a cell the deflection at x is p/(pi E') times
 * the integral of 1/|x - x'| over the cell: these functions compute that
 * integral (m), with the point x at the origin of the cell's coordinates.
 *   Rectangle (Love's closed form): with F(x, y) = x asinh(y/|x|) +
 *   y asinh(x/|y|), whose mixed derivative is 1/sqrt(x^2 + y^2), the
 *   integral over [xa, xb] x [ya, yb] is F(xb, yb) - F(xa, yb) -
 *   F(xb, ya) + F(xa, ya), exact for a point inside, on the edge or
 *   outside (F(0, y) = 0 is the limit).
 *   Annular sector r0..r1, psi0..psi1 (angle from the point's ray), the
 *   point at radius rho: there is no closed form. The radial integral is
 *   done in closed form,
 *     int r dr / D = D + rho c ln(r - rho c + D),
 *     D = sqrt(r^2 - 2 r rho c + rho^2), c = cos(psi),
 *   with the logarithm rewritten where r - rho c < 0 so that nothing
 *   cancels; this removes the 1/|x - x'| singularity and leaves in psi a
 *   function g(psi) that is analytic but for a logarithmic singularity at
 *   psi = 0 when rho lies inside (r0, r1) (the self cell), on a face or
 *   near one (then g has complex branch points at psi = +-i beta,
 *   beta = acosh(1 + (r - rho)^2 / (2 r rho)), close to the real axis).
 *   The angular integral is Gauss-Legendre of an order chosen from the
 *   Bernstein ellipse of the nearest branch point (error below 1e-15 of
 *   the integrand's scale) and, where that point is near or on the
 *   interval, a geometric mesh graded towards psi = 0 (ratio 1/4, 16
 *   points per interval, down to beta or 1e-15 of the interval), which
 *   integrates x^a and log x singularities with exponential convergence.
 *   Why not the closed-form rectangle for the sector: a polar cell is not
 *   a rectangle, and a rectangle/sector decomposition still leaves the
 *   curved part to quadrature; integrating the radial part exactly leaves
 *   only a one-dimensional, weakly singular integral, which the graded
 *   mesh resolves to round-off whatever the cell's aspect ratio and
 *   wherever the point lies (inside, on a face, at a corner, outside).
 * All state is in the caller's struct halfspace_rules (the Gauss nodes),
 * computed once; the functions are pure and thread-safe.
 */
#ifndef SWASHGAP_HALFSPACE_H
#define SWASHGAP_HALFSPACE_H

#define HALFSPACE_NRULES 6

/* Gauss-Legendre rules of 4, 6, 8, 12, 16 and 24 points on [-1, 1]. */
struct halfspace_rules {
    int m[HALFSPACE_NRULES];
    double x[HALFSPACE_NRULES][24], w[HALFSPACE_NRULES][24];
};

/* Computes the rules (Newton on the Legendre recurrence, to round-off). */
void halfspace_rules_init(struct halfspace_rules *q);

/* Integral of 1/|x'| over the rectangle [xa, xb] x [ya, yb] (xa < xb,
 * ya < yb, m): the point at the origin. */
double halfspace_rect(double xa, double xb, double ya, double yb);

/* Integral of 1/|x - x'| over the annular sector r0 <= r <= r1,
 * psi0 <= psi <= psi1 (0 <= r0 < r1, psi0 < psi1, psi1 - psi0 <= 2 pi;
 * angles in rad from the ray through the point), the point x at radius
 * rho >= 0 on the ray psi = 0. */
double halfspace_sector(const struct halfspace_rules *q, double rho, double r0,
                        double r1, double psi0, double psi1);

#endif
