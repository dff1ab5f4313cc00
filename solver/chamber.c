/*
 * chamber.c: pressures of the displacement chambers and of the
 * high-pressure port, paper eq. 18, integrated with CVODE (see chamber.h).
 *
 * State y = (p_0 .. p_{z-1}, p_HP) in Pa, then three volumes (below), at
 * time t = phi / omega (s).
 * Chamber i sits at phi_i = omega t + 2 pi i / z; its kidney is centred at
 * phi_i in the valve plate's frame. With K(p) = K0 + K1 p (fluid.h) and the
 * orifice law Q(A, p_a, p_b) of valve_plate.h:
 *   Q_hp,i = Q(A_hp(phi_i), p_HP, p_i),  Q_lp,i = Q(A_lp(phi_i), p_low, p_i)
 *   R_i    = Q_hp,i + Q_lp,i - Q_leak,i - dV_i/dt
 *   dp_i/dt  = K(p_i) / V_i R_i
 *   Q_load = Q(A_load, p_HP, p_far)
 *   R_HP   = -sum_i Q_hp,i - Q_load
 *   dp_HP/dt = K(p_HP) / V_HP R_HP
 * Load: pump, p_far = p_low (the load is an orifice to the low-pressure
 * side); motor, p_far = 2 p_high - p_low (a supply behind the same
 * orifice). In both the area A_load passes the ideal mean flow
 * Q_i = V_g omega / (2 pi) at |p_far - p_high| = p_high - p_low, so p_HP
 * stays near p_high. All orifices use the density at p_low (constant, so
 * the Jacobian needs no density derivative; the density varies by about
 * 1 % between the two sides).
 * Three more states integrate volumes since the last reset, so that
 * balances need no sampling of the flows: dV_load/dt = Q_load,
 * dV_hp/dt = sum_i Q_hp,i, dV_lp/dt = sum_i Q_lp,i (m^3). They feed back
 * into nothing; their Jacobian rows are the flows' derivatives.
 * Jacobian, dense, in closed form, with q' = dQ/dp_b < 0 from
 * valve_plate_flow:
 *   d f_i / d p_i   = K1 R_i / V_i + K(p_i) / V_i (q'_hp,i + q'_lp,i)
 *   d f_i / d p_HP  = -K(p_i) / V_i q'_hp,i
 *   d f_HP / d p_i  = -K(p_HP) / V_HP q'_hp,i
 *   d f_HP / d p_HP = K1 R_HP / V_HP
 *                     + K(p_HP) / V_HP (sum_i q'_hp,i + q'_load)
 * Invariants: the configuration passed chamber_create's checks; the
 * CVODE objects exist for the handle's whole life (chamber_reset only
 * re-initialises them); c->t is the time of the state in c->y.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "chamber.h"
#include "errors.h"

/* Default tolerances where the configuration gives 0. */
#define CHAMBER_RTOL_DEFAULT    1e-6
#define CHAMBER_ATOL_DEFAULT_PA 1.0
/* Largest step, in shaft angle. The opening areas are continuous but kink
 * at every port edge and groove tip; on a quiet stretch (a closed chamber
 * near a dead centre) a long step could carry a chamber past a whole
 * groove before the error test notices. Output steps of 0.5 deg with a
 * stop time bound the step anyway; this guards callers that step
 * farther. */
#define CHAMBER_MAX_STEP_RAD (0.25 * M_PI / 180.0)
/* Steps allowed within one chamber_advance call. */
#define CHAMBER_MAX_STEPS 100000L
/* Absolute tolerance of the volume states as a fraction of V_g. */
#define CHAMBER_ATOL_VOLUME 1e-9
/* Unknowns: z chamber pressures, the port's, three volumes. */
#define CHAMBER_NY (CHAMBER_MAX + 4)

