/*
 * run_summary.c: encodes a gap's or a cycle's result as the summary JSON
 * (see run_summary.h).
 *
 * Tables of {key, offset} list the numbers of each result struct; the key
 * is the member's name, so that the JSON and the headers in solver/ name
 * every quantity alike, unit included. The writer remembers the first
 * allocation that failed and the caller checks once, instead of after
 * every member.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "case_model.h"
#include "run_summary.h"

struct writer {
    int nomem;
};

struct number_key {
    const char *key;
    size_t offset;
};

/* clang-format off */
#define NK(T, m) {#m, offsetof(T, m)}
/* clang-format on */

static const struct number_key piston_keys[] = {
    NK(struct piston_result, F_x_N),
    NK(struct piston_result, F_y_N),
    NK(struct piston_result, M_x_Nm),
    NK(struct piston_result, M_y_Nm),
    NK(struct piston_result, Q_chamber_m3_s),
    NK(struct piston_result, Q_case_m3_s),
    NK(struct piston_result, F_T_axial_N),
    NK(struct piston_result, F_T_circ_N),
    NK(struct piston_result, M_T_Nm),
    /* F_contact_N is left out: the motion model computes it, a gap
     * analysis does not, and a 0 would read as "no contact". */
};

static const struct number_key slipper_keys[] = {
    NK(struct slipper_result, F_z_N),
    NK(struct slipper_result, M_x_Nm),
    NK(struct slipper_result, M_y_Nm),
    NK(struct slipper_result, p_pocket_Pa),
    NK(struct slipper_result, Q_orifice_m3_s),
    NK(struct slipper_result, Q_case_m3_s),
    NK(struct slipper_result, F_T_x_N),
    NK(struct slipper_result, F_T_y_N),
    NK(struct slipper_result, M_T_Nm),
};

static const struct number_key block_keys[] = {
    NK(struct block_result, F_z_N),
    NK(struct block_result, M_x_Nm),
    NK(struct block_result, M_y_Nm),
    NK(struct block_result, Q_case_m3_s),
    NK(struct block_result, Q_inner_m3_s),
    NK(struct block_result, Q_outer_m3_s),
    NK(struct block_result, Q_vent_m3_s),
    NK(struct block_result, Q_bearing_m3_s),
    NK(struct block_result, Q_high_m3_s),
    NK(struct block_result, Q_low_m3_s),
    NK(struct block_result, M_T_Nm),
    NK(struct block_result, kidney_area_m2),
};

static const struct number_key summary_keys[] = {
    NK(struct gap_summary, power_loss_W),
    NK(struct gap_summary, friction_power_W),
    NK(struct gap_summary, flow_power_W),
    NK(struct gap_summary, squeeze_power_W),
    NK(struct gap_summary, h_min_m),
    NK(struct gap_summary, h_max_m),
    NK(struct gap_summary, contact_depth_m),
    NK(struct gap_summary, contact_area_m2),
    NK(struct gap_summary, p_max_Pa),
    NK(struct gap_summary, T_max_C),
    NK(struct gap_summary, T_mean_C),
    NK(struct gap_summary, mu_min_Pa_s),
    NK(struct gap_summary, mu_max_Pa_s),
};

/* Elastic faces only: the deflection's range (in result) and what the
 * coupled solve did (in cost). */
static const struct number_key deflection_keys[] = {
    NK(struct gap_summary, w_min_m),
    NK(struct gap_summary, w_max_m),
};
static const char *const deflection_optional[] = {"w_min_m", "w_max_m", NULL};

static const struct number_key mass_keys[] = {
    NK(struct film_mass_balance, in_m3_s),
    NK(struct film_mass_balance, out_m3_s),
    NK(struct film_mass_balance, dVdt_m3_s),
    NK(struct film_mass_balance, imbalance_m3_s),
};

static const struct number_key energy_keys[] = {
    NK(struct film_energy_balance, dissipated_W),
    NK(struct film_energy_balance, convected_W),
    NK(struct film_energy_balance, walls_W),
    NK(struct film_energy_balance, defect_W),
    NK(struct film_energy_balance, imbalance_W),
};

#define NKEYS(t) (sizeof(t) / sizeof(t[0]))

/* The rows and columns of each gap's Jacobian, and the unit of each row. */
static const char *const piston_rows[] = {"F_x_N", "F_y_N", "M_x_Nm", "M_y_Nm"};
static const char *const piston_cols[] = {"de1_m_s", "de2_m_s", "de3_m_s",
                                          "de4_m_s"};
