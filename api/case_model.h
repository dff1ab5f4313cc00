/*
 * case_model.h: a design case as C structs, parsed and validated from its
 * JSON (../docs/case-format.md), and turned into the solver's structs.
 *
 * Every member is named exactly as its JSON key (the spec tables in
 * case_model.c take the key from the member name), in SI units with the
 * unit in the name; angles in degrees, speeds in rpm, as in the document.
 * After a successful case_model_parse() every field the chosen analysis
 * uses is filled, defaults included (has_X flags say which optional
 * fields are present; defaults that depend on other fields, like the
 * temperatures that default to the fluid's T0_C, are filled too), and
 * every cross-field check has passed. The conversions to solver structs
 * only copy and convert units: they never fail and never re-parse.
 */
#ifndef SWASHGAP_CASE_MODEL_H
#define SWASHGAP_CASE_MODEL_H

#include <stddef.h>

#include "case.h"
#include "solver/block_gap.h"
#include "solver/cycle.h"
#include "solver/film.h"
#include "solver/fluid.h"
#include "solver/gap_elastic.h"
#include "solver/piston_gap.h"
#include "solver/slipper_gap.h"

#define CASE_NAME_CHARS  128
#define CASE_MAX_PISTONS BLOCK_MAX_PISTONS
#define CASE_MAX_CELLS   262144 /* ni * nj of one gap grid */
/* A cycle's work and output, bounded so that no case can hold a worker
 * for days or fill its memory: output steps of all revolutions times the
 * bodies simulated (max_revolutions * 360 / step_deg * (2 z' + 1), z' = 1
 * or z), and the values of the fields kept over the last revolution. */
#define CASE_MAX_BODY_STEPS   10000000L
#define CASE_MAX_FIELD_VALUES 50000000L
/* The valve plate's laminar-turbulent transition (valve_plate.h), not a
 * case field: it only keeps the orifice law smooth through dp = 0. */
#define CASE_DP_TRANSITION_PA 1e4

enum case_analysis { CASE_GAP, CASE_CYCLE };
enum case_interface { CASE_PISTON, CASE_SLIPPER, CASE_BLOCK };

struct case_piston {
    double diameter_m, clearance_m, bushing_length_m;
    /* optional, a cycle needs them */
    double length_m, mass_kg;
    double com_from_ball_m; /* default: length_m / 2 */
    int has_length_m, has_mass_kg, has_com_from_ball_m;
};

struct case_slipper {
    double pocket_radius_m, outer_radius_m;
    double orifice_diameter_m, orifice_length_m;
    /* optional, a cycle needs them */
    double mass_kg, hold_down_N, ball_height_m;
    int has_mass_kg, has_hold_down_N, has_ball_height_m;
    /* the retainer's stop (cycle): 0 play for none */
    double retainer_play_m, retainer_stiffness_N_m;
};

struct case_block {
    double sealing_land_m[4]; /* R1 < R2 < R3 < R4 */
    double bearing_land_m[2]; /* R5 < R6, if has_ */
    double spring_force_N;    /* optional (cycle) */
    double spline_position_m; /* where the shaft carries the block, from
                                 the bushings' chamber end (cycle);
                                 default: the balls' mean position */
    int has_bearing_land_m, has_spring_force_N, has_spline_position_m;
};

struct case_valve_plate {
    double kidney_angle_deg;
    double hp_port_deg[2], lp_port_deg[2];   /* [start, end], 0..360 */
    double groove_angle_deg, groove_area_m2; /* V-notches (cycle) */
    double discharge_coefficient;            /* of the ports (cycle) */
    /* optional, a cycle needs them */
    double dead_volume_m3, hp_volume_m3;
    int has_dead_volume_m3, has_hp_volume_m3;
};

/* Solid contact below the film floor (paper sec. 5): the contact pressure
 * is the overlap times young_modulus_Pa / layer_m. */
struct case_contact {
    double young_modulus_Pa, layer_m;
};

/* Which gaps machine.deformation makes elastic (gaps_names). */
enum case_deformed_gaps {
    CASE_DEFORM_BOTH,
    CASE_DEFORM_SLIPPER,
    CASE_DEFORM_BLOCK
};

