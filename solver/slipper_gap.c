/*
 * slipper_gap.c: film height, wall motion and results of the slipper /
 * swash plate gap (see slipper_gap.h for the geometry and conventions).
 *
 * Grid: polar, ni cells around (theta from x_G), nj across the land
 * (r = R_i..R_o); the pocket is the film's lumped south node, fed through
 * the orifice's laminar conductance pi d^4 / (128 mu l); north boundary at
 * case pressure. The three dofs are dh1..dh3; the film plane is linear in
 * them (gap_plane_unit), in the pocket too, where the mean height changes
 * the pocket volume at (dh1 + dh2 + dh3)/3 * pi R_i^2.
 * Wall velocities in the slipper's axes: the slipper (wall B) is at rest,
 * the plate (wall A) moves at U_A = -u - omega x r, so the relative
 * velocity of the slipper is du = u + omega x r and the mean is -du/2.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "gap_elastic.h"
#include "slipper_gap.h"

struct slipper_gap {
    struct slipper_geometry geo;
    struct film *f;
    double *h_geom;
    struct gap_elastic *el; /* elastic faces, NULL: rigid */
    int solved;
    char errmsg[448]; /* a coupled solve's reason is up to 300 characters */
};

struct slipper_gap *slipper_gap_create(const struct slipper_geometry *geo,
                                       int ni, int nj)
{
    struct slipper_gap *g;
    struct grid grid;
    double *r;
    int i, j, k;

    if (!(geo->pocket_radius_m > 0.0) ||
        !(geo->outer_radius_m > geo->pocket_radius_m) ||
        !(geo->orifice_diameter_m > 0.0) || !(geo->orifice_length_m > 0.0))
        return NULL;
    g = calloc(1, sizeof(*g));
    r = malloc((size_t)(nj + 1) * sizeof(double));
    if (!g || !r || nj < 1)
        goto fail;
    g->geo = *geo;
    grid_faces_uniform(r, nj, geo->pocket_radius_m, geo->outer_radius_m);
    if (grid_init_polar(&grid, ni, nj, r))
        goto fail;
    g->f = film_create(&grid, 3, 1);
    g->h_geom = malloc((size_t)ni * (size_t)nj * sizeof(double));
    if (!g->f || !g->h_geom)
        goto fail;
    for (j = 0; j < nj; j++) {
        for (i = 0; i < ni; i++) {
            int c = j * ni + i;
            double rc = g->f->g.s_c[j], s[3];

            gap_plane_unit(geo->outer_radius_m, rc * g->f->g.cos_c[i],
                           rc * g->f->g.sin_c[i], s);
            for (k = 0; k < 3; k++)
                g->f->dhdt_unit[(size_t)k * g->f->n + c] = s[k];
        }
    }
    for (k = 0; k < 3; k++)
        g->f->lump.dhdt_unit[k] = 1.0 / 3.0;
    g->f->lump.area_m2 = M_PI * geo->pocket_radius_m * geo->pocket_radius_m;
    free(r);
    return g;
fail:
    free(r);
    slipper_gap_destroy(g);
    return NULL;
}

void slipper_gap_destroy(struct slipper_gap *g)
{
    if (!g)
        return;
    gap_elastic_destroy(g->el);
    film_destroy(g->f);
    free(g->h_geom);
    free(g);
}

int slipper_gap_set_elastic(struct slipper_gap *g,
                            const struct gap_elastic_options *o)
{
    struct gap_elastic *el = NULL;
    int rc = SOLVER_OK;

    g->errmsg[0] = '\0';
    if (o) {
        rc = gap_elastic_create(&el, g->f, g->h_geom, o, g->geo.pocket_radius_m,
                                g->errmsg, sizeof(g->errmsg));
        if (rc)
            return rc;
    }
    gap_elastic_destroy(g->el);
    g->el = el;
    g->solved = 0;
    return rc;
}

struct gap_elastic *slipper_gap_elastic(struct slipper_gap *g)
{
    return g->el;
}

const double *slipper_gap_deflection(const struct slipper_gap *g)
{
    return g->el ? g->el->w : NULL;
}

const struct film *slipper_gap_film(const struct slipper_gap *g)
{
    return g->f;
}

struct film *slipper_gap_film_mut(struct slipper_gap *g)
{
    return g->f;
}

void slipper_gap_integrate(const struct slipper_gap *g, const double *p,
                           double p_pocket, double out[3])
{
    const struct grid *gr = &g->f->g;
    int c;

    out[0] = p_pocket * g->f->lump.area_m2;
    out[1] = out[2] = 0.0;
    for (c = 0; c < g->f->n; c++) {
        int i = c % gr->ni, j = c / gr->ni;
        double A = gr->area[j], r = gr->s_c[j];

        out[0] += p[c] * A;
        out[1] += p[c] * r * gr->sin_c[i] * A;
        out[2] -= p[c] * r * gr->cos_c[i] * A;
    }
}

const char *slipper_gap_errmsg(const struct slipper_gap *g)
{
    return g->errmsg;
}

/* Relative velocity of the slipper over the plate at (x, y). */
static void rel_velocity(const struct slipper_state *st, double x, double y,
                         double *dux, double *duy)
{
    *dux = st->u_m_s[0] - st->omega_rad_s * y;
    *duy = st->u_m_s[1] + st->omega_rad_s * x;
}

