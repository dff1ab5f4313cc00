/*
 * case_check.c: cross-field checks of a parsed case (see case_check.h).
 *
 * Each rule is written as "report if the condition is broken", with every
 * value it reads known to be valid first (isfinite for numbers, not
 * SPEC_BAD_INT for integers), so that a field that already failed its own
 * check does not drag others into errors. Messages say what the value must
 * be and name the other field involved by its path.
 *
 * Film planes: the slipper and the block faces are planes through three
 * heights h1..h3 at radius R, at 90, 210 and 330 degrees. With those
 * points, h(x, y) = a + b x + c y has a = mean(h) and
 * (b, c) = 2/(3R) sum h_k (cos, sin)(theta_k), so its lowest value over a
 * face of outer radius R_f is a - R_f |(b, c)|: it must be positive.
 */
#include <math.h>
#include <stdio.h>

#include "case_check.h"
#include "spec.h"

#define NUM_CHARS 32

static int ok(double x)
{
    return isfinite(x);
}

static int ok_int(int v)
{
    return v != SPEC_BAD_INT;
}

static const char *fmt(char buf[NUM_CHARS], double v)
{
    return spec_format_number(buf, NUM_CHARS, v);
}

/* ---- what each analysis needs ------------------------------------------ */

static void need(struct api_errors *err, int has, const char *pointer,
                 const char *why)
{
    if (!has)
        spec_error(err, pointer, "is required %s", why);
}

static void check_gap_needs(const struct case_model *m, struct api_errors *err)
{
    const struct case_machine *mc = &m->machine;

    if (!m->has_interface) {
        spec_error(err, "/interface",
                   "is required for a gap analysis: \"piston\", \"slipper\" "
                   "or \"block\"");
        return;
    }
    if (!ok_int(m->interface))
        return;
    if (m->has_machine) {
        switch (m->interface) {
        case CASE_PISTON:
            need(err, mc->has_piston, "/machine/piston", "for a piston gap");
            break;
        case CASE_SLIPPER:
            need(err, mc->has_slipper, "/machine/slipper", "for a slipper gap");
            break;
        case CASE_BLOCK:
            need(err, mc->has_block, "/machine/block", "for a block gap");
            need(err, mc->has_valve_plate, "/machine/valve_plate",
                 "for a block gap");
            break;
        }
    }
    need(err, m->has_state, "/state", "for a gap analysis");
}

static void check_cycle_needs(const struct case_model *m,
                              struct api_errors *err)
{
    const struct case_machine *mc = &m->machine;
    const char *why = "for a cycle analysis";

    if (m->has_interface)
        spec_error(err, "/interface",
                   "only a gap analysis names an interface: a cycle runs "
                   "all three");
    if (m->has_machine) {
        need(err, mc->has_pitch_radius_m, "/machine/pitch_radius_m", why);
        need(err, mc->has_swash_angle_deg, "/machine/swash_angle_deg", why);
        need(err, mc->has_piston, "/machine/piston", why);
        need(err, mc->has_slipper, "/machine/slipper", why);
        need(err, mc->has_block, "/machine/block", why);
        need(err, mc->has_valve_plate, "/machine/valve_plate", why);
    }
    need(err, m->has_operating, "/operating", why);
}

/* ---- geometry ------------------------------------------------------------ */

static void check_piston(const struct case_piston *p, struct api_errors *err)
{
    char a[NUM_CHARS];

    if (p->has_length_m && ok(p->length_m) && ok(p->bushing_length_m) &&
        p->bushing_length_m > p->length_m)
        spec_error(err, "/machine/piston/bushing_length_m",
                   "must not exceed the piston's length_m (%s m): the film "
                   "cannot be longer than the piston",
                   fmt(a, p->length_m));
}

static void check_slipper(const struct case_slipper *s, struct api_errors *err)
{
    char a[NUM_CHARS], b[NUM_CHARS];

    if (ok(s->pocket_radius_m) && ok(s->outer_radius_m) &&
        !(s->pocket_radius_m < s->outer_radius_m))
        spec_error(err, "/machine/slipper/pocket_radius_m",
                   "must be smaller than outer_radius_m (%s m), got %s m: "
                   "the sealing land would vanish",
                   fmt(a, s->outer_radius_m), fmt(b, s->pocket_radius_m));
    if (ok(s->pocket_radius_m) && ok(s->orifice_diameter_m) &&
        !(s->orifice_diameter_m < 2 * s->pocket_radius_m))
        spec_error(err, "/machine/slipper/orifice_diameter_m",
                   "must be smaller than the pocket's diameter (%s m)",
                   fmt(a, 2 * s->pocket_radius_m));
}

