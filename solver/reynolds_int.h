/*
 * reynolds_int.h: what reynolds.c (the solve) and reynolds_response.c (its
 * linear responses: to the squeeze velocities and to the film heights)
 * share. Private to those two files; the interface is reynolds.h.
 */
#ifndef SWASHGAP_REYNOLDS_INT_H
#define SWASHGAP_REYNOLDS_INT_H

#include "reynolds.h"

enum {
    DIR_E = GRID_E,
    DIR_W = GRID_W,
    DIR_N = GRID_N,
    DIR_S = GRID_S,
    NDIR = GRID_NDIR
};

/* What lies across one face of a film cell. */
enum nb_kind { NB_FILM, NB_FIXED, NB_BOUNDARY, NB_LUMP };

struct reynolds {
    int n, ni, nj, nu, n_dof, lumped;
    struct sparse *s;
    double *Ge, *Gn; /* conductance of east faces (n), faces across (nf) */
    double *Gn2;     /* nf: second coefficient of a three-point face */
    int *c2n;        /* nf: its second film cell, or -1 */
    double *Ce, *Cn; /* full-film Couette flow of the same faces */
    double *b;       /* nu * (1 + n_dof) right-hand sides */
    double *b_saved; /* the last main right-hand side, for benchmarks */
    double *peff;    /* n: pressure after cavitation, for post-processing */
    double dscale;   /* magnitude given to identity rows */
    /* Reduced pressure q = (1 - exp(-a p)) / a of the current solve (a =
     * alpha_p): the known values in q, the temperature part of the
     * viscosity, and the lumped node's linearisation point. */
    double a, qcav, qsouth, qnorth, qreg[FILM_MAX_REGIONS], qL0;
    double *muT; /* n: mu0 exp(-k_T (T - T0)) */
    /* what muT is of: the temperatures (n), the fluid's mu0, k_T and T0,
     * and whether it is of anything yet */
    double *muT_T, muT_of[3];
    int muT_valid;
    double *qeff; /* n: q after cavitation, for the flows */
    /* lumped: the column of the node in the inverse (A^-1 e_L) and the
     * change of the node's diagonal from its linearisation at qL0 to that
     * at the solution, for the unit responses (Sherman-Morrison) */
    double *zL, dL;
    double *x_last; /* nu: the last solve's solution, for the height
                       response */
    double *dx;     /* nu: work of the height response */
    /* The height response's rows, linear in the face heights at the last
     * solve: cell c's balance changes by sum_d hr_a[NDIR c + d] dh[face]
     * over its faces (E, W in h_e at c and hr_w[c]; N, S in h_n at c +
     * ni and c). Built by the first response after a solve (hr_valid). */
    double *hr_a;
    int *hr_w, hr_valid;
};

/* One face of film cell c seen from c: its conductance, its Couette flow
 * out of c, what lies across, and the pressure there if that is known
 * (both as pressure p_nb and as reduced pressure q_nb). */
struct face {
    double G, Cout;
    enum nb_kind kind;
    int nb;       /* the neighbour cell (NB_FILM, NB_FIXED) */
    double p_nb;  /* NB_FIXED, NB_BOUNDARY */
    double q_nb;  /* the same in q */
    double G2;    /* three-point face: coefficient of c2 (see three_point) */
    int c2, dir2; /* the second film cell, -1 if none; its direction */
};

/* dp/dq of the reduced pressure q (fluid.h) at alpha_p a. */
double reynolds__dp_dq(double a, double q);

/* The face of film cell c in direction dir, seen from c. */
void reynolds__face_of(const struct reynolds *r, const struct film *f, int c,
                       int dir, struct face *fa);

/* Net outflow of film cell c at the reduced pressure field x (the LCP's
 * w), its magnitude's scale in *scale. */
double reynolds__net_outflow(const struct reynolds *r, const struct film *f,
                             int c, const double *x, double *scale);

/* SOLVER_ENUMERIC (with the cell in f->errmsg) if any of x[0..nu) is not
 * finite, else 0. */
int reynolds__check_finite(struct film *f, const double *x, int nu);

/* The unit squeeze responses of the final active set, in pressure, into
 * f->p_unit and f->p_lump_unit (r->b's further right-hand sides, on the
 * solve's factorisation). Returns 0, SOLVER_ESINGULAR or SOLVER_ENUMERIC. */
int reynolds__unit_responses(struct reynolds *r, struct film *f,
                             const double *x, const struct film_options *o);

/* Keeps this solve's reduced-pressure solution and unit responses in the
 * film for film_predict(). */
void reynolds__store_base(const struct reynolds *r, struct film *f,
                          const double *x, const struct film_options *o);

#endif