static const char *const piston_units[] = {"N s/m", "N s/m", "N s", "N s"};
static const char *const plane_rows[] = {"F_z_N", "M_x_Nm", "M_y_Nm"};
static const char *const plane_cols[] = {"dh1_m_s", "dh2_m_s", "dh3_m_s"};
static const char *const plane_units[] = {"N s/m", "N s", "N s"};

static cJSON *checked(struct writer *w, cJSON *item)
{
    if (!item)
        w->nomem = 1;
    return item;
}

/* Adds item to obj under key; deletes it if that fails. */
static void put(struct writer *w, cJSON *obj, const char *key, cJSON *item)
{
    if (!item || !obj) {
        cJSON_Delete(item);
        w->nomem = 1;
        return;
    }
    if (!cJSON_AddItemToObject(obj, key, item)) {
        cJSON_Delete(item);
        w->nomem = 1;
    }
}

static void number(struct writer *w, cJSON *obj, const char *key, double v)
{
    put(w, obj, key, cJSON_CreateNumber(v));
}

static void numbers(struct writer *w, cJSON *obj, const struct number_key *k,
                    size_t n, const void *base)
{
    size_t i;

    for (i = 0; i < n; i++)
        number(w, obj, k[i].key,
               *(const double *)((const char *)base + k[i].offset));
}

static cJSON *object(struct writer *w, cJSON *parent, const char *key)
{
    cJSON *o = checked(w, cJSON_CreateObject());

    put(w, parent, key, o);
    return w->nomem ? NULL : o;
}

static void jacobian(struct writer *w, cJSON *obj, int n, const double *jac,
                     const char *const *rows, const char *const *cols,
                     const char *const *units)
{
    cJSON *j = object(w, obj, "jacobian"), *values;
    int r;

    if (!j)
        return;
    put(w, j, "rows", checked(w, cJSON_CreateStringArray(rows, n)));
    put(w, j, "columns", checked(w, cJSON_CreateStringArray(cols, n)));
    put(w, j, "units", checked(w, cJSON_CreateStringArray(units, n)));
    values = checked(w, cJSON_CreateArray());
    put(w, j, "values", values);
    for (r = 0; r < n && !w->nomem; r++)
        if (!cJSON_AddItemToArray(
                values, checked(w, cJSON_CreateDoubleArray(jac + r * n, n))))
            w->nomem = 1;
}

static void leakage(struct writer *w, cJSON *obj, double Q_m3_s)
{
    number(w, obj, "leakage_m3_s", Q_m3_s);
    number(w, obj, "leakage_l_min", Q_m3_s * 6e4);
}

static void gap_result(struct writer *w, cJSON *res,
                       const struct run_summary_gap *g)
{
    const struct piston_result *pr = g->result;
    const struct slipper_result *sr = g->result;
    const struct block_result *br = g->result;

    switch (g->interface) {
    case CASE_PISTON:
        numbers(w, res, piston_keys, NKEYS(piston_keys), pr);
        jacobian(w, res, 4, &pr->jac[0][0], piston_rows, piston_cols,
                 piston_units);
        leakage(w, res, pr->Q_case_m3_s);
        break;
    case CASE_SLIPPER:
        numbers(w, res, slipper_keys, NKEYS(slipper_keys), sr);
        jacobian(w, res, 3, &sr->jac[0][0], plane_rows, plane_cols,
                 plane_units);
        leakage(w, res, sr->Q_case_m3_s);
        break;
    case CASE_BLOCK:
        numbers(w, res, block_keys, NKEYS(block_keys), br);
        put(w, res, "Q_bore_m3_s",
            checked(w, cJSON_CreateDoubleArray(br->Q_bore_m3_s, g->pistons)));
        jacobian(w, res, 3, &br->jac[0][0], plane_rows, plane_cols,
                 plane_units);
        leakage(w, res, br->Q_case_m3_s);
        break;
    }
    numbers(w, res, summary_keys, NKEYS(summary_keys), g->s);
    if (g->elastic)
        numbers(w, res, deflection_keys, NKEYS(deflection_keys), g->s);
}

/* What a gap solve cost, in the order cost() writes it; the counts are
 * integers. */
struct cost_key {
    const char *key;
    int integer;
};

static const struct cost_key gap_cost_keys[] = {
    {"coupled_iterations", 1}, {"active_set_iterations", 1},
    {"factorizations", 1},     {"cavitated_cells", 1},
    {"mu_change", 0},          {"rcond", 0},
    {"wall_time_s", 0},
};

