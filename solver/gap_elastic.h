/*
 * gap_elastic.h: the elastic deformation of the faces of a plane gap (the
 * slipper on the swash plate, the cylinder block on the valve plate): one
 * deflection handle (deflection.h) on the gap's own film grid, built once,
 * and the gap's film solve coupled to it (elastohydrodynamics, issue 13).
 *
 * The film is h = h_rigid + w at the cell centres and h_rigid + w
 * interpolated to the faces (deflection_faces()), each held at the
 * contact floor; w = K (s (p - p_case)) [+ the slipper's pocket as an
 * annulus load], solved by deflection_couple() to its tolerance, warm
 * started from the gap's last converged w. s is the share of the film
 * pressure that loads a face pair, per cell, from which faces exist
 * there (the gap decides, see gap_elastic_set_share()): with both faces
 * half-spaces of compliance c = (1 - nu^2)/E,
 *   w = K_1 (p on face 1) + K_2 (p on face 2),  K_k = c_k / pi int 1/r,
 * and K built with the composite modulus 1/E' = c_1 + c_2, so a cell that
 * loads only face k has s = c_k / (c_1 + c_2) and a film cell s = 1. A
 * finite-element matrix is the engineer's model of both parts under the
 * pressure of every cell: its shares are all 1.
 * The squeeze term of the film is that of the rigid motion: the faces are
 * quasi-static (dw/dt is not in the Reynolds equation), so the unit
 * squeeze responses of the last film solve are those at fixed w.
 * Who owns what: the handle owns its deflection and its arrays; the film
 * and the gap's h_geom are the gap's, borrowed for the handle's life.
 * Not thread-safe on one handle; handles never share anything.
 */
#ifndef SWASHGAP_GAP_ELASTIC_H
#define SWASHGAP_GAP_ELASTIC_H

#include <stddef.h>

#include "deflection.h"
#include "film.h"
#include "gap.h"
#include "gap_contact.h"

/* Which faces a cell's pressure loads (gap_elastic_set_share()). */
#define GAP_ELASTIC_PART    1 /* the floating part: slipper, block */
#define GAP_ELASTIC_COUNTER 2 /* the swash plate, the valve plate */

struct gap_elastic_options {
    struct deflection_body part;    /* slipper or block face */
    struct deflection_body counter; /* swash plate or valve plate */
    const void *matrix;             /* a finite-element matrix file
                                       (deflection.h), borrowed for the
                                       call; NULL: the half-space */
    size_t matrix_bytes;
    struct deflection_coupling coupling; /* p_ref is set at each solve */
    int fixed_point;      /* 1: the relaxed fixed point (deflection_couple())
                             instead of Newton */
    double weak_coupling; /* the unit responses' coupled correction
                             below which it is measured only every
                             GAP_ELASTIC_WEAK_REFRESH solves (0: every
                             solve; default GAP_ELASTIC_WEAK) */
};

/* The coupling's tolerance in a gap: 1e-9 m, 1e-3 of a 1 um film (the
 * block's), where a film solve's own tolerance moves the pressure by
 * 1e-4..1e-6; the solves allowed: the safeguarded fixed point of a
 * steel block at 3 um needs about 65, the reference's bronze-faced block
 * at 2..3 um (api/examples/gap-block.json) 339. */
#define GAP_ELASTIC_TOL_M    1e-9
#define GAP_ELASTIC_MAX_ITER 400

/* Newton's safeguards: the Krylov solve of a step to GAP_ELASTIC_ETA of
 * the change it removes, in at most GAP_ELASTIC_KRYLOV_MAX iterations; a
 * step halved at most GAP_ELASTIC_HALVINGS times until the change
 * decreases, then the shifted steps ((1 + s) I - K dp/dh) dw = F,
 * s = GAP_ELASTIC_MIN_SHIFT up to GAP_ELASTIC_MAX_SHIFT by tens. A halving
 * costs one film solve; a shifted step a new Krylov solve, 20-45 products
 * of a film response each, which is what a coupled solve's time goes to.
 * So the halvings go on to 1/1024 of the step: on the reference pump's
 * elastic block (short grids) 8 % of the steps need 2 to 10 halvings,
 * and with 3 the shifted solves were 42 % of the Krylov iterations. */
