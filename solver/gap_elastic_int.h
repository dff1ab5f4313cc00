/*
 * gap_elastic_int.h: what gap_elastic.c (the handle, the film callback,
 * the fixed point and the order of a solve) and gap_elastic_newton.c (the
 * Newton-Krylov coupled solve) share. Private to those two files; the
 * interface is gap_elastic.h.
 */
#ifndef SWASHGAP_GAP_ELASTIC_INT_H
#define SWASHGAP_GAP_ELASTIC_INT_H

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_spgmr.h>

#include "gap_elastic.h"

/* Newton's workspace: SPGMR on vectors that wrap b and x, and the arrays
 * of a step (n values each, nf for the faces across). */
struct gap_elastic_newton {
    SUNContext ctx;
    SUNLinearSolver ls;
    N_Vector vb, vx;
    double *b, *x;         /* n: right-hand side F, step dw */
    double *wt, *h, *g;    /* n: w + w_add, h_rigid + wt, K p */
    double *w_try;         /* n: the trial deflection */
    double *v_w;           /* n: a direction, 0 on the contact set */
    double *v_e, *v_n;     /* n, nf: a direction at the faces */
    double *dh_e, *dh_n;   /* n, nf: what the film's heights do */
    double *dp, *dq;       /* n: the film's response, that of the load */
    struct gap_elastic *e; /* for the product */
    double shift;          /* the product is ((1 + shift) I - K S dp/dh) */
    double *y_unit;        /* n_dof n: the bending of each unit response */
    double *dxr;           /* n + 1: a response in the reduced pressure */
    /* where Newton last stalled: the change, the film's range (m), its
     * cells below the floor and its peak pressure (Pa) and cell */
    double stall_m, stall_lo, stall_hi, stall_p;
    int stall_floored, stall_cell;
};

/* Newton's workspace for e (its film's sizes); NULL if out of memory.
 * Destroy accepts NULL. */
struct gap_elastic_newton *gap_elastic__newton_create(struct gap_elastic *e);
void gap_elastic__newton_destroy(struct gap_elastic_newton *nk);

/* deflection_couple()'s film callback (ctx: the gap_elastic): the film
 * at the rigid heights plus w, solved; the load p (and the pocket's in
 * p_extra). Newton's residual calls it too. */
int gap_elastic__film_cb(void *ctx, const double *h, const double *w, double *p,
                         double *p_extra, char *msg, size_t cap);

/* Newton's coupled solve from e->w with the contact (gap_contact.h): 0,
 * or SOLVER_ENOCONV where it stalls (the stall in e->nk) or runs out of
 * film solves, the reason in msg. */
int gap_elastic__newton_solve(struct gap_elastic *e, char *msg, size_t cap);

/* The coupled unit responses of the last film solve (f->p_unit and its
 * lumped node's corrected in place): one Krylov solve a degree of
 * freedom. */
int gap_elastic__unit_responses(struct gap_elastic *e, char *msg, size_t cap);

/* Moves e->w by the bending the last unit responses predict for the
 * squeeze velocities dq; returns 1 if it moved. */
int gap_elastic__predict(struct gap_elastic *e, const double *dq);

#endif
