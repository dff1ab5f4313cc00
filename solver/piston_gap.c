/*
 * piston_gap.c: film height, wall motion and results of the piston/bore
 * gap (see piston_gap.h for the geometry and conventions).
 *
 * Grid: unwrapped, ni cells around (x = R phi), nj along (z = 0..l_F);
 * south boundary = chamber end, north = case end. The four degrees of
 * freedom are e1..e4; their unit squeeze fields follow from eq. 26:
 *   dh/dt = -(1 - z/l) (de1 cos + de2 sin) - (z/l) (de3 cos + de4 sin).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "piston_gap.h"

struct piston_gap {
    struct piston_geometry geo;
    double R; /* piston radius */
    struct film *f;
    double *h_geom; /* n: film height before the contact floor */
    int solved;     /* a state exists to warm-start from */
    char errmsg[256];
};

/* dh/de_k at (cos phi, sin phi, z/l) for the four dofs. */
static void unit_squeeze(double cs, double sn, double zl, double s[4])
{
    s[0] = -(1.0 - zl) * cs;
    s[1] = -(1.0 - zl) * sn;
    s[2] = -zl * cs;
    s[3] = -zl * sn;
}

struct piston_gap *piston_gap_create(const struct piston_geometry *geo, int ni,
                                     int nj)
{
    struct piston_gap *g;
    struct grid grid;
    double *z;
    int i, j, k;

    if (!(geo->diameter_m > 0.0) || !(geo->clearance_m > 0.0) ||
        !(geo->bushing_length_m > 0.0))
        return NULL;
    g = calloc(1, sizeof(*g));
    z = malloc((size_t)(nj + 1) * sizeof(double));
    if (!g || !z || nj < 1)
        goto fail;
    g->geo = *geo;
    g->R = 0.5 * geo->diameter_m;
    grid_faces_uniform(z, nj, 0.0, geo->bushing_length_m);
    if (grid_init_unwrapped(&grid, ni, nj, g->R, z))
        goto fail;
    g->f = film_create(&grid, 4, 0);
    g->h_geom = malloc((size_t)ni * (size_t)nj * sizeof(double));
    if (!g->f || !g->h_geom)
        goto fail;
    for (j = 0; j < nj; j++) {
        double zl = g->f->g.s_c[j] / geo->bushing_length_m;

        for (i = 0; i < ni; i++) {
            int c = j * ni + i;
            double s[4];

            unit_squeeze(g->f->g.cos_c[i], g->f->g.sin_c[i], zl, s);
            for (k = 0; k < 4; k++)
                g->f->dhdt_unit[(size_t)k * g->f->n + c] = s[k];
        }
    }
    free(z);
    return g;
fail:
    free(z);
    piston_gap_destroy(g);
    return NULL;
}

void piston_gap_destroy(struct piston_gap *g)
{
    if (!g)
        return;
    film_destroy(g->f);
    free(g->h_geom);
    free(g);
}

const struct film *piston_gap_film(const struct piston_gap *g)
{
    return g->f;
}

struct film *piston_gap_film_mut(struct piston_gap *g)
{
    return g->f;
}

void piston_gap_integrate(const struct piston_gap *g, const double *p,
                          double out[4])
{
    const struct grid *gr = &g->f->g;
    int c;

    out[0] = out[1] = out[2] = out[3] = 0.0;
    for (c = 0; c < g->f->n; c++) {
        int i = c % gr->ni, j = c / gr->ni;
        double A = gr->area[j], z = gr->s_c[j];
        double cs = gr->cos_c[i], sn = gr->sin_c[i];

        out[0] -= p[c] * cs * A;
        out[1] -= p[c] * sn * A;
        out[2] -= z * p[c] * sn * A;
        out[3] += z * p[c] * cs * A;
    }
}

const char *piston_gap_errmsg(const struct piston_gap *g)
{
    return g->errmsg;
}

/* Film height at angle (cs, sn) and axial position z. */
static double height(const struct piston_gap *g, const struct piston_state *st,
                     double cs, double sn, double z)
{
    double zl = z / g->geo.bushing_length_m;
    double ex = st->e_m[0] + (st->e_m[2] - st->e_m[0]) * zl;
    double ey = st->e_m[1] + (st->e_m[3] - st->e_m[1]) * zl;

    return g->geo.clearance_m - ex * cs - ey * sn;
}

