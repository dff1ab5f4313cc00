/*
 * kinematics.c: stroke, velocity, volume and ideal flow of the pistons of
 * a swash plate machine (see kinematics.h; verification.md, kinematics).
 *
 * Piston i is at phi_i = phi + 2 pi i / z, phi the shaft angle of piston 0
 * from its outer dead centre. With H = R_B tan(beta) (half the stroke):
 *   s = H (1 - cos phi),  ds/dt = omega H sin phi,
 *   d2s/dt2 = omega^2 H cos phi,
 *   V = V_dead + A_K H (1 + cos phi),  dV/dt = -omega A_K H sin phi,
 *   V_g = 2 z A_K H.
 * A piston delivers for 0 <= phi_i < pi (its volume shrinks). Units: SI,
 * angles in radians. Invariants after kinematics_init: z >= 1, every
 * length, area and volume positive, 0 <= beta < pi/2.
 */
#include <math.h>

#include "errors.h"
#include "kinematics.h"

int kinematics_init(struct kinematics *k, int z, double R_B_m,
                    double beta_max_rad, double fraction, double omega_rad_s,
                    double d_K_m, double V_dead_m3)
{
    if (z < 1 || !(R_B_m > 0.0) || !(beta_max_rad >= 0.0) ||
        !(beta_max_rad < 0.5 * M_PI) || !(fraction >= 0.0) ||
        !(fraction <= 1.0) || !isfinite(omega_rad_s) || !(d_K_m > 0.0) ||
        !(V_dead_m3 > 0.0) || !isfinite(R_B_m) || !isfinite(d_K_m) ||
        !isfinite(V_dead_m3))
        return SOLVER_EINVAL;
    k->z = z;
    k->R_B_m = R_B_m;
    k->beta_rad = atan(fraction * tan(beta_max_rad));
    k->omega_rad_s = omega_rad_s;
    k->A_K_m2 = 0.25 * M_PI * d_K_m * d_K_m;
    k->V_dead_m3 = V_dead_m3;
    return 0;
}

/* Half the stroke, R_B tan(beta). */
static double half_stroke(const struct kinematics *k)
{
    return k->R_B_m * tan(k->beta_rad);
}

double kinematics_stroke(const struct kinematics *k, double phi)
{
    return half_stroke(k) * (1.0 - cos(phi));
}

double kinematics_velocity(const struct kinematics *k, double phi)
{
    return k->omega_rad_s * half_stroke(k) * sin(phi);
}

double kinematics_acceleration(const struct kinematics *k, double phi)
{
    return k->omega_rad_s * k->omega_rad_s * half_stroke(k) * cos(phi);
}

double kinematics_volume(const struct kinematics *k, double phi)
{
    return k->V_dead_m3 + k->A_K_m2 * half_stroke(k) * (1.0 + cos(phi));
}

double kinematics_dvolume_dt(const struct kinematics *k, double phi)
{
    return -k->omega_rad_s * k->A_K_m2 * half_stroke(k) * sin(phi);
}

double kinematics_displacement(const struct kinematics *k)
{
    return 2.0 * k->z * k->A_K_m2 * half_stroke(k);
}

double kinematics_piston_angle(const struct kinematics *k, double phi, int i)
{
    double a = fmod(phi + 2.0 * M_PI * i / k->z, 2.0 * M_PI);

    if (a < 0.0)
        a += 2.0 * M_PI;
    /* fmod of a value just below a multiple of 2 pi, plus 2 pi, can round
     * up to 2 pi itself */
    if (a >= 2.0 * M_PI)
        a = 0.0;
    return a;
}

/* Sum of f(phi_i) over the pistons in delivery, 0 <= phi_i < pi. */
static double delivery_sum(const struct kinematics *k, double phi,
                           double (*f)(double))
{
    double sum = 0.0;
    int i;

    for (i = 0; i < k->z; i++) {
        double a = kinematics_piston_angle(k, phi, i);

        if (a < M_PI)
            sum += f(a);
    }
    return sum;
}

double kinematics_ideal_flow(const struct kinematics *k, double phi)
{
    return k->A_K_m2 * k->omega_rad_s * half_stroke(k) *
           delivery_sum(k, phi, sin);
}

double kinematics_ideal_moment_sum(const struct kinematics *k, double phi)
{
    return delivery_sum(k, phi, cos);
}