#define GAP_ELASTIC_ETA        1e-3
#define GAP_ELASTIC_KRYLOV_MAX 60
#define GAP_ELASTIC_HALVINGS   10
#define GAP_ELASTIC_MIN_SHIFT  1e-2
#define GAP_ELASTIC_MAX_SHIFT  1e2
/* Plain fixed-point steps w += K p - w come first, while each cuts the
 * change to this fraction; where the first does not (a coupling too
 * strong for them: a steel block's), the next GAP_ELASTIC_FP_SKIP solves
 * start with Newton (the step's film solve, and the one that restored the
 * start, saved: the reference's block 19,617 film solves -> 13,521). */
#define GAP_ELASTIC_FP_RATIO 0.25
#define GAP_ELASTIC_FP_SKIP  64

/* The coupled correction of the unit squeeze responses (the faces' bending
 * under a squeeze) is most of a coupled solve's cost. Where it changes them
 * by less than GAP_ELASTIC_WEAK (relative L2, the largest over the dofs) it
 * is measured again only every GAP_ELASTIC_WEAK_REFRESH solves, and the
 * solves between keep the rigid faces' responses: the body's Newton then
 * has a Jacobian within 5 % of the coupled one (its contraction a step
 * at least 20, against the quadratic one; the balance is still that of
 * coupled solves), and film_predict() predicts within 5 % of the change,
 * which the motion solver confirms by a real solve. */
#define GAP_ELASTIC_WEAK         0.05
#define GAP_ELASTIC_WEAK_REFRESH 8

/* Defaults: steel on steel (2.1e11 Pa, 0.3), the half-space, Newton,
 * GAP_ELASTIC_WEAK, and
 * deflection_coupling_default() with GAP_ELASTIC_TOL_M and
 * GAP_ELASTIC_MAX_ITER (the fixed point's relaxation and Anderson depth;
 * each of its solves starts at twice the relaxation the last one ended
 * with, at most the options'). */
void gap_elastic_options_default(struct gap_elastic_options *o);

struct gap_elastic {
    struct deflection *d;
    struct film *f; /* borrowed: the gap's film */
    double *h_geom; /* borrowed: the gap's n heights before the floor */
    double c_part, c_counter;      /* compliances (1 - nu^2)/E (1/Pa) */
    int matrix;                    /* a finite-element matrix */
    int pocket;                    /* the pocket's extra load, -1: none */
    struct deflection_coupling co; /* relax: where the next solve starts */
    double relax0;                 /* the options' relaxation */
    double *h_rigid, *h_e_rigid, *h_n_rigid; /* n, n, nf: the rigid film */
    double *w;      /* n: the deflection of the last solve (m) */
    double *w_good; /* n: that of the last converged solve */
    int have_good;
    double dq_good[FILM_MAX_DOF]; /* its squeeze velocities */
    /* the unit responses' coupled correction: its relative size when last
     * measured (INFINITY: not yet), the solves since, how often measured */
    double weak, unit_ratio;
    int unit_since;
    long unit_exact;
    double *share;     /* n: the load's share of each cell's pressure */
    double *p_load;    /* n: the pressure that loads the faces */
    double *w_e, *w_n; /* n, nf: w at the faces */
    double *w_add;     /* n: the added deflection, NULL: none */
    /* the solve in progress, for the film callback */
    const struct fluid *fl;
    const struct film_options *fo;
    struct film_options fo_film; /* fo without the unit responses: those of
                                    the last film solve are made after it */
    struct deflection_coupling_report rep; /* of the last solve */
    int newton_steps, linear_iterations;   /* of the last solve (Newton) */
    long fallbacks; /* Newton's stalls the fixed point took over, all
                       solves */
    int fixed_point;
    int fp_skip; /* solves left that skip the fixed-point steps */
    struct gap_elastic_newton *nk; /* Newton's Krylov solver, NULL: none */
    struct gap_contact ct;         /* the faces' solid contact */
};

/* Creates the handle on the film f (borrowed) of a gap whose heights
 * before the floor are h_geom (n, borrowed), builds the half-space matrix
 * of the two bodies (or loads o->matrix) and, if pocket_radius_m > 0,
 * the pocket's annulus 0..pocket_radius_m as an extra load (a matrix
 * file brings it as its column: one extra load with a pocket, none
 * without). Every share starts at 1. Returns 0 with *out, SOLVER_EINVAL
 * (a modulus or ratio out of range, two rigid bodies, a matrix that is
 * not the grid's or whose extra loads are not the gap's) with the reason
 * in msg, or SOLVER_ENOMEM. */