struct chamber {
    struct chamber_config cfg;
    int z;
    double rho_kg_m3; /* density used in every orifice */
    double A_load_m2; /* load (pump) or supply (motor) orifice */
    double p_far_Pa;  /* pressure behind the load orifice */
    double Q_leak_m3_s[CHAMBER_MAX];
    double V_leak_m3; /* leaked since the last reset */
    double t;         /* time of the state in y */
    int fresh;        /* no CVode call since the last reset */
    SUNContext ctx;
    void *cvode;
    N_Vector y, atol;
    SUNMatrix J;
    SUNLinearSolver ls;
    char cv_msg[256]; /* CVODE's last error message */
    char errmsg[512];
};

/* The flows at one state and their derivatives with respect to the
 * downstream pressure (the chamber's, the load's far side). */
struct chamber_eval {
    struct chamber_flows f;
    double dQhp[CHAMBER_MAX], dQlp[CHAMBER_MAX], dQload;
    double V[CHAMBER_MAX], dVdt[CHAMBER_MAX];
};

static void evaluate(const struct chamber *c, double t, const double *p,
                     double p_hp, struct chamber_eval *e)
{
    const struct chamber_config *cfg = &c->cfg;
    double phi = cfg->kin.omega_rad_s * t, rho = c->rho_kg_m3;
    int i;

    for (i = 0; i < c->z; i++) {
        double a = kinematics_piston_angle(&cfg->kin, phi, i);

        e->V[i] = kinematics_volume(&cfg->kin, a);
        e->dVdt[i] = kinematics_dvolume_dt(&cfg->kin, a);
        valve_plate_areas(&cfg->vp, a, &e->f.A_hp[i], &e->f.A_lp[i]);
        e->f.Q_hp[i] = valve_plate_flow(&cfg->vp, e->f.A_hp[i], p_hp, p[i], rho,
                                        &e->dQhp[i]);
        e->f.Q_lp[i] = valve_plate_flow(&cfg->vp, e->f.A_lp[i], cfg->p_low_Pa,
                                        p[i], rho, &e->dQlp[i]);
    }
    /* Q_load runs from the port to the far side: its derivative with
     * respect to p_HP is minus the one returned for the far side */
    e->f.Q_load = valve_plate_flow(&cfg->vp, c->A_load_m2, p_hp, c->p_far_Pa,
                                   rho, &e->dQload);
}

/* Net inflows R_i (i < z) and R_HP (index z) of an evaluated state. */
static void net_inflows(const struct chamber *c, const struct chamber_eval *e,
                        double *R)
{
    double out_hp = 0.0;
    int i;

    for (i = 0; i < c->z; i++) {
        R[i] = e->f.Q_hp[i] + e->f.Q_lp[i] - c->Q_leak_m3_s[i] - e->dVdt[i];
        out_hp += e->f.Q_hp[i];
    }
    R[c->z] = -out_hp - e->f.Q_load;
}

/* dy/dt and, unless jac is NULL, the Jacobian (row-major, n x n with
 * n = z + 4) at state y. Returns 0, or 1 if a rate is not finite or a bulk
 * modulus not positive (CVODE then retries with a smaller step). */
static int rates(const struct chamber *c, double t, const double *y,
                 double *ydot, double *jac)
{
    const struct fluid *fl = &c->cfg.fluid;
    struct chamber_eval e;
    double R[CHAMBER_MAX + 1], K[CHAMBER_MAX + 1], cap[CHAMBER_MAX + 1];
    int z = c->z, n = z + 4, i;
    int iv_load = z + 1, iv_hp = z + 2, iv_lp = z + 3;

    evaluate(c, t, y, y[z], &e);
    net_inflows(c, &e, R);
    ydot[iv_load] = e.f.Q_load;
    ydot[iv_hp] = ydot[iv_lp] = 0.0;
    for (i = 0; i <= z; i++) {
        K[i] = fluid_bulk_modulus(fl, y[i]);
        if (!(K[i] > 0.0))
            return 1;
        cap[i] = i < z ? e.V[i] : c->cfg.V_hp_m3;
        ydot[i] = K[i] / cap[i] * R[i];
        if (!isfinite(ydot[i]))
            return 1;
        if (i < z) {
            ydot[iv_hp] += e.f.Q_hp[i];
            ydot[iv_lp] += e.f.Q_lp[i];
        }
    }
    if (!jac)
        return 0;
    memset(jac, 0, (size_t)n * (size_t)n * sizeof(double));
    jac[z * n + z] = fl->K1 * R[z] / cap[z] + K[z] / cap[z] * e.dQload;
    jac[iv_load * n + z] = -e.dQload;
    for (i = 0; i < z; i++) {
        jac[i * n + i] =
            fl->K1 * R[i] / cap[i] + K[i] / cap[i] * (e.dQhp[i] + e.dQlp[i]);
        jac[i * n + z] = -K[i] / cap[i] * e.dQhp[i];
        jac[z * n + i] = -K[z] / cap[z] * e.dQhp[i];
        jac[z * n + z] += K[z] / cap[z] * e.dQhp[i];
        jac[iv_hp * n + i] = e.dQhp[i];
        jac[iv_hp * n + z] -= e.dQhp[i];
        jac[iv_lp * n + i] = e.dQlp[i];
    }
    return 0;
}