/* The elastic deformation of the slipper and block gaps' faces (issue 13,
 * solver/gap_elastic.h): off unless enabled; the gaps it makes elastic;
 * each part's Young's modulus and Poisson ratio, two half-spaces per gap;
 * or, for the block gap and the slipper gap, the finite-element influence
 * matrix named by its SHA-256 (case_matrix.h), whose faces replace that
 * gap's two half-spaces. */
struct case_deformation {
    int enabled;
    int gaps; /* enum case_deformed_gaps */
    double slipper_young_modulus_Pa, slipper_poisson_ratio;
    double swash_plate_young_modulus_Pa, swash_plate_poisson_ratio;
    double block_young_modulus_Pa, block_poisson_ratio;
    double valve_plate_young_modulus_Pa, valve_plate_poisson_ratio;
    char block_matrix_sha256[CASE_SHA256_HEX + 1]; /* lowercase hex */
    int has_block_matrix_sha256;
    char slipper_matrix_sha256[CASE_SHA256_HEX + 1]; /* lowercase hex */
    int has_slipper_matrix_sha256;
};

struct case_machine {
    int pistons;
    double pitch_radius_m, swash_angle_deg; /* optional (cycle) */
    struct case_piston piston;
    struct case_slipper slipper;
    struct case_block block;
    struct case_valve_plate valve_plate;
    struct case_contact contact;
    struct case_deformation deformation;
    int has_pitch_radius_m, has_swash_angle_deg;
    int has_piston, has_slipper, has_block, has_valve_plate;
};

/* The operating point of a cycle. */
struct case_operating {
    int mode; /* 0 pump, 1 motor */
    double speed_rpm, p_high_Pa, p_low_Pa, p_case_Pa;
    double displacement_fraction;
    double T_high_C, T_low_C, T_case_C; /* default: fluid T0_C */
    int has_T_high_C, has_T_low_C, has_T_case_C;
};

struct case_fluid {
    double density_kg_m3, viscosity_Pa_s, alpha_p_1_Pa, k_T_1_K, T0_C;
    double bulk_modulus_Pa, bulk_modulus_dp, cp_J_kgK, conductivity_W_mK;
};

struct case_piston_state {
    double eccentricity_m[4], eccentricity_velocity_m_s[4];
    double axial_velocity_m_s, spin_rpm;
    double p_chamber_Pa, p_case_Pa;
    double T_chamber_C, T_case_C; /* default: fluid T0_C */
    int has_T_chamber_C, has_T_case_C;
};

struct case_slipper_state {
    double film_m[3], film_velocity_m_s[3], sliding_velocity_m_s[2];
    double spin_rpm, p_chamber_Pa, p_case_Pa;
    double T_chamber_C, T_case_C; /* default: fluid T0_C */
    int has_T_chamber_C, has_T_case_C;
};

struct case_block_state {
    double film_m[3], film_velocity_m_s[3];
    double speed_rpm, shaft_angle_deg;
    double p_bore_Pa[CASE_MAX_PISTONS]; /* n_p_bore_Pa == pistons */
    double p_high_Pa, p_low_Pa, p_case_Pa;
    double T_bore_C[CASE_MAX_PISTONS];  /* default: T_high_C for a
                                           kidney centre over the HP
                                           port, else T_low_C */
    double T_high_C, T_low_C, T_case_C; /* default: fluid T0_C */
    int n_p_bore_Pa, n_T_bore_C;
    int has_T_bore_C, has_T_high_C, has_T_low_C, has_T_case_C;
};

/* Only the member named by `interface` is parsed and used. */
struct case_state {
    struct case_piston_state piston;
    struct case_slipper_state slipper;
    struct case_block_state block;
};

/* Each gap's grid: [ni around, nj across]. */
struct case_grid {
    int piston[2], slipper[2], block[2];
};

enum case_parts { CASE_SYMMETRIC, CASE_FULL };

