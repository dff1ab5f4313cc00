/*
 * film.h: the lubricating film of one gap, its fields and its coupled solve.
 *
 * A film is what the three gaps share: a grid (grid.h), the fields a gap
 * sets from the position and motion of its parts (film height, surface
 * velocities, squeeze), the fields the solve finds (pressure, film
 * fraction, temperature, viscosity, face flows) and the balances that prove
 * the solve (mass and energy).
 *
 * Equations (gauge-free: all pressures absolute, Pa; temperatures deg C):
 *   Reynolds, flux form (paper eq. 7):
 *     div q + d(theta h)/dt = 0,   q = -h^3/(12 mu) grad p + theta h U,
 *     U = (U_A + U_B)/2 the mean velocity of the two walls.
 *   Energy, steady and averaged across the film (paper eq. 8 and 9),
 *     see energy.h.
 *   Viscosity mu(p, T) after paper eq. 10 (fluid.h); its pressure part is
 *   exact in the Reynolds solve (reduced pressure, reynolds.h), its
 *   temperature part couples Reynolds and energy.
 * Boundaries across: south (s_face[0]) and north (s_face[nj]) are flooded
 * at a given pressure and inflow temperature; the south boundary may instead
 * be one lumped node (the slipper's pocket) fed through a conductance from a
 * source pressure. Inside, a cell may belong to a fixed-pressure region
 * (a kidney, a port, a vent groove): region[c] > 0 names it.
 *
 * Who owns what: a film owns all its arrays; film_create() allocates them
 * once, the gap writes the inputs before every film_solve(), and reads the
 * outputs after it. Nothing here is shared between films, so two films on
 * two threads never meet.
 */
#ifndef SWASHGAP_FILM_H
#define SWASHGAP_FILM_H

#include "fluid.h"
#include "grid.h"

#define FILM_MAX_DOF     8  /* squeeze degrees of freedom of one body */
#define FILM_MAX_REGIONS 40 /* fixed-pressure regions, ids 1..39 */

enum film_cavitation {
    FILM_CAV_NONE,            /* linear Reynolds, negative pressures kept */
    FILM_CAV_HALF_SOMMERFELD, /* clip below p_cav once, after the solve */
    FILM_CAV_GUEMBEL,         /* clip inside the iteration (Swift-Stieber) */
    FILM_CAV_JFO              /* mass-conserving Elrod-Adams / JFO */
};

enum film_walls {
    FILM_WALLS_ADIABATIC, /* all dissipated heat leaves with the fluid */
    FILM_WALLS_ISOTHERMAL /* both walls held at wall_T_C */
};

struct film_options {
    enum film_cavitation cavitation;
    double p_cav_Pa; /* cavitation pressure (absolute) */
    int thermal;     /* solve the energy equation */
    enum film_walls walls;
    double wall_T_C;
    double tol;         /* max relative change of viscosity between two
                           coupled iterations that counts as converged */
    int max_iter;       /* coupled Reynolds/energy/viscosity iterations */
    int max_active_set; /* cavitation active-set iterations per solve */
    int want_unit;      /* also solve the unit-squeeze responses */
    double h_floor_m;   /* minimum film height: where the parts would
                           touch, the film is held at this height and
                           the overlap is reported as contact (paper
                           sec. 5: 0.1 um) */
    double contact_stiffness_Pa_m; /* contact pressure per overlap below
                                      h_floor (E / layer depth); 0: no
                                      contact force */
    int warm_start;                /* start from the film's last temperature,
                                      viscosity and cavitation state instead of
                                      the inflow state */
    int krylov; /* solve a changed matrix by GMRES on the last LU
                   (sparse.h) where that is cheaper than factorising */
};

/* Global mass balance of one solve (m^3/s): what flows in through the
 * boundaries and regions, what flows out, and the rate of change of the
 * fluid volume in the film; imbalance = in - out - dVdt. */
struct film_mass_balance {
    double in_m3_s;
    double out_m3_s;
    double dVdt_m3_s;
    double imbalance_m3_s;
};

/* Global energy balance (W): dissipation = carried out by the fluid
 * (enthalpy out - in, including the stored part of a squeezing film) +
 * heat conducted to the walls + heat of the mass defect of a
 * non-conservative cavitation model; imbalance is what is left. */
