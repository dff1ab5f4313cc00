/*
 * block_gap.c: film height, cell kinds and results of the cylinder block /
 * valve plate gap (see block_gap.h for the geometry and conventions).
 *
 * Grid: polar in the valve plate's frame, theta = shaft angle from the
 * outer dead centre. Radial cells are laid zone by zone (inner land,
 * kidneys, outer land, [vent groove: one cell, bearing land]) so that a
 * narrow sealing land is never left with one cell; every zone boundary is a
 * face. Fixed-pressure regions of the film:
 *   REGION_VENT   the vent groove, case pressure
 *   REGION_HP     valve plate high-pressure port under a block web
 *   REGION_LP     low-pressure port under a block web
 *   REGION_BORE+k the kidney opening of bore k
 * A cell in the kidney zone belongs to a kidney when its centre angle lies
 * within half the kidney angle of the kidney's centre (phi + 360 k / z),
 * else to a port when it lies within the port's arc, else it is film.
 * Where a kidney or port edge cuts the ring between a film cell and a
 * fixed one, the film gets the edge's true position (film.h, edge_e) and
 * the force integrals move the sliver between the edge and the face to
 * the side it belongs to, so areas are exact and the forces move smoothly
 * with the shaft angle instead of by whole cells.
 * The block is wall B, rotating at omega: du = omega r e_theta.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "block_gap.h"
#include "errors.h"
#include "gap_elastic.h"

enum { REGION_VENT = 1, REGION_HP = 2, REGION_LP = 3, REGION_BORE = 4 };

struct block_gap {
    struct block_geometry geo;
    struct film *f;
    double *h_geom;
    double *edge_w;         /* n: true edge of a face around where the
                               kind of cell changes (see set_edges) */
    double *w_force;        /* 3 n: (F_z, M_x, M_y) = sum_c p[c] w_force[k n
                               + c] at the last film set (force_weights) */
    int j_kid0, j_kid1;     /* radial cells of the kidney zone [j0, j1) */
    int j_vent;             /* the vent groove's ring, or -1 */
    struct gap_elastic *el; /* elastic faces, NULL: rigid */
    int solved;
    char errmsg[448]; /* a coupled solve's reason is up to 300 characters */
};

/* Splits n cells over nz zones of the given widths in proportion, at least
 * two per zone (largest remainder). Returns 0, or -1 if n < 2 nz. */
static int split_cells(int n, int nz, const double *w, int *out)
{
    double total = 0.0, rem[4];
    int z, left = n, best;

    if (n < 2 * nz)
        return -1;
    for (z = 0; z < nz; z++)
        total += w[z];
    for (z = 0; z < nz; z++) {
        double share = 2.0 + (n - 2.0 * nz) * w[z] / total;

        out[z] = (int)share;
        rem[z] = share - out[z];
        left -= out[z];
    }
    while (left-- > 0) {
        best = 0;
        for (z = 1; z < nz; z++)
            if (rem[z] > rem[best])
                best = z;
        out[best]++;
        rem[best] = -1.0;
    }
    return 0;
}

/* Radial faces of the zones; returns the number of cells or -1. */
static int radial_faces(struct block_gap *g, int nj, double *r)
{
    const struct block_geometry *geo = &g->geo;
    int bearing = geo->r_bearing_m[1] > geo->r_bearing_m[0];
    double edge[6], w[4];
    int nz = bearing ? 4 : 3, cells[4], z, k = 0, j;

    edge[0] = geo->r_seal_m[0];
    edge[1] = geo->r_seal_m[1];
    edge[2] = geo->r_seal_m[2];
    edge[3] = geo->r_seal_m[3];
    edge[4] = geo->r_bearing_m[0];
    edge[5] = geo->r_bearing_m[1];
    for (z = 0; z < 3; z++)
        w[z] = edge[z + 1] - edge[z];
    w[3] = edge[5] - edge[4];
    if (split_cells(nj - (bearing ? 1 : 0), nz, w, cells))
        return -1;
    r[k] = edge[0];
    for (z = 0; z < 3; z++) {
        for (j = 1; j <= cells[z]; j++)
            r[k + j] = edge[z] + (edge[z + 1] - edge[z]) * j / cells[z];
        if (z == 1) {
            g->j_kid0 = k;
            g->j_kid1 = k + cells[z];
        }
        k += cells[z];
    }
    g->j_vent = -1;
    if (bearing) {
        g->j_vent = k;
        r[++k] = edge[4];
        for (j = 1; j <= cells[3]; j++)
            r[k + j] = edge[4] + (edge[5] - edge[4]) * j / cells[3];
        k += cells[3];
    }
    return k;
}

