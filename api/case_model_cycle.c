/*
 * case_model_cycle.c: the solver's view of a cycle case (case_model.h):
 * struct case_model to the three structs of solver/cycle.h.
 *
 * Like the gap conversions it only copies and converts units (degrees to
 * radians, rpm to rad/s): case_model_parse() has checked every value and
 * every relation between them (case_check.c), so nothing here can fail.
 * The geometry of each part is the gap conversion's (case_model_piston()
 * and friends, whose states a cycle does not use); the numerics start
 * from cycle_numerics_default(), so that a member cycle.h adds later has
 * the solver's default until the case format learns it.
 */
#include <math.h>
#include <string.h>

#include "case_model.h"

static double rad(double deg)
{
    return deg * M_PI / 180.0;
}

static void machine(const struct case_model *m, struct cycle_machine *mc)
{
    const struct case_machine *c = &m->machine;
    const struct case_valve_plate *v = &c->valve_plate;
    struct piston_state ps;
    struct slipper_state ss;
    struct block_state bs;

    memset(mc, 0, sizeof(*mc));
    mc->z = c->pistons;
    mc->R_B_m = c->pitch_radius_m;
    mc->beta_max_rad = rad(c->swash_angle_deg);
    case_model_piston(m, &mc->piston, &ps);
    mc->piston_length_m = c->piston.length_m;
    mc->piston_mass_kg = c->piston.mass_kg;
    mc->piston_com_m = c->piston.com_from_ball_m;
    case_model_slipper(m, &mc->slipper, &ss);
    mc->slipper_mass_kg = c->slipper.mass_kg;
    mc->hold_down_N = c->slipper.hold_down_N;
    mc->ball_height_m = c->slipper.ball_height_m;
    mc->retainer_play_m = c->slipper.retainer_play_m;
    mc->retainer_stiffness_N_m = c->slipper.retainer_stiffness_N_m;
    case_model_block(m, &mc->block, &bs);
    mc->spring_force_N = c->block.spring_force_N;
    mc->block_support_m = c->block.spline_position_m;
    mc->vp.kidney_rad = rad(v->kidney_angle_deg);
    mc->vp.r_inner_m = c->block.sealing_land_m[1];
    mc->vp.r_outer_m = c->block.sealing_land_m[2];
    mc->vp.hp_rad[0] = rad(v->hp_port_deg[0]);
    mc->vp.hp_rad[1] = rad(v->hp_port_deg[1]);
    mc->vp.lp_rad[0] = rad(v->lp_port_deg[0]);
    mc->vp.lp_rad[1] = rad(v->lp_port_deg[1]);
    mc->vp.groove_rad = rad(v->groove_angle_deg);
    mc->vp.groove_area_m2 = v->groove_area_m2;
    mc->vp.Cd = v->discharge_coefficient;
    mc->vp.dp_transition_Pa = CASE_DP_TRANSITION_PA;
    mc->V_dead_m3 = v->dead_volume_m3;
    mc->V_hp_m3 = v->hp_volume_m3;
    mc->contact_stiffness_Pa_m =
        c->contact.young_modulus_Pa / c->contact.layer_m;
    mc->elastic = (case_model_elastic(m, CASE_SLIPPER, &mc->slipper_elastic)
                       ? CYCLE_ELASTIC_SLIPPER
                       : 0) |
                  (case_model_elastic(m, CASE_BLOCK, &mc->block_elastic)
                       ? CYCLE_ELASTIC_BLOCK
                       : 0);
}

static void operating(const struct case_model *m, struct cycle_operating *op)
{
    const struct case_operating *o = &m->operating;

    memset(op, 0, sizeof(*op));
    op->mode = o->mode == 1 ? CHAMBER_MOTOR : CHAMBER_PUMP;
    op->omega_rad_s = case_model_rad_s(o->speed_rpm);
    op->p_high_Pa = o->p_high_Pa;
    op->p_low_Pa = o->p_low_Pa;
    op->p_case_Pa = o->p_case_Pa;
    op->fraction = o->displacement_fraction;
    op->T_high_C = o->T_high_C;
    op->T_low_C = o->T_low_C;
    op->T_case_C = o->T_case_C;
}

static void numerics(const struct case_model *m, struct cycle_numerics *nu)
{
    const struct case_numerics *n = &m->numerics;

    cycle_numerics_default(nu);
    case_model_film_options(m, &nu->film);
    /* a cycle starts each solve from the gap's last state (cycle.c does
     * too) and presses through contact with the machine's stiffness */
    nu->film.warm_start = 1;
    nu->film.contact_stiffness_Pa_m =
        m->machine.contact.young_modulus_Pa / m->machine.contact.layer_m;
    case_model_grid(m, CASE_PISTON, &nu->grid_piston[0], &nu->grid_piston[1]);
    case_model_grid(m, CASE_SLIPPER, &nu->grid_slipper[0],
                    &nu->grid_slipper[1]);
    case_model_grid(m, CASE_BLOCK, &nu->grid_block[0], &nu->grid_block[1]);
    nu->step_rad = rad(n->step_deg);
    nu->revolutions_min = n->revolutions;
    nu->revolutions_max = n->max_revolutions;
    nu->periodic_tol = n->periodic_tolerance;
    nu->protocol = n->protocol == CYCLE_PROTOCOL_PAPER ? CYCLE_PROTOCOL_PAPER
                                                       : CYCLE_PROTOCOL_SETTLED;
    nu->drift_tol = n->drift_tolerance;
    nu->squeeze_tol = n->squeeze_tolerance;
    nu->full = n->parts == CASE_FULL;
    nu->stepping = n->stepping == CYCLE_STEPPING_CAREFUL
                       ? CYCLE_STEPPING_CAREFUL
                       : CYCLE_STEPPING_FAST;
    nu->film_tol = n->position_tolerance;
    nu->newton_tol = n->newton_tolerance;
    nu->fields_every_rad = rad(n->fields_every_deg);
    memcpy(nu->e0_m, n->initial_eccentricity_m, sizeof(nu->e0_m));
    nu->h_slipper0_m = n->initial_slipper_film_m;
    nu->h_block0_m = n->initial_block_film_m;
}

void case_model_cycle(const struct case_model *m, struct cycle_machine *mc,
                      struct cycle_operating *op, struct cycle_numerics *nu)
{
    machine(m, mc);
    operating(m, op);
    numerics(m, nu);
}