struct case_numerics {
    int thermal;
    int cavitation; /* index of cavitation_names */
    double p_cavitation_Pa;
    int walls;                 /* 0 adiabatic, 1 isothermal */
    double wall_temperature_C; /* default: fluid T0_C */
    double tolerance;
    int max_iterations;
    double min_film_m;
    struct case_grid grid;
    /* a cycle's (written for every case, used by a cycle only) */
    int revolutions, max_revolutions;
    double step_deg, periodic_tolerance;
    int protocol; /* enum cycle_protocol */
    double drift_tolerance, squeeze_tolerance;
    int parts;    /* enum case_parts */
    int stepping; /* enum cycle_stepping */
    double fields_every_deg, position_tolerance, newton_tolerance;
    double initial_slipper_film_m, initial_block_film_m;
    double initial_eccentricity_m[4];
    int has_wall_temperature_C;
};

struct case_model {
    char name[CASE_NAME_CHARS * 4 + 1]; /* UTF-8 */
    int analysis;                       /* enum case_analysis */
    int interface;                      /* enum case_interface */
    struct case_machine machine;
    struct case_operating operating;
    struct case_fluid fluid;
    struct case_state state;
    struct case_numerics numerics;
    int has_interface, has_machine, has_operating, has_state;
};

struct spec_object;

/* Parses and validates the case json[0..len) into m (overwritten). Returns
 * API_OK, API_EINVALID with err filled (a syntax error, or field errors
 * in document order followed by the cross-field ones), or API_ENOMEM.
 * Thread-safe; m and err belong to the caller. */
int case_model_parse(const char *json, size_t len, struct case_model *m,
                     struct api_errors *err);

/* Writes m, parsed by case_model_parse(), as canonical JSON: every key in
 * table order, every default present, compact. Returns API_OK with *out
 * (malloc'd through cJSON's allocator: free() it unless the program
 * installed other cJSON hooks, then cJSON_free() it) or API_ENOMEM. */
int case_model_write(const struct case_model *m, char **out);

/* The spec of the whole document (for tests and documentation). */
const struct spec_object *case_model_spec(void);

/* The interface's name as in the document ("piston"), "" if out of
 * range. */
const char *case_model_interface_name(int interface);

/* rpm to rad/s: rpm * 2 pi / 60. */
double case_model_rad_s(double rpm);

/* The solver's view of a case that case_model_parse() accepted: each
 * fills its output structs completely (zeroing what the case does not
 * set), converting rpm to rad/s; none fails or allocates, and all are
 * thread-safe. The fluid and the film options are those of every gap;
 * the geometry and state of one gap are those of machine/<interface> and
 * state (the block's also machine/valve_plate and machine/pistons). */
void case_model_fluid(const struct case_model *m, struct fluid *f);
void case_model_film_options(const struct case_model *m,
                             struct film_options *o);
void case_model_piston(const struct case_model *m, struct piston_geometry *g,
                       struct piston_state *s);
void case_model_slipper(const struct case_model *m, struct slipper_geometry *g,
                        struct slipper_state *s);
void case_model_block(const struct case_model *m, struct block_geometry *g,
                      struct block_state *s);

/* Whether machine/deformation makes the faces of the gap of interface
 * (CASE_SLIPPER, CASE_BLOCK) elastic: enabled, and that gap among its
 * gaps. The piston's never. */
int case_model_deforms(const struct case_model *m, int interface);

/* The elastic faces of the slipper's (interface CASE_SLIPPER) or the
 * block's gap (CASE_BLOCK) into o (gap_elastic_options_default() with the
 * case's moduli and ratios): returns 1 if case_model_deforms() that gap,
 * else 0 (o then untouched). */
int case_model_elastic(const struct case_model *m, int interface,
                       struct gap_elastic_options *o);

/* The grid of one interface: *ni cells around, *nj across. */
void case_model_grid(const struct case_model *m, int interface, int *ni,
                     int *nj);

/* The solver's view of a cycle case that case_model_parse() accepted
 * (case_model_cycle.c): fills every member of the three structs of
 * solver/cycle.h, starting from cycle_numerics_default(), converting
 * degrees to radians and rpm to rad/s. The valve plate's kidney radii are
 * the block's R2 and R3 (machine/block/sealing_land_m[1], [2]); the
 * contact stiffness is young_modulus_Pa / layer_m. Never fails, never
 * allocates; thread-safe. */
void case_model_cycle(const struct case_model *m, struct cycle_machine *mc,
                      struct cycle_operating *op, struct cycle_numerics *nu);

#endif