static void check_block(const struct case_block *b, struct api_errors *err)
{
    char a[NUM_CHARS], ptr[48];
    const double *r = b->sealing_land_m, *s = b->bearing_land_m;
    int k;

    for (k = 1; k < 4; k++) {
        if (!ok(r[k - 1]) || !ok(r[k]) || r[k] > r[k - 1])
            continue;
        snprintf(ptr, sizeof(ptr), "/machine/block/sealing_land_m/%d", k);
        spec_error(err, ptr,
                   "must be greater than R%d = %s m: the radii R1 < R2 < R3 "
                   "< R4 increase strictly",
                   k, fmt(a, r[k - 1]));
    }
    if (!b->has_bearing_land_m)
        return;
    if (ok(r[3]) && ok(s[0]) && !(s[0] > r[3]))
        spec_error(err, "/machine/block/bearing_land_m/0",
                   "must be greater than sealing_land_m R4 = %s m: the "
                   "bearing land lies outside the outer sealing land",
                   fmt(a, r[3]));
    if (ok(s[0]) && ok(s[1]) && !(s[1] > s[0]))
        spec_error(err, "/machine/block/bearing_land_m/1",
                   "must be greater than R5 = %s m", fmt(a, s[0]));
}

/* An arc [start, end] inside 0..360 with start < end; 1 if usable. */
static int check_arc(const double arc[2], const char *pointer,
                     struct api_errors *err)
{
    char a[NUM_CHARS], b[NUM_CHARS];

    if (!ok(arc[0]) || !ok(arc[1]))
        return 0;
    if (arc[0] < arc[1])
        return 1;
    spec_error(err, pointer,
               "must be [start, end] with start < end (got [%s, %s]); a port "
               "may not run through 0 deg",
               fmt(a, arc[0]), fmt(b, arc[1]));
    return 0;
}

static void check_valve_plate(const struct case_model *m,
                              struct api_errors *err)
{
    const struct case_valve_plate *v = &m->machine.valve_plate;
    char a[NUM_CHARS], b[NUM_CHARS];
    int z = m->machine.pistons;
    int hp = check_arc(v->hp_port_deg, "/machine/valve_plate/hp_port_deg", err);
    int lp = check_arc(v->lp_port_deg, "/machine/valve_plate/lp_port_deg", err);

    if (hp && lp && v->lp_port_deg[0] < v->hp_port_deg[1] &&
        v->hp_port_deg[0] < v->lp_port_deg[1])
        spec_error(err, "/machine/valve_plate/lp_port_deg",
                   "overlaps the high-pressure port hp_port_deg (%s to %s "
                   "deg)",
                   fmt(a, v->hp_port_deg[0]), fmt(b, v->hp_port_deg[1]));
    if (ok_int(z) && ok(v->kidney_angle_deg) &&
        !(v->kidney_angle_deg < 360.0 / z))
        spec_error(err, "/machine/valve_plate/kidney_angle_deg",
                   "must be < %s deg (360 deg / machine/pistons): the %d "
                   "kidneys would overlap",
                   fmt(a, 360.0 / z), z);
}

/* ---- states -------------------------------------------------------------- */

static void check_eccentricity(const struct case_model *m,
                               struct api_errors *err)
{
    const double *e = m->state.piston.eccentricity_m;
    double c = m->machine.piston.clearance_m;
    char a[NUM_CHARS], b[NUM_CHARS];
    int end;

    if (!m->machine.has_piston || !ok(c))
        return;
    for (end = 0; end < 2; end++) {
        double r = hypot(e[2 * end], e[2 * end + 1]);

        if (!ok(r) || r < c)
            continue;
        spec_error(err, "/state/eccentricity_m",
                   "the piston would cut into the bore: |(e%d, e%d)| = %s m "
                   "is not below machine/piston/clearance_m = %s m",
                   2 * end + 1, 2 * end + 2, fmt(a, r), fmt(b, c));
    }
}

/* Lowest height over a face of radius r_face of the plane through h[3]
 * at radius r_pts (see the head of this file). */
static double plane_min(const double h[3], double r_pts, double r_face)
{
    static const double deg[3] = {90.0, 210.0, 330.0};
    double b = 0.0, c = 0.0;
    int k;

    for (k = 0; k < 3; k++) {
        b += h[k] * cos(deg[k] * M_PI / 180.0);
        c += h[k] * sin(deg[k] * M_PI / 180.0);
    }
    b *= 2.0 / (3.0 * r_pts);
    c *= 2.0 / (3.0 * r_pts);
    return (h[0] + h[1] + h[2]) / 3.0 - r_face * hypot(b, c);
}

static void check_plane(const double h[3], double r_pts, double r_face,
                        const char *what, struct api_errors *err)
{
    char a[NUM_CHARS], b[NUM_CHARS];
    double lo;

    if (!ok(h[0]) || !ok(h[1]) || !ok(h[2]) || !ok(r_pts) || !ok(r_face))
        return;
    lo = plane_min(h, r_pts, r_face);
    if (lo > 0.0)
        return;
    spec_error(err, "/state/film_m",
               "the %s would touch: the plane through these heights falls "
               "to %s m at radius %s m",
               what, fmt(a, lo), fmt(b, r_face));
}