/* ... and with machine.deformation enabled (optional in the schema) */
static const struct cost_key deflection_cost_keys[] = {
    {"deflection_iterations", 1},
    {"deflection_change_m", 0},
    {"contact_cells", 1},
    {"contact_changes", 1},
};

static void cost(struct writer *w, cJSON *obj, const struct run_summary_gap *g)
{
    const struct film_report *r = &g->s->rep;
    const double v[NKEYS(gap_cost_keys)] = {
        r->iterations,     r->active_set_iterations,
        r->factorizations, r->cavitated_cells,
        r->mu_change,      r->rcond,
        g->wall_time_s};
    const double d[NKEYS(deflection_cost_keys)] = {
        g->s->deflection_iterations, g->s->deflection_change_m,
        g->s->contact_cells, g->s->contact_changes};
    cJSON *c = object(w, obj, "cost");
    size_t k;

    for (k = 0; k < NKEYS(gap_cost_keys); k++)
        number(w, c, gap_cost_keys[k].key, v[k]);
    for (k = 0; g->elastic && k < NKEYS(deflection_cost_keys); k++)
        number(w, c, deflection_cost_keys[k].key, d[k]);
}

/* The grid of one gap, as all[name]. */
static void grid(struct writer *w, cJSON *all, const char *name,
                 const struct grid *gr)
{
    cJSON *one = all ? object(w, all, name) : NULL;

    if (!one)
        return;
    put(w, one, "kind",
        checked(w, cJSON_CreateString(gr->kind == GRID_POLAR ? "polar"
                                                             : "unwrapped")));
    number(w, one, "ni", gr->ni);
    number(w, one, "nj", gr->nj);
    if (gr->kind == GRID_UNWRAPPED)
        number(w, one, "radius_m", gr->radius_m);
    put(w, one, "s_face_m",
        checked(w, cJSON_CreateDoubleArray(gr->s_face, gr->nj + 1)));
}

cJSON *run_summary_gap(const struct run_summary_gap *g)
{
    struct writer w = {0};
    cJSON *root = checked(&w, cJSON_CreateObject()), *o;

    put(&w, root, "name", checked(&w, cJSON_CreateString(g->name)));
    put(&w, root, "analysis", checked(&w, cJSON_CreateString("gap")));
    put(&w, root, "interface",
        checked(&w,
                cJSON_CreateString(case_model_interface_name(g->interface))));
    o = object(&w, root, "result");
    if (o)
        gap_result(&w, o, g);
    o = object(&w, root, "mass_balance");
    if (o)
        numbers(&w, o, mass_keys, NKEYS(mass_keys), &g->s->rep.mass);
    if (g->thermal) {
        o = object(&w, root, "energy_balance");
        if (o)
            numbers(&w, o, energy_keys, NKEYS(energy_keys), &g->s->rep.energy);
    }
    if (!w.nomem)
        cost(&w, root, g);
    if (!w.nomem)
        grid(&w, object(&w, root, "grid"),
             case_model_interface_name(g->interface), &g->film->g);
    if (w.nomem) {
        cJSON_Delete(root);
        return NULL;
    }
    return root;
}

/* ---- a cycle ------------------------------------------------------------- */

static const struct number_key cycle_keys[] = {
    NK(struct cycle_summary, Q_SK_m3_s),
    NK(struct cycle_summary, Q_SG_m3_s),
    NK(struct cycle_summary, Q_SB_m3_s),
    NK(struct cycle_summary, Q_Se_m3_s),
    NK(struct cycle_summary, M_SK_Nm),
    NK(struct cycle_summary, M_SG_Nm),
    NK(struct cycle_summary, M_SB_Nm),
    NK(struct cycle_summary, M_S_Nm),
    NK(struct cycle_summary, P_S_W),
    NK(struct cycle_summary, P_dissipated_W),
    NK(struct cycle_summary, P_leak_W),
    NK(struct cycle_summary, P_squeeze_W),
    NK(struct cycle_summary, Q_ideal_m3_s),
    NK(struct cycle_summary, Q_out_m3_s),
    NK(struct cycle_summary, eta_v),
    NK(struct cycle_summary, eta_hm),
    NK(struct cycle_summary, eta_t),
    NK(struct cycle_summary, M_Sx_mean_Nm),
    NK(struct cycle_summary, ripple),
    NK(struct cycle_summary, periodic_residual),
};

