/*
 * kinematics.h: kinematics of a swash plate machine (verification.md).
 *
 * Shaft angle phi of a piston measured from its outer dead centre (ODC,
 * phi = 0) in the direction of rotation. Pumping: 0 < phi < pi is the
 * delivery stroke, the piston moving into its bore. Stroke from ODC
 *   s = R_B tan(beta) (1 - cos phi),   ds/dt = omega R_B tan(beta) sin phi,
 *   d2s/dt2 = omega^2 R_B tan(beta) cos phi,
 *   V = V_dead + A_K R_B tan(beta) (1 + cos phi),
 *   V_g = 2 z A_K R_B tan(beta).
 * Piston i sits at phi + 2 pi i / z. Units: SI, angles in radians.
 */
#ifndef SWASHGAP_KINEMATICS_H
#define SWASHGAP_KINEMATICS_H

struct kinematics {
    int z;              /* pistons */
    double R_B_m;       /* pitch radius */
    double beta_rad;    /* swash angle (after the displacement fraction) */
    double omega_rad_s; /* shaft speed */
    double A_K_m2;      /* piston area */
    double V_dead_m3;   /* chamber volume at inner dead centre (phi = pi) */
};

/* Fills k; the swash angle is atan(fraction * tan(beta_max)) so that the
 * displacement scales with the fraction, A_K = pi d_K^2 / 4. Returns 0 or
 * SOLVER_EINVAL (z < 1, a length or V_dead not positive, beta_max outside
 * [0, pi/2), fraction outside [0, 1], omega not finite); k is untouched
 * then. */
int kinematics_init(struct kinematics *k, int z, double R_B_m,
                    double beta_max_rad, double fraction, double omega_rad_s,
                    double d_K_m, double V_dead_m3);

double kinematics_stroke(const struct kinematics *k, double phi);
double kinematics_velocity(const struct kinematics *k, double phi);
double kinematics_acceleration(const struct kinematics *k, double phi);
double kinematics_volume(const struct kinematics *k, double phi);
double kinematics_dvolume_dt(const struct kinematics *k, double phi);
double kinematics_displacement(const struct kinematics *k);

/* Ideal outlet flow at shaft angle phi: A_K omega R_B tan(beta) times the
 * sum of sin(phi_i) over the pistons in delivery (0 <= phi_i < pi). */
double kinematics_ideal_flow(const struct kinematics *k, double phi);

/* Sum of cos(phi_i) over the pistons in delivery (0 <= phi_i < pi): the
 * swash plate moment with ideal ports in units of dp A_K R_B / cos^2 beta
 * (verification.md). For odd z a sawtooth between -0.5 and +0.5 of period
 * pi / z, jumping by +1 where a piston enters or leaves delivery. */
double kinematics_ideal_moment_sum(const struct kinematics *k, double phi);

/* Angle of piston i when piston 0 is at phi, wrapped into [0, 2 pi). */
double kinematics_piston_angle(const struct kinematics *k, double phi, int i);

#endif
