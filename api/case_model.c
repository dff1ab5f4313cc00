/*
 * case_model.c: the spec tables of the case document, its parse into
 * struct case_model, the defaults that depend on other fields, the
 * canonical writer and the conversions to solver structs.
 *
 * The tables are the single statement of every key, type, unit, range and
 * default; docs/case-format.md describes the same (a unit test checks that
 * every key of these tables appears there). Ranges reject the impossible,
 * not the unusual: a 100 mm piston, a 150 um clearance or a fluid of
 * constant viscosity are cases a designer may want. Cross-field checks are
 * in case_check.c.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "case_check.h"
#include "case_model.h"
#include "json_util.h"
#include "spec.h"

#define REQ SPEC_REQUIRED
#define GT  SPEC_MIN_OPEN /* lower bound open */
#define LT  SPEC_MAX_OPEN /* upper bound open */

/* Bounds shared by many fields. */
#define P_MAX   1e9       /* Pa, absolute pressures: 10 kbar */
#define T_MIN   (-273.15) /* degC, open: above absolute zero */
#define T_MAX   1000.0    /* degC */
#define V_MAX   1000.0    /* m/s, any wall or squeeze velocity */
#define RPM_MAX 1e5
#define H_MAX   1e-3 /* m, a film height or eccentricity */
#define F_MAX   1e6  /* N, a spring or hold-down force */

/* Defaults of the cycle's valve plate and contact model (docs/validation.md
 * says why). */
#define DISCHARGE_COEFFICIENT 0.7
#define YOUNG_MODULUS_PA      1.1e11 /* steel on bronze */
/* A retainer plate of a few millimetres of steel, bent between its guide
 * and the slipper's collar: 1e8 N/m, a micrometre of overlap pushes back
 * with 100 N (docs/case-format.md) */
#define RETAINER_STIFFNESS_N_M 1e8
#define CONTACT_LAYER_M        1e-3
#define BRONZE_E_PA            1.1e11
#define BRONZE_NU              0.34
#define STEEL_E_PA             2.1e11
#define STEEL_NU               0.3

/* The pistons of a case must fit the chamber model and the block gap. */
_Static_assert(CASE_MAX_PISTONS <= CHAMBER_MAX, "pistons beyond chamber.h");

/* Rows of a table for the struct S (#define'd before each table); the key
 * is the member's name. Hand-aligned: clang-format would indent the
 * braces of a macro body as a block. */
/* clang-format off */
#define KEY(m) .key = #m, .offset = offsetof(S, m)
#define HAS(m) .has_offset = offsetof(S, has_##m)
#define NUM(m, u, lo, hi, fl, d)                                              \
    {KEY(m), .type = SPEC_NUMBER, .unit = u, .min = lo, .max = hi,            \
     .flags = (fl), .def = d}
#define OPT(m, u, lo, hi, fl)                                                 \
    {KEY(m), HAS(m), .type = SPEC_NUMBER, .unit = u, .min = lo, .max = hi,    \
     .flags = (fl) | SPEC_OPTIONAL | SPEC_HAS}
#define ARR(m, n, u, lo, hi, fl, d)                                           \
    {KEY(m), .type = SPEC_NUMBER, .len = n, .unit = u, .min = lo, .max = hi,  \
     .flags = (fl), .def_array = d}