static int geometry_ok(const struct block_geometry *geo)
{
    const double *r = geo->r_seal_m;
    int bearing = geo->r_bearing_m[0] != 0.0 || geo->r_bearing_m[1] != 0.0;

    if (geo->pistons < 1 || geo->pistons > BLOCK_MAX_PISTONS)
        return 0;
    if (!(r[0] > 0.0 && r[1] > r[0] && r[2] > r[1] && r[3] > r[2]))
        return 0;
    if (bearing && !(geo->r_bearing_m[0] > r[3] &&
                     geo->r_bearing_m[1] > geo->r_bearing_m[0]))
        return 0;
    return geo->kidney_angle_deg > 0.0 &&
           geo->kidney_angle_deg < 360.0 / geo->pistons;
}

struct block_gap *block_gap_create(const struct block_geometry *geo, int ni,
                                   int nj)
{
    struct block_gap *g;
    struct grid grid;
    double *r;
    int i, j, k, n;

    if (!geometry_ok(geo) || nj < 1)
        return NULL;
    g = calloc(1, sizeof(*g));
    r = malloc((size_t)(nj + 1) * sizeof(double));
    if (!g || !r)
        goto fail;
    g->geo = *geo;
    n = radial_faces(g, nj, r);
    if (n != nj || grid_init_polar(&grid, ni, nj, r))
        goto fail;
    g->f = film_create(&grid, 3, 0);
    g->h_geom = malloc((size_t)ni * (size_t)nj * sizeof(double));
    g->edge_w = malloc((size_t)ni * (size_t)nj * sizeof(double));
    g->w_force = calloc(3 * (size_t)ni * (size_t)nj, sizeof(double));
    if (!g->f || !g->h_geom || !g->edge_w || !g->w_force)
        goto fail;
    for (j = 0; j < nj; j++) {
        for (i = 0; i < ni; i++) {
            int c = j * ni + i;
            double rc = g->f->g.s_c[j], s[3];

            gap_plane_unit(geo->r_seal_m[3], rc * g->f->g.cos_c[i],
                           rc * g->f->g.sin_c[i], s);
            for (k = 0; k < 3; k++)
                g->f->dhdt_unit[(size_t)k * g->f->n + c] = s[k];
        }
    }
    free(r);
    return g;
fail:
    free(r);
    block_gap_destroy(g);
    return NULL;
}

void block_gap_destroy(struct block_gap *g)
{
    if (!g)
        return;
    gap_elastic_destroy(g->el);
    film_destroy(g->f);
    free(g->h_geom);
    free(g->edge_w);
    free(g->w_force);
    free(g);
}

int block_gap_set_elastic(struct block_gap *g,
                          const struct gap_elastic_options *o)
{
    struct gap_elastic *el = NULL;
    int rc = SOLVER_OK;

    g->errmsg[0] = '\0';
    if (o) {
        rc = gap_elastic_create(&el, g->f, g->h_geom, o, 0.0, g->errmsg,
                                sizeof(g->errmsg));
        if (rc)
            return rc;
    }
    gap_elastic_destroy(g->el);
    g->el = el;
    g->solved = 0;
    return rc;
}

struct gap_elastic *block_gap_elastic(struct block_gap *g)
{
    return g->el;
}

const double *block_gap_deflection(const struct block_gap *g)
{
    return g->el ? g->el->w : NULL;
}

const struct film *block_gap_film(const struct block_gap *g)
{
    return g->f;
}

struct film *block_gap_film_mut(struct block_gap *g)
{
    return g->f;
}

const char *block_gap_errmsg(const struct block_gap *g)
{
    return g->errmsg;
}

/* Angle a (deg) brought into [0, 360). */
static double wrap360(double a)
{
    a = fmod(a, 360.0);
    return a < 0.0 ? a + 360.0 : a;
}

/* Is angle a within the arc from start to end (deg, increasing, may wrap
 * through 360)? */
static int in_arc(double a, const double arc[2])
{
    double len = wrap360(arc[1] - arc[0]);

    return wrap360(a - arc[0]) < len;
}

