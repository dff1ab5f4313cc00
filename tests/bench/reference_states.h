/*
 * reference_states.h: one representative state of each gap of the
 * reference 75 cm^3 pump (../shared/reference/reference-75cc.md) in its
 * high-pressure phase, shared by the grid study, the convergence tests and
 * the benchmarks so that they all measure the same thing.
 */
#ifndef SWASHGAP_REFERENCE_STATES_H
#define SWASHGAP_REFERENCE_STATES_H

#include "solver/block_gap.h"
#include "solver/piston_gap.h"
#include "solver/slipper_gap.h"

static const struct fluid ref_fluid = {.rho0_kg_m3 = 849.0,
                                       .mu0_Pa_s = 0.0167,
                                       .alpha_p_1_Pa = 1.7e-8,
                                       .k_T_1_K = 0.036,
                                       .T0_C = 52.0,
                                       .K0_Pa = 1.7e9,
                                       .K1 = 0.0,
                                       .cp_J_kgK = 2000.0,
                                       .lambda_W_mK = 0.125};

static const struct piston_geometry ref_piston_geo = {
    .diameter_m = 0.021, .clearance_m = 10e-6, .bushing_length_m = 0.040};

/* Mid delivery stroke: piston moving into the bore at 3 m/s, spinning
 * with the shaft, tilted in the bushing. */
static const struct piston_state ref_piston_state = {
    .e_m = {4e-6, 2e-6, -3e-6, 1e-6},
    .de_m_s = {0, 0, 0, 0},
    .v_axial_m_s = -3.0,
    .omega_rad_s = 314.159,
    .p_chamber_Pa = 220e5,
    .p_case_Pa = 1e5,
    .T_chamber_C = 52.0,
    .T_case_C = 52.0};

static const struct slipper_geometry ref_slipper_geo = {
    .pocket_radius_m = 0.009,
    .outer_radius_m = 0.013,
    .orifice_diameter_m = 1.0e-3,
    .orifice_length_m = 0.08};

/* Sliding at the pitch circle's speed, slightly tilted, 10 um. */
static const struct slipper_state ref_slipper_state = {
    .h_m = {10e-6, 12e-6, 9e-6},
    .dh_m_s = {0, 0, 0},
    .u_m_s = {12.4, 0.0},
    .omega_rad_s = 0.0,
    .p_chamber_Pa = 220e5,
    .p_case_Pa = 1e5,
    .T_chamber_C = 52.0,
    .T_case_C = 52.0};

static const struct block_geometry ref_block_geo = {
    .pistons = 9,
    .r_seal_m = {0.0315, 0.0350, 0.0440, 0.0475},
    .r_bearing_m = {0.050, 0.056},
    .kidney_angle_deg = 26.0,
    .hp_port_deg = {15.0, 165.0},
    .lp_port_deg = {195.0, 345.0}};

/* 3000 rpm, a tilted 2-3 um film; a bore whose kidney overlaps the
 * high-pressure port (15..165 deg) is at high pressure, the others low. */
static inline struct block_state ref_block_state(void)
{
    struct block_state st = {.h_m = {2.5e-6, 3.0e-6, 2.0e-6},
                             .omega_rad_s = 314.159,
                             .phi_deg = 10.0,
                             .p_high_Pa = 220e5,
                             .p_low_Pa = 20e5,
                             .p_case_Pa = 1e5,
                             .T_high_C = 52.0,
                             .T_low_C = 52.0,
                             .T_case_C = 52.0};
    int k;

    for (k = 0; k < 9; k++) {
        double a = 10.0 + 40.0 * k;

        st.p_bore_Pa[k] = (a + 13.0 > 15.0 && a - 13.0 < 165.0) ? 220e5 : 20e5;
        st.T_bore_C[k] = 52.0;
    }
    return st;
}

#endif