static void check_count(int n, int z, const char *pointer,
                        struct api_errors *err)
{
    if (ok_int(n) && ok_int(z) && n != z)
        spec_error(err, pointer,
                   "must have one value per piston: %d (machine/pistons), "
                   "got %d",
                   z, n);
}

static void check_block_state(const struct case_model *m,
                              struct api_errors *err)
{
    const struct case_block_state *s = &m->state.block;
    const struct case_block *b = &m->machine.block;
    int z = m->machine.pistons;

    check_count(s->n_p_bore_Pa, z, "/state/p_bore_Pa", err);
    if (s->has_T_bore_C)
        check_count(s->n_T_bore_C, z, "/state/T_bore_C", err);
    if (m->machine.has_block)
        check_plane(s->film_m, b->sealing_land_m[3],
                    b->has_bearing_land_m ? b->bearing_land_m[1]
                                          : b->sealing_land_m[3],
                    "block face and the valve plate", err);
}

static void check_state(const struct case_model *m, struct api_errors *err)
{
    if (m->analysis != CASE_GAP || !m->has_state)
        return;
    switch (m->interface) {
    case CASE_PISTON:
        check_eccentricity(m, err);
        break;
    case CASE_SLIPPER:
        if (m->machine.has_slipper)
            check_plane(m->state.slipper.film_m,
                        m->machine.slipper.outer_radius_m,
                        m->machine.slipper.outer_radius_m,
                        "slipper and the swash plate", err);
        break;
    case CASE_BLOCK:
        check_block_state(m, err);
        break;
    }
}

/* ---- grids and the operating point ------------------------------------- */

static void check_cells(const int g[2], const char *pointer,
                        struct api_errors *err)
{
    if (!ok_int(g[0]) || !ok_int(g[1]) ||
        (long)g[0] * (long)g[1] <= CASE_MAX_CELLS)
        return;
    spec_error(err, pointer, "%d x %d = %ld cells: at most %d", g[0], g[1],
               (long)g[0] * (long)g[1], CASE_MAX_CELLS);
}

static void check_grids(const struct case_model *m, struct api_errors *err)
{
    const struct case_grid *g = &m->numerics.grid;
    const struct case_block *b = &m->machine.block;
    double kidney = m->machine.valve_plate.kidney_angle_deg;
    /* block_gap.c: two cells across each land and the kidney zone, and
     * one for the vent groove before a bearing land */
    int bearing = b->has_bearing_land_m;
    int min_nj = bearing ? 2 * 4 + 1 : 2 * 3;
    char a[NUM_CHARS];

    check_cells(g->piston, "/numerics/grid/piston", err);
    check_cells(g->slipper, "/numerics/grid/slipper", err);
    check_cells(g->block, "/numerics/grid/block", err);
    if (m->machine.has_block && ok_int(g->block[1]) && g->block[1] < min_nj)
        spec_error(err, "/numerics/grid/block/1",
                   "must be at least %d for this block: two cells across "
                   "each sealing land%s and the kidneys%s",
                   min_nj, bearing ? ", the bearing land" : "",
                   bearing ? ", one for the vent groove" : "");
    if (m->machine.has_block && m->machine.has_valve_plate && ok(kidney) &&
        ok_int(g->block[0]) && kidney * g->block[0] < 360.0)
        spec_error(err, "/numerics/grid/block/0",
                   "must be at least %d: a kidney (%s deg, "
                   "machine/valve_plate/kidney_angle_deg) must span a cell",
                   (int)ceil(360.0 / kidney), fmt(a, kidney));
}

static void check_operating(const struct case_operating *o,
                            struct api_errors *err)
{
    char a[NUM_CHARS];

    if (ok(o->p_low_Pa) && ok(o->p_high_Pa) && !(o->p_low_Pa < o->p_high_Pa))
        spec_error(err, "/operating/p_low_Pa",
                   "must be below p_high_Pa (%s Pa)", fmt(a, o->p_high_Pa));
}

void case_check(const struct case_model *m, struct api_errors *err)
{
    const struct case_machine *mc = &m->machine;

    if (m->analysis == CASE_GAP)
        check_gap_needs(m, err);
    else if (m->analysis == CASE_CYCLE)
        check_cycle_needs(m, err);
    if (mc->has_piston)
        check_piston(&mc->piston, err);
    if (mc->has_slipper)
        check_slipper(&mc->slipper, err);
    if (mc->has_block)
        check_block(&mc->block, err);
    if (mc->has_valve_plate)
        check_valve_plate(m, err);
    check_state(m, err);
    check_grids(m, err);
    if (m->has_operating)
        check_operating(&m->operating, err);
}
