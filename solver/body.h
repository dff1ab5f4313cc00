/*
 * body.h: one interface for the three bodies that float on a film.
 *
 * A piston in its bore, a slipper on the swash plate and the cylinder
 * block on the valve plate are alike to everything above their gaps: each
 * has a few degrees of freedom across its film (the piston's eccentricities
 * e1..e4, the slipper's and the block's film heights h1..h3), a state that
 * fixes the film (those positions, their velocities, the sliding speeds,
 * the boundary pressures), a solve of the film at that state, and a result
 * whose film + contact force and moments along the same degrees of freedom
 * the force balance needs (motion.h). The motion solver, the cycle driver
 * and the `gap` analysis loop over struct body instead of holding an
 * adapter for each kind; what is particular to a kind (its geometry, state
 * and result structs, its JSON keys, its external loads) stays with the
 * kind's own gap (piston_gap.h, slipper_gap.h, block_gap.h) and with the
 * cycle's loads (cycle_loads.c).
 *
 * Force components, in the order of the degrees of freedom:
 *   piston  (F_x, F_y, M_x, M_y) about section A, eq. 11-14
 *   slipper (F_z, M_x, M_y) about the slipper centre on its face
 *   block   (F_z, M_x, M_y) about the block axis on its running face
 * Who owns what: a body owns its gap (and so the gap's film); state and
 * result are plain members the caller reads and writes. Not thread-safe
 * on one body; two bodies never share anything.
 */
#ifndef SWASHGAP_BODY_H
#define SWASHGAP_BODY_H

#include "block_gap.h"
#include "piston_gap.h"
#include "slipper_gap.h"

#define BODY_MAX_DOF 4

enum body_kind { BODY_PISTON, BODY_SLIPPER, BODY_BLOCK, BODY_KINDS };

union body_geometry {
    struct piston_geometry piston;
    struct slipper_geometry slipper;
    struct block_geometry block;
};

union body_state {
    struct piston_state piston;
    struct slipper_state slipper;
    struct block_state block;
};

union body_result {
    struct piston_result piston;
    struct slipper_result slipper;
    struct block_result block;
};

struct body_ops;

struct body {
    enum body_kind kind;
    const struct body_ops *ops;
    int n_dof;
    /* the scale of each force component in the balance: 1 for a force,
     * the body's length (bushing, outer radius) for a moment */
    double unit[BODY_MAX_DOF];
    void *gap;
    union body_state st;
    union body_result res; /* of the last successful solve */
    int solved;            /* res holds a solve */
    long film_solves;      /* film solves of the successful coupled
                              solves (elastic faces; 0 for rigid) */
};

/* "piston", "slipper" or "block" ("" for anything else). */
const char *body_kind_name(int kind);

/* Degrees of freedom of a kind: 4 for the piston, 3 otherwise. */
int body_kind_dof(enum body_kind kind);

/* Creates a body of the kind on an ni x nj grid of its gap. Returns NULL
 * for a geometry the gap refuses or when out of memory. The state starts
 * zeroed: the caller fills it before the first solve. */
struct body *body_create(enum body_kind kind, const union body_geometry *geo,
                         int ni, int nj);

/* Frees the body and its gap; accepts NULL. */
void body_destroy(struct body *b);

/* The positions (n_dof values: e_m or h_m) and their velocities (de_m_s
 * or dh_m_s) inside b->st. */
double *body_position(struct body *b);
double *body_velocity(struct body *b);

/* Solves the gap at b->st; on success fills b->res and sets b->solved
 * (a failure leaves both as they were). Returns 0 or the gap's SOLVER_E
 * code, its reason in body_errmsg(). */
int body_solve(struct body *b, const struct fluid *fl,
               const struct film_options *o);

/* body_solve() without the film's unit squeeze responses, for a solve
 * that confirms a point predicted from the last solve (motion.h): the
 * force is this solve's, the Jacobian stays the last solve's, which is
 * the prediction's (exact for a rigid film whose cavitation state holds),
 * and the film has no base for film_predict() after it. With elastic
 * faces the unit responses are most of a coupled solve's cost. */
int body_confirm(struct body *b, const struct fluid *fl,
                 const struct film_options *o);

/* The film + contact force of the last solve (n_dof components) and its
 * Jacobian d(force)/d(velocity), row-major n_dof x n_dof. */
void body_force(const struct body *b, double *force, double *jac);

/* The force of a pressure field over the film (a lumped pocket at
 * p_lump); a field of unit responses gives a Jacobian column. */
void body_integrate(const struct body *b, const double *p, double p_lump,
                    double *out);

/* The contact force of the last solve (it depends on position only). */
void body_contact(const struct body *b, double *fc);

/* The film of the gap (borrowed): its fields after the last solve. */
const struct film *body_film(const struct body *b);
struct film *body_film_mut(struct body *b);

/* What every gap reports alike, from the last solve (in b->res). */
const struct gap_summary *body_summary(const struct body *b);

/* The gap's reason for its last failure ("" after a success). */
const char *body_errmsg(const struct body *b);

struct gap_elastic_options;

/* Makes the faces of the body's gap elastic (gap_elastic.h; the slipper's
 * and the block's: see slipper_gap_set_elastic(), block_gap_set_elastic())
 * or, o NULL, rigid. The film's unit squeeze responses, and so the
 * Jacobian of body_force(), are then those at the fixed deflection of
 * the last solve (motion.h says what that does to the balance). Returns
 * 0, SOLVER_EINVAL (a piston: its bore and piston stay rigid; or the
 * gap's reason in body_errmsg()) or SOLVER_ENOMEM. */
int body_set_elastic(struct body *b, const struct gap_elastic_options *o);

/* The gap's elastic faces (gap_elastic.h: its deflection handle, for a
 * matrix file of them); NULL for rigid faces or a kind without them. */
struct gap_elastic *body_elastic(struct body *b);

/* The deflection of the faces in the film of the last solve (n values at
 * the cell centres, m); NULL for rigid faces. */
const double *body_deflection(const struct body *b);

#endif