/* The fixed region of a cell of the kidney zone at angle th (deg). */
static int kidney_zone_region(const struct block_gap *g, double th, double phi)
{
    const struct block_geometry *geo = &g->geo;
    double pitch = 360.0 / geo->pistons;
    int k;

    for (k = 0; k < geo->pistons; k++) {
        double d = wrap360(th - (phi + k * pitch) + 180.0) - 180.0;

        if (fabs(d) < 0.5 * geo->kidney_angle_deg)
            return REGION_BORE + k;
    }
    if (in_arc(th, geo->hp_port_deg))
        return REGION_HP;
    if (in_arc(th, geo->lp_port_deg))
        return REGION_LP;
    return 0;
}

/* Signed angle b - a brought into (-180, 180]. */
static double angle_diff(double b, double a)
{
    return wrap360(b - a + 180.0) - 180.0;
}

/* The edge of region reg that faces a film cell lying west of it (east =
 * 0: the region's start) or east of it (east = 1: its end), in degrees. */
static double region_edge(const struct block_gap *g, int reg, int east,
                          double phi)
{
    const struct block_geometry *geo = &g->geo;

    if (reg == REGION_HP)
        return geo->hp_port_deg[east];
    if (reg == REGION_LP)
        return geo->lp_port_deg[east];
    return phi + (reg - REGION_BORE) * 360.0 / geo->pistons +
           (east ? 0.5 : -0.5) * geo->kidney_angle_deg;
}

/* The edge between two different kinds of cell, west region rw and east
 * region re (0: film), in degrees: a region's own edge facing film, a
 * kidney's edge facing a port (a kidney opens over the port), else the
 * west region's end. */
static double edge_between(const struct block_gap *g, int rw, int re,
                           double phi)
{
    if (rw == 0)
        return region_edge(g, re, 0, phi);
    if (re == 0 || rw >= REGION_BORE)
        return region_edge(g, rw, 1, phi);
    if (re >= REGION_BORE)
        return region_edge(g, re, 0, phi);
    return region_edge(g, rw, 1, phi);
}

/* For every face around in the kidney rings that separates two kinds of
 * cell, where the true edge lies: the fraction of the centre distance
 * from the west cell (g->edge_w; -1 where the kind does not change), and
 * the same seen from the film cell for the Reynolds solver (edge_e). */
static void set_edges(struct block_gap *g, double phi)
{
    struct film *f = g->f;
    int ni = f->g.ni, i, j;
    double dth = 360.0 / ni;

    for (j = 0; j < f->g.nj; j++) {
        for (i = 0; i < ni; i++) {
            int c = j * ni + i, e = j * ni + (i + 1) % ni;
            int rw = f->region[c], re = f->region[e];
            double d;

            f->edge_e[c] = 0.0;
            g->edge_w[c] = -1.0;
            if (j < g->j_kid0 || j >= g->j_kid1 || rw == re)
                continue;
            d = angle_diff(edge_between(g, rw, re, phi), (i + 0.5) * dth) / dth;
            d = d < 0.0 ? 0.0 : (d > 1.0 ? 1.0 : d);
            g->edge_w[c] = d;
            if (rw == 0)
                f->edge_e[c] = d;
            else if (re == 0)
                f->edge_e[c] = 1.0 - d;
        }
    }
}

/* Which faces the pressure of a cell of the given region loads: the film
 * both; a port only the block's web over it (the plate has its port
 * there); a kidney only the plate (the block has its opening there). */
static int loaded_faces(int region)
{
    if (region == REGION_HP || region == REGION_LP)
        return GAP_ELASTIC_PART;
    if (region >= REGION_BORE)
        return GAP_ELASTIC_COUNTER;
    return GAP_ELASTIC_PART | GAP_ELASTIC_COUNTER;
}

/* Visits the areas of the block's face: every cell, then the slivers
 * between a kidney or port edge and the face next to it, moved to the
 * side they belong to (the west cell's kind reaches into the east cell
 * when the edge lies beyond the face, and the other way): the fraction w
 * (< 0: removed) of the area of cell at, carrying the kind of cell of and
 * its value. */
typedef void (*area_visit)(void *ctx, const struct film *f, int at, int of,
                           double w);

static void walk_areas(const struct block_gap *g, area_visit visit, void *ctx)
{
    const struct film *f = g->f;
    int ni = f->g.ni, c;

    for (c = 0; c < f->n; c++)
        visit(ctx, f, c, c, 1.0);
    for (c = 0; c < f->n; c++) {
        int e = (c / ni) * ni + (c % ni + 1) % ni;
        double s = g->edge_w[c] - 0.5;

        if (g->edge_w[c] < 0.0)
            continue;
        if (s > 0.0) {
            visit(ctx, f, e, e, -s);
            visit(ctx, f, e, c, s);
        } else if (s < 0.0) {
            visit(ctx, f, c, c, s);
            visit(ctx, f, c, e, -s);
        }
    }
}