struct film_energy_balance {
    double dissipated_W;
    double convected_W;
    double walls_W;
    double defect_W;
    double imbalance_W;
};

struct film_report {
    int iterations;            /* coupled iterations */
    int active_set_iterations; /* summed over all Reynolds solves */
    int factorizations;        /* KLU numeric factorizations (refactor+full) */
    int cavitated_cells;
    double mu_change; /* last relative change of viscosity */
    double rcond;     /* KLU's cheap reciprocal condition estimate */
    struct film_mass_balance mass;
    struct film_energy_balance energy;
};

struct film_lump {
    double G_m3_Pas; /* conductance from the source to the node */
    double p_src_Pa; /* source pressure */
    double T_src_C;  /* temperature of what flows in from it */
    double area_m2;  /* area of the node's recess (squeeze) */
    double dhdt_m_s; /* its squeeze at the prescribed velocities */
    double dhdt_unit[FILM_MAX_DOF];
};

struct film {
    struct grid g;
    int n;  /* cells, ni*nj */
    int nf; /* faces across, ni*(nj+1) */
    int n_dof;

    /* Inputs, written by the gap before each solve. */
    double *h;             /* n   film height at centres (m) */
    double *h_e;           /* n   film height at east faces */
    double *h_n;           /* nf  film height at faces across */
    double *u_e;           /* n   mean wall velocity through east faces */
    double *u_n;           /* nf  mean wall velocity through faces across */
    double *du_i, *du_j;   /* n   body wall minus other wall, at centres,
                                  components around and across (m/s) */
    double *dhdt;          /* n   dh/dt at the prescribed velocities */
    double *dhdt_unit;     /* n_dof*n  dh/dt per unit velocity of dof k */
    unsigned char *region; /* n   0: film; r > 0: fixed region r */
    double *edge_e;        /* n   east face between a film and a fixed
                                  cell: where the region's edge lies, as
                                  the fraction of the centre distance
                                  from the film cell (0: at the face) */
    double p_region[FILM_MAX_REGIONS];
    double T_region[FILM_MAX_REGIONS];
    double p_south, T_south; /* south boundary (unless lumped) */
    double p_north, T_north;
    int south_lumped;
    struct film_lump lump;

    /* Outputs (mu and T also carry the previous state into a solve). */
    double *p;      /* n   pressure */
    double *theta;  /* n   film fraction, 1 where p > p_cav */
    double *T;      /* n   temperature, averaged across */
    double *mu;     /* n   viscosity */
    double *p_unit; /* n_dof*n  pressure per unit dof velocity */
    double p_lump, p_lump_unit[FILM_MAX_DOF];
    double *q_e, *q_n;     /* volume flow through east faces, faces
                              across (m^3/s, towards +i, +j) */
    double *phi;           /* n   dissipation per area (W/m^2) */
    double *tau_i, *tau_j; /* n   shear stress on the body wall (Pa) */
    unsigned char *cav;    /* n   1: cavitated (warm start kept) */

    /* Flows out of the film (m^3/s) into each boundary and region. */
    double q_south_m3_s, q_north_m3_s, q_lump_src_m3_s;
    double q_region_m3_s[FILM_MAX_REGIONS];

    struct film_report rep;
    struct reynolds *reynolds;
    struct energy *energy;
    /* The last solve in reduced pressure (reynolds.h): its solution and
     * unit responses (nu = n + lumped values each), and for the cells
     * Guembel cavitated their net outflow and its unit responses: what
     * film_predict() needs to evaluate the film at other squeeze
     * velocities without a new solve. */
    double *qx, *qx_unit, *w0, *w_unit, *w_scale;
    double alpha_used, qcav_used;
    int cav_used; /* enum film_cavitation of that solve; -1: none */
    /* film_predict()'s output: pressure and its unit responses */
    double *pv, *uv, pv_lump, uv_lump[FILM_MAX_DOF];
    struct anderson *accel; /* of the thermal coupling */
    double *Tx, *Tg;        /* n: its iterate and image */
    char errmsg[256];
};