/* The flows also in l/min, as a designer reads them. */
static const struct number_key cycle_l_min_keys[] = {
    {"Q_SK_l_min", offsetof(struct cycle_summary, Q_SK_m3_s)},
    {"Q_SG_l_min", offsetof(struct cycle_summary, Q_SG_m3_s)},
    {"Q_SB_l_min", offsetof(struct cycle_summary, Q_SB_m3_s)},
    {"Q_Se_l_min", offsetof(struct cycle_summary, Q_Se_m3_s)},
    {"Q_ideal_l_min", offsetof(struct cycle_summary, Q_ideal_m3_s)},
    {"Q_out_l_min", offsetof(struct cycle_summary, Q_out_m3_s)},
};

static const char *const part_names[4] = {"piston", "slipper", "block",
                                          "chamber"};

int run_summary_cycle_finite(const struct cycle_summary *s, const char **key)
{
    size_t i;

    for (i = 0; i < NKEYS(cycle_keys); i++) {
        double v = *(const double *)((const char *)s + cycle_keys[i].offset);

        if (!isfinite(v)) {
            *key = cycle_keys[i].key;
            return 0;
        }
    }
    for (i = 1; i < 3; i++) {
        if (!isfinite(s->drift[i]) || !isfinite(s->squeeze[i])) {
            *key = !isfinite(s->drift[i]) ? "drift" : "squeeze";
            return 0;
        }
    }
    return 1;
}

/* Per part: {"piston": v[0], "slipper": v[1], "block": v[2]
 * [, "chamber": v[3]]}. */
static void per_part(struct writer *w, cJSON *obj, const char *key,
                     const double *v, int n)
{
    cJSON *o = object(w, obj, key);
    int k;

    for (k = 0; k < n && o; k++)
        number(w, o, part_names[k], v[k]);
}

/* The films' linear systems' counts in a cycle's cost, per part: each a
 * long of struct sparse_stats (the cycle summary's linear[]). */
static const struct number_key linear_keys[] = {
    {"factorizations", offsetof(struct sparse_stats, factorizations)},
    {"krylov_solves", offsetof(struct sparse_stats, krylov_solves)},
    {"krylov_iterations", offsetof(struct sparse_stats, krylov_iterations)},
    {"krylov_fallbacks", offsetof(struct sparse_stats, krylov_fallbacks)},
    {"row_updates", offsetof(struct sparse_stats, row_updates)},
    {"row_update_solves", offsetof(struct sparse_stats, row_update_solves)},
    {"row_update_fallbacks",
     offsetof(struct sparse_stats, row_update_fallbacks)},
    {"energy_gs_solves", offsetof(struct sparse_stats, gs_solves)},
    {"energy_gs_sweeps", offsetof(struct sparse_stats, gs_sweeps)},
    {"energy_gs_fallbacks", offsetof(struct sparse_stats, gs_fallbacks)},
};

static void cycle_cost(struct writer *w, cJSON *obj,
                       const struct run_summary_cycle *c)
{
    const struct cycle_summary *s = c->sum;
    cJSON *o = object(w, obj, "cost");
    double solves[3], newton[3];
    size_t i;
    int k;

    if (!o)
        return;
    for (k = 0; k < 3; k++) {
        solves[k] = (double)s->gap_solves[k];
        newton[k] = (double)s->newton_iterations[k];
    }
    per_part(w, o, "gap_solves", solves, 3);
    per_part(w, o, "newton_iterations", newton, 3);
    for (i = 0; i < NKEYS(linear_keys); i++) {
        double v[3];

        for (k = 0; k < 3; k++)
            v[k] = (double)*(const long *)((const char *)&s->linear[k] +
                                           linear_keys[i].offset);
        per_part(w, o, linear_keys[i].key, v, 3);
    }
    if (c->elastic) {
        for (k = 0; k < 3; k++)
            solves[k] = (double)s->deflection_solves[k];
        per_part(w, o, "deflection_solves", solves, 3);
    }
    number(w, o, "ode_steps", (double)s->ode_steps);
    number(w, o, "ode_rhs", (double)s->ode_rhs);
    number(w, o, "careful_steps", (double)s->careful_steps);
    number(w, o, "chamber_steps", (double)s->chamber_steps);
    number(w, o, "steps", s->steps);
    number(w, o, "steps_per_revolution", c->steps_per_revolution);
    per_part(w, o, "wall_time_s", s->wall_s, 4);
    number(w, o, "wall_total_s", s->wall_total_s);
}

