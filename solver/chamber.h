/*
 * chamber.h: pressures in the displacement chambers and the
 * high-pressure port (paper eq. 18), integrated with SUNDIALS CVODE (BDF,
 * Newton with a dense Jacobian given in closed form).
 *
 *   dp_i/dt  = K(p_i) / V_i (Q_r,i - Q_leak,i - dV_i/dt),  i = 0..z-1
 *   dp_HP/dt = K(p_HP) / V_HP (-sum_i Q_hp,i - Q_load)
 * Q_r,i = Q_hp,i + Q_lp,i, the flows into chamber i from the two ports
 * through the opening areas of valve_plate.h; the low-pressure port is
 * held at p_low (a boost supply); the high-pressure port, of volume V_HP,
 * feeds the load, an orifice to p_low sized so that the ideal mean flow
 * passes it at p_high: its pressure pulsates with the flow. In motoring
 * mode the port over the stroke where the chambers grow (pi..2 pi) is the
 * high-pressure one and the load becomes a supply held at p_high through
 * the same orifice. Leakages Q_leak,i are set by the caller from the gap
 * solves and held constant until set again. Time t = phi / omega with phi
 * the shaft angle of piston 0.
 */
#ifndef SWASHGAP_CHAMBER_H
#define SWASHGAP_CHAMBER_H

#include "fluid.h"
#include "kinematics.h"
#include "valve_plate.h"

#define CHAMBER_MAX 15

enum chamber_mode { CHAMBER_PUMP, CHAMBER_MOTOR };

struct chamber_config {
    struct kinematics kin;
    struct valve_plate vp;
    struct fluid fluid;
    enum chamber_mode mode;
    double p_high_Pa, p_low_Pa;
    double V_hp_m3;            /* high-pressure port and line volume */
    double rtol, atol_Pa;      /* CVODE tolerances */
};

/* Flows at the current state (m^3/s). */
struct chamber_flows {
    double Q_hp[CHAMBER_MAX];  /* into chamber i from the HP port */
    double Q_lp[CHAMBER_MAX];  /* into chamber i from the LP port */
    double Q_load;             /* out of the HP port into the load (Q_HD) */
    double A_hp[CHAMBER_MAX], A_lp[CHAMBER_MAX];
};

/* Creates the integrator; returns NULL if out of memory or if cfg is not
 * valid. */
struct chamber *chamber_create(const struct chamber_config *cfg);
void chamber_destroy(struct chamber *c);

/* (Re)starts at time t0 with chamber pressures p0[z] and port p_hp0. */
int chamber_reset(struct chamber *c, double t0, const double *p0,
                  double p_hp0);

/* Leakage out of each chamber (z values), held until the next call. */
void chamber_set_leakage(struct chamber *c, const double *Q_leak_m3_s);

/* Integrates to t_out and writes the pressures there. Returns 0 or a
 * SOLVER_E code with CVODE's reason in chamber_errmsg(). */
int chamber_advance(struct chamber *c, double t_out, double *p_Pa,
                    double *p_hp_Pa);

/* Flows at the last state reached. */
void chamber_get_flows(const struct chamber *c, struct chamber_flows *out);

/* CVODE's counters since the last reset: steps, RHS evaluations,
 * Jacobian evaluations, nonlinear iterations. */
void chamber_get_stats(const struct chamber *c, long *steps, long *rhs,
                       long *jac, long *newton);

const char *chamber_errmsg(const struct chamber *c);

#endif