static int cv_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user)
{
    return rates(user, t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot),
                 NULL);
}

static int cv_jac(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J,
                  void *user, N_Vector tmp1, N_Vector tmp2, N_Vector tmp3)
{
    const struct chamber *c = user;
    double jac[CHAMBER_NY * CHAMBER_NY], ydot[CHAMBER_NY];
    int n = c->z + 4, i, j, rc;

    (void)fy;
    (void)tmp1;
    (void)tmp2;
    (void)tmp3;
    rc = rates(c, t, N_VGetArrayPointer(y), ydot, jac);
    if (rc)
        return rc;
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++)
            SM_ELEMENT_D(J, i, j) = jac[i * n + j];
    return 0;
}

/* CVODE reports through this instead of printing (solver/ does no I/O). */
static void cv_err(int code, const char *module, const char *function,
                   char *msg, void *user)
{
    struct chamber *c = user;

    if (code == CV_WARNING)
        return;
    snprintf(c->cv_msg, sizeof(c->cv_msg), "%s: %s: %s", module, function, msg);
}

#define CHAMBER_CV_FLAGS(X)                                                    \
    X(CV_TOO_MUCH_WORK)                                                        \
    X(CV_TOO_MUCH_ACC)                                                         \
    X(CV_ERR_FAILURE)                                                          \
    X(CV_CONV_FAILURE)                                                         \
    X(CV_LINIT_FAIL)                                                           \
    X(CV_LSETUP_FAIL)                                                          \
    X(CV_LSOLVE_FAIL)                                                          \
    X(CV_RHSFUNC_FAIL)                                                         \
    X(CV_FIRST_RHSFUNC_ERR)                                                    \
    X(CV_REPTD_RHSFUNC_ERR)                                                    \
    X(CV_UNREC_RHSFUNC_ERR)                                                    \
    X(CV_NLS_INIT_FAIL)                                                        \
    X(CV_NLS_SETUP_FAIL)                                                       \
    X(CV_NLS_FAIL)                                                             \
    X(CV_MEM_FAIL)                                                             \
    X(CV_MEM_NULL)                                                             \
    X(CV_ILL_INPUT)                                                            \
    X(CV_NO_MALLOC)                                                            \
    X(CV_BAD_T)                                                                \
    X(CV_TOO_CLOSE)                                                            \
    X(CV_VECTOROP_ERR)                                                         \
    X(CV_CONTEXT_ERR)

/* CVODE's name of a return flag (CVodeGetReturnFlagName allocates and
 * cannot fail cleanly). */
static const char *cv_flag_name(int flag)
{
    switch (flag) {
#define CHAMBER_CV_NAME(name)                                                  \
    case name:                                                                 \
        return #name;
        CHAMBER_CV_FLAGS(CHAMBER_CV_NAME)
#undef CHAMBER_CV_NAME
    }
    return "CV_UNRECOGNIZED_ERR";
}