/* {"slipper": v[1], "block": v[2]}: the parts with a mean film. */
static void plane_parts(struct writer *w, cJSON *obj, const char *key,
                        const double *v)
{
    cJSON *o = object(w, obj, key);
    int k;

    for (k = 1; k < 3 && o; k++)
        number(w, o, part_names[k], v[k]);
}

/* How the run ended its revolutions, and the settled criterion's figures
 * for the last one (cycle_settle.c): the slipper's and the block's, the
 * parts with a mean film to creep in. */
static void settling(struct writer *w, cJSON *obj,
                     const struct run_summary_cycle *c)
{
    cJSON *o = object(w, obj, "settling");

    if (!o)
        return;
    put(w, o, "protocol",
        checked(w, cJSON_CreateString(c->nu->protocol == CYCLE_PROTOCOL_PAPER
                                          ? "paper"
                                          : "settled")));
    put(w, o, "settled",
        checked(w, cJSON_CreateBool(cycle_settled(c->sum, c->nu))));
    number(w, o, "periodic_tolerance", c->nu->periodic_tol);
    plane_parts(w, o, "drift", c->sum->drift);
    number(w, o, "drift_tolerance", c->nu->drift_tol);
    plane_parts(w, o, "squeeze", c->sum->squeeze);
    number(w, o, "squeeze_tolerance", c->nu->squeeze_tol);
}

cJSON *run_summary_cycle(const struct run_summary_cycle *c)
{
    struct writer w = {0};
    cJSON *root = checked(&w, cJSON_CreateObject()), *o;
    size_t i;
    int k;

    put(&w, root, "name", checked(&w, cJSON_CreateString(c->name)));
    put(&w, root, "analysis", checked(&w, cJSON_CreateString("cycle")));
    o = object(&w, root, "result");
    if (o) {
        numbers(&w, o, cycle_keys, NKEYS(cycle_keys), c->sum);
        for (i = 0; i < NKEYS(cycle_l_min_keys); i++)
            number(&w, o, cycle_l_min_keys[i].key,
                   6e4 * *(const double *)((const char *)c->sum +
                                           cycle_l_min_keys[i].offset));
        number(&w, o, "revolutions", c->sum->revolutions);
    }
    if (!w.nomem)
        settling(&w, root, c);
    if (!w.nomem)
        cycle_cost(&w, root, c);
    o = w.nomem ? NULL : object(&w, root, "grid");
    for (k = 0; k < 3 && o; k++)
        grid(&w, o, part_names[k], c->grids[k]);
    if (w.nomem) {
        cJSON_Delete(root);
        return NULL;
    }
    return root;
}

/* ---- the schemas of the summaries -------------------------------------- */

/* The unit a key's suffix names (run_summary.h: keys carry their unit),
 * or NULL. Longer suffixes first: "_Pa_s" before "_s". */
static const char *unit_of(const char *key)
{
    static const char *const suffix[][2] = {
        {"_m3_s", "m3/s"}, {"_l_min", "l/min"}, {"_Pa_s", "Pa s"},
        {"_m_s", "m/s"},   {"_Nm", "N m"},      {"_m2", "m2"},
        {"_Pa", "Pa"},     {"_N", "N"},         {"_W", "W"},
        {"_C", "degC"},    {"_m", "m"},         {"_s", "s"},
        {"_deg", "deg"},
    };
    size_t n = strlen(key), k;

    for (k = 0; k < sizeof(suffix) / sizeof(suffix[0]); k++) {
        size_t m = strlen(suffix[k][0]);

        if (n > m && !strcmp(key + n - m, suffix[k][0]))
            return suffix[k][1];
    }
    return NULL;
}

struct schema {
    cJSON *all; /* components/schemas */
    int nomem;
};

static cJSON *s_obj(struct schema *s, cJSON *parent, const char *key)
{
    cJSON *o = cJSON_CreateObject();

    if (!o || (parent && !cJSON_AddItemToObject(parent, key, o))) {
        cJSON_Delete(o);
        s->nomem = 1;
        return NULL;
    }
    return o;
}

static void s_str(struct schema *s, cJSON *o, const char *key, const char *v)
{
    if (o && !cJSON_AddStringToObject(o, key, v))
        s->nomem = 1;
}

/* {"type": type, "description": "unit: ..."} as property key of props. */
static void s_scalar(struct schema *s, cJSON *props, const char *key,
                     const char *type)
{
    cJSON *p = s_obj(s, props, key);
    const char *u = unit_of(key);
    char d[48];

    s_str(s, p, "type", type);
    if (u) {
        snprintf(d, sizeof(d), "unit: %s", u);
        s_str(s, p, "description", d);
    }
}