/* The force's weights: a pressure on cell of pushes with the area it
 * carries, at that area's radius and angle; ports count, kidney openings
 * do not (their pressure acts on the bore floor). */
static void force_weight(void *ctx, const struct film *f, int at, int of,
                         double w)
{
    const struct grid *gr = &f->g;
    double *wf = ctx, A, r;
    int i = at % gr->ni, j = at / gr->ni;

    if (f->region[of] >= REGION_BORE)
        return;
    A = w * gr->area[j];
    r = gr->s_c[j];
    wf[of] += A;
    wf[f->n + of] += r * gr->sin_c[i] * A;
    wf[2 * f->n + of] -= r * gr->cos_c[i] * A;
}

/* The weights of (F_z, M_x, M_y) for the film as set: once a solve, where
 * the main field, the unit responses and every prediction are summed. */
static void force_weights(struct block_gap *g)
{
    memset(g->w_force, 0, 3 * (size_t)g->f->n * sizeof(double));
    walk_areas(g, force_weight, g->w_force);
}

/* The film's inputs at the state, its heights before the contact floor. */
static void set_film(struct block_gap *g, const struct block_state *st)
{
    struct film *f = g->f;
    const struct grid *gr = &f->g;
    double R = g->geo.r_seal_m[3], w = st->omega_rad_s;
    struct gap_plane pl = gap_plane(st->h_m, R);
    int ni = gr->ni, nj = gr->nj, i, j, k;

    for (j = 0; j < nj; j++) {
        double r = gr->s_c[j];
        int kid = j >= g->j_kid0 && j < g->j_kid1;

        for (i = 0; i < ni; i++) {
            int c = j * ni + i;
            double cs = gr->cos_c[i], sn = gr->sin_c[i];
            double h = gap_plane_at(&pl, r * cs, r * sn);

            g->h_geom[c] = h;
            f->h[c] = h;
            f->h_e[c] = gap_plane_at(&pl, r * gr->cos_e[i], r * gr->sin_e[i]);
            f->u_e[c] = 0.5 * w * r;
            f->du_i[c] = w * r;
            f->du_j[c] = 0.0;
            if (j == g->j_vent)
                f->region[c] = REGION_VENT;
            else if (kid)
                f->region[c] = (unsigned char)kidney_zone_region(
                    g, grid_theta_c(gr, i) * 180.0 / M_PI, st->phi_deg);
            else
                f->region[c] = 0;
            if (g->el)
                gap_elastic_set_share(g->el, c, loaded_faces(f->region[c]));
            f->dhdt[c] = 0.0;
            for (k = 0; k < 3; k++)
                f->dhdt[c] +=
                    st->dh_m_s[k] * f->dhdt_unit[(size_t)k * f->n + c];
        }
    }
    for (j = 0; j <= nj; j++) {
        double r = gr->s_face[j];

        for (i = 0; i < ni; i++) {
            int fi = j * ni + i;

            f->h_n[fi] = gap_plane_at(&pl, r * gr->cos_c[i], r * gr->sin_c[i]);
            f->u_n[fi] = 0.0;
        }
    }
    set_edges(g, st->phi_deg);
    force_weights(g);
    f->p_south = f->p_north = st->p_case_Pa;
    f->T_south = f->T_north = st->T_case_C;
    f->p_region[REGION_VENT] = st->p_case_Pa;
    f->T_region[REGION_VENT] = st->T_case_C;
    f->p_region[REGION_HP] = st->p_high_Pa;
    f->T_region[REGION_HP] = st->T_high_C;
    f->p_region[REGION_LP] = st->p_low_Pa;
    f->T_region[REGION_LP] = st->T_low_C;
    for (k = 0; k < g->geo.pistons; k++) {
        f->p_region[REGION_BORE + k] = st->p_bore_Pa[k];
        f->T_region[REGION_BORE + k] = st->T_bore_C[k];
    }
}

/* The viscous torque (the shear around, film only) and the area of bore
 * 0's kidney, summed once a solve. */
struct torque_sum {
    const double *tau;
    double torque, kidney;
};