/* The SOLVER_E code of a failed CVODE call. */
static int cv_code(int flag)
{
    switch (flag) {
    case CV_MEM_FAIL:
        return SOLVER_ENOMEM;
    case CV_ILL_INPUT:
    case CV_TOO_CLOSE:
    case CV_BAD_T:
        return SOLVER_EINVAL;
    case CV_RHSFUNC_FAIL:
    case CV_FIRST_RHSFUNC_ERR:
    case CV_REPTD_RHSFUNC_ERR:
    case CV_UNREC_RHSFUNC_ERR:
        return SOLVER_ENUMERIC;
    }
    return SOLVER_ENOCONV;
}

/* printf-like: the format is checked at every call */
static int fail(struct chamber *c, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static int fail(struct chamber *c, int code, const char *fmt, ...)
{
    va_list ap;

    va_start(ap, fmt);
    vsnprintf(c->errmsg, sizeof(c->errmsg), fmt, ap);
    va_end(ap);
    return code;
}

/* Checks a CVODE call's flag; the message names the call and the time. */
static int cv_check(struct chamber *c, int flag, const char *call)
{
    if (flag >= 0)
        return 0;
    return fail(c, cv_code(flag),
                "chamber: %s failed with %s at t = %.9g s (shaft angle "
                "%.4g deg): %s",
                call, cv_flag_name(flag), c->t,
                c->t * c->cfg.kin.omega_rad_s * 180.0 / M_PI,
                c->cv_msg[0] ? c->cv_msg : "no detail");
}

static int config_valid(const struct chamber_config *cfg)
{
    const struct kinematics *k = &cfg->kin;
    const struct fluid *f = &cfg->fluid;
    const double *hp = cfg->vp.hp_rad;
    double mid = 0.5 * (hp[0] + hp[1]);

    if (k->z < 1 || k->z > CHAMBER_MAX || !(k->R_B_m > 0.0) ||
        !(k->beta_rad >= 0.0) || !(k->beta_rad < 0.5 * M_PI) ||
        !(k->omega_rad_s > 0.0) || !isfinite(k->omega_rad_s) ||
        !(k->A_K_m2 > 0.0) || !(k->V_dead_m3 > 0.0))
        return 0;
    if (valve_plate_check(&cfg->vp))
        return 0;
    if (!(f->rho0_kg_m3 > 0.0) || !(f->K0_Pa > 0.0) || !(f->K1 >= 0.0) ||
        !isfinite(f->K0_Pa) || !isfinite(f->K1))
        return 0;
    if (!isfinite(cfg->p_low_Pa) || !(cfg->p_high_Pa > cfg->p_low_Pa) ||
        !isfinite(cfg->p_high_Pa) || !(cfg->V_hp_m3 > 0.0) ||
        !isfinite(cfg->V_hp_m3) || !(cfg->rtol >= 0.0) ||
        !(cfg->atol_Pa >= 0.0))
        return 0;
    /* pump: the HP port over the shrinking stroke; motor: the growing */
    if (cfg->mode == CHAMBER_PUMP)
        return mid < M_PI;
    if (cfg->mode == CHAMBER_MOTOR)
        return mid > M_PI;
    return 0;
}

/* The CVODE objects for c->z + 4 unknowns, initialised at c->t from c->y;
 * 0 or -1 on any failure (only out of memory is possible with a valid
 * configuration). */
static int cv_setup(struct chamber *c)
{
    const struct chamber_config *cfg = &c->cfg;
    double rtol = cfg->rtol > 0.0 ? cfg->rtol : CHAMBER_RTOL_DEFAULT;
    double atol = cfg->atol_Pa > 0.0 ? cfg->atol_Pa : CHAMBER_ATOL_DEFAULT_PA;
    double hmax = CHAMBER_MAX_STEP_RAD / cfg->kin.omega_rad_s;
    double atol_V = CHAMBER_ATOL_VOLUME * kinematics_displacement(&cfg->kin);
    int n = c->z + 4, i;

    c->cvode = CVodeCreate(CV_BDF, c->ctx);
    c->J = SUNDenseMatrix(n, n, c->ctx);
    c->atol = N_VNew_Serial(n, c->ctx);
    if (!c->cvode || !c->J || !c->atol)
        return -1;
    for (i = 0; i < n; i++)
        NV_Ith_S(c->atol, i) = i <= c->z ? atol : atol_V;
    c->ls = SUNLinSol_Dense(c->y, c->J, c->ctx);
    if (!c->ls)
        return -1;
    if (CVodeSetErrHandlerFn(c->cvode, cv_err, c) != CV_SUCCESS ||
        CVodeInit(c->cvode, cv_rhs, c->t, c->y) != CV_SUCCESS ||
        CVodeSetUserData(c->cvode, c) != CV_SUCCESS ||
        CVodeSVtolerances(c->cvode, rtol, c->atol) != CV_SUCCESS ||
        CVodeSetLinearSolver(c->cvode, c->ls, c->J) != CVLS_SUCCESS ||
        CVodeSetJacFn(c->cvode, cv_jac) != CVLS_SUCCESS ||
        CVodeSetMaxNumSteps(c->cvode, CHAMBER_MAX_STEPS) != CV_SUCCESS ||
        CVodeSetMaxStep(c->cvode, hmax) != CV_SUCCESS)
        return -1;
    return 0;
}

struct chamber *chamber_create(const struct chamber_config *cfg)
{
    struct chamber *c;
    double Q_mean, dp, unit;
    int i;

    if (!cfg || !config_valid(cfg))
        return NULL;
    c = calloc(1, sizeof(*c));
    if (!c)
        return NULL;
    c->cfg = *cfg;
    c->z = cfg->kin.z;
    c->fresh = 1;
    c->rho_kg_m3 = fluid_density(&cfg->fluid, cfg->p_low_Pa);
    dp = cfg->p_high_Pa - cfg->p_low_Pa;
    c->p_far_Pa =
        cfg->mode == CHAMBER_PUMP ? cfg->p_low_Pa : cfg->p_high_Pa + dp;
    /* the flow through a unit area at dp, then the area for Q_mean */
    Q_mean = kinematics_displacement(&cfg->kin) * cfg->kin.omega_rad_s /
             (2.0 * M_PI);
    unit = valve_plate_flow(&cfg->vp, 1.0, dp, 0.0, c->rho_kg_m3, NULL);
    c->A_load_m2 = Q_mean / unit;
    if (SUNContext_Create(NULL, &c->ctx) != 0) {
        c->ctx = NULL;
        goto out;
    }
    c->y = N_VNew_Serial(c->z + 4, c->ctx);
    if (!c->y)
        goto out;
    N_VConst(0.0, c->y);
    for (i = 0; i < c->z; i++)
        NV_Ith_S(c->y, i) = cfg->p_low_Pa;
    NV_Ith_S(c->y, c->z) = cfg->p_high_Pa;
    if (cv_setup(c))
        goto out;
    return c;
out:
    chamber_destroy(c);
    return NULL;
}

void chamber_destroy(struct chamber *c)
{
    if (!c)
        return;
    CVodeFree(&c->cvode);
    SUNLinSolFree(c->ls);
    SUNMatDestroy(c->J);
    N_VDestroy(c->y);
    N_VDestroy(c->atol);
    SUNContext_Free(&c->ctx);
    free(c);
}

int chamber_reset(struct chamber *c, double t0, const double *p0, double p_hp0)
{
    int i;

    c->errmsg[0] = c->cv_msg[0] = '\0';
    if (!isfinite(t0) || !isfinite(p_hp0))
        return fail(c, SOLVER_EINVAL, "chamber: reset to t = %g, p_HP = %g", t0,
                    p_hp0);
    for (i = 0; i < c->z; i++)
        if (!isfinite(p0[i]))
            return fail(c, SOLVER_EINVAL,
                        "chamber: reset with p[%d] = %g, not finite", i, p0[i]);
    N_VConst(0.0, c->y);
    for (i = 0; i < c->z; i++)
        NV_Ith_S(c->y, i) = p0[i];
    NV_Ith_S(c->y, c->z) = p_hp0;
    c->t = t0;
    c->V_leak_m3 = 0.0;
    c->fresh = 1;
    return cv_check(c, CVodeReInit(c->cvode, t0, c->y), "CVodeReInit");
}

void chamber_set_leakage(struct chamber *c, const double *Q_leak_m3_s)
{
    memcpy(c->Q_leak_m3_s, Q_leak_m3_s, (size_t)c->z * sizeof(double));
}

int chamber_advance(struct chamber *c, double t_out, double *p_Pa,
                    double *p_hp_Pa)
{
    double tret = c->t;
    int rc, i;

    c->errmsg[0] = c->cv_msg[0] = '\0';
    if (!(t_out >= c->t) || !isfinite(t_out))
        return fail(c, SOLVER_EINVAL,
                    "chamber: advance to t = %.9g s, before the state at "
                    "%.9g s",
                    t_out, c->t);
    if (t_out > c->t) {
        /* the stop time keeps CVODE from integrating past t_out with the
         * leakage of this interval */
        rc = cv_check(c, CVodeSetStopTime(c->cvode, t_out), "CVodeSetStopTime");
        if (rc)
            return rc;
        rc = CVode(c->cvode, t_out, c->y, &tret, CV_NORMAL);
        c->fresh = 0;
        for (i = 0; i < c->z; i++)
            c->V_leak_m3 += c->Q_leak_m3_s[i] * (tret - c->t);
        c->t = tret;
        rc = cv_check(c, rc, "CVode");
        if (rc)
            return rc;
        c->t = t_out;
    }
    for (i = 0; i < c->z; i++)
        p_Pa[i] = NV_Ith_S(c->y, i);
    *p_hp_Pa = NV_Ith_S(c->y, c->z);
    return 0;
}

void chamber_get_flows(const struct chamber *c, struct chamber_flows *out)
{
    struct chamber_eval e;

    evaluate(c, c->t, N_VGetArrayPointer(c->y), NV_Ith_S(c->y, c->z), &e);
    *out = e.f;
}

int chamber_rates(const struct chamber *c, double t, const double *p,
                  double p_hp, double *dpdt, double *jac)
{
    double y[CHAMBER_NY] = {0}, ydot[CHAMBER_NY];
    double J[CHAMBER_NY * CHAMBER_NY];
    int z = c->z, n = z + 4, i, j;

    memcpy(y, p, (size_t)z * sizeof(double));
    y[z] = p_hp;
    if (rates(c, t, y, ydot, jac ? J : NULL))
        return SOLVER_ENUMERIC;
    /* the pressures' block of the full system */
    for (i = 0; i <= z; i++) {
        dpdt[i] = ydot[i];
        for (j = 0; jac && j <= z; j++)
            jac[i * (z + 1) + j] = J[i * n + j];
    }
    return 0;
}

void chamber_get_volumes(const struct chamber *c, struct chamber_volumes *v)
{
    v->V_load_m3 = NV_Ith_S(c->y, c->z + 1);
    v->V_hp_m3 = NV_Ith_S(c->y, c->z + 2);
    v->V_lp_m3 = NV_Ith_S(c->y, c->z + 3);
    v->V_leak_m3 = c->V_leak_m3;
}

double chamber_load_area(const struct chamber *c)
{
    return c->A_load_m2;
}

void chamber_set_load_area(struct chamber *c, double A_m2)
{
    c->A_load_m2 = A_m2;
}

void chamber_get_stats(const struct chamber *c, long *steps, long *rhs,
                       long *jac, long *newton)
{
    /* CVodeReInit restarts CVODE's counters, but the linear solver's
     * (Jacobian evaluations) only at the first step after it */
    if (c->fresh) {
        *steps = *rhs = *jac = *newton = 0;
        return;
    }
    if (CVodeGetNumSteps(c->cvode, steps) != CV_SUCCESS)
        *steps = -1;
    if (CVodeGetNumRhsEvals(c->cvode, rhs) != CV_SUCCESS)
        *rhs = -1;
    if (CVodeGetNumJacEvals(c->cvode, jac) != CVLS_SUCCESS)
        *jac = -1;
    if (CVodeGetNumNonlinSolvIters(c->cvode, newton) != CV_SUCCESS)
        *newton = -1;
}

const char *chamber_errmsg(const struct chamber *c)
{
    return c->errmsg;
}