static void s_ref(struct schema *s, cJSON *props, const char *key,
                  const char *name)
{
    char buf[96];

    snprintf(buf, sizeof(buf), "#/components/schemas/%s", name);
    s_str(s, s_obj(s, props, key), "$ref", buf);
}

static void s_enum(struct schema *s, cJSON *props, const char *key,
                   const char *const *names, int n)
{
    cJSON *p = s_obj(s, props, key), *e;

    s_str(s, p, "type", "string");
    e = p ? cJSON_CreateStringArray(names, n) : NULL;
    if (!e || !cJSON_AddItemToObject(p, "enum", e)) {
        cJSON_Delete(e);
        s->nomem = 1;
    }
}

/* An object schema named name (NULL: returned, not registered) with
 * additionalProperties false; its properties are filled by the caller,
 * and every one of them is required unless listed in optional. */
static cJSON *s_object(struct schema *s, const char *name,
                       const char *description, cJSON **props)
{
    cJSON *o = s_obj(s, name ? s->all : NULL, name);

    s_str(s, o, "type", "object");
    if (description)
        s_str(s, o, "description", description);
    *props = s_obj(s, o, "properties");
    return o;
}

static void s_close(struct schema *s, cJSON *o, const char *const *optional)
{
    cJSON *props = cJSON_GetObjectItemCaseSensitive(o, "properties");
    cJSON *req, *p;
    const char *const *k;

    if (!o || !props)
        return;
    req = cJSON_AddArrayToObject(o, "required");
    if (!req)
        s->nomem = 1;
    for (p = props->child; p && req; p = p->next) {
        for (k = optional; k && *k; k++)
            if (!strcmp(*k, p->string))
                break;
        if (k && *k)
            continue;
        if (!cJSON_AddItemToArray(req, cJSON_CreateString(p->string)))
            s->nomem = 1;
    }
    if (!cJSON_AddFalseToObject(o, "additionalProperties"))
        s->nomem = 1;
}

static void s_numbers(struct schema *s, cJSON *props,
                      const struct number_key *k, size_t n)
{
    size_t i;

    for (i = 0; i < n; i++)
        s_scalar(s, props, k[i].key, "number");
}

/* An array of numbers (of arrays of numbers with depth 2). */
static void s_array(struct schema *s, cJSON *props, const char *key,
                    const char *items, int depth)
{
    cJSON *a = s_obj(s, props, key), *it;
    const char *u = unit_of(key);
    char d[48];

    s_str(s, a, "type", "array");
    if (u) {
        snprintf(d, sizeof(d), "unit: %s", u);
        s_str(s, a, "description", d);
    }
    it = s_obj(s, a, "items");
    if (depth == 2) {
        s_str(s, it, "type", "array");
        it = s_obj(s, it, "items");
    }
    s_str(s, it, "type", items);
}

static const char *const gap_names[3] = {"piston", "slipper", "block"};
static const char *const gap_optional[4] = {"piston", "slipper", "block", NULL};

static void s_grid(struct schema *s)
{
    static const char *const kinds[] = {"polar", "unwrapped"};
    static const char *const optional[] = {"radius_m", NULL};
    cJSON *props, *o = s_object(s, "GapGrid",
                                "a gap's grid: ni cells around, nj across; "
                                "s_face_m the nj + 1 face positions across "
                                "(z for the piston, r for slipper and "
                                "block), radius_m the unwrapped grid's",
                                &props);

    s_enum(s, props, "kind", kinds, 2);
    s_scalar(s, props, "ni", "integer");
    s_scalar(s, props, "nj", "integer");
    s_scalar(s, props, "radius_m", "number");
    s_array(s, props, "s_face_m", "number", 1);
    s_close(s, o, optional);
}

