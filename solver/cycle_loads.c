/*
 * cycle_loads.c: the external loads on the bodies (see cycle_loads.h for
 * the equations, frames and signs).
 */
#include <math.h>

#include "cycle_loads.h"
#include "kinematics.h"

#define TWO_PI (2.0 * M_PI)

/* The three height points of a plane body (gap.h) at 90, 210, 330 deg. */
static const double point_cos[3] = {0.0, -0.86602540378443865,
                                    0.86602540378443865};
static const double point_sin[3] = {1.0, -0.5, -0.5};

double cycle_loads_axial(const struct cycle_loads *L, double phi, double pD,
                         double F_T_axial_N)
{
    return (pD - L->p_case_Pa) * L->kin->A_K_m2 +
           L->m->piston_mass_kg * kinematics_acceleration(L->kin, phi) +
           F_T_axial_N;
}

/* The centrifugal force of piston and slipper, eq. 21. */
static double centrifugal(const struct cycle_loads *L)
{
    const struct cycle_machine *m = L->m;

    return (m->piston_mass_kg + m->slipper_mass_kg) * L->omega_rad_s *
           L->omega_rad_s * m->R_B_m;
}

/* The ball's distance from section A (cycle_loads.h). */
static double z_ball(const struct cycle_loads *L, double phi)
{
    return L->m->piston_length_m - kinematics_stroke(L->kin, phi);
}

void cycle_loads_piston(const struct cycle_loads *L, double phi, double pD,
                        double F_T_axial_N, const double F_TG_N[2], double F[4])
{
    double F_SKy =
        cycle_loads_axial(L, phi, pD, F_T_axial_N) * tan(L->kin->beta_rad);
    double F_w = centrifugal(L), zb = z_ball(L, phi);
    double F_ball_x = -F_SKy * sin(phi) + F_TG_N[0];
    double F_ball_y = F_SKy * cos(phi) + F_TG_N[1];

    F[0] = F_ball_x;
    F[1] = F_ball_y + F_w;
    F[2] = zb * F_ball_y + (zb - L->m->piston_com_m) * F_w;
    F[3] = -zb * F_ball_x;
}

double cycle_loads_slipper_normal(const struct cycle_loads *L, double phi,
                                  double pD, double F_T_axial_N)
{
    const struct cycle_machine *m = L->m;
    double axial = (pD - L->p_case_Pa) * L->kin->A_K_m2 +
                   (m->piston_mass_kg + m->slipper_mass_kg) *
                       kinematics_acceleration(L->kin, phi) +
                   F_T_axial_N;

    return axial / cos(L->kin->beta_rad);
}

void cycle_loads_retainer(const struct cycle_machine *m, const double h[3],
                          double F[3])
{
    double Ro = m->slipper.outer_radius_m;
    int k;

    F[0] = F[1] = F[2] = 0.0;
    if (!(m->retainer_play_m > 0.0))
        return;
    for (k = 0; k < 3; k++) {
        double over = h[k] - m->retainer_play_m, Fk;

        if (over <= 0.0)
            continue;
        Fk = -m->retainer_stiffness_N_m * over;
        F[0] += Fk;
        F[1] += Ro * point_sin[k] * Fk;
        F[2] -= Ro * point_cos[k] * Fk;
    }
}

void cycle_loads_slipper(const struct cycle_loads *L, double phi, double pD,
                         double F_T_axial_N, const double F_TG_N[2],
                         const double h[3], double F[3])
{
    const struct cycle_machine *m = L->m;
    double Ro = m->slipper.outer_radius_m, Fr[3];

    cycle_loads_retainer(m, h, Fr);
    F[0] = -cycle_loads_slipper_normal(L, phi, pD, F_T_axial_N) -
           m->hold_down_N - L->p_case_Pa * M_PI * Ro * Ro + Fr[0];
    F[1] = m->ball_height_m * F_TG_N[1] + Fr[1];
    F[2] = -m->ball_height_m * F_TG_N[0] + Fr[2];
}

void cycle_loads_block_tilt(const struct cycle_loads *L, double phi,
                            const struct cycle_bore *bores, double M[2])
{
    const struct cycle_machine *m = L->m;
    double F_w = centrifugal(L), tb = tan(L->kin->beta_rad);
    int i;

    M[0] = M[1] = 0.0;
    for (i = 0; i < m->z; i++) {
        double th = phi + TWO_PI * i / m->z, ct = cos(th), st = sin(th);
        const struct cycle_bore *b = &bores[i];
        double F_SKy = cycle_loads_axial(L, th, b->p_Pa, b->F_T_axial_N) * tb;
        /* piston frame (tangential x, radial y) at the ball and at the
         * centre of mass, then the block's (x, y) */
        double bx = -F_SKy * st + b->F_TG_N[0], by = F_SKy * ct + b->F_TG_N[1];
        double Fx_ball = -bx * st + by * ct, Fy_ball = bx * ct + by * st;
        double Fx_com = F_w * ct, Fy_com = F_w * st;
        double lever_ball = z_ball(L, th) - m->block_support_m;
        double lever_com = lever_ball - m->piston_com_m;

        M[0] -= lever_ball * Fy_ball + lever_com * Fy_com;
        M[1] += lever_ball * Fx_ball + lever_com * Fx_com;
    }
}

void cycle_loads_block(const struct cycle_loads *L, double phi,
                       const struct cycle_bore *bores, double kidney_A,
                       double F[3])
{
    const struct cycle_machine *m = L->m;
    const double *r = m->block.r_seal_m;
    double pc = L->p_case_Pa, Rout, face, A_K = L->kin->A_K_m2, M[2];
    int i;

    Rout = m->block.r_bearing_m[1] > m->block.r_bearing_m[0]
               ? m->block.r_bearing_m[1]
               : r[3];
    face = M_PI * (Rout * Rout - r[0] * r[0]) - m->z * kidney_A;
    F[0] = -m->spring_force_N - pc * face;
    F[1] = F[2] = 0.0;
    for (i = 0; i < m->z; i++) {
        double th = phi + TWO_PI * i / m->z;
        double Fi =
            -(bores[i].p_Pa - pc) * (A_K - kidney_A) - bores[i].F_T_axial_N;

        F[0] += Fi;
        F[1] += m->R_B_m * sin(th) * Fi;
        F[2] -= m->R_B_m * cos(th) * Fi;
    }
    cycle_loads_block_tilt(L, phi, bores, M);
    F[1] += M[0];
    F[2] += M[1];
}
