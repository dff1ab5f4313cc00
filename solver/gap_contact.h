/*
 * gap_contact.h: the solid contact of a plane gap's elastic faces, solved
 * inside the coupled film solve (gap_elastic.h) as the complementarity it
 * is (issue 13).
 *
 * On every film cell c (a cell of no region: both faces exist there)
 *   g_c = h_rigid_c + w_c + w_add_c - h_floor >= 0,  p_c >= 0,  p_c g_c = 0,
 *   w = K (s (p_film - p_ref) + p_c)  [+ the pocket's load],
 * the contact pressure p_c (Pa) loading both faces, by the gap's influence
 * matrix K (the half-space's or a finite-element one, as the film's load).
 * The contact set A holds the cells in contact: there g_c = 0 (w_c is
 * held, gap_contact_hold()) and p_c is the unknown; elsewhere p_c = 0 and
 * w_c is. Newton's unknown on a cell of A is x_c = (p_c - p_c') / kappa
 * with p_c' the trial's contact pressure (gap_contact_trial()), kappa =
 * 1 / mean diag K, so that its column of the coupled Jacobian, kappa K, has
 * a unit diagonal like the deflection's. The set is updated after each
 * accepted Newton step (gap_contact_update(), a semi-smooth Newton / primal-
 * dual active set): a cell leaves when its p_c < 0, enters when its
 * g_c < -tol_m (the coupling's tolerance). Converged is the coupled
 * residual within tol_m on a set that the update leaves as it is; then
 * p_c >= 0, p_c g_c = 0 exactly and g_c >= -tol_m.
 * Who owns what: the struct owns its arrays; it lives in struct
 * gap_elastic. Not thread-safe on one struct.
 */
#ifndef SWASHGAP_GAP_CONTACT_H
#define SWASHGAP_GAP_CONTACT_H

#include "deflection.h"

struct gap_contact {
    int n;                       /* cells */
    double kappa_Pa_m;           /* the unknown's scale: 1 / mean diag K */
    double *p_Pa;                /* n: the contact pressure of the solve (Pa) */
    double *p_try;               /* n: that of a trial */
    double *p_good;              /* n: that of the last converged solve */
    unsigned char *on, *on_good; /* n: the contact set, and the converged */
    unsigned char *on_try;       /* n: that of a trial */
    int cells;                   /* cells in the set */
    int changes; /* cells that entered or left it in the last solve */
    int solved;  /* the last solve's contact is p_Pa (Newton's); 0: the
                    fixed point's film floor, with no contact pressure */
};

/* Allocates the arrays for n cells, all out of contact, and sets the scale
 * from d's matrix. Returns 0 or SOLVER_ENOMEM (free with gap_contact_free()
 * either way). */
int gap_contact_init(struct gap_contact *ct, int n, const struct deflection *d);

/* Frees the arrays; accepts a struct that gap_contact_init() failed. */
void gap_contact_free(struct gap_contact *ct);

/* The deflection that holds cell c at the floor, h_floor - h_rigid_c -
 * w_add_c (w_add may be NULL): where the rigid faces overlap the floor,
 * how far the elastic ones are bent open there. */
static inline double gap_contact_held(const double *h_rigid,
                                      const double *w_add, double h_floor_m,
                                      int c)
{
    return h_floor_m - h_rigid[c] - (w_add ? w_add[c] : 0.0);
}

/* Holds w on the contact set at the floor: w_c = gap_contact_held(). */
void gap_contact_hold(const struct gap_contact *ct, const double *h_rigid,
                      const double *w_add, double h_floor_m, double *w);

/* The trial of Newton's step x (n) by lambda from w: off the set
 * w_try = w + lambda x, where that keeps g >= 0; a film cell (region 0)
 * whose trial would cross the floor enters the trial's set, held there
 * (w_try at the floor, p_try 0: a projected step); on the set w_try = w
 * and p_try = p_Pa - lambda kappa x. gap_contact_accept() takes it. */
void gap_contact_trial(struct gap_contact *ct, double lambda, const double *x,
                       const double *w, const double *h_rigid,
                       const double *w_add, const unsigned char *region,
                       double h_floor_m, double *w_try);

/* Takes the last trial's pressure and set. */
void gap_contact_accept(struct gap_contact *ct);

/* Updates the set at the deflection w (region: the film's, a cell of a
 * region never in contact): a cell of the set whose p_c < 0 leaves it
 * (p_c = 0, w_c stays), a film cell with g_c < -tol_m enters it (w_c
 * held, p_c = 0). Returns the cells that moved. */
int gap_contact_update(struct gap_contact *ct, const double *h_rigid,
                       const double *w_add, const unsigned char *region,
                       double h_floor_m, double tol_m, double *w);

/* Keeps the set and its pressure as the last converged (save) or goes
 * back to them (restore). */
void gap_contact_save(struct gap_contact *ct);
void gap_contact_restore(struct gap_contact *ct);

#endif
