/*
 * case_check.c: cross-field checks of a parsed case (see case_check.h).
 *
 * Each rule is written as "report if the condition is broken", with every
 * value it reads known to be valid first (isfinite for numbers, not
 * SPEC_BAD_INT for integers), so that a field that already failed its own
 * check does not drag others into errors. More than that, a rule runs only
 * if every section it reads (machine/piston, operating, numerics/grid...)
 * passed its own checks: a section of the wrong type holds no values at
 * all, and one field's error can make its siblings meaningless. Messages
 * say what the value must be and name the other field involved by its
 * path; every number they show is finite (a value near the limits of a
 * double must not print as inf or feed an integer conversion).
 *
 * Film planes: the slipper and the block faces are planes through three
 * heights h1..h3 at radius R, at 90, 210 and 330 degrees. With those
 * points, h(x, y) = a + b x + c y has a = mean(h) and
 * (b, c) = 2/(3R) sum h_k (cos, sin)(theta_k), so its lowest value over a
 * face of outer radius R_f is a - R_f |(b, c)|: it must be positive.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "case_check.h"
#include "case_matrix.h"
#include "spec.h"

#define NUM_CHARS 32

/* The sections of a case, as bits: which ones had errors of their own. */
enum section {
    SEC_MACHINE = 1 << 0, /* its own fields: pistons, pitch radius, angle */
    SEC_PISTON = 1 << 1,
    SEC_SLIPPER = 1 << 2,
    SEC_BLOCK = 1 << 3,
    SEC_VALVE_PLATE = 1 << 4,
    SEC_CONTACT = 1 << 5,
    SEC_OPERATING = 1 << 6,
    SEC_FLUID = 1 << 7,
    SEC_STATE = 1 << 8,
    SEC_NUMERICS = 1 << 9, /* its own fields */
    SEC_GRID = 1 << 10,
    SEC_ALL = (1 << 11) - 1
};

static const struct {
    const char *pointer;
    unsigned whole; /* the section, when the pointer names it exactly */
    unsigned part;  /* when the pointer lies under it */
} sections[] = {
    {"/machine/piston", SEC_PISTON, SEC_PISTON},
    {"/machine/slipper", SEC_SLIPPER, SEC_SLIPPER},
    {"/machine/block", SEC_BLOCK, SEC_BLOCK},
    {"/machine/valve_plate", SEC_VALVE_PLATE, SEC_VALVE_PLATE},
    {"/machine/contact", SEC_CONTACT, SEC_CONTACT},
    {"/machine",
     SEC_MACHINE | SEC_PISTON | SEC_SLIPPER | SEC_BLOCK | SEC_VALVE_PLATE |
         SEC_CONTACT,
     SEC_MACHINE},
    {"/operating", SEC_OPERATING, SEC_OPERATING},
    {"/fluid", SEC_FLUID, SEC_FLUID},
    {"/state", SEC_STATE, SEC_STATE},
    {"/numerics/grid", SEC_GRID, SEC_GRID},
    {"/numerics", SEC_NUMERICS | SEC_GRID, SEC_NUMERICS},
};

/* The sections that errors e[0..n) fall in; all of them if some errors
 * were not kept. */
