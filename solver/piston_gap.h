/*
 * piston_gap.h: the gap between a piston and its bore (paper sec. 3, 5).
 *
 * Geometry: a piston of diameter d in a bushing of length l_F with radial
 * clearance c. Coordinates (paper Fig. 3, 8): z along the bore from the
 * displacement-chamber end of the bushing (section A, z = 0) to the case
 * end (section B, z = l_F); phi around, measured from the piston's x_K axis
 * towards y_K. The piston axis sits at (e1, e2) in section A and (e3, e4)
 * in section B, so
 *   h(phi, z) = c - e_x(z) cos(phi) - e_y(z) sin(phi),
 *   e_x = e1 + (e3 - e1) z/l_F,  e_y = e2 + (e4 - e2) z/l_F,
 * and the squeeze follows paper eq. 26. The film is the unwrapped grid of
 * grid.h: ni cells around, nj along; chamber pressure at z = 0, case
 * pressure at z = l_F. The bore is wall A (at rest), the piston wall B
 * (axial velocity v, spin omega).
 * Results (on the piston): fluid force and moments about section A (paper
 * eq. 11-14), viscous friction (eq. 15, 16), flows across both ends
 * (eq. 17), and d(F_x, F_y, M_x, M_y)/d(de1..de4) from the unit responses.
 */
#ifndef SWASHGAP_PISTON_GAP_H
#define SWASHGAP_PISTON_GAP_H

#include "gap.h"

/* Default grid (around x across), from the grid study of
 * docs/verification.md: at the reference state its force, moments and leakage
 * within 0.6 % of a grid 16 times finer. */
#define PISTON_GAP_DEFAULT_NI 32
#define PISTON_GAP_DEFAULT_NJ 16

struct piston_geometry {
    double diameter_m;       /* d_K */
    double clearance_m;      /* radial clearance c */
    double bushing_length_m; /* l_F, the length of the film */
};

struct piston_state {
    double e_m[4];      /* e1, e2 (section A), e3, e4 (section B) */
    double de_m_s[4];   /* their velocities */
    double v_axial_m_s; /* piston velocity along +z (towards the
                           case) relative to the bore */
    double omega_rad_s; /* piston spin relative to the bore */
    double p_chamber_Pa, p_case_Pa;
    double T_chamber_C, T_case_C; /* temperature of what flows in */
};

struct piston_result {
    double F_x_N, F_y_N;     /* fluid force on the piston, eq. 11, 12 */
    double M_x_Nm, M_y_Nm;   /* its moments about section A, eq. 13, 14 */
    double jac[4][4];        /* d(F_x, F_y, M_x, M_y) / d(de1..de4),
                                N s/m and N s */
    double Q_chamber_m3_s;   /* from the chamber into the gap (z = 0) */
    double Q_case_m3_s;      /* from the gap into the case, Q_SK */
    double F_T_axial_N;      /* viscous force on the piston along +z */
    double F_T_circ_N;       /* along +phi at the surface, eq. 15, 16 */
    double M_T_Nm;           /* friction torque about the piston axis */
    double Fc_x_N, Fc_y_N;   /* contact force on the piston (paper Fig. 10) */
    double Mc_x_Nm, Mc_y_Nm; /* and its moments about section A */
    struct gap_summary s;
};

/* Creates the gap with ni x nj cells (around x along). Returns NULL if
 * the geometry is not positive or out of memory. */
struct piston_gap *piston_gap_create(const struct piston_geometry *geo, int ni,
                                     int nj);

/* Frees the gap; accepts NULL. */
void piston_gap_destroy(struct piston_gap *g);

/* Solves the film at state st and fills res. Returns 0 or a SOLVER_E
 * code with the reason in piston_gap_errmsg(g). Not thread-safe on one
 * handle; independent handles are. */
int piston_gap_solve(struct piston_gap *g, const struct piston_state *st,
                     const struct fluid *fl, const struct film_options *o,
                     struct piston_result *res);

/* The film with the fields of the last solve (borrowed). */
const struct film *piston_gap_film(const struct piston_gap *g);

/* The film of the last solve, for film_predict() (borrowed, mutable). */
struct film *piston_gap_film_mut(struct piston_gap *g);

/* Force and moments (F_x, F_y, M_x, M_y) on the piston of the pressure
 * field p (eq. 11-14); a field of unit responses gives a Jacobian
 * column. */
void piston_gap_integrate(const struct piston_gap *g, const double *p,
                          double out[4]);

/* The reason of the last failure ("" after a success). */
const char *piston_gap_errmsg(const struct piston_gap *g);

#endif
