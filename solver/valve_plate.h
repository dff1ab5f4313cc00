/*
 * valve_plate.h: opening areas between a bore's kidney and the valve
 * plate's ports, and the flow through them.
 *
 * Angles in radians in the valve plate's frame, from the outer dead centre
 * in the direction of rotation (the frame of block_gap.h). A bore's kidney
 * (angular width kidney, between radii R2 and R3) centred at theta overlaps
 * a port arc [start, end]; the overlap angle times the kidney's radial
 * width and mean radius is the opening area. Relief grooves (V-notches)
 * extend each port's leading edge (the edge a kidney reaches first) by
 * groove_angle with a cross-section that grows as the square of the
 * kidney edge's penetration, from 0 at the groove's tip to groove_area at
 * the port's edge, so that the chamber pressure changes gradually. For a
 * rotation in +theta the leading edge is each port's start. The groove
 * stays open in parallel while the kidney covers the port's edge, and the
 * opening never exceeds the kidney's own area (valve_plate.c gives the
 * formulas); the area is then continuous in theta.
 * Flow through an opening of area A from pressure p_a to p_b: turbulent
 *   Q = C_d A sqrt(2 |dp| / rho) sign(dp),
 * made smooth through dp = 0 as Q = C_d A sqrt(2/rho) dp / (dp^2 +
 * dp_t^2)^(1/4), laminar below the transition dp_t, so that a stiff
 * integrator sees a continuous Jacobian.
 */
#ifndef SWASHGAP_VALVE_PLATE_H
#define SWASHGAP_VALVE_PLATE_H

struct valve_plate {
    double kidney_rad;           /* angular width of a bore's kidney */
    double r_inner_m, r_outer_m; /* kidney radii R2, R3 */
    double hp_rad[2];            /* high-pressure port [start, end] */
    double lp_rad[2];            /* low-pressure port [start, end] */
    double groove_rad;           /* V-notch length ahead of each port (0:
                                    none) */
    double groove_area_m2;       /* V-notch cross-section at the port edge */
    double Cd;                   /* discharge coefficient */
    double dp_transition_Pa;     /* laminar-turbulent transition dp_t */
};

/* 0 if vp describes a valve plate the functions below are made for, else
 * SOLVER_EINVAL: 0 < kidney < pi; 0 <= R2 < R3; each port an arc with
 * 0 <= start < end <= 2 pi (no wrap through 0) at least a kidney long;
 * groove >= 0 with groove + kidney < pi, groove area >= 0; the ports, each
 * extended by its groove, do not overlap; C_d > 0; dp_t > 0. */
int valve_plate_check(const struct valve_plate *vp);

/* Opening areas (m^2) of a kidney centred at theta (any real: it may
 * reach across 0) to the high- and the low-pressure port, grooves
 * included. */
void valve_plate_areas(const struct valve_plate *vp, double theta,
                       double *A_hp_m2, double *A_lp_m2);

/* The kidney's own area, kidney (R3^2 - R2^2) / 2: the largest opening. */
double valve_plate_kidney_area(const struct valve_plate *vp);

/* Flow (m^3/s) through area A from p_a to p_b, fluid density rho; its
 * derivative with respect to p_b in *dQ_dpb (dQ/dp_a = -dQ/dp_b) unless
 * dQ_dpb is NULL. Needs dp_t > 0 for a finite slope at dp = 0. */
double valve_plate_flow(const struct valve_plate *vp, double A_m2,
                        double p_a_Pa, double p_b_Pa, double rho_kg_m3,
                        double *dQ_dpb);

#endif
