/*
 * fluid.c: viscosity, density and bulk modulus of the fluid (see fluid.h).
 */
#include <math.h>

#include "fluid.h"

double fluid_viscosity(const struct fluid *f, double p_Pa, double T_C)
{
    double p = p_Pa > 0.0 ? p_Pa : 0.0;

    return f->mu0_Pa_s *
           exp(f->alpha_p_1_Pa * p - f->k_T_1_K * (T_C - f->T0_C));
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
