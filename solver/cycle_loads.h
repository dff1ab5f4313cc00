/*
 * cycle_loads.h: the external loads on piston, slipper and block over the
 * shaft revolution (paper sec. 5, eq. 19-25), in each body's own force
 * components (body.h).
 *
 * Frames and signs. Piston frame (paper Fig. 7): x_K tangential in the
 * direction of rotation, y_K radial outward, z along the bore from the
 * bushing's chamber end (section A) towards the swash plate. At outer dead
 * centre the piston's inner end face is at the bushing's chamber end, so
 * the film always spans the whole bushing and the ball centre sits at
 * z_ball = l_K - s(phi), beyond the bushing's case end. Moments about
 * section A have the sign of the film's own (paper eq. 13, 14, where the
 * bore coordinate is the lever): a force (F_x, F_y) at z gives
 *   M_x = z F_y,  M_y = -z F_x,
 * so that the film, which carries the load, balances it component by
 * component. External forces on the piston (eq. 19-25):
 *   F_AKz = (p_D - p_case) A_K + m_K d2s/dt2 + F_T,axial (towards the
 *           plate; the inertia of the piston alone, eq. 19)
 *   F_SKy = F_AKz tan(beta)                       (eq. 20, at the ball)
 *   F_w   = (m_K + m_G) omega^2 R_B               (eq. 21, at the centre
 *                                                  of mass, l_sc below
 *                                                  the ball)
 *   F_x = -F_SKy sin(phi) + F_TG,x,  F_y = F_SKy cos(phi) + F_w + F_TG,y
 *                                                  (eq. 22, 23)
 *   M_x = z_ball (F_SKy cos(phi) + F_TG,y) + (z_ball - l_sc) F_w,
 *   M_y = -z_ball F_x                              (eq. 24, 25)
 * with F_TG the slipper's friction passed on through the ball.
 * Slipper (z_G off the plate): the swash plate takes forces normal to it
 * only, so the axial balance of piston and slipper together along the
 * piston axis gives the normal force
 *   N = [(p_D - p_case) A_K + (m_K + m_G) d2s/dt2 + F_T,axial] / cos(beta);
 * the centrifugal force is perpendicular to the piston axis and is carried
 * by the bore (F_w above), not by the plate. On the slipper:
 *   F_z = -N - F_spring - p_case pi R_o^2 + F_retainer,
 *   (M_x, M_y) = l_b (F_TG,y, -F_TG,x) + the retainer's moments,
 * l_b (F_TG,y, -F_TG,x) being the couple of the face friction and the
 * ball's reaction at height l_b. The retainer (paper sec. 6.2) is a stop
 * with play: free while the film heights at g1..g3 are below the play, it
 * pushes each point that lifts past it back with a stiff spring, as the
 * bore's contact does for the piston; F_spring is a constant hold-down on
 * top (0 for a retainer without spring).
 * Block (z off the valve plate, moments about its axis on the running
 * face, right-handed: M_x = y F_z - z F_y, M_y = z F_x - x F_z): the bores
 * press it on with (p_i - p_case)(A_K - A_kidney) at (R_B, phi_i), the
 * spring with F_spring, the pistons' friction on the bores pushes it with
 * -F_T,axial, the case pressure presses its face. The pistons' lateral
 * loads (F_x, F_y above: the swash plate reaction, the centrifugal force
 * and the slipper friction) reach the block through the piston films; the
 * block is carried radially where its spline sits, so their lateral force
 * goes into the shaft there and their moment about that point tilts the
 * block on its film: each piston's load in the block's plane, applied at
 * its ball (swash plate reaction, friction) and its centre of mass
 * (centrifugal force), times its height above the support. Units SI,
 * angles in radians, pressures absolute.
 */
#ifndef SWASHGAP_CYCLE_LOADS_H
#define SWASHGAP_CYCLE_LOADS_H

#include "cycle.h"
#include "kinematics.h"

struct cycle_loads {
    const struct cycle_machine *m;
    const struct kinematics *kin;
    double omega_rad_s;
    double p_case_Pa;
};

/* What the block needs of one bore at shaft angle phi_i. */
struct cycle_bore {
    double p_Pa;        /* chamber pressure */
    double F_T_axial_N; /* the piston's friction along +z */
    double F_TG_N[2];   /* its slipper's friction, piston frame x, y */
};

/* F_AKz, eq. 19: the axial force on the piston towards the plate. */
double cycle_loads_axial(const struct cycle_loads *L, double phi, double pD,
                         double F_T_axial_N);

/* The external load (F_x, F_y, M_x, M_y) on a piston at phi (eq. 20-25),
 * F_TG the slipper's friction (piston frame x, y). */
void cycle_loads_piston(const struct cycle_loads *L, double phi, double pD,
                        double F_T_axial_N, const double F_TG_N[2],
                        double F[4]);

/* N, the force with which the piston presses its slipper onto the plate,
 * normal to it, without the hold-down (axial balance above). */
double cycle_loads_slipper_normal(const struct cycle_loads *L, double phi,
                                  double pD, double F_T_axial_N);

/* The retainer's force and moments (F_z, M_x, M_y) on a slipper whose film
 * heights at g1..g3 are h (none below the play, or without a retainer). */
void cycle_loads_retainer(const struct cycle_machine *m, const double h[3],
                          double F[3]);

/* The external load (F_z, M_x, M_y) on a slipper at phi with film heights
 * h: normal force, hold-down, case pressure, friction couple, retainer. */
void cycle_loads_slipper(const struct cycle_loads *L, double phi, double pD,
                         double F_T_axial_N, const double F_TG_N[2],
                         const double h[3], double F[3]);

/* The external load (F_z, M_x, M_y) on the block when piston 0 is at phi,
 * bore i at phi + 2 pi i / z described by bores[i], each kidney of area
 * kidney_A. */
void cycle_loads_block(const struct cycle_loads *L, double phi,
                       const struct cycle_bore *bores, double kidney_A,
                       double F[3]);

/* The part of the block's moments (M_x, M_y) that comes from the pistons'
 * lateral loads (included in cycle_loads_block()). */
void cycle_loads_block_tilt(const struct cycle_loads *L, double phi,
                            const struct cycle_bore *bores, double M[2]);

#endif
