/*
 * fluid.h: properties of the hydraulic fluid as functions of state.
 *
 * Viscosity after paper eq. 10, mu = mu0 * exp(alpha_p * p - k_T * (T - T0)),
 * with p the absolute pressure (mu0 is the viscosity at p = 0 and T = T0).
 * Bulk modulus linear in pressure, K(p) = K0 + K1 * p, and the density that
 * follows from it, d(rho)/dp = rho / K:
 *   rho(p) = rho0 * (1 + K1 p / K0)^(1/K1),  or rho0 * exp(p / K0) for K1 = 0.
 * A constant-property fluid is alpha_p = k_T = 0 (and K1 = 0).
 * Units: SI, temperatures in degrees Celsius.
 */
#ifndef SWASHGAP_FLUID_H
#define SWASHGAP_FLUID_H

struct fluid {
    double rho0_kg_m3;   /* density at p = 0 */
    double mu0_Pa_s;     /* dynamic viscosity at p = 0, T = T0 */
    double alpha_p_1_Pa; /* pressure coefficient of viscosity */
    double k_T_1_K;      /* temperature coefficient of viscosity */
    double T0_C;         /* reference temperature of mu0 */
    double K0_Pa;        /* bulk modulus at p = 0 */
    double K1;           /* dK/dp, dimensionless (0: constant K) */
    double cp_J_kgK;     /* specific heat capacity */
    double lambda_W_mK;  /* thermal conductivity */
};

/* Eq. 10 holds while alpha_p p <= FLUID_PIEZO_CAP; beyond, the viscosity
 * stays at its value there (see fluid.c). The temperature part of the
 * exponent is kept within +-FLUID_EXPONENT_CAP. */
#define FLUID_PIEZO_CAP    3.0
#define FLUID_EXPONENT_CAP 20.0
/* a q where the cap begins, 1 - exp(-FLUID_PIEZO_CAP), and exp(
 * FLUID_PIEZO_CAP): literals, where expm1() and exp() would be called at
 * every cell of every solve (test_fluid checks them) */
#define FLUID_PIEZO_CAP_AQ  0.950212931632136
#define FLUID_PIEZO_CAP_EXP 20.085536923187668

/* Dynamic viscosity (Pa s) at absolute pressure p_Pa and temperature T_C.
 * Negative pressures are evaluated at p = 0: a film never carries tension.
 * Beyond alpha_p p = FLUID_PIEZO_CAP the pressure part stays constant.
 * This is the one viscosity law: the Reynolds solve's reduced pressure
 * below is its exact transform, and shear, friction and dissipation use
 * it directly. */
double fluid_viscosity(const struct fluid *f, double p_Pa, double T_C);

/* The pressure part of the viscosity's exponent, min(alpha_p max(p, 0),
 * FLUID_PIEZO_CAP) for alpha_p >= 0. */
double fluid_piezo_exponent(double alpha_p_1_Pa, double p_Pa);

/* Reduced pressure of the piezoviscous Reynolds equation: with mu =
 * mu_T exp(a p), q = (1 - exp(-a p)) / a has dq/dp = mu_T / mu, which
 * makes the Poiseuille term linear in q. Beyond a p = FLUID_PIEZO_CAP,
 * where the viscosity stops growing, q continues linearly with the slope
 * exp(-FLUID_PIEZO_CAP); a = 0 gives q = p. */
double fluid_reduced_pressure(double alpha_p_1_Pa, double p_Pa);

/* The inverse of fluid_reduced_pressure(), and dp/dq there (if dpdq is
 * not NULL): finite for every q, where the pure Barus law would run away
 * at q = 1/a. */
double fluid_pressure_from_reduced(double alpha_p_1_Pa, double q, double *dpdq);

/* The pressure at reduced pressure q, as fluid_pressure_from_reduced(),
 * and in mu the viscosity there from mu_T, that of the temperature alone
 * (fluid_viscosity(f, 0, T)): exp(a p) is dp/dq, so no exp() is needed
 * (for p <= 0 the factor is 1, as in fluid_viscosity()). */
double fluid_pressure_viscosity_from_reduced(double alpha_p_1_Pa, double q,
                                             double mu_T, double *mu);

/* Density (kg/m^3) at absolute pressure p_Pa (temperature-independent). */
double fluid_density(const struct fluid *f, double p_Pa);

/* Isentropic bulk modulus (Pa) at absolute pressure p_Pa. */
double fluid_bulk_modulus(const struct fluid *f, double p_Pa);

#endif