static void s_gap_result(struct schema *s, int interface)
{
    static const struct number_key *const keys[3] = {piston_keys, slipper_keys,
                                                     block_keys};
    static const size_t n[3] = {NKEYS(piston_keys), NKEYS(slipper_keys),
                                NKEYS(block_keys)};
    static const char *const names[3] = {"GapResultPiston", "GapResultSlipper",
                                         "GapResultBlock"};
    cJSON *props, *o = s_object(s, names[interface], NULL, &props);

    s_numbers(s, props, keys[interface], n[interface]);
    if (interface == CASE_BLOCK)
        s_array(s, props, "Q_bore_m3_s", "number", 1);
    s_ref(s, props, "jacobian", "GapJacobian");
    s_scalar(s, props, "leakage_m3_s", "number");
    s_scalar(s, props, "leakage_l_min", "number");
    s_numbers(s, props, summary_keys, NKEYS(summary_keys));
    if (interface != CASE_PISTON)
        s_numbers(s, props, deflection_keys, NKEYS(deflection_keys));
    s_close(s, o, interface != CASE_PISTON ? deflection_optional : NULL);
}

static void s_gap(struct schema *s)
{
    static const char *const analysis[] = {"gap"};
    static const char *const optional[] = {"energy_balance", NULL};
    const char *cost_optional[NKEYS(deflection_cost_keys) + 1];
    cJSON *props, *o, *res, *one, *grid, *gp;
    size_t k;
    int i;

    o = s_object(s, "GapJacobian",
                 "d(forces, moments)/d(squeeze velocities): values[row]"
                 "[column], with the rows, columns and each row's unit",
                 &props);
    s_array(s, props, "rows", "string", 1);
    s_array(s, props, "columns", "string", 1);
    s_array(s, props, "units", "string", 1);
    s_array(s, props, "values", "number", 2);
    s_close(s, o, NULL);
    for (i = 0; i < 3; i++)
        s_gap_result(s, i);
    o = s_object(s, "GapMassBalance", NULL, &props);
    s_numbers(s, props, mass_keys, NKEYS(mass_keys));
    s_close(s, o, NULL);
    o = s_object(s, "GapEnergyBalance", NULL, &props);
    s_numbers(s, props, energy_keys, NKEYS(energy_keys));
    s_close(s, o, NULL);
    o = s_object(s, "GapCost",
                 "deflection_iterations (film solves of the coupled solve), "
                 "deflection_change_m (its last change max |K p - w|), "
                 "contact_cells (cells where the elastic faces touch) and "
                 "contact_changes (cells that entered or left the contact "
                 "set in the solve) only with machine.deformation enabled",
                 &props);
    for (k = 0; k < NKEYS(gap_cost_keys); k++)
        s_scalar(s, props, gap_cost_keys[k].key,
                 gap_cost_keys[k].integer ? "integer" : "number");
    for (k = 0; k < NKEYS(deflection_cost_keys); k++) {
        s_scalar(s, props, deflection_cost_keys[k].key,
                 deflection_cost_keys[k].integer ? "integer" : "number");
        cost_optional[k] = deflection_cost_keys[k].key;
    }
    cost_optional[k] = NULL;
    s_close(s, o, cost_optional);
    s_grid(s);
    o = s_object(s, "GapSummary",
                 "the summary of a gap analysis (docs/case-format.md, "
                 "results of a gap analysis); energy_balance only when "
                 "thermal",
                 &props);
    s_str(s, s_obj(s, props, "name"), "type", "string");
    s_enum(s, props, "analysis", analysis, 1);
    s_enum(s, props, "interface", gap_names, 3);
    res = s_obj(s, props, "result");
    one = res ? cJSON_AddArrayToObject(res, "oneOf") : NULL;
    for (i = 0; i < 3 && one; i++) {
        char buf[96];
        cJSON *r = cJSON_CreateObject();

        snprintf(buf, sizeof(buf), "#/components/schemas/%s",
                 i == 0   ? "GapResultPiston"
                 : i == 1 ? "GapResultSlipper"
                          : "GapResultBlock");
        if (!r || !cJSON_AddStringToObject(r, "$ref", buf) ||
            !cJSON_AddItemToArray(one, r)) {
            cJSON_Delete(r);
            s->nomem = 1;
        }
    }
    s_ref(s, props, "mass_balance", "GapMassBalance");
    s_ref(s, props, "energy_balance", "GapEnergyBalance");
    s_ref(s, props, "cost", "GapCost");
    grid = s_object(s, NULL, "the gap's grid, under its interface's name", &gp);
    for (i = 0; i < 3; i++)
        s_ref(s, gp, gap_names[i], "GapGrid");
    s_close(s, grid, gap_optional); /* one of the three */
    if (grid && props && !cJSON_AddItemToObject(props, "grid", grid)) {
        cJSON_Delete(grid);
        s->nomem = 1;
    }
    s_close(s, o, optional);
}

