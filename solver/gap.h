/*
 * gap.h: what every gap reports besides its own forces.
 *
 * The piston, slipper and block gaps (piston_gap.h, slipper_gap.h,
 * block_gap.h) each solve one film and fill a struct gap_summary with the
 * quantities a designer compares between gaps; their own result structs
 * add the forces, moments and flows particular to each.
 */
#ifndef SWASHGAP_GAP_H
#define SWASHGAP_GAP_H

#include "film.h"

struct gap_summary {
    double power_loss_W;     /* viscous dissipation in the film (W) */
    double friction_power_W; /* shear power of the moving walls */
    double flow_power_W;     /* pressure work of the flows through the
                                boundaries: sum p Q (leakage loss) */
    double squeeze_power_W;  /* work of the approaching walls, -sum p dh/dt A */
    double h_min_m, h_max_m; /* film height, before the contact floor */
    double contact_depth_m;  /* deepest overlap below h_floor (0: none);
                                elastic faces in contact: the deepest
                                overlap of the rigid faces on the
                                contact set, which the faces bend open */
    double contact_area_m2;  /* area held at h_floor (elastic faces in
                                contact: the contact set's) */
    double p_max_Pa;
    double T_max_C, T_mean_C; /* film temperature (inflow value if
                                 isothermal) */
    double mu_min_Pa_s, mu_max_Pa_s;
    struct film_report rep; /* iterations, balances */
    /* the elastic faces (gap_elastic.h), zero for rigid ones: film
     * solves of the coupled solve, its last change max |K p - w| (m),
     * the deflection's range (m) */
    int deflection_iterations;
    double deflection_change_m;
    double w_min_m, w_max_m;
    /* and their solid contact (gap_contact.h): the cells in contact, and
     * how many entered or left the set in the solve */
    int contact_cells, contact_changes;
};

/* Fills s from f after a film_solve(). h_geom (n values) is the film
 * height before the contact floor was applied; friction_power_W is the
 * power the moving walls put into the film, which only the gap can
 * compute from its wall velocities. Balance of the terms:
 *   power_loss = friction_power + flow_power + squeeze_power
 * up to the discretisation error (exact in the continuum). */
void gap_summarize(const struct film *f, const double *h_geom,
                   const struct film_options *o, double friction_power_W,
                   struct gap_summary *s);

/* Holds the film's heights at the centres and at every face at h_floor_m
 * at least (the contact floor, paper sec. 5); a gap writes them before
 * the floor and calls this, or gap_elastic_solve(), before film_solve(). */
void gap_floor_heights(struct film *f, double h_floor_m);

/* Contact pressure of cell c (Pa): where the parts overlap below the
 * floor, the overlap times o->contact_stiffness_Pa_m (paper sec. 5: the
 * deformation and Young's modulus give the contact force). */
double gap_contact_pressure(const double *h_geom, int c,
                            const struct film_options *o);

/* The plane h = a + b x + c y through three points on the circle of
 * radius R at 90, 210 and 330 degrees with heights h[3] (gap_plane()),
 * its height at (x, y) (gap_plane_at(), inline: a film's every cell and
 * face asks it at every solve), and dh/dh_k at (x, y) in dhk[3]. Used by
 * the slipper and the block. */
struct gap_plane {
    double a, b, c;
};
struct gap_plane gap_plane(const double h[3], double R);
static inline double gap_plane_at(const struct gap_plane *p, double x, double y)
{
    return p->a + p->b * x + p->c * y;
}
void gap_plane_unit(double R, double x, double y, double dhk[3]);

#endif
