/*
 * halfspace.c: the Boussinesq kernel integrated over a rectangle (closed
 * form) and over an annular sector (closed form in r, graded Gauss in the
 * angle); see halfspace.h for the formulas and why.
 * Invariant: the angular integrand is only ever evaluated off psi = 0
 * (Gauss nodes are interior and the graded mesh stops 1e-15 of the
 * interval short of it), so its logarithms stay finite.
 */
#include <math.h>

#include "halfspace.h"

#define GRADE_RATIO   0.25 /* geometric mesh towards the singular angle */
#define GRADE_RULE    4    /* index of the 16-point rule */
#define GRADE_DEPTH   1e-15
#define BERNSTEIN_MIN 2.5 /* below: grade; above: one Gauss rule */

void halfspace_rules_init(struct halfspace_rules *q)
{
    static const int sizes[HALFSPACE_NRULES] = {4, 6, 8, 12, 16, 24};
    int r, k, it, l;

    for (r = 0; r < HALFSPACE_NRULES; r++) {
        int m = sizes[r];

        q->m[r] = m;
        for (k = 0; k < m; k++) {
            double x = cos(M_PI * (k + 0.75) / (m + 0.5)), dp = 1.0;

            for (it = 0; it < 100; it++) {
                double p0 = 1.0, p1 = x, dx;

                for (l = 2; l <= m; l++) {
                    double p2 = ((2.0 * l - 1.0) * x * p1 - (l - 1.0) * p0) / l;

                    p0 = p1;
                    p1 = p2;
                }
                /* p1 = P_m(x), p0 = P_{m-1}(x) */
                dp = m * (x * p1 - p0) / (x * x - 1.0);
                dx = p1 / dp;
                x -= dx;
                if (fabs(dx) < 1e-16)
                    break;
            }
            q->x[r][k] = x;
            q->w[r][k] = 2.0 / ((1.0 - x * x) * dp * dp);
        }
    }
}

/* x asinh(y/|x|) + y asinh(x/|y|); its mixed derivative is 1/|(x, y)|. */
static double love_F(double x, double y)
{
    double f = 0.0;

    if (x != 0.0)
        f += x * asinh(y / fabs(x));
    if (y != 0.0)
        f += y * asinh(x / fabs(y));
    return f;
}

double halfspace_rect(double xa, double xb, double ya, double yb)
{
    return love_F(xb, yb) - love_F(xa, yb) - love_F(xb, ya) + love_F(xa, ya);
}

/* The radial integral of r / |x - x'| from r0 to r1 at angle psi. */
static double radial(double rho, double r0, double r1, double psi)
{
    double c = cos(psi), bs = rho * sin(psi);
    double a0 = r0 - rho * c, a1 = r1 - rho * c;
    double D0 = hypot(a0, bs), D1 = hypot(a1, bs), dl;

    if (a0 >= 0.0)
        dl = log((a1 + D1) / (a0 + D0));
    else if (a1 < 0.0)
        dl = log((D0 - a0) / (D1 - a1));
    else /* a + D = (rho s)^2 / (D - a) for the limit below rho c */
        dl = log(a1 + D1) + log(D0 - a0) - 2.0 * log(fabs(bs));
    return D1 - D0 + rho * c * dl;
}

static double gauss(const struct halfspace_rules *q, int rule, double rho,
                    double r0, double r1, double a, double b)
{
    double hl = 0.5 * (b - a), mid = 0.5 * (a + b), s = 0.0;
    int k;

    for (k = 0; k < q->m[rule]; k++)
        s += q->w[rule][k] * radial(rho, r0, r1, mid + hl * q->x[rule][k]);
    return hl * s;
}

/* The angular integral from t0 to t0 + len (len of either sign) on a
 * geometric mesh graded towards t0, down to the distance beta of the
 * branch points (or GRADE_DEPTH of the interval when beta = 0). */
static double graded(const struct halfspace_rules *q, double rho, double r0,
                     double r1, double t0, double len, double beta)
{
    double x = fabs(len), dir = len < 0.0 ? -1.0 : 1.0, s = 0.0;
    double stop = fmax(beta, GRADE_DEPTH * x);

    if (x == 0.0)
        return 0.0;
    /* gauss() integrates from its first to its second limit, so the
     * pieces keep the sign of len */
    while (x > stop) {
        double lo = GRADE_RATIO * x;

        s += gauss(q, GRADE_RULE, rho, r0, r1, t0 + dir * lo, t0 + dir * x);
        x = lo;
    }
    return s + gauss(q, GRADE_RULE, rho, r0, r1, t0, t0 + dir * x);
}

/* acosh(1 + (r - rho)^2 / (2 r rho)): the imaginary part of the branch
 * points of the radial integral's limit at r (infinite for r = 0). */
static double branch_beta(double r, double rho)
{
    double x, d = r - rho;

    if (r <= 0.0)
        return INFINITY;
    x = d * d / (2.0 * r * rho);
    return log1p(x + sqrt(x * (x + 2.0)));
}

/* Parameter of the Bernstein ellipse of [mid - hl, mid + hl] through the
 * point (zr, zi): the convergence rate of Gauss-Legendre is its -2m-th
 * power. */
static double bernstein(double mid, double hl, double zr, double zi)
{
    double ur = (zr - mid) / hl, ui = zi / hl;
    double A = 0.5 * (hypot(ur - 1.0, ui) + hypot(ur + 1.0, ui));

    return A + sqrt(fmax(A * A - 1.0, 0.0));
}

double halfspace_sector(const struct halfspace_rules *q, double rho, double r0,
                        double r1, double psi0, double psi1)
{
    double mid, hl, beta, t0, t, best, rB;
    int k;

    if (rho <= 0.0)
        return (r1 - r0) * (psi1 - psi0);
    /* the interval's middle into [-pi, pi) */
    mid = 0.5 * (psi0 + psi1);
    t = 2.0 * M_PI * floor((mid + M_PI) / (2.0 * M_PI));
    psi0 -= t;
    psi1 -= t;
    mid -= t;
    hl = 0.5 * (psi1 - psi0);
    beta = (r0 < rho && rho < r1)
               ? 0.0
               : fmin(branch_beta(r0, rho), branch_beta(r1, rho));
    /* the image of psi = 0 nearest the interval */
    t0 = 0.0;
    best = INFINITY;
    for (k = -1; k <= 1; k++) {
        double z = 2.0 * M_PI * k;
        double dist = z < psi0 ? psi0 - z : (z > psi1 ? z - psi1 : 0.0);

        if (dist < best) {
            best = dist;
            t0 = z;
        }
    }
    rB = isinf(beta) ? INFINITY : bernstein(mid, hl, t0, beta);
    if (rB >= BERNSTEIN_MIN) {
        /* one rule with rB^(-2m) <= 1e-15 */
        int rule = HALFSPACE_NRULES - 1;

        for (k = 0; k < HALFSPACE_NRULES; k++) {
            if (2.0 * q->m[k] * log(rB) >= 34.6) {
                rule = k;
                break;
            }
        }
        return gauss(q, rule, rho, r0, r1, psi0, psi1);
    }
    /* int_psi0^psi1 = int_t0^psi1 - int_t0^psi0, both graded towards t0,
     * whether t0 lies inside the interval or just beside it */
    return graded(q, rho, r0, r1, t0, psi1 - t0, beta) -
           graded(q, rho, r0, r1, t0, psi0 - t0, beta);
}
