/*
 * valve_plate.c: kidney/port opening areas with V-notch relief grooves and
 * the smooth orifice law (see valve_plate.h).
 *
 * Areas. The kidney of a bore centred at theta covers the annular sector
 * [theta - k/2, theta + k/2] x [R2, R3]; a port is the sector [start, end]
 * x [R2, R3] with 0 <= start < end <= 2 pi (ports do not wrap; the kidney
 * may). The direct opening is the sector both cover,
 *   A_o = dtheta (R3^2 - R2^2) / 2,
 * dtheta the length of the intersection of the two arcs on the circle.
 * The groove ahead of a port's start (the leading edge for rotation in
 * +theta) runs from start - g to start; with x the penetration of the
 * kidney's leading edge past the groove's tip,
 *   A_g = G (x / g)^2   for 0 <= x <= g,
 *   A_g = G             for g < x <= g + k (the kidney still covers the
 *                       port's edge, the groove feeds it in parallel),
 *   A_g = 0             otherwise,
 * and the opening is A = min(A_o + A_g, A_k), A_k = k (R3^2 - R2^2) / 2 the
 * kidney's own area. A is continuous in theta when every port is at least
 * a kidney long (valve_plate_check): at x = g + k the kidney lies wholly
 * over the port and the cap already holds A at A_k.
 * Flow. Q = C_d A sqrt(2/rho) dp / (dp^2 + dp_t^2)^(1/4), dp = p_a - p_b:
 * odd in dp, C_d A sqrt(2 |dp| / rho) sign(dp) for |dp| >> dp_t, linear
 * with the slope C_d A sqrt(2/rho) / sqrt(dp_t) through 0, and
 *   dQ/d(dp) = C_d A sqrt(2/rho) (dp^2/2 + dp_t^2) / (dp^2 + dp_t^2)^(5/4).
 * Units: SI, angles in radians.
 */
#include <math.h>

#include "errors.h"
#include "valve_plate.h"

#define TWO_PI (2.0 * M_PI)

/* a - b wrapped into [-pi, pi). */
static double angle_diff(double a, double b)
{
    double d = fmod(a - b + M_PI, TWO_PI);

    if (d < 0.0)
        d += TWO_PI;
    return d - M_PI;
}

/* Length of the intersection of the arcs [a, b] (b - a < 2 pi, any real a)
 * and [s, e] (0 <= s < e <= 2 pi) on the circle. */
static double arc_overlap(double a, double b, double s, double e)
{
    double shift = floor(a / TWO_PI) * TWO_PI, len = 0.0;
    int m;

    /* with a in [0, 2 pi) after the shift, [a, b] lies in [0, 4 pi): the
     * port and its copy one turn on cover every intersection */
    a -= shift;
    b -= shift;
    for (m = 0; m < 2; m++) {
        double lo = fmax(a, s + m * TWO_PI), hi = fmin(b, e + m * TWO_PI);

        if (hi > lo)
            len += hi - lo;
    }
    return len;
}

static double sector_area(const struct valve_plate *vp, double dtheta)
{
    return 0.5 * dtheta *
           (vp->r_outer_m * vp->r_outer_m - vp->r_inner_m * vp->r_inner_m);
}

/* Groove area A_g for the port starting at s, kidney centred at theta. */
static double groove_area(const struct valve_plate *vp, double theta, double s)
{
    double g = vp->groove_rad, k = vp->kidney_rad, x, u;

    if (!(g > 0.0))
        return 0.0;
    x = angle_diff(theta + 0.5 * k, s - g);
    if (x < 0.0 || x > g + k)
        return 0.0;
    if (x >= g)
        return vp->groove_area_m2;
    u = x / g;
    return vp->groove_area_m2 * u * u;
}

static double port_area(const struct valve_plate *vp, double theta,
                        const double arc[2])
{
    double k = vp->kidney_rad;
    double A_o = sector_area(
        vp, arc_overlap(theta - 0.5 * k, theta + 0.5 * k, arc[0], arc[1]));

    return fmin(A_o + groove_area(vp, theta, arc[0]), sector_area(vp, k));
}

void valve_plate_areas(const struct valve_plate *vp, double theta,
                       double *A_hp_m2, double *A_lp_m2)
{
    *A_hp_m2 = port_area(vp, theta, vp->hp_rad);
    *A_lp_m2 = port_area(vp, theta, vp->lp_rad);
}

double valve_plate_kidney_area(const struct valve_plate *vp)
{
    return sector_area(vp, vp->kidney_rad);
}

static int arc_valid(const double arc[2], double kidney)
{
    return arc[0] >= 0.0 && arc[1] <= TWO_PI && arc[1] - arc[0] >= kidney;
}

int valve_plate_check(const struct valve_plate *vp)
{
    const double *h = vp->hp_rad, *l = vp->lp_rad;
    double g = vp->groove_rad, k = vp->kidney_rad;

    if (!(k > 0.0) || !(k < M_PI) || !(vp->r_inner_m >= 0.0) ||
        !(vp->r_outer_m > vp->r_inner_m) || !isfinite(vp->r_outer_m) ||
        !arc_valid(h, k) || !arc_valid(l, k) || !(g >= 0.0) ||
        !(g + k < M_PI) || !(vp->groove_area_m2 >= 0.0) ||
        !isfinite(vp->groove_area_m2) || !(vp->Cd > 0.0) || !isfinite(vp->Cd) ||
        !(vp->dp_transition_Pa > 0.0) || !isfinite(vp->dp_transition_Pa))
        return SOLVER_EINVAL;
    /* the ports, each with its groove, must not meet */
    if (arc_overlap(h[0] - g, h[1], l[0], l[1]) > 0.0 ||
        arc_overlap(l[0] - g, l[1], h[0], h[1]) > 0.0)
        return SOLVER_EINVAL;
    return 0;
}

double valve_plate_flow(const struct valve_plate *vp, double A_m2,
                        double p_a_Pa, double p_b_Pa, double rho_kg_m3,
                        double *dQ_dpb)
{
    double dp = p_a_Pa - p_b_Pa, t = vp->dp_transition_Pa;
    double s = dp * dp + t * t, r = sqrt(sqrt(s));
    double c = vp->Cd * A_m2 * sqrt(2.0 / rho_kg_m3);

    if (!(s > 0.0)) {
        /* dp_t = 0 and dp = 0: the law's slope is infinite there */
        if (dQ_dpb)
            *dQ_dpb = 0.0;
        return 0.0;
    }
    if (dQ_dpb)
        *dQ_dpb = -c * (0.5 * dp * dp + t * t) / (s * r);
    return c * dp / r;
}
