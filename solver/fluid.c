/*
 * fluid.c: viscosity, density and bulk modulus of the fluid (see fluid.h).
 */
#include <math.h>

#include "fluid.h"

double fluid_piezo_exponent(double alpha_p_1_Pa, double p_Pa)
{
    double x = alpha_p_1_Pa * (p_Pa > 0.0 ? p_Pa : 0.0);

    return x < FLUID_PIEZO_CAP ? x : FLUID_PIEZO_CAP;
}

double fluid_viscosity(const struct fluid *f, double p_Pa, double T_C)
{
    double xT = f->k_T_1_K * (T_C - f->T0_C);

    if (xT > FLUID_EXPONENT_CAP)
        xT = FLUID_EXPONENT_CAP;
    else if (xT < -FLUID_EXPONENT_CAP)
        xT = -FLUID_EXPONENT_CAP;
    return f->mu0_Pa_s * exp(fluid_piezo_exponent(f->alpha_p_1_Pa, p_Pa) - xT);
}

double fluid_reduced_pressure(double a, double p)
{
    if (a == 0.0)
        return p;
    if (a > 0.0 && a * p > FLUID_PIEZO_CAP)
        return -expm1(-FLUID_PIEZO_CAP) / a +
               (p - FLUID_PIEZO_CAP / a) * exp(-FLUID_PIEZO_CAP);
    return -expm1(-a * p) / a;
}

double fluid_pressure_from_reduced(double a, double q, double *dpdq)
{
    double d, p;

    if (a == 0.0) {
        d = 1.0;
        p = q;
    } else {
        if (a > 0.0 && a * q > FLUID_PIEZO_CAP_AQ) {
            d = FLUID_PIEZO_CAP_EXP;
            p = FLUID_PIEZO_CAP / a + (q - FLUID_PIEZO_CAP_AQ / a) * d;
        } else {
            d = 1.0 / (1.0 - a * q);
            p = -log1p(-a * q) / a;
        }
    }
    if (dpdq)
        *dpdq = d;
    return p;
}

double fluid_pressure_viscosity_from_reduced(double a, double q, double mu_T,
                                             double *mu)
{
    double d, p = fluid_pressure_from_reduced(a, q, &d);

    *mu = q > 0.0 ? mu_T * d : mu_T;
    return p;
}

double fluid_bulk_modulus(const struct fluid *f, double p_Pa)
{
    return f->K0_Pa + f->K1 * p_Pa;
}

double fluid_density(const struct fluid *f, double p_Pa)
{
    if (f->K1 == 0.0)
        return f->rho0_kg_m3 * exp(p_Pa / f->K0_Pa);
    return f->rho0_kg_m3 * pow(1.0 + f->K1 * p_Pa / f->K0_Pa, 1.0 / f->K1);
}