/* Writes the film's inputs for state st. */
static void set_film(struct piston_gap *g, const struct piston_state *st,
                     double h_floor)
{
    struct film *f = g->f;
    const struct grid *gr = &f->g;
    double U = g->R * st->omega_rad_s, V = st->v_axial_m_s;
    int ni = gr->ni, nj = gr->nj, i, j, k;

    for (j = 0; j < nj; j++) {
        double z = gr->s_c[j];

        for (i = 0; i < ni; i++) {
            int c = j * ni + i;
            double h = height(g, st, gr->cos_c[i], gr->sin_c[i], z);

            g->h_geom[c] = h;
            f->h[c] = fmax(h, h_floor);
            f->h_e[c] =
                fmax(height(g, st, gr->cos_e[i], gr->sin_e[i], z), h_floor);
            f->u_e[c] = 0.5 * U;
            f->du_i[c] = U;
            f->du_j[c] = V;
            f->region[c] = 0;
            f->dhdt[c] = 0.0;
            for (k = 0; k < 4; k++)
                f->dhdt[c] +=
                    st->de_m_s[k] * f->dhdt_unit[(size_t)k * f->n + c];
        }
    }
    for (j = 0; j <= nj; j++) {
        for (i = 0; i < ni; i++) {
            int fi = j * ni + i;

            f->h_n[fi] =
                fmax(height(g, st, gr->cos_c[i], gr->sin_c[i], gr->s_face[j]),
                     h_floor);
            f->u_n[fi] = 0.5 * V;
        }
    }
    f->p_south = st->p_chamber_Pa;
    f->T_south = st->T_chamber_C;
    f->p_north = st->p_case_Pa;
    f->T_north = st->T_case_C;
}

int piston_gap_solve(struct piston_gap *g, const struct piston_state *st,
                     const struct fluid *fl, const struct film_options *o,
                     struct piston_result *res)
{
    struct film *f = g->f;
    const struct grid *gr = &f->g;
    double fric = 0.0, v[4];
    int c, k, m, rc;

    memset(res, 0, sizeof(*res));
    g->errmsg[0] = '\0';
    set_film(g, st, o->h_floor_m);
    if (!o->warm_start || !g->solved)
        film_reset_state(f, fl, 0.5 * (st->p_chamber_Pa + st->p_case_Pa),
                         st->T_chamber_C);
    rc = film_solve(f, fl, o);
    if (rc) {
        snprintf(g->errmsg, sizeof(g->errmsg), "piston gap: %.230s", f->errmsg);
        g->solved = 0;
        return rc;
    }
    g->solved = 1;
    piston_gap_integrate(g, f->p, v);
    res->F_x_N = v[0];
    res->F_y_N = v[1];
    res->M_x_Nm = v[2];
    res->M_y_Nm = v[3];
    for (k = 0; k < 4; k++) {
        piston_gap_integrate(g, f->p_unit + (size_t)k * f->n, v);
        for (m = 0; m < 4; m++)
            res->jac[m][k] = v[m];
    }
    for (c = 0; c < f->n; c++) {
        int i = c % gr->ni, j = c / gr->ni;
        double A = gr->area[j], z = gr->s_c[j];
        double cs = gr->cos_c[i], sn = gr->sin_c[i];
        double pc = gap_contact_pressure(g->h_geom, c, o);

        if (pc > 0.0) {
            res->Fc_x_N -= pc * cs * A;
            res->Fc_y_N -= pc * sn * A;
            res->Mc_x_Nm -= z * pc * sn * A;
            res->Mc_y_Nm += z * pc * cs * A;
        }
        res->F_T_circ_N += f->tau_i[c] * A;
        res->F_T_axial_N += f->tau_j[c] * A;
        /* the bore is at rest: the piston does all the shear work */
        fric -= (f->tau_i[c] * f->du_i[c] + f->tau_j[c] * f->du_j[c]) * A;
    }
    res->M_T_Nm = g->R * res->F_T_circ_N;
    res->Q_chamber_m3_s = -f->q_south_m3_s;
    res->Q_case_m3_s = f->q_north_m3_s;
    gap_summarize(f, g->h_geom, o, fric, &res->s);
    return SOLVER_OK;
}