/* The film's inputs at the state, its heights before the contact floor. */
static void set_film(struct slipper_gap *g, const struct slipper_state *st,
                     const struct fluid *fl)
{
    struct film *f = g->f;
    const struct grid *gr = &f->g;
    double Ro = g->geo.outer_radius_m, d = g->geo.orifice_diameter_m;
    double mu_c = fluid_viscosity(fl, st->p_chamber_Pa, st->T_chamber_C);
    struct gap_plane pl = gap_plane(st->h_m, Ro);
    double sinc;
    int ni = gr->ni, nj = gr->nj, i, j, k;

    for (j = 0; j < nj; j++) {
        double r = gr->s_c[j];

        for (i = 0; i < ni; i++) {
            int c = j * ni + i;
            double cs = gr->cos_c[i], sn = gr->sin_c[i], ce = gr->cos_e[i];
            double se = gr->sin_e[i], dux, duy;
            double h = gap_plane_at(&pl, r * cs, r * sn);

            g->h_geom[c] = h;
            f->h[c] = h;
            f->h_e[c] = gap_plane_at(&pl, r * ce, r * se);
            rel_velocity(st, r * cs, r * sn, &dux, &duy);
            f->du_i[c] = -dux * sn + duy * cs;
            f->du_j[c] = dux * cs + duy * sn;
            rel_velocity(st, r * ce, r * se, &dux, &duy);
            f->u_e[c] = -0.5 * (-dux * se + duy * ce);
            f->region[c] = 0;
            f->dhdt[c] = 0.0;
            for (k = 0; k < 3; k++)
                f->dhdt[c] +=
                    st->dh_m_s[k] * f->dhdt_unit[(size_t)k * f->n + c];
        }
    }
    /* Through an arc face a uniform velocity carries U . e_r(theta_c) r
     * 2 sin(dtheta/2): the factor sinc(dtheta/2) makes the discrete
     * divergence of a translation exactly zero, as it is. */
    sinc = sin(0.5 * gr->dtheta) / (0.5 * gr->dtheta);
    for (j = 0; j <= nj; j++) {
        double r = gr->s_face[j];

        for (i = 0; i < ni; i++) {
            int fi = j * ni + i;
            double cs = gr->cos_c[i], sn = gr->sin_c[i], dux, duy;

            f->h_n[fi] = gap_plane_at(&pl, r * cs, r * sn);
            rel_velocity(st, r * cs, r * sn, &dux, &duy);
            f->u_n[fi] = -0.5 * sinc * (dux * cs + duy * sn);
        }
    }
    f->lump.G_m3_Pas =
        M_PI * pow(d, 4) / (128.0 * mu_c * g->geo.orifice_length_m);
    f->lump.p_src_Pa = st->p_chamber_Pa;
    f->lump.T_src_C = st->T_chamber_C;
    f->lump.dhdt_m_s = (st->dh_m_s[0] + st->dh_m_s[1] + st->dh_m_s[2]) / 3.0;
    f->p_north = st->p_case_Pa;
    f->T_north = st->T_case_C;
    f->p_south = st->p_case_Pa; /* unused: the south boundary is lumped */
    f->T_south = st->T_chamber_C;
}

int slipper_gap_solve(struct slipper_gap *g, const struct slipper_state *st,
                      const struct fluid *fl, const struct film_options *o,
                      struct slipper_result *res)
{
    struct film *f = g->f;
    const struct grid *gr = &f->g;
    double fric = 0.0, v[3];
    int c, k, rc;

    memset(res, 0, sizeof(*res));
    g->errmsg[0] = '\0';
    set_film(g, st, fl);
    if (!o->warm_start || !g->solved)
        film_reset_state(f, fl, 0.5 * (st->p_chamber_Pa + st->p_case_Pa),
                         st->T_chamber_C);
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
        snprintf(g->errmsg, sizeof(g->errmsg), "slipper gap: %.420s", why);
        g->solved = 0;
        return rc;
    }
    g->solved = 1;
    slipper_gap_integrate(g, f->p, f->p_lump, v);
    res->F_z_N = v[0];
    res->M_x_Nm = v[1];
    res->M_y_Nm = v[2];
    for (k = 0; k < 3; k++) {
        slipper_gap_integrate(g, f->p_unit + (size_t)k * f->n,
                              f->p_lump_unit[k], v);
        res->jac[0][k] = v[0];
        res->jac[1][k] = v[1];
        res->jac[2][k] = v[2];
    }
    for (c = 0; c < f->n; c++) {
        int i = c % gr->ni, j = c / gr->ni;
        double A = gr->area[j], r = gr->s_c[j];
        double x = r * gr->cos_c[i], y = r * gr->sin_c[i];
        double cs = gr->cos_c[i], sn = gr->sin_c[i], h = f->h[c];
        double ti = f->tau_i[c], tj = f->tau_j[c], visc, dui, duj;
        double pc = gap_elastic_contact_pressure(g->el, g->h_geom, c, o);

        res->Fc_z_N += pc * A;
        res->Mc_x_Nm += pc * y * A;
        res->Mc_y_Nm -= pc * x * A;
        res->F_T_x_N += (-ti * sn + tj * cs) * A;
        res->F_T_y_N += (ti * cs + tj * sn) * A;
        res->M_T_Nm += r * ti * A;
        /* The plate (wall A, moving at -du) does the shear work. Its shear
         * stress is tau_A = tau_B + 2 theta mu du / h, which follows from
         * tau_A + tau_B = -h grad p and the definition of tau_B. */
        dui = f->du_i[c];
        duj = f->du_j[c];
        visc = 2.0 * f->theta[c] * f->mu[c] / h;
        fric += ((ti + visc * dui) * dui + (tj + visc * duj) * duj) * A;
    }
    res->p_pocket_Pa = f->p_lump;
    res->Q_orifice_m3_s = f->q_lump_src_m3_s;
    res->Q_case_m3_s = f->q_north_m3_s;
    gap_summarize(f, g->h_geom, o, fric, &res->s);
    if (g->el)
        gap_elastic_summarize(g->el, o, &res->s);
    return SOLVER_OK;
}
