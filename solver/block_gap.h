/*
 * block_gap.h: the gap between the cylinder block and the valve plate
 * (paper sec. 6.3, Fig. 20, 21).
 *
 * Geometry, in the valve plate's frame, angles in the direction of
 * rotation from the outer dead centre (phi = 0): the block's running face
 * carries the z kidney openings of its bores (angular width kidney_angle,
 * between radii R2 and R3), an inner sealing land R1..R2, an outer sealing
 * land R3..R4 and, optionally, a vented groove R4..R5 and an outer bearing
 * land R5..R6. The valve plate has a high-pressure and a low-pressure port
 * over the kidney radii, each an arc [start, end]. A cell of the film is
 *   a kidney (pressure of that bore) where a kidney opening lies over it,
 *   a port (port pressure) where the block's web lies over a port,
 *   the vent groove (case pressure), or film.
 * The block face is a plane over the valve plate given by the heights h1,
 * h2, h3 at points on radius R4 at 90, 210 and 330 degrees. Polar grid:
 * ni cells around, nj across split over the lands in proportion to their
 * widths (at least two cells each). The valve plate is wall A (at rest),
 * the block wall B (rotating at omega).
 * Results (on the block): the force pushing it off the plate and its
 * moments about the block axis (kidney openings excluded: their pressure
 * acts on the bore floors); flows to the case (Q_SB), out of each bore and
 * port; the viscous torque; d(F_z, M_x, M_y) / d(dh1..dh3).
 */
#ifndef SWASHGAP_BLOCK_GAP_H
#define SWASHGAP_BLOCK_GAP_H

#include "gap.h"

/* Default grid (around x across), from the grid study of
 * docs/verification.md: at the reference state its force, moments and leakage
 * within 0.4 % of a grid 16 times finer. */
#define BLOCK_GAP_DEFAULT_NI 96
#define BLOCK_GAP_DEFAULT_NJ 36

#define BLOCK_MAX_PISTONS 15

struct block_geometry {
    int pistons;           /* z */
    double r_seal_m[4];    /* R1 < R2 < R3 < R4 */
    double r_bearing_m[2]; /* R5 < R6 (vented bearing land), or 0, 0 */
    double kidney_angle_deg;
    double hp_port_deg[2]; /* [start, end] of the high-pressure port */
    double lp_port_deg[2];
};

struct block_state {
    double h_m[3], dh_m_s[3];
    double omega_rad_s; /* block speed relative to the valve plate */
    double phi_deg;     /* shaft angle: bore 0's kidney centre */
    double p_bore_Pa[BLOCK_MAX_PISTONS];
    double p_high_Pa, p_low_Pa, p_case_Pa;
    double T_bore_C[BLOCK_MAX_PISTONS];
    double T_high_C, T_low_C, T_case_C;
};

struct block_result {
    double F_z_N;          /* fluid force on the block, off the plate */
    double M_x_Nm, M_y_Nm; /* its moments about the block axis */
    double jac[3][3];      /* d(F_z, M_x, M_y) / d(dh1..dh3) */
    double Q_case_m3_s;    /* to the case: Q_SB */
    double Q_inner_m3_s, Q_outer_m3_s, Q_vent_m3_s, Q_bearing_m3_s;
    double Q_bore_m3_s[BLOCK_MAX_PISTONS]; /* out of each bore's kidney */
    double Q_high_m3_s, Q_low_m3_s;        /* out of each port */
    double M_T_Nm;                   /* viscous torque on the block, about its
                                        axis, positive against the rotation */
    double kidney_area_m2;           /* area of one kidney on this grid */
    double Fc_z_N, Mc_x_Nm, Mc_y_Nm; /* contact force and moments */
    struct gap_summary s;
};

struct block_gap *block_gap_create(const struct block_geometry *geo, int ni,
                                   int nj);
void block_gap_destroy(struct block_gap *g);

struct gap_elastic_options;

/* Makes the block's running face and the valve plate elastic
 * (gap_elastic.h): o->part is the block, o->counter the valve plate. A
 * film cell's pressure loads both faces, a port's only the block's web
 * over it, a kidney's only the plate (the block has its opening there);
 * a finite-element matrix (o->matrix) is the engineer's model of both
 * under every cell's pressure. The influence matrix is built or loaded
 * here, once. o NULL makes the faces rigid again. Returns 0,
 * SOLVER_EINVAL with the reason in block_gap_errmsg() (a matrix file
 * that is not this grid's: which field and both values) or
 * SOLVER_ENOMEM; on failure the faces stay as they were. */
int block_gap_set_elastic(struct block_gap *g,
                          const struct gap_elastic_options *o);

/* The deflection w (m, n values at the cell centres, in the film's h)
 * of the last solve; NULL for rigid faces. */
const double *block_gap_deflection(const struct block_gap *g);

/* The gap's elastic faces (for gap_elastic_set_added(), the seam for a
 * thermal deflection); NULL for rigid faces. */
struct gap_elastic *block_gap_elastic(struct block_gap *g);

/* As piston_gap_solve(). */
int block_gap_solve(struct block_gap *g, const struct block_state *st,
                    const struct fluid *fl, const struct film_options *o,
                    struct block_result *res);
const struct film *block_gap_film(const struct block_gap *g);
struct film *block_gap_film_mut(struct block_gap *g);

/* Force and moments (F_z, M_x, M_y) on the block of the pressure field p
 * over the face (fixed cells hold their region's pressure; kidney
 * openings are left out, slivers at kidney and port edges counted where
 * they belong). A field of unit responses gives a Jacobian column. */
void block_gap_integrate(const struct block_gap *g, const double *p,
                         double out[3]);
const char *block_gap_errmsg(const struct block_gap *g);

#endif