int gap_elastic_create(struct gap_elastic **out, struct film *f, double *h_geom,
                       const struct gap_elastic_options *o,
                       double pocket_radius_m, char *msg, size_t cap);

/* Frees the handle; accepts NULL. */
void gap_elastic_destroy(struct gap_elastic *e);

/* The contact pressure (Pa) of cell c after the last solve, what the gap
 * reports to the body's balance: Newton's contact pressure p_c
 * (gap_contact.h), or where the fixed point solved the coupling (its
 * option, or its fallback: it knows no contact) the rigid model's penalty
 * on the overlap below the floor (gap_contact_pressure(), h_geom the
 * gap's heights h_rigid + w). e NULL (rigid faces): the penalty. */
double gap_elastic_contact_pressure(const struct gap_elastic *e,
                                    const double *h_geom, int c,
                                    const struct film_options *o);

/* Writes what the last solve did into a gap's summary (gap_summarize()'s,
 * after it): the coupling's film solves, its last change, the
 * deflection's range, and where Newton solved the contact the contact's
 * cells, changes, area and depth. */
void gap_elastic_summarize(const struct gap_elastic *e,
                           const struct film_options *o, struct gap_summary *s);

/* Sets the share of cell c's pressure in the load from the faces that
 * exist there (GAP_ELASTIC_PART | GAP_ELASTIC_COUNTER; 0: none). A
 * finite-element matrix keeps 1 everywhere. */
void gap_elastic_set_share(struct gap_elastic *e, int c, int faces);

/* The seam for a thermal deflection: a second deflection (m, n values at
 * the cell centres, copied) that every later solve adds to the film as
 * given, h = h_rigid + w + w_add (deflection_couple()); NULL removes it.
 * The deflection the gap reports stays w, the elastic one. Returns 0 or
 * SOLVER_ENOMEM (the handle unchanged). */
int gap_elastic_set_added(struct gap_elastic *e, const double *w_add_m);

/* Solves the film coupled to the deflection: the film's h, h_e and h_n
 * hold the rigid heights before the floor on entry (the gap's set_film);
 * by Newton's method on F(w) = K p(h_rigid + w) - w (the default): each
 * step solves (I - K dp/dh) dw = F by GMRES (SUNDIALS' SPGMR, matrix-
 * free: dp/dh v is film_height_response(), one back-substitution on the
 * film's factorisation, and K v one product), from the last converged w,
 * the step shortened so that no film closes by more than half and halved
 * until max |F| decreases; or by the relaxed fixed point (options'
 * fixed_point). Converged when max |F| <= the coupling's tol_m, within
 * its max_iter film solves (every trial counts). dq (the film's n_dof
 * squeeze velocities, or NULL) moves the starting w by the bending per
 * unit squeeze of the last solve's unit responses times the change of dq
 * from the last converged solve's: a body's balance solves its film at
 * one position for several squeeze velocities. Where the coupling fails
 * from that start it is solved once more from the last converged w.
 * Newton solves the faces' contact with it (gap_contact.h): F(w, p_c) =
 * K (s (p - p_ref) + p_c) - w, the contact set updated after each
 * accepted step, w held at the floor on it; the fixed point (its option,
 * or its fallback where Newton stalls with no cell in contact) keeps the
 * film's floor alone. The unit squeeze responses on the contact set add
 * the contact pressure's change at the fixed set to the film's (p_unit),
 * so that the gap's force Jacobian is that of film and contact together.
 * On success the film holds the solve at h_rigid + w (floored at
 * fo->h_floor_m), h_geom = h_rigid + w at the centres, e->w the
 * deflection, e->ct the contact and e->rep what the coupling did.
 * p_ref_Pa is the pressure all round the parts (the case's). Returns 0 or
 * the coupled solve's code with its reason in msg; after a failure w and
 * the contact are back at the last converged ones. */
int gap_elastic_solve(struct gap_elastic *e, const struct fluid *fl,
                      const struct film_options *fo, double p_ref_Pa,
                      const double *dq, char *msg, size_t cap);

#endif