/* {"piston": n, "slipper": n, "block": n[, "chamber": n]} */
static void s_parts(struct schema *s, const char *name, int n, const char *type,
                    const char *description)
{
    cJSON *props, *o = s_object(s, name, description, &props);
    int k;

    for (k = 0; k < n; k++)
        s_str(s, s_obj(s, props, part_names[k]), "type", type);
    s_close(s, o, NULL);
}

static void s_cycle(struct schema *s)
{
    static const char *const cycle_cost_optional[] = {"deflection_solves",
                                                      NULL};
    static const char *const protocol_names[] = {"settled", "paper"};
    static const char *const analysis[] = {"cycle"};
    static const char *const counts[] = {
        "ode_steps",     "ode_rhs", "careful_steps",
        "chamber_steps", "steps",   "steps_per_revolution"};
    cJSON *props, *o, *grid, *gp;
    size_t k;

    o = s_object(s, "CycleResult",
                 "means over the last revolution of all the machine's "
                 "parts, the flows also in l/min; revolutions: those run",
                 &props);
    s_numbers(s, props, cycle_keys, NKEYS(cycle_keys));
    for (k = 0; k < NKEYS(cycle_l_min_keys); k++)
        s_scalar(s, props, cycle_l_min_keys[k].key, "number");
    s_scalar(s, props, "revolutions", "integer");
    s_close(s, o, NULL);
    s_parts(s, "CycleCountsByPart", 3, "integer", NULL);
    s_parts(s, "CycleSecondsByPart", 4, "number", "unit: s");
    o = s_object(s, "CycleCost",
                 "deflection_solves (the film solves of the coupled "
                 "solves, per part) only with machine.deformation enabled",
                 &props);
    s_ref(s, props, "gap_solves", "CycleCountsByPart");
    s_ref(s, props, "newton_iterations", "CycleCountsByPart");
    for (k = 0; k < NKEYS(linear_keys); k++)
        s_ref(s, props, linear_keys[k].key, "CycleCountsByPart");
    s_ref(s, props, "deflection_solves", "CycleCountsByPart");
    for (k = 0; k < sizeof(counts) / sizeof(counts[0]); k++)
        s_scalar(s, props, counts[k], "integer");
    s_ref(s, props, "wall_time_s", "CycleSecondsByPart");
    s_scalar(s, props, "wall_total_s", "number");
    s_close(s, o, cycle_cost_optional);
    o = s_object(s, "CyclePlaneParts",
                 "per part with a mean film: the slipper and the block",
                 &props);
    for (k = 1; k < 3; k++)
        s_scalar(s, props, part_names[k], "number");
    s_close(s, o, NULL);
    o = s_object(s, "CycleSettling",
                 "how the run ended its revolutions (numerics.protocol) and "
                 "whether its last revolution passed the settled criterion: "
                 "periodic to periodic_tolerance, each mean film drifting "
                 "less than drift_tolerance and creeping with a squeeze "
                 "below squeeze_tolerance of its load (docs/cycle.md)",
                 &props);
    s_enum(s, props, "protocol", protocol_names, 2);
    s_scalar(s, props, "settled", "boolean");
    s_scalar(s, props, "periodic_tolerance", "number");
    s_ref(s, props, "drift", "CyclePlaneParts");
    s_scalar(s, props, "drift_tolerance", "number");
    s_ref(s, props, "squeeze", "CyclePlaneParts");
    s_scalar(s, props, "squeeze_tolerance", "number");
    s_close(s, o, NULL);
    o = s_object(s, "CycleSummary",
                 "the summary of a cycle analysis (docs/case-format.md, "
                 "results of a cycle analysis)",
                 &props);
    s_str(s, s_obj(s, props, "name"), "type", "string");
    s_enum(s, props, "analysis", analysis, 1);
    s_ref(s, props, "result", "CycleResult");
    s_ref(s, props, "settling", "CycleSettling");
    s_ref(s, props, "cost", "CycleCost");
    grid = s_object(s, NULL, NULL, &gp);
    for (k = 0; k < 3; k++)
        s_ref(s, gp, gap_names[k], "GapGrid");
    s_close(s, grid, NULL);
    if (grid && props && !cJSON_AddItemToObject(props, "grid", grid)) {
        cJSON_Delete(grid);
        s->nomem = 1;
    }
    s_close(s, o, NULL);
}

int run_summary_schemas(cJSON *schemas)
{
    struct schema s = {schemas, 0};

    s_gap(&s);
    s_cycle(&s);
    return s.nomem ? API_ENOMEM : 0;
}