static unsigned failed_sections(const struct api_errors *err)
{
    unsigned failed = err->truncated ? SEC_ALL : 0;
    size_t k, j;

    for (k = 0; k < (size_t)err->n; k++) {
        const char *p = err->e[k].pointer;

        for (j = 0; j < sizeof(sections) / sizeof(sections[0]); j++) {
            size_t n = strlen(sections[j].pointer);

            if (strncmp(p, sections[j].pointer, n))
                continue;
            if (p[n] == '\0') {
                failed |= sections[j].whole;
                break;
            }
            if (p[n] == '/') {
                failed |= sections[j].part;
                break;
            }
        }
    }
    return failed;
}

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
    if (m->interface == CASE_PISTON && mc->deformation.enabled)
        spec_error(err, "/machine/deformation/enabled",
                   "is for the slipper and block gaps: the piston gap's "
                   "faces stay rigid");
    else if (m->interface != CASE_PISTON && mc->deformation.enabled &&
             !case_model_deforms(m, m->interface))
        spec_error(err, "/machine/deformation/gaps",
                   "leaves the %s gap rigid, and this is a %s gap case: "
                   "\"both\" or \"%s\" makes its faces elastic, or set "
                   "/machine/deformation/enabled false",
                   case_model_interface_name(m->interface),
                   case_model_interface_name(m->interface),
                   case_model_interface_name(m->interface));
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
    if (mc->has_piston) {
        need(err, mc->piston.has_length_m, "/machine/piston/length_m", why);
        need(err, mc->piston.has_mass_kg, "/machine/piston/mass_kg", why);
    }
    if (mc->has_slipper) {
        need(err, mc->slipper.has_mass_kg, "/machine/slipper/mass_kg", why);
        need(err, mc->slipper.has_hold_down_N, "/machine/slipper/hold_down_N",
             why);
        need(err, mc->slipper.has_ball_height_m,
             "/machine/slipper/ball_height_m", why);
    }
    if (mc->has_block)
        need(err, mc->block.has_spring_force_N, "/machine/block/spring_force_N",
             why);
    if (mc->has_valve_plate) {
        need(err, mc->valve_plate.has_dead_volume_m3,
             "/machine/valve_plate/dead_volume_m3", why);
        need(err, mc->valve_plate.has_hp_volume_m3,
             "/machine/valve_plate/hp_volume_m3", why);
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
    if (p->has_length_m && p->has_com_from_ball_m && ok(p->length_m) &&
        ok(p->com_from_ball_m) && !(p->com_from_ball_m < p->length_m))
        spec_error(err, "/machine/piston/com_from_ball_m",
                   "must be below length_m (%s m): the centre of mass lies "
                   "between the ball centre and the piston's inner end",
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

/* The piston axis at e[4] must stay inside the bore at both ends. */
static void check_eccentricity(const struct case_model *m, const double *e,
                               const char *pointer, struct api_errors *err)
{
    double c = m->machine.piston.clearance_m;
    char a[NUM_CHARS], b[NUM_CHARS];
    int end;

    if (!m->machine.has_piston || !ok(c))
        return;
    for (end = 0; end < 2; end++) {
        double r = hypot(e[2 * end], e[2 * end + 1]);

        if (!ok(r) || r < c)
            continue;
        spec_error(err, pointer,
                   "the piston would cut into the bore: |(e%d, e%d)| = %s m "
                   "is not below machine/piston/clearance_m = %s m",
                   2 * end + 1, 2 * end + 2, fmt(a, r), fmt(b, c));
    }
}

/* Lowest height over a face of radius r_face of the plane through h[3]
 * at radius r_pts (see the head of this file), as a - (r_face / r_pts)
 * 2/3 |sum h_k (cos, sin)|, so that radii near the smallest doubles do
 * not overflow: -HUGE_VAL when the tilt over that ratio does. */
static double plane_min(const double h[3], double r_pts, double r_face)
{
    /* sum h_k (cos, sin)(90, 210, 330 deg), exactly zero when the heights
     * are equal */
    double b = 0.5 * sqrt(3.0) * (h[2] - h[1]);
    double c = h[0] - 0.5 * (h[1] + h[2]), tilt, lo;

    tilt = 2.0 / 3.0 * hypot(b, c);
    lo = (h[0] + h[1] + h[2]) / 3.0;
    if (tilt > 0.0)
        lo -= r_face / r_pts * tilt;
    return isfinite(lo) ? lo : -HUGE_VAL;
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
    if (lo > -HUGE_VAL)
        spec_error(err, "/state/film_m",
                   "the %s would touch: the plane through these heights "
                   "falls to %s m at radius %s m",
                   what, fmt(a, lo), fmt(b, r_face));
    else
        spec_error(err, "/state/film_m",
                   "the %s would touch: the plane through these heights, "
                   "tilted over so small a radius, falls far below zero at "
                   "radius %s m",
                   what, fmt(b, r_face));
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

static void check_state(const struct case_model *m, unsigned failed,
                        struct api_errors *err)
{
    static const unsigned part[3] = {SEC_PISTON, SEC_SLIPPER,
                                     SEC_BLOCK | SEC_MACHINE};

    if (m->analysis != CASE_GAP || !m->has_state || !ok_int(m->interface) ||
        (failed & (SEC_STATE | part[m->interface])))
        return;
    switch (m->interface) {
    case CASE_PISTON:
        check_eccentricity(m, m->state.piston.eccentricity_m,
                           "/state/eccentricity_m", err);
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

static void check_grids(const struct case_model *m, unsigned failed,
                        struct api_errors *err)
{
    const struct case_grid *g = &m->numerics.grid;
    const struct case_block *b = &m->machine.block;
    double kidney = m->machine.valve_plate.kidney_angle_deg;
    /* block_gap.c: two cells across each land and the kidney zone, and
     * one for the vent groove before a bearing land */
    int bearing = b->has_bearing_land_m;
    int min_nj = bearing ? 2 * 4 + 1 : 2 * 3;
    char a[NUM_CHARS], c[NUM_CHARS];

    if (failed & SEC_GRID)
        return;
    check_cells(g->piston, "/numerics/grid/piston", err);
    check_cells(g->slipper, "/numerics/grid/slipper", err);
    check_cells(g->block, "/numerics/grid/block", err);
    if (!m->machine.has_block || (failed & SEC_BLOCK))
        return;
    if (ok_int(g->block[1]) && g->block[1] < min_nj)
        spec_error(err, "/numerics/grid/block/1",
                   "must be at least %d for this block: two cells across "
                   "each sealing land%s and the kidneys%s",
                   min_nj, bearing ? ", the bearing land" : "",
                   bearing ? ", one for the vent groove" : "");
    /* 360 / kidney may pass any int (a kidney of 1e-300 deg): shown as a
     * double, never converted */
    if (!m->machine.has_valve_plate || (failed & SEC_VALVE_PLATE) ||
        !ok(kidney) || !ok_int(g->block[0]) || !(kidney * g->block[0] < 360.0))
        return;
    if (360.0 / kidney < 1e9)
        spec_error(err, "/numerics/grid/block/0",
                   "must be at least %s: a kidney (%s deg, "
                   "machine/valve_plate/kidney_angle_deg) must span a cell",
                   fmt(c, ceil(360.0 / kidney)), fmt(a, kidney));
    else
        spec_error(err, "/numerics/grid/block/0",
                   "can be no grid: a kidney of %s deg "
                   "(machine/valve_plate/kidney_angle_deg) would need more "
                   "than 1e9 cells around to span one",
                   fmt(a, kidney));
}

static void check_operating(const struct case_operating *o,
                            struct api_errors *err)
{
    char a[NUM_CHARS];

    if (ok(o->p_low_Pa) && ok(o->p_high_Pa) && !(o->p_low_Pa < o->p_high_Pa))
        spec_error(err, "/operating/p_low_Pa",
                   "must be below p_high_Pa (%s Pa)", fmt(a, o->p_high_Pa));
}

/* ---- a cycle --------------------------------------------------------------
 *
 * A cycle puts the parts together: the pistons on the pitch circle, the
 * stroke 2 R_B tan(beta) inside the piston, the kidneys under the bores
 * and the valve plate's ports timed for the mode; and it bounds the work
 * and the output of the run. The solver refuses what these checks let
 * through only for reasons they cannot see (chamber.h, valve_plate.h).
 */

static double rad(double deg)
{
    return deg * M_PI / 180.0;
}

/* Angle from the end of arc `from` to the start of arc `to`, in the
 * direction of rotation: the bridge a kidney crosses between them. */
static double bridge_deg(const double from[2], const double to[2])
{
    double d = fmod(to[0] - from[1], 360.0);

    return d < 0.0 ? d + 360.0 : d;
}

/* Pistons, slippers and kidneys on the pitch circle; the stroke in the
 * piston. */
static void check_cycle_machine(const struct case_model *m, unsigned failed,
                                struct api_errors *err)
{
    const struct case_machine *mc = &m->machine;
    const struct case_piston *p = &mc->piston;
    const double *r = mc->block.sealing_land_m;
    double R = mc->pitch_radius_m, beta = mc->swash_angle_deg;
    double kidney = mc->valve_plate.kidney_angle_deg, chord;
    char a[NUM_CHARS], b[NUM_CHARS];
    int z = mc->pistons;
    int piston = mc->has_piston && !(failed & SEC_PISTON);
    int slipper = mc->has_slipper && !(failed & SEC_SLIPPER);
    int block = mc->has_block && !(failed & SEC_BLOCK);
    int plate = mc->has_valve_plate && !(failed & SEC_VALVE_PLATE);

    if (failed & SEC_MACHINE)
        return;
    if (mc->has_swash_angle_deg && ok(beta) && !(beta > 0.0))
        spec_error(err, "/machine/swash_angle_deg",
                   "must be > 0 deg for a cycle (got %s): the stroke is "
                   "2 R_B tan(beta); a motor is operating/mode \"motor\" "
                   "with the HP port over 180..360 deg",
                   fmt(a, beta));
    if (!mc->has_pitch_radius_m || !ok(R) || !ok_int(z))
        return;
    chord = 2.0 * R * sin(M_PI / z); /* between neighbouring bores */
    if (piston && ok(p->diameter_m) && !(p->diameter_m < chord))
        spec_error(err, "/machine/piston/diameter_m",
                   "must be below %s m, the distance of two neighbouring "
                   "bores on machine/pitch_radius_m: the bores would "
                   "overlap",
                   fmt(a, chord));
    if (slipper && ok(mc->slipper.outer_radius_m) &&
        !(2.0 * mc->slipper.outer_radius_m < chord))
        spec_error(err, "/machine/slipper/outer_radius_m",
                   "must be below %s m, half the distance of two "
                   "neighbouring pistons: their slippers would overlap at "
                   "the outer dead centre",
                   fmt(a, 0.5 * chord));
    if (piston && p->has_length_m && ok(p->length_m) &&
        ok(p->bushing_length_m) && ok(beta) && beta > 0.0) {
        double need_m = p->bushing_length_m + 2.0 * R * tan(rad(beta));

        if (!(p->length_m > need_m))
            spec_error(err, "/machine/piston/length_m",
                       "must exceed bushing_length_m plus the stroke "
                       "2 R_B tan(beta), %s m: at the outer dead centre the "
                       "inner end is at the bushing's chamber end, and at "
                       "the inner dead centre the ball would enter the "
                       "bushing",
                       fmt(a, need_m));
    }
    if (block && ok(r[1]) && ok(r[2]) && !(r[1] < R && R < r[2]))
        spec_error(err, "/machine/pitch_radius_m",
                   "must lie between the kidney radii R2 = %s m and R3 = "
                   "%s m (machine/block/sealing_land_m): each kidney opens "
                   "its bore to the valve plate",
                   fmt(a, r[1]), fmt(b, r[2]));
    if (block && plate && piston && ok(r[1]) && ok(r[2]) && ok(kidney) &&
        ok(p->diameter_m)) {
        double A_k = 0.5 * rad(kidney) * (r[2] * r[2] - r[1] * r[1]);
        double A_K = 0.25 * M_PI * p->diameter_m * p->diameter_m;

        if (!(A_k < A_K))
            spec_error(err, "/machine/valve_plate/kidney_angle_deg",
                       "gives a kidney of %s m2 between R2 and R3, not "
                       "smaller than the piston's %s m2: a kidney is an "
                       "opening in its bore's floor",
                       fmt(a, A_k), fmt(b, A_K));
    }
}

/* Ports as wide as a kidney, grooves inside the bridges, the HP port over
 * the stroke of the mode. */
static void check_cycle_ports(const struct case_model *m,
                              struct api_errors *err)
{
    const struct case_valve_plate *v = &m->machine.valve_plate;
    const double *hp = v->hp_port_deg, *lp = v->lp_port_deg;
    double k = v->kidney_angle_deg, g = v->groove_angle_deg;
    int mode = m->operating.mode;
    char a[NUM_CHARS], b[NUM_CHARS];

    if (!ok(hp[0]) || !ok(hp[1]) || !ok(lp[0]) || !ok(lp[1]) ||
        !(hp[0] < hp[1]) || !(lp[0] < lp[1]))
        return; /* check_valve_plate() has said why */
    if (ok(k) && !(hp[1] - hp[0] >= k))
        spec_error(err, "/machine/valve_plate/hp_port_deg",
                   "must be at least as wide as a kidney (kidney_angle_deg "
                   "= %s deg)",
                   fmt(a, k));
    if (ok(k) && !(lp[1] - lp[0] >= k))
        spec_error(err, "/machine/valve_plate/lp_port_deg",
                   "must be at least as wide as a kidney (kidney_angle_deg "
                   "= %s deg)",
                   fmt(a, k));
    if (ok(g) && ok(k) && !(g + k < 180.0))
        spec_error(err, "/machine/valve_plate/groove_angle_deg",
                   "plus kidney_angle_deg (%s deg) must be below 180 deg",
                   fmt(a, k));
    if (ok(g) && g > 0.0) {
        double bridge = fmin(bridge_deg(lp, hp), bridge_deg(hp, lp));

        if (!(g < bridge))
            spec_error(err, "/machine/valve_plate/groove_angle_deg",
                       "must be below %s deg, the narrower bridge between "
                       "the ports: a groove ahead of one port would reach "
                       "the other",
                       fmt(a, bridge));
    }
    if (ok(g) && ok(v->groove_area_m2) && (g > 0.0) != (v->groove_area_m2 > 0))
        spec_error(err, "/machine/valve_plate/groove_area_m2",
                   g > 0.0 ? "must be > 0 m2: the grooves (groove_angle_deg "
                             "= %s deg) need a cross-section"
                           : "must be 0 without grooves (groove_angle_deg = "
                             "%s deg)",
                   fmt(a, g));
    if (!ok_int(mode))
        return;
    if (mode == 0 && !(0.5 * (hp[0] + hp[1]) < 180.0))
        spec_error(err, "/machine/valve_plate/hp_port_deg",
                   "must lie over the delivery stroke of a pump, its middle "
                   "below 180 deg (got %s to %s deg): for a motor set "
                   "operating/mode to \"motor\"",
                   fmt(a, hp[0]), fmt(b, hp[1]));
    if (mode == 1 && !(0.5 * (hp[0] + hp[1]) > 180.0))
        spec_error(err, "/machine/valve_plate/hp_port_deg",
                   "must lie over the stroke where the chambers grow in a "
                   "motor, its middle above 180 deg (got %s to %s deg)",
                   fmt(a, hp[0]), fmt(b, hp[1]));
}

/* In the low-pressure stroke the net pressure force on a piston is
 * (p_low - p_case) A_K: below the case pressure it pulls piston and
 * slipper off the swash plate, against the hold-down alone. The model has
 * no lift-off and no retainer stop, so it needs p_low >= p_case, as in
 * the paper's boosted closed circuit. */
static void check_cycle_operating(const struct case_operating *o,
                                  struct api_errors *err)
{
    char a[NUM_CHARS];

    if (ok(o->p_low_Pa) && ok(o->p_case_Pa) && !(o->p_low_Pa >= o->p_case_Pa))
        spec_error(err, "/operating/p_low_Pa",
                   "must be at least p_case_Pa (%s Pa): below the case "
                   "pressure the low-pressure stroke pulls the slippers off "
                   "the swash plate, which the model does not follow",
                   fmt(a, o->p_case_Pa));
}

/* The revolutions of the block's speed-up before the ones that count
 * (solver/cycle.c): it ends when a revolution repeats the one before,
 * which the first cannot, or at max_revolutions / 2 at the latest. */
static int speedup_revolutions(int max_revolutions)
{
    return max_revolutions / 2 <= 1 ? 1 : 2;
}

/* 1 if x is within round-off of a positive integer. */
static int integral(double x)
{
    return x >= 1.0 - 1e-9 && fabs(x - nearbyint(x)) <= 1e-9 * x;
}

static long grid_cells(const int g[2])
{
    return ok_int(g[0]) && ok_int(g[1]) ? (long)g[0] * g[1] : 0;
}

/* A film the cycle starts from must be above the contact floor. */
static void check_initial_film(double h, double floor_m, const char *pointer,
                               const char *part, struct api_errors *err)
{
    char a[NUM_CHARS];

    if (ok(h) && ok(floor_m) && !(h > floor_m))
        spec_error(err, pointer,
                   "must be above min_film_m (%s m): the %s would start in "
                   "contact",
                   fmt(a, floor_m), part);
}

/* Steps that divide the revolution, fields on steps, and the work and
 * output of the run within their caps. */
static void check_cycle_numerics(const struct case_model *m, int bad_piston,
                                 struct api_errors *err)
{
    const struct case_numerics *n = &m->numerics;
    const struct case_grid *g = &n->grid;
    double step = n->step_deg, every = n->fields_every_deg;
    int z = m->machine.pistons, revs = n->max_revolutions;
    char a[NUM_CHARS], b[NUM_CHARS], c[NUM_CHARS];

    if (ok_int(n->revolutions) && ok_int(revs) &&
        revs < n->revolutions + speedup_revolutions(revs))
        spec_error(err, "/numerics/max_revolutions",
                   "must be at least revolutions + %d (%d): the block's "
                   "speed-up takes the first %s, and revolutions counts only "
                   "those after it (docs/case-format.md)",
                   speedup_revolutions(revs),
                   n->revolutions + speedup_revolutions(revs),
                   speedup_revolutions(revs) == 1 ? "revolution"
                                                  : "two revolutions at least");
    if (ok(step) && !isfinite(360.0 / step)) {
        spec_error(err, "/numerics/step_deg",
                   "must divide 360 deg into whole steps (got %s deg, far "
                   "too small)",
                   fmt(a, step));
        return;
    }
    if (ok(step) && !integral(360.0 / step)) {
        spec_error(err, "/numerics/step_deg",
                   "must divide 360 deg into whole steps (got %s deg, "
                   "360 / %s = %s)",
                   fmt(a, step), fmt(b, step), fmt(c, 360.0 / step));
        return;
    }
    if (ok(step) && ok(every) && every > 0.0 && !integral(every / step)) {
        spec_error(err, "/numerics/fields_every_deg",
                   "must be 0 or a multiple of step_deg (%s deg)",
                   fmt(a, step));
        every = NAN; /* a multiple of no step: its count means nothing */
    }
    if (ok(step) && ok_int(revs) && ok_int(z) && ok_int(n->parts)) {
        long bodies = n->parts == CASE_FULL ? 2L * z + 1 : 3;
        double work = revs * nearbyint(360.0 / step) * (double)bodies;

        if (work > (double)CASE_MAX_BODY_STEPS)
            spec_error(err, "/numerics/max_revolutions",
                       "%d revolutions of %s steps with %ld bodies (parts "
                       "\"%s\") are %s body steps: at most %ld",
                       revs, fmt(a, nearbyint(360.0 / step)), bodies,
                       n->parts == CASE_FULL ? "full" : "symmetric",
                       fmt(b, work), CASE_MAX_BODY_STEPS);
    }
    if (ok(every) && every > 0.0) {
        /* five quantities a cell; the deflection of elastic faces on the
         * slipper's and the block's */
        double values =
            floor(360.0 / every + 1e-9) *
            (5.0 * (double)(grid_cells(g->piston) + grid_cells(g->slipper) +
                            grid_cells(g->block)) +
             (case_model_deforms(m, CASE_SLIPPER)
                  ? (double)grid_cells(g->slipper)
                  : 0.0) +
             (case_model_deforms(m, CASE_BLOCK) ? (double)grid_cells(g->block)
                                                : 0.0));

        if (values > (double)CASE_MAX_FIELD_VALUES)
            spec_error(err, "/numerics/fields_every_deg",
                       "keeps %s field values over a revolution on these "
                       "grids: at most %ld",
                       fmt(a, values), CASE_MAX_FIELD_VALUES);
    }
    check_initial_film(n->initial_slipper_film_m, n->min_film_m,
                       "/numerics/initial_slipper_film_m", "slippers", err);
    check_initial_film(n->initial_block_film_m, n->min_film_m,
                       "/numerics/initial_block_film_m", "block", err);
    if (!bad_piston)
        check_eccentricity(m, n->initial_eccentricity_m,
                           "/numerics/initial_eccentricity_m", err);
}

/* The contact stiffness young_modulus_Pa / layer_m (case_model_cycle.c)
 * must be a number: a layer of 1e-310 m makes it overflow. */
static void check_contact(const struct case_contact *c, struct api_errors *err)
{
    char a[NUM_CHARS];

    if (ok(c->young_modulus_Pa) && ok(c->layer_m) &&
        !isfinite(c->young_modulus_Pa / c->layer_m))
        spec_error(err, "/machine/contact/layer_m",
                   "is too thin: the contact stiffness young_modulus_Pa / "
                   "layer_m (%s Pa / this) is beyond a double",
                   fmt(a, c->young_modulus_Pa));
}

static void check_cycle(const struct case_model *m, unsigned failed,
                        struct api_errors *err)
{
    unsigned ports = SEC_VALVE_PLATE | SEC_OPERATING;
    unsigned numerics = SEC_NUMERICS | SEC_GRID | SEC_MACHINE;

    check_cycle_machine(m, failed, err);
    if (!(failed & SEC_CONTACT))
        check_contact(&m->machine.contact, err);
    if (m->machine.has_valve_plate && m->has_operating && !(failed & ports))
        check_cycle_ports(m, err);
    if (m->has_operating && !(failed & SEC_OPERATING))
        check_cycle_operating(&m->operating, err);
    /* the initial eccentricities are checked against the piston's
     * clearance: a broken piston section skips that one rule */
    if (!(failed & numerics))
        check_cycle_numerics(m, (failed & SEC_PISTON) != 0, err);
}

void case_check(const struct case_model *m, struct api_errors *err)
{
    const struct case_machine *mc = &m->machine;
    unsigned failed = failed_sections(err);

    if (m->analysis == CASE_GAP)
        check_gap_needs(m, err);
    else if (m->analysis == CASE_CYCLE)
        check_cycle_needs(m, err);
    if (mc->has_piston && !(failed & SEC_PISTON))
        check_piston(&mc->piston, err);
    if (mc->has_slipper && !(failed & SEC_SLIPPER))
        check_slipper(&mc->slipper, err);
    if (mc->has_block && !(failed & SEC_BLOCK))
        check_block(&mc->block, err);
    if (mc->has_valve_plate && !(failed & (SEC_VALVE_PLATE | SEC_MACHINE)))
        check_valve_plate(m, err);
    check_state(m, failed, err);
    check_grids(m, failed, err);
    if (m->has_operating && !(failed & SEC_OPERATING))
        check_operating(&m->operating, err);
    if (m->analysis == CASE_CYCLE)
        check_cycle(m, failed, err);
    case_matrix_check_field(m, err);
}