#define VAR(m, u, lo, hi, fl)                                                 \
    {KEY(m), .type = SPEC_NUMBER, .len = SPEC_VARLEN,                         \
     .max_len = CASE_MAX_PISTONS, .count_offset = offsetof(S, n_##m),         \
     .unit = u, .min = lo, .max = hi, .flags = (fl)}
#define INT(m, lo, hi, d)                                                     \
    {KEY(m), .type = SPEC_INTEGER, .min = lo, .max = hi, .def = d}
#define GRID(m, d)                                                            \
    {KEY(m), .type = SPEC_INTEGER, .len = 2, .unit = "cells",                 \
     .bounds = grid_bounds, .def_array = d}
#define ENUM(m, names_, fl, d)                                                \
    {KEY(m), .type = SPEC_ENUM, .names = names_, .flags = (fl), .def = d}
#define BOOL(m, d) {KEY(m), .type = SPEC_BOOL, .def = d}
#define OBJ(m, spec) {KEY(m), .type = SPEC_OBJECT, .object = &spec}
#define OBJ_OPT(m, spec)                                                      \
    {KEY(m), HAS(m), .type = SPEC_OBJECT, .object = &spec,                    \
     .flags = SPEC_OPTIONAL | SPEC_HAS}
#define SPEC(rows) {rows, (int)(sizeof(rows) / sizeof(rows[0]))}
/* clang-format on */

static const char *const analysis_names[] = {"gap", "cycle", NULL};
static const char *const interface_names[] = {"piston", "slipper", "block",
                                              NULL};
/* In the order of enum film_cavitation and enum film_walls. */
static const char *const cavitation_names[] = {"none", "half_sommerfeld",
                                               "guembel", "jfo", NULL};
static const char *const walls_names[] = {"adiabatic", "isothermal", NULL};
static const char *const mode_names[] = {"pump", "motor", NULL};
static const char *const gaps_names[] = {"both", "slipper", "block", NULL};
static const char *const parts_names[] = {"symmetric", "full", NULL};
/* In the order of enum cycle_protocol and enum cycle_stepping. */
static const char *const protocol_names[] = {"settled", "paper", NULL};
static const char *const stepping_names[] = {"fast", "careful", NULL};

/* ---- machine ------------------------------------------------------------- */

#define S struct case_piston
static const struct spec_field piston_rows[] = {
    NUM(diameter_m, "m", 1e-3, 0.2, REQ, 0),
    NUM(clearance_m, "m", 0, H_MAX, REQ | GT, 0),
    NUM(bushing_length_m, "m", 0, 1, REQ | GT, 0),
    OPT(length_m, "m", 0, 2, GT),
    OPT(mass_kg, "kg", 0, 100, GT),
    OPT(com_from_ball_m, "m", 0, 2, 0),
};
#undef S

#define S struct case_slipper
static const struct spec_field slipper_rows[] = {
    NUM(pocket_radius_m, "m", 0, 0.5, REQ | GT, 0),
    NUM(outer_radius_m, "m", 0, 0.5, REQ | GT, 0),
    NUM(orifice_diameter_m, "m", 0, 0.05, REQ | GT, 0),
    NUM(orifice_length_m, "m", 0, 1, REQ | GT, 0),
    OPT(mass_kg, "kg", 0, 100, GT),
    OPT(hold_down_N, "N", 0, F_MAX, 0),
    OPT(ball_height_m, "m", 0, 0.5, GT),
    NUM(retainer_play_m, "m", 0, 1e-3, 0, 0),
    NUM(retainer_stiffness_N_m, "N/m", 0, 1e12, GT, RETAINER_STIFFNESS_N_M),
};
#undef S

#define S struct case_block
static const struct spec_field block_rows[] = {
    ARR(sealing_land_m, 4, "m", 0, 1, REQ | GT, NULL),
    {KEY(bearing_land_m), HAS(bearing_land_m), .type = SPEC_NUMBER, .len = 2,
     .unit = "m", .min = 0, .max = 1, .flags = GT | SPEC_NULLABLE | SPEC_HAS},
    OPT(spring_force_N, "N", 0, F_MAX, 0),
    OPT(spline_position_m, "m", -2, 2, 0),
};
#undef S

#define S struct case_valve_plate
static const struct spec_field valve_plate_rows[] = {
    NUM(kidney_angle_deg, "deg", 0, 120, REQ | GT, 0),
    ARR(hp_port_deg, 2, "deg", 0, 360, REQ, NULL),
    ARR(lp_port_deg, 2, "deg", 0, 360, REQ, NULL),
    NUM(groove_angle_deg, "deg", 0, 90, LT, 0),
    NUM(groove_area_m2, "m2", 0, 1e-2, 0, 0),
    NUM(discharge_coefficient, "", 0, 1, GT, DISCHARGE_COEFFICIENT),
    OPT(dead_volume_m3, "m3", 0, 1e-3, GT),
    OPT(hp_volume_m3, "m3", 0, 1, GT),
};
#undef S

#define S struct case_contact
static const struct spec_field contact_rows[] = {
    NUM(young_modulus_Pa, "Pa", 0, 1e13, GT, YOUNG_MODULUS_PA),
    NUM(layer_m, "m", 0, 1, GT, CONTACT_LAYER_M),
};
#undef S

/* Defaults: the slipper and the block's running face bronze, the swash
 * plate and the valve plate steel (the contact model's "steel on
 * bronze"). */
#define S struct case_deformation
static const struct spec_field deformation_rows[] = {
    BOOL(enabled, 0),
    ENUM(gaps, gaps_names, 0, CASE_DEFORM_BOTH),
    NUM(slipper_young_modulus_Pa, "Pa", 0, 1e13, GT, BRONZE_E_PA),
    NUM(slipper_poisson_ratio, "", -1, 0.5, GT, BRONZE_NU),
    NUM(swash_plate_young_modulus_Pa, "Pa", 0, 1e13, GT, STEEL_E_PA),
    NUM(swash_plate_poisson_ratio, "", -1, 0.5, GT, STEEL_NU),
    NUM(block_young_modulus_Pa, "Pa", 0, 1e13, GT, BRONZE_E_PA),
    NUM(block_poisson_ratio, "", -1, 0.5, GT, BRONZE_NU),
    NUM(valve_plate_young_modulus_Pa, "Pa", 0, 1e13, GT, STEEL_E_PA),
    NUM(valve_plate_poisson_ratio, "", -1, 0.5, GT, STEEL_NU),
    {KEY(block_matrix_sha256), HAS(block_matrix_sha256), .type = SPEC_STRING,
     .cap = sizeof(((S *)0)->block_matrix_sha256), .min = CASE_SHA256_HEX,
     .max = CASE_SHA256_HEX, .flags = SPEC_OPTIONAL | SPEC_HAS},
    {KEY(slipper_matrix_sha256), HAS(slipper_matrix_sha256),
     .type = SPEC_STRING, .cap = sizeof(((S *)0)->slipper_matrix_sha256),
     .min = CASE_SHA256_HEX, .max = CASE_SHA256_HEX,
     .flags = SPEC_OPTIONAL | SPEC_HAS},
};
#undef S

static const struct spec_object piston_spec = SPEC(piston_rows);
static const struct spec_object slipper_spec = SPEC(slipper_rows);
static const struct spec_object block_spec = SPEC(block_rows);
static const struct spec_object valve_plate_spec = SPEC(valve_plate_rows);
static const struct spec_object contact_spec = SPEC(contact_rows);
static const struct spec_object deformation_spec = SPEC(deformation_rows);

#define S struct case_machine
static const struct spec_field machine_rows[] = {
    INT(pistons, 3, CASE_MAX_PISTONS, 9),
    OPT(pitch_radius_m, "m", 0, 1, GT),
    OPT(swash_angle_deg, "deg", -45, 45, GT | LT),
    OBJ_OPT(piston, piston_spec),
    OBJ_OPT(slipper, slipper_spec),
    OBJ_OPT(block, block_spec),
    OBJ_OPT(valve_plate, valve_plate_spec),
    OBJ(contact, contact_spec),
    OBJ(deformation, deformation_spec),
};
#undef S

#define S struct case_operating
static const struct spec_field operating_rows[] = {
    ENUM(mode, mode_names, 0, 0),
    NUM(speed_rpm, "rpm", 0, RPM_MAX, REQ | GT, 0),
    NUM(p_high_Pa, "Pa", 0, P_MAX, REQ | GT, 0),
    NUM(p_low_Pa, "Pa", 0, P_MAX, REQ | GT, 0),
    NUM(p_case_Pa, "Pa", 0, P_MAX, 0, 1e5),
    NUM(displacement_fraction, "", 0, 1, GT, 1),
    OPT(T_high_C, "degC", T_MIN, T_MAX, GT),
    OPT(T_low_C, "degC", T_MIN, T_MAX, GT),
    OPT(T_case_C, "degC", T_MIN, T_MAX, GT),
};
#undef S

/* ---- fluid: HLP 32 at 52 degC by default ------------------------------- */

#define S struct case_fluid
static const struct spec_field fluid_rows[] = {
    NUM(density_kg_m3, "kg/m3", 0, 3e4, GT, 849),
    NUM(viscosity_Pa_s, "Pa s", 0, 100, GT, 0.0167),
    NUM(alpha_p_1_Pa, "1/Pa", -1e-8, 1e-7, 0, 1.7e-8),
    NUM(k_T_1_K, "1/K", 0, 0.5, 0, 0.036),
    NUM(T0_C, "degC", T_MIN, T_MAX, GT, 52),
    NUM(bulk_modulus_Pa, "Pa", 0, 1e11, GT, 1.7e9),
    NUM(bulk_modulus_dp, "", 0, 100, 0, 0),
    NUM(cp_J_kgK, "J/(kg K)", 0, 1e5, GT, 2000),
    NUM(conductivity_W_mK, "W/(m K)", 0, 1e3, GT, 0.125),
};
#undef S

/* ---- state, one per interface ------------------------------------------ */

/* What the piston and the slipper state share (for the struct S in
 * effect): a spin, and the two ends of the film, the displacement chamber
 * and the case; their temperatures default to the fluid's T0_C. */
/* clang-format off */
#define SPIN_AND_ENDS                                                         \
    NUM(spin_rpm, "rpm", -RPM_MAX, RPM_MAX, 0, 0),                            \
    NUM(p_chamber_Pa, "Pa", 0, P_MAX, REQ, 0),                                \
    NUM(p_case_Pa, "Pa", 0, P_MAX, 0, 1e5),                                   \
    OPT(T_chamber_C, "degC", T_MIN, T_MAX, GT),                               \
    OPT(T_case_C, "degC", T_MIN, T_MAX, GT)
/* clang-format on */

#define S struct case_piston_state
static const struct spec_field piston_state_rows[] = {
    ARR(eccentricity_m, 4, "m", -H_MAX, H_MAX, REQ, NULL),
    ARR(eccentricity_velocity_m_s, 4, "m/s", -V_MAX, V_MAX, 0, NULL),
    NUM(axial_velocity_m_s, "m/s", -V_MAX, V_MAX, 0, 0),
    SPIN_AND_ENDS,
};
#undef S

#define S struct case_slipper_state
static const struct spec_field slipper_state_rows[] = {
    ARR(film_m, 3, "m", 0, H_MAX, REQ | GT, NULL),
    ARR(film_velocity_m_s, 3, "m/s", -V_MAX, V_MAX, 0, NULL),
    ARR(sliding_velocity_m_s, 2, "m/s", -V_MAX, V_MAX, 0, NULL),
    SPIN_AND_ENDS,
};
#undef S

#define S struct case_block_state
static const struct spec_field block_state_rows[] = {
    ARR(film_m, 3, "m", 0, H_MAX, REQ | GT, NULL),
    ARR(film_velocity_m_s, 3, "m/s", -V_MAX, V_MAX, 0, NULL),
    NUM(speed_rpm, "rpm", -RPM_MAX, RPM_MAX, REQ, 0),
    NUM(shaft_angle_deg, "deg", -360, 360, 0, 0),
    VAR(p_bore_Pa, "Pa", 0, P_MAX, REQ),
    NUM(p_high_Pa, "Pa", 0, P_MAX, REQ, 0),
    NUM(p_low_Pa, "Pa", 0, P_MAX, REQ, 0),
    NUM(p_case_Pa, "Pa", 0, P_MAX, 0, 1e5),
    {KEY(T_bore_C), HAS(T_bore_C), .type = SPEC_NUMBER, .len = SPEC_VARLEN,
     .max_len = CASE_MAX_PISTONS, .count_offset = offsetof(S, n_T_bore_C),
     .unit = "degC", .min = T_MIN, .max = T_MAX,
     .flags = GT | SPEC_OPTIONAL | SPEC_HAS},
    OPT(T_high_C, "degC", T_MIN, T_MAX, GT),
    OPT(T_low_C, "degC", T_MIN, T_MAX, GT),
    OPT(T_case_C, "degC", T_MIN, T_MAX, GT),
};
#undef S

static const struct spec_object piston_state_spec = SPEC(piston_state_rows);
static const struct spec_object slipper_state_spec = SPEC(slipper_state_rows);
static const struct spec_object block_state_spec = SPEC(block_state_rows);

/* The state member's spec, by interface (enum case_interface order). */
static const struct spec_field state_choices[] = {
    {.type = SPEC_OBJECT,
     .object = &piston_state_spec,
     .offset = offsetof(struct case_model, state.piston)},
    {.type = SPEC_OBJECT,
     .object = &slipper_state_spec,
     .offset = offsetof(struct case_model, state.slipper)},
    {.type = SPEC_OBJECT,
     .object = &block_state_spec,
     .offset = offsetof(struct case_model, state.block)},
};

static const struct spec_field *choose_state(const void *base, const char **why)
{
    const struct case_model *m = base;

    if (m->analysis == CASE_CYCLE) {
        *why = "only a gap analysis has a state: a cycle finds its own";
        return NULL;
    }
    if (m->analysis != CASE_GAP || !m->has_interface || m->interface < 0)
        return NULL; /* the error on analysis or interface says why */
    return &state_choices[m->interface];
}

/* ---- numerics ------------------------------------------------------------ */

/* [ni around, nj across]. The defaults are the solver's, chosen by its
 * grid study (docs/verification.md); a canonical case writes its grid
 * out, so a stored case keeps its grid when these change. */
static const double grid_bounds[2][2] = {{8, 1024}, {2, 512}};
static const double grid_piston[2] = {PISTON_GAP_DEFAULT_NI,
                                      PISTON_GAP_DEFAULT_NJ};
static const double grid_slipper[2] = {SLIPPER_GAP_DEFAULT_NI,
                                       SLIPPER_GAP_DEFAULT_NJ};
static const double grid_block[2] = {BLOCK_GAP_DEFAULT_NI,
                                     BLOCK_GAP_DEFAULT_NJ};

#define S struct case_grid
static const struct spec_field grid_rows[] = {
    GRID(piston, grid_piston),
    GRID(slipper, grid_slipper),
    GRID(block, grid_block),
};
#undef S

static const struct spec_object grid_spec = SPEC(grid_rows);

#define S struct case_numerics
static const struct spec_field numerics_rows[] = {
    BOOL(thermal, 0),
    ENUM(cavitation, cavitation_names, 0, FILM_CAV_GUEMBEL),
    NUM(p_cavitation_Pa, "Pa", 0, 1e7, 0, 0),
    ENUM(walls, walls_names, 0, FILM_WALLS_ADIABATIC),
    OPT(wall_temperature_C, "degC", T_MIN, T_MAX, GT),
    NUM(tolerance, "", 1e-14, 0.1, 0, 1e-6),
    INT(max_iterations, 1, 10000, 100),
    NUM(min_film_m, "m", 0, 1e-5, GT, 1e-7),
    OBJ(grid, grid_spec),
    /* the cycle's; the defaults are cycle_numerics_default()'s
     * (test_cycle_case.c compares them) */
    INT(revolutions, 2, 1000, 3),
    INT(max_revolutions, 2, 1000, 12),
    NUM(step_deg, "deg", 0, 10, GT, 0.5),
    NUM(periodic_tolerance, "", 0, 1, GT, 0.01),
    ENUM(protocol, protocol_names, 0, CYCLE_PROTOCOL_SETTLED),
    NUM(drift_tolerance, "", 0, 1, GT, 1e-3),
    NUM(squeeze_tolerance, "", 0, 1, GT, 0.01),
    ENUM(parts, parts_names, 0, CASE_SYMMETRIC),
    ENUM(stepping, stepping_names, 0, CYCLE_STEPPING_FAST),
    NUM(fields_every_deg, "deg", 0, 360, 0, 10),
    NUM(position_tolerance, "", 0, 1, GT, 0.01),
    NUM(newton_tolerance, "", 1e-14, 0.1, 0, 1e-6),
    NUM(initial_slipper_film_m, "m", 0, H_MAX, GT, 10e-6),
    NUM(initial_block_film_m, "m", 0, H_MAX, GT, 2e-6),
    ARR(initial_eccentricity_m, 4, "m", -H_MAX, H_MAX, 0, NULL),
};
#undef S

/* ---- the document -------------------------------------------------------- */

static const struct spec_object machine_spec = SPEC(machine_rows);
static const struct spec_object operating_spec = SPEC(operating_rows);
static const struct spec_object fluid_spec = SPEC(fluid_rows);
static const struct spec_object numerics_spec = SPEC(numerics_rows);

#define S struct case_model
static const struct spec_field case_rows[] = {
    {KEY(name), .type = SPEC_STRING, .cap = sizeof(((S *)0)->name), .min = 1,
     .max = CASE_NAME_CHARS, .def_str = "unnamed"},
    ENUM(analysis, analysis_names, REQ | SPEC_EARLY, 0),
    {KEY(interface), HAS(interface), .type = SPEC_ENUM,
     .names = interface_names, .flags = SPEC_OPTIONAL | SPEC_HAS | SPEC_EARLY},
    {KEY(machine), HAS(machine), .type = SPEC_OBJECT, .object = &machine_spec,
     .flags = REQ | SPEC_HAS},
    OBJ_OPT(operating, operating_spec),
    OBJ(fluid, fluid_spec),
    {.key = "state",
     HAS(state),
     .type = SPEC_OBJECT,
     .choose = choose_state,
     .flags = SPEC_OPTIONAL | SPEC_HAS},
    OBJ(numerics, numerics_spec),
};
#undef S

static const struct spec_object case_spec = SPEC(case_rows);

const struct spec_object *case_model_spec(void)
{
    return &case_spec;
}

const char *case_model_interface_name(int interface)
{
    if (interface < CASE_PISTON || interface > CASE_BLOCK)
        return "";
    return interface_names[interface];
}

double case_model_rad_s(double rpm)
{
    return rpm * 2.0 * M_PI / 60.0;
}

/* ---- defaults that depend on other fields ------------------------------ */

static void default_T(double *T_C, int *has, double T0_C)
{
    if (!*has) {
        *T_C = T0_C;
        *has = 1;
    }
}

/* Whether angle a (deg, any turn) lies on the arc [start, end), as the
 * block gap decides which port a cell is over. */
static int on_arc(double a, const double arc[2])
{
    a = fmod(a, 360.0);
    if (a < 0)
        a += 360.0;
    return a >= arc[0] && a < arc[1];
}

static void fill_block_temperatures(struct case_model *m, double T0_C)
{
    struct case_block_state *b = &m->state.block;
    int k, z = m->machine.pistons;

    default_T(&b->T_high_C, &b->has_T_high_C, T0_C);
    default_T(&b->T_low_C, &b->has_T_low_C, T0_C);
    default_T(&b->T_case_C, &b->has_T_case_C, T0_C);
    if (b->has_T_bore_C || z < 3 || z > CASE_MAX_PISTONS)
        return;
    for (k = 0; k < z; k++) {
        double a = b->shaft_angle_deg + 360.0 * k / z;

        b->T_bore_C[k] = on_arc(a, m->machine.valve_plate.hp_port_deg)
                             ? b->T_high_C
                             : b->T_low_C;
    }
    b->n_T_bore_C = z;
    b->has_T_bore_C = 1;
}

/* The piston's centre of mass halfway along it, the block's spline at
 * the balls' mean position, and the inflow
 * temperatures of the operating point at the fluid's T0_C. */
static void fill_cycle_defaults(struct case_model *m, double T0_C)
{
    struct case_piston *p = &m->machine.piston;
    struct case_operating *o = &m->operating;

    struct case_block *b = &m->machine.block;

    if (m->machine.has_piston && p->has_length_m && isfinite(p->length_m) &&
        !p->has_com_from_ball_m) {
        p->com_from_ball_m = 0.5 * p->length_m;
        p->has_com_from_ball_m = 1;
    }
    /* the spline where the balls sit on average, l_K - R_B tan(beta): the
     * swash plate's lateral reaction then tilts the block only by how
     * far each ball is from its mean */
    if (m->machine.has_piston && m->machine.has_block && p->has_length_m &&
        m->machine.has_pitch_radius_m && m->machine.has_swash_angle_deg &&
        !b->has_spline_position_m) {
        b->spline_position_m =
            p->length_m - m->machine.pitch_radius_m *
                              tan(m->machine.swash_angle_deg * M_PI / 180.0);
        b->has_spline_position_m = isfinite(b->spline_position_m);
    }
    if (!m->has_operating)
        return;
    default_T(&o->T_high_C, &o->has_T_high_C, T0_C);
    default_T(&o->T_low_C, &o->has_T_low_C, T0_C);
    default_T(&o->T_case_C, &o->has_T_case_C, T0_C);
}

static void fill_defaults(struct case_model *m)
{
    double T0 = m->fluid.T0_C;

    default_T(&m->numerics.wall_temperature_C,
              &m->numerics.has_wall_temperature_C, T0);
    fill_cycle_defaults(m, T0);
    if (m->analysis != CASE_GAP || !m->has_state)
        return;
    switch (m->interface) {
    case CASE_PISTON:
        default_T(&m->state.piston.T_chamber_C,
                  &m->state.piston.has_T_chamber_C, T0);
        default_T(&m->state.piston.T_case_C, &m->state.piston.has_T_case_C, T0);
        break;
    case CASE_SLIPPER:
        default_T(&m->state.slipper.T_chamber_C,
                  &m->state.slipper.has_T_chamber_C, T0);
        default_T(&m->state.slipper.T_case_C, &m->state.slipper.has_T_case_C,
                  T0);
        break;
    case CASE_BLOCK:
        fill_block_temperatures(m, T0);
        break;
    }
}

/* ---- parse and write ----------------------------------------------------- */

int case_model_parse(const char *json, size_t len, struct case_model *m,
                     struct api_errors *err)
{
    cJSON *root;
    int rc = API_OK;

    memset(m, 0, sizeof(*m));
    rc = json_util_parse(json, len, &root, err);
    if (rc != API_OK)
        return rc;
    if (!cJSON_IsObject(root)) {
        spec_error(err, "", "a case must be a JSON object (got %s)",
                   cJSON_IsArray(root) ? "an array" : "a single value");
        rc = API_EINVALID;
        goto out;
    }
    spec_parse(&case_spec, root, "", m, err);
    case_check(m, err);
    fill_defaults(m);
    if (err->n > 0 || err->truncated)
        rc = API_EINVALID;
out:
    cJSON_Delete(root);
    return rc;
}

int case_model_write(const struct case_model *m, char **out)
{
    cJSON *root = cJSON_CreateObject();
    int rc = API_ENOMEM;

    *out = NULL;
    if (!root || spec_write(&case_spec, m, root))
        goto out;
    *out = cJSON_PrintUnformatted(root);
    if (*out)
        rc = API_OK;
out:
    cJSON_Delete(root);
    return rc;
}

/* ---- the solver's view ----------------------------------------------------
 */

void case_model_fluid(const struct case_model *m, struct fluid *f)
{
    const struct case_fluid *c = &m->fluid;

    f->rho0_kg_m3 = c->density_kg_m3;
    f->mu0_Pa_s = c->viscosity_Pa_s;
    f->alpha_p_1_Pa = c->alpha_p_1_Pa;
    f->k_T_1_K = c->k_T_1_K;
    f->T0_C = c->T0_C;
    f->K0_Pa = c->bulk_modulus_Pa;
    f->K1 = c->bulk_modulus_dp;
    f->cp_J_kgK = c->cp_J_kgK;
    f->lambda_W_mK = c->conductivity_W_mK;
}

void case_model_film_options(const struct case_model *m, struct film_options *o)
{
    const struct case_numerics *n = &m->numerics;
    static const enum film_cavitation cav[] = {FILM_CAV_NONE,
                                               FILM_CAV_HALF_SOMMERFELD,
                                               FILM_CAV_GUEMBEL, FILM_CAV_JFO};

    film_options_default(o);
    if (n->cavitation >= 0 && n->cavitation < 4)
        o->cavitation = cav[n->cavitation];
    o->p_cav_Pa = n->p_cavitation_Pa;
    o->thermal = n->thermal;
    o->walls = n->walls == 1 ? FILM_WALLS_ISOTHERMAL : FILM_WALLS_ADIABATIC;
    o->wall_T_C = n->wall_temperature_C;
    o->tol = n->tolerance;
    o->max_iter = n->max_iterations;
    o->h_floor_m = n->min_film_m;
    o->want_unit = 1;
    o->warm_start = 0;
}

void case_model_piston(const struct case_model *m, struct piston_geometry *g,
                       struct piston_state *s)
{
    const struct case_piston *p = &m->machine.piston;
    const struct case_piston_state *c = &m->state.piston;

    memset(g, 0, sizeof(*g));
    memset(s, 0, sizeof(*s));
    g->diameter_m = p->diameter_m;
    g->clearance_m = p->clearance_m;
    g->bushing_length_m = p->bushing_length_m;
    memcpy(s->e_m, c->eccentricity_m, sizeof(s->e_m));
    memcpy(s->de_m_s, c->eccentricity_velocity_m_s, sizeof(s->de_m_s));
    s->v_axial_m_s = c->axial_velocity_m_s;
    s->omega_rad_s = case_model_rad_s(c->spin_rpm);
    s->p_chamber_Pa = c->p_chamber_Pa;
    s->p_case_Pa = c->p_case_Pa;
    s->T_chamber_C = c->T_chamber_C;
    s->T_case_C = c->T_case_C;
}

void case_model_slipper(const struct case_model *m, struct slipper_geometry *g,
                        struct slipper_state *s)
{
    const struct case_slipper *p = &m->machine.slipper;
    const struct case_slipper_state *c = &m->state.slipper;

    memset(g, 0, sizeof(*g));
    memset(s, 0, sizeof(*s));
    g->pocket_radius_m = p->pocket_radius_m;
    g->outer_radius_m = p->outer_radius_m;
    g->orifice_diameter_m = p->orifice_diameter_m;
    g->orifice_length_m = p->orifice_length_m;
    memcpy(s->h_m, c->film_m, sizeof(s->h_m));
    memcpy(s->dh_m_s, c->film_velocity_m_s, sizeof(s->dh_m_s));
    memcpy(s->u_m_s, c->sliding_velocity_m_s, sizeof(s->u_m_s));
    s->omega_rad_s = case_model_rad_s(c->spin_rpm);
    s->p_chamber_Pa = c->p_chamber_Pa;
    s->p_case_Pa = c->p_case_Pa;
    s->T_chamber_C = c->T_chamber_C;
    s->T_case_C = c->T_case_C;
}

void case_model_block(const struct case_model *m, struct block_geometry *g,
                      struct block_state *s)
{
    const struct case_block *p = &m->machine.block;
    const struct case_valve_plate *v = &m->machine.valve_plate;
    const struct case_block_state *c = &m->state.block;
    int k;

    memset(g, 0, sizeof(*g));
    memset(s, 0, sizeof(*s));
    g->pistons = m->machine.pistons;
    memcpy(g->r_seal_m, p->sealing_land_m, sizeof(g->r_seal_m));
    if (p->has_bearing_land_m)
        memcpy(g->r_bearing_m, p->bearing_land_m, sizeof(g->r_bearing_m));
    g->kidney_angle_deg = v->kidney_angle_deg;
    memcpy(g->hp_port_deg, v->hp_port_deg, sizeof(g->hp_port_deg));
    memcpy(g->lp_port_deg, v->lp_port_deg, sizeof(g->lp_port_deg));
    memcpy(s->h_m, c->film_m, sizeof(s->h_m));
    memcpy(s->dh_m_s, c->film_velocity_m_s, sizeof(s->dh_m_s));
    s->omega_rad_s = case_model_rad_s(c->speed_rpm);
    s->phi_deg = c->shaft_angle_deg;
    for (k = 0; k < g->pistons && k < BLOCK_MAX_PISTONS; k++) {
        s->p_bore_Pa[k] = c->p_bore_Pa[k];
        s->T_bore_C[k] = c->T_bore_C[k];
    }
    s->p_high_Pa = c->p_high_Pa;
    s->p_low_Pa = c->p_low_Pa;
    s->p_case_Pa = c->p_case_Pa;
    s->T_high_C = c->T_high_C;
    s->T_low_C = c->T_low_C;
    s->T_case_C = c->T_case_C;
}

int case_model_deforms(const struct case_model *m, int interface)
{
    const struct case_deformation *d = &m->machine.deformation;

    if (!d->enabled)
        return 0;
    if (interface == CASE_SLIPPER)
        return d->gaps != CASE_DEFORM_BLOCK;
    if (interface == CASE_BLOCK)
        return d->gaps != CASE_DEFORM_SLIPPER;
    return 0;
}

int case_model_elastic(const struct case_model *m, int interface,
                       struct gap_elastic_options *o)
{
    const struct case_deformation *d = &m->machine.deformation;

    if (!case_model_deforms(m, interface))
        return 0;
    gap_elastic_options_default(o);
    if (interface == CASE_SLIPPER) {
        o->part.E_Pa = d->slipper_young_modulus_Pa;
        o->part.nu = d->slipper_poisson_ratio;
        o->counter.E_Pa = d->swash_plate_young_modulus_Pa;
        o->counter.nu = d->swash_plate_poisson_ratio;
    } else {
        o->part.E_Pa = d->block_young_modulus_Pa;
        o->part.nu = d->block_poisson_ratio;
        o->counter.E_Pa = d->valve_plate_young_modulus_Pa;
        o->counter.nu = d->valve_plate_poisson_ratio;
    }
    return 1;
}

void case_model_grid(const struct case_model *m, int interface, int *ni,
                     int *nj)
{
    const int *g = interface == CASE_SLIPPER ? m->numerics.grid.slipper
                   : interface == CASE_BLOCK ? m->numerics.grid.block
                                             : m->numerics.grid.piston;

    *ni = g[0];
    *nj = g[1];
}