/* Creates a film on the grid g (taken over: the film frees it) with n_dof
 * squeeze degrees of freedom and, if south_lumped, a lumped south node.
 * Runs KLU's symbolic analysis once. Returns NULL if out of memory; on a
 * NULL return g has been freed. */
struct film *film_create(struct grid *g_take, int n_dof, int south_lumped);

/* Frees the film; accepts NULL. */
void film_destroy(struct film *f);

struct sparse_stats;

/* What the film's linear systems (Reynolds and energy) have done since it
 * was created, summed into out (sparse.h; out is added to, not cleared). */
void film_linear_stats(const struct film *f, struct sparse_stats *out);

/* Sets every cell to temperature T_C and viscosity mu(p = p_C, T_C): the
 * state a coupled iteration starts from. */
void film_reset_state(struct film *f, const struct fluid *fl, double p_Pa,
                      double T_C);

/* One step of the temperature field from the last solve: the energy
 * equation on that solve's flows and dissipation, then the viscosity
 * mu(p, T) of every film cell; the pressures, flows and results stay
 * those of the solve. A cycle's fast stepping (cycle.h) calls it once a
 * step after isothermal solves at the step's temperature, where the
 * careful one iterates the coupled fixed point inside every solve.
 * Returns 0, SOLVER_ESINGULAR or SOLVER_ENUMERIC (f->errmsg). */
int film_update_temperature(struct film *f, const struct fluid *fl,
                            const struct film_options *o);

/* Solves Reynolds (and, if o->thermal, the energy equation) with viscosity
 * mu(p, T) until the viscosity changes by less than o->tol, then fills the
 * face flows, dissipation, shear, flows per boundary and both balances.
 * Returns 0, SOLVER_ENOCONV (with the iteration count in the message),
 * SOLVER_ESINGULAR, SOLVER_ECOLLAPSE (a film height <= 0) or
 * SOLVER_ENUMERIC; the message is in f->errmsg. */
int film_solve(struct film *f, const struct fluid *fl,
               const struct film_options *o);

/* The unit responses and film_predict()'s base of the last film_solve(),
 * made after a solve without them (o->want_unit 0; o otherwise its own):
 * reynolds_unit_responses(). Returns 0, SOLVER_ESINGULAR or
 * SOLVER_ENUMERIC (f->errmsg). */
int film_unit_responses(struct film *f, const struct film_options *o);

/* The first-order change of the last film_solve()'s pressure (dp, n;
 * *dp_lump, the lumped node's; dq, if not NULL, that of its reduced
 * pressure, n + lumped values) for changes dh_e (n) and dh_n (nf) of the
 * face heights, at that solve's cavitation state and temperature, on its
 * factorisation (reynolds_height_response()): what an elastic coupling's
 * Newton iteration needs. o is the options of that solve. Returns 0,
 * SOLVER_ESINGULAR or SOLVER_ENUMERIC (f->errmsg). */
int film_height_response(struct film *f, const struct film_options *o,
                         const double *dh_e, const double *dh_n, double *dp,
                         double *dp_lump, double *dq);

/* Default options: Guembel, p_cav 0, isothermal, tol 1e-6, 100 coupled
 * and 200 active-set iterations, unit responses on, h_floor 0.1 um, no
 * warm start. */
void film_options_default(struct film_options *o);

/* Evaluates the film of the last solve at squeeze velocities changed by
 * ddq (n_dof values) without solving: for a fixed cavitation state and
 * temperature the reduced pressure is exactly linear in the squeeze
 * velocities, so q = q0 + sum ddq_k q_k and p = p(q). Writes the pressure
 * into f->pv (f->pv_lump) and dp/d(dq_k) into f->uv (f->uv_lump). Returns
 * 1 if the cavitation state of the last solve still holds there (every
 * pressurised cell at or above p_cav, every Guembel-cavitated cell still
 * losing fluid), 0 if a new solve is needed (always 0 for JFO, whose
 * film fraction makes the system depend on the squeeze). */
int film_predict(struct film *f, const double *ddq);

/* Index helpers. */
static inline int film_cell(const struct film *f, int i, int j)
{
    return j * f->g.ni + i;
}

#endif