static void torque_area(void *ctx, const struct film *f, int at, int of,
                        double w)
{
    struct torque_sum *t = ctx;
    int j = at / f->g.ni, reg = f->region[of];
    double A = w * f->g.area[j];

    if (reg == 0)
        t->torque -= f->g.s_c[j] * t->tau[of] * A;
    else if (reg == REGION_BORE)
        t->kidney += A;
}

void block_gap_integrate(const struct block_gap *g, const double *p,
                         double out[3])
{
    const double *w = g->w_force;
    int n = g->f->n, c;

    out[0] = out[1] = out[2] = 0.0;
    for (c = 0; c < n; c++) {
        out[0] += p[c] * w[c];
        out[1] += p[c] * w[n + c];
        out[2] += p[c] * w[2 * n + c];
    }
}

int block_gap_solve(struct block_gap *g, const struct block_state *st,
                    const struct fluid *fl, const struct film_options *o,
                    struct block_result *res)
{
    struct film *f = g->f;
    const struct grid *gr = &f->g;
    struct torque_sum ts = {f->tau_i, 0.0, 0.0};
    double fric = 0.0, v[3];
    int c, k, rc;

    memset(res, 0, sizeof(*res));
    g->errmsg[0] = '\0';
    set_film(g, st);
    if (!o->warm_start || !g->solved)
        film_reset_state(f, fl, st->p_case_Pa, st->T_case_C);
    if (g->el) {
        rc = gap_elastic_solve(g->el, fl, o, st->p_case_Pa, st->dh_m_s,
                               g->errmsg, sizeof(g->errmsg));
    } else {
        gap_floor_heights(f, o->h_floor_m);
        rc = film_solve(f, fl, o);
        if (rc)
            snprintf(g->errmsg, sizeof(g->errmsg), "%s", f->errmsg);
    }
    if (rc) {
        char why[sizeof(g->errmsg)];

        memcpy(why, g->errmsg, sizeof(why));
        snprintf(g->errmsg, sizeof(g->errmsg), "block gap at %.2f deg: %.400s",
                 st->phi_deg, why);
        g->solved = 0;
        return rc;
    }
    g->solved = 1;
    for (c = 0; c < f->n; c++) {
        double pc = f->region[c]
                        ? 0.0
                        : gap_elastic_contact_pressure(g->el, g->h_geom, c, o);

        if (pc > 0.0) {
            int i = c % gr->ni, j = c / gr->ni;
            double A = gr->area[j], r = gr->s_c[j];

            res->Fc_z_N += pc * A;
            res->Mc_x_Nm += pc * r * gr->sin_c[i] * A;
            res->Mc_y_Nm -= pc * r * gr->cos_c[i] * A;
        }
        if (f->region[c] == 0)
            fric -= f->tau_i[c] * f->du_i[c] * gr->area[c / gr->ni];
    }
    block_gap_integrate(g, f->p, v);
    res->F_z_N = v[0];
    res->M_x_Nm = v[1];
    res->M_y_Nm = v[2];
    for (k = 0; k < 3; k++) {
        block_gap_integrate(g, f->p_unit + (size_t)k * f->n, v);
        res->jac[0][k] = v[0];
        res->jac[1][k] = v[1];
        res->jac[2][k] = v[2];
    }
    walk_areas(g, torque_area, &ts);
    res->M_T_Nm = ts.torque;
    res->kidney_area_m2 = ts.kidney;
    res->Q_inner_m3_s = f->q_south_m3_s;
    if (g->j_vent >= 0) {
        res->Q_outer_m3_s = f->q_region_m3_s[REGION_VENT];
        res->Q_bearing_m3_s = f->q_north_m3_s;
    } else {
        res->Q_outer_m3_s = f->q_north_m3_s;
    }
    res->Q_vent_m3_s = f->q_region_m3_s[REGION_VENT];
    res->Q_case_m3_s =
        res->Q_inner_m3_s + res->Q_outer_m3_s + res->Q_bearing_m3_s;
    res->Q_high_m3_s = -f->q_region_m3_s[REGION_HP];
    res->Q_low_m3_s = -f->q_region_m3_s[REGION_LP];
    for (k = 0; k < g->geo.pistons; k++)
        res->Q_bore_m3_s[k] = -f->q_region_m3_s[REGION_BORE + k];
    gap_summarize(f, g->h_geom, o, fric, &res->s);
    if (g->el)
        gap_elastic_summarize(g->el, o, &res->s);
    return SOLVER_OK;
}
