/*
 * chamber.h: pressures in the displacement chambers and the
 * high-pressure port (paper eq. 18), integrated with SUNDIALS CVODE (BDF,
 * Newton with a dense Jacobian given in closed form).
 *
 *   dp_i/dt  = K(p_i) / V_i (Q_r,i - Q_leak,i - dV_i/dt),  i = 0..z-1
 *   dp_HP/dt = K(p_HP) / V_HP (-sum_i Q_hp,i - Q_load)
 * Q_r,i = Q_hp,i + Q_lp,i, the flows into chamber i from the two ports
 * through the opening areas of valve_plate.h (kidney i centred at the
 * piston's angle phi_i); K = K0 + K1 p (fluid.h); V_i, dV_i/dt from
 * kinematics.h. The low-pressure port is held at p_low (a boost supply);
 * the high-pressure port, of volume V_HP, is joined by the load orifice,
 * of area A_load, to a far side:
 *   pump:  the load, an orifice to p_low; Q_load > 0 (out of the port);
 *   motor: a supply held at p_high + (p_high - p_low) behind the same
 *          orifice; Q_load < 0 (into the port).
 * A_load passes the ideal mean flow V_g omega / (2 pi) at the pressure
 * difference p_high - p_low, so p_HP pulsates about p_high in both modes
 * (a little below in the pump, where compressibility delivers less than
 * the ideal flow). Expressing motoring: mode = CHAMBER_MOTOR and a valve
 * plate whose hp arc lies over the stroke where the chambers grow
 * (pi..2 pi, e.g. hp 195..345 deg, lp 15..165 deg); rotation stays +phi,
 * so the leading edges (and grooves) are still at the arcs' starts.
 * chamber_create refuses an HP arc on the wrong half for the mode.
 * Leakages Q_leak,i are set by the caller from the gap solves and held
 * constant until set again. Time t = phi / omega (s) with phi the shaft
 * angle of piston 0; pressures absolute, Pa; flows m^3/s. No cavitation
 * model: a closed chamber that expands may reach negative pressure. One
 * handle per thread; handles share nothing.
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
    double V_hp_m3;       /* high-pressure port and line volume */
    double rtol, atol_Pa; /* CVODE tolerances (0: 1e-6, 1 Pa) */
};

/* Flows at the current state (m^3/s). */
struct chamber_flows {
    double Q_hp[CHAMBER_MAX]; /* into chamber i from the HP port */
    double Q_lp[CHAMBER_MAX]; /* into chamber i from the LP port */
    double Q_load;            /* out of the HP port into the load (Q_HD) */
    double A_hp[CHAMBER_MAX], A_lp[CHAMBER_MAX];
};

/* Volumes (m^3) passed since the last reset, integrated with the
 * pressures (no sampling error). Over a revolution whose end state equals
 * its start state (periodic), with constant K: V_load = -V_hp, and
 * V_hp + V_lp - V_leak = sum_i (closed integral of V_i / K dp_i), the
 * volume lost to compression. */
struct chamber_volumes {
    double V_load_m3; /* out of the HP port into the load: int Q_load dt */
    double V_hp_m3;   /* into the chambers from the HP port */
    double V_lp_m3;   /* into the chambers from the LP port */
    double V_leak_m3; /* out of the chambers as leakage */
};

/* Creates the integrator (cfg is copied); returns NULL if out of memory
 * or if cfg is not valid: 1 <= z <= CHAMBER_MAX, omega > 0, positive
 * lengths, areas and volumes, valve_plate_check(), rho0, K0 > 0, K1 >= 0,
 * p_high > p_low, tolerances >= 0, the HP arc's middle in (0, pi) for a
 * pump and in (pi, 2 pi) for a motor. The state starts at t = 0 with every
 * chamber at p_low, the port at p_high, no leakage; call chamber_reset to
 * start from a state of your own. */
struct chamber *chamber_create(const struct chamber_config *cfg);
void chamber_destroy(struct chamber *c);

/* (Re)starts at time t0 with chamber pressures p0[z] and port p_hp0; the
 * counters of chamber_get_stats and the volumes restart from 0, the
 * leakage is kept.
 * Returns 0 or SOLVER_EINVAL (a value not finite). */
int chamber_reset(struct chamber *c, double t0, const double *p0, double p_hp0);

/* Leakage out of each chamber (z values, m^3/s, positive out of the
 * chamber into the case), held until the next call. */
void chamber_set_leakage(struct chamber *c, const double *Q_leak_m3_s);

/* Integrates to t_out (never past it: the next interval may have another
 * leakage) and writes the z chamber pressures and the port pressure
 * there. Call it once per output step (about 0.5 deg of shaft angle; any
 * step works, the integrator chooses its own steps of at most 0.25 deg).
 * t_out equal to the current time returns the current state. Returns 0,
 * SOLVER_EINVAL (t_out before the current time), or the code of a CVODE
 * failure (SOLVER_ENOCONV: error test or Newton failures, too much work;
 * SOLVER_ENUMERIC: rates not finite; SOLVER_ENOMEM) with CVODE's flag
 * name, the time and shaft angle reached and CVODE's message in
 * chamber_errmsg(); the state then is the last one reached. */
int chamber_advance(struct chamber *c, double t_out, double *p_Pa,
                    double *p_hp_Pa);

/* Flows and areas at the last state reached. */
void chamber_get_flows(const struct chamber *c, struct chamber_flows *out);

/* Volumes passed between the last reset and the last state reached. */
void chamber_get_volumes(const struct chamber *c, struct chamber_volumes *v);

/* The right-hand side at any state, for tests and for callers that want
 * the rates: dpdt[0..z-1] the chambers', dpdt[z] the port's (Pa/s), and,
 * unless jac is NULL, the Jacobian d(dpdt)/d(p_0..p_{z-1}, p_HP), row-major
 * (z + 1) x (z + 1), that CVODE uses. Uses the leakage set. Returns 0 or
 * SOLVER_ENUMERIC (a rate not finite, a bulk modulus not positive). */
int chamber_rates(const struct chamber *c, double t, const double *p,
                  double p_hp, double *dpdt, double *jac);

/* Area of the load (pump) or supply (motor) orifice, m^2. */
double chamber_load_area(const struct chamber *c);

/* Sets it (a pressure controller of the test rig: the caller adjusts the
 * throttle so that the mean port pressure is the operating one). Takes
 * effect from the next chamber_advance(). */
void chamber_set_load_area(struct chamber *c, double A_m2);

/* CVODE's counters since the last reset: steps, RHS evaluations,
 * Jacobian evaluations, nonlinear iterations (-1 where CVODE does not
 * answer). */
void chamber_get_stats(const struct chamber *c, long *steps, long *rhs,
                       long *jac, long *newton);

/* Why the last failing call failed; "" after a call that succeeded. */
const char *chamber_errmsg(const struct chamber *c);

#endif
