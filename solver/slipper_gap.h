/*
 * slipper_gap.h: the gap between a slipper and the swash plate (paper
 * sec. 6.2, Fig. 16).
 *
 * Geometry: a hydrostatic pocket of radius R_i, fed from the displacement
 * chamber through the capillary orifice in piston and slipper (diameter
 * d_c, length l_c, laminar: R_c = 128 mu l_c / (pi d_c^4)), and a flat
 * sealing land out to R_o, vented to the case. Slipper axes: x_G, y_G in
 * the plane of the plate, z_G from the plate to the slipper. The slipper
 * face is a plane over the plate, given by the film heights h1, h2, h3 at
 * points g1, g2, g3 on the circle of radius R_o at 90, 210 and 330 degrees
 * from x_G. Polar grid: ni cells around, nj across the land; the pocket
 * is one lumped node whose pressure is solved with the film.
 * The slipper is wall B (at rest in its own axes); the plate is wall A,
 * moving at -u - omega x r under it when the slipper slides at u and
 * spins at omega over the plate.
 * Results (on the slipper): the force normal to the plate, pocket
 * included, and its moments about the slipper centre; pocket pressure;
 * flows through the orifice and out to the case; friction force and torque;
 * d(F_z, M_x, M_y) / d(dh1..dh3).
 */
#ifndef SWASHGAP_SLIPPER_GAP_H
#define SWASHGAP_SLIPPER_GAP_H

#include "gap.h"

/* Default grid (around x across), from the grid study of
 * docs/verification.md: at the reference state its force, moments and leakage
 * within 0.6 % of a grid 16 times finer. */
#define SLIPPER_GAP_DEFAULT_NI 32
#define SLIPPER_GAP_DEFAULT_NJ 16

struct slipper_geometry {
    double pocket_radius_m;    /* R_i */
    double outer_radius_m;     /* R_o */
    double orifice_diameter_m; /* d_c */
    double orifice_length_m;   /* l_c */
};

struct slipper_state {
    double h_m[3];      /* film heights at g1, g2, g3 */
    double dh_m_s[3];   /* their velocities */
    double u_m_s[2];    /* slipper velocity over the plate, x_G, y_G */
    double omega_rad_s; /* slipper spin relative to the plate */
    double p_chamber_Pa, p_case_Pa;
    double T_chamber_C, T_case_C;
};

struct slipper_result {
    double F_z_N;          /* fluid force pushing the slipper off */
    double M_x_Nm, M_y_Nm; /* its moments about the slipper centre */
    double jac[3][3];      /* d(F_z, M_x, M_y) / d(dh1..dh3) */
    double p_pocket_Pa;
    double Q_orifice_m3_s;           /* chamber to pocket */
    double Q_case_m3_s;              /* land to case, Q_SG */
    double F_T_x_N, F_T_y_N;         /* viscous force on the slipper */
    double M_T_Nm;                   /* viscous torque about the slipper axis */
    double Fc_z_N, Mc_x_Nm, Mc_y_Nm; /* contact force and moments */
    struct gap_summary s;
};

struct slipper_gap *slipper_gap_create(const struct slipper_geometry *geo,
                                       int ni, int nj);
void slipper_gap_destroy(struct slipper_gap *g);

struct gap_elastic_options;

/* Makes the slipper face and the swash plate elastic (gap_elastic.h):
 * o->part is the slipper, o->counter the plate; the land's film pressure
 * loads both, and so does the pocket's, as a uniform load on the disc
 * r < R_i (an extra load of the half-space; a finite-element matrix of
 * the slipper and the plate carries it as its one extra load's column,
 * deflection.h, and is refused without it). The influence matrix is
 * built here, once. o NULL makes the faces rigid again. Returns 0,
 * SOLVER_EINVAL with the reason in slipper_gap_errmsg() or SOLVER_ENOMEM; on
 * failure the faces stay as they were. */
int slipper_gap_set_elastic(struct slipper_gap *g,
                            const struct gap_elastic_options *o);

/* The deflection w (m, n values at the cell centres, in the film's h)
 * of the last solve; NULL for rigid faces. */
const double *slipper_gap_deflection(const struct slipper_gap *g);

/* The gap's elastic faces (for gap_elastic_set_added(), the seam for a
 * thermal deflection); NULL for rigid faces. */
struct gap_elastic *slipper_gap_elastic(struct slipper_gap *g);

/* As piston_gap_solve(). */
int slipper_gap_solve(struct slipper_gap *g, const struct slipper_state *st,
                      const struct fluid *fl, const struct film_options *o,
                      struct slipper_result *res);
const struct film *slipper_gap_film(const struct slipper_gap *g);
struct film *slipper_gap_film_mut(struct slipper_gap *g);

/* Force and moments (F_z, M_x, M_y) on the slipper of the pressure field
 * p over the land and p_pocket over the pocket; unit responses give a
 * Jacobian column. */
void slipper_gap_integrate(const struct slipper_gap *g, const double *p,
                           double p_pocket, double out[3]);
const char *slipper_gap_errmsg(const struct slipper_gap *g);

#endif
