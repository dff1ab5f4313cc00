/*
 * reynolds.c: assembly, KLU solve, cavitation active set and the derived
 * fields (face flows, dissipation, wall shear) of one film; its linear
 * responses are in reynolds_response.c. The method is
 * described in reynolds.h; the notation here:
 *   c      a cell, nb its neighbour across one face;
 *   G      Poiseuille conductance of a face (m^3/(Pa s));
 *   C      Couette flow of a face for a full film (m^3/s), +i/+j;
 *   state  0 pressurised (unknown p), 1 cavitated (unknown theta for JFO,
 *          p = p_cav for Guembel).
 * Unknown k < n is cell k; with a lumped south node, unknown n is its
 * pressure. Matrix rows are cell balances, columns unknowns (CSC).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "reynolds.h"
#include "reynolds_int.h"
#include "sparse.h"

struct reynolds *reynolds_create(const struct film *f)
{
    struct reynolds *r = calloc(1, sizeof(*r));
    int c;

    if (!r)
        return NULL;
    r->n = f->n;
    r->ni = f->g.ni;
    r->nj = f->g.nj;
    r->n_dof = f->n_dof;
    r->lumped = f->south_lumped;
    r->nu = r->n + (r->lumped ? 1 : 0);
    r->s = sparse_create(&f->g, r->lumped);
    r->Ge = malloc((size_t)f->n * sizeof(double));
    r->Ce = malloc((size_t)f->n * sizeof(double));
    r->Gn = malloc((size_t)f->nf * sizeof(double));
    r->Cn = malloc((size_t)f->nf * sizeof(double));
    r->Gn2 = malloc((size_t)f->nf * sizeof(double));
    r->c2n = malloc((size_t)f->nf * sizeof(int));
    r->b = malloc((size_t)r->nu * (size_t)(1 + r->n_dof) * sizeof(double));
    r->b_saved = malloc((size_t)r->nu * sizeof(double));
    r->peff = malloc((size_t)r->n * sizeof(double));
    r->muT = malloc((size_t)r->n * sizeof(double));
    r->muT_T = malloc((size_t)r->n * sizeof(double));
    r->qeff = malloc((size_t)r->n * sizeof(double));
    r->zL = malloc((size_t)r->nu * sizeof(double));
    r->x_last = malloc((size_t)r->nu * sizeof(double));
    r->dx = malloc((size_t)r->nu * sizeof(double));
    r->hr_a = malloc((size_t)f->n * NDIR * sizeof(double));
    r->hr_w = malloc((size_t)f->n * sizeof(int));
    if (!r->x_last || !r->dx || !r->hr_a || !r->hr_w || !r->muT || !r->muT_T ||
        !r->qeff || !r->zL || !r->s || !r->Ge || !r->Ce || !r->Gn || !r->Cn ||
        !r->Gn2 || !r->c2n || !r->b || !r->b_saved || !r->peff) {
        reynolds_destroy(r);
        return NULL;
    }
    for (c = 0; c < f->n; c++)
        r->hr_w[c] = grid_neighbour(&f->g, c, DIR_W);
    return r;
}

void reynolds_destroy(struct reynolds *r)
{
    if (!r)
        return;
    sparse_destroy(r->s);
    free(r->Ge);
    free(r->Ce);
    free(r->Gn);
    free(r->Cn);
    free(r->Gn2);
    free(r->c2n);
    free(r->b);
    free(r->b_saved);
    free(r->peff);
    free(r->muT);
    free(r->muT_T);
    free(r->qeff);
    free(r->zL);
    free(r->x_last);
    free(r->dx);
    free(r->hr_a);
    free(r->hr_w);
    free(r);
}

int reynolds_unknowns(const struct reynolds *r)
{
    return r->nu;
}

int reynolds_nonzeros(const struct reynolds *r)
{
    return r->s->nnz;
}

/* ---- reduced pressure -------------------------------------------------- */

/* The Reynolds equation is solved in the reduced pressure of fluid.h
 * (fluid_reduced_pressure()), in which the piezoviscous Poiseuille term
 * h^3/(12 mu) grad p = h^3/(12 mu_T) grad q is linear, exactly: an
 * isothermal film needs no viscosity iteration. */
static double q_of(double a, double p)
{
    return fluid_reduced_pressure(a, p);
}

static double p_of(double a, double q)
{
    return fluid_pressure_from_reduced(a, q, NULL);
}

double reynolds__dp_dq(double a, double q)
{
    double d;

    fluid_pressure_from_reduced(a, q, &d);
    return d;
}

/* ---- faces ------------------------------------------------------------- */

/* Conductance of a face of film height h and viscosity mu, length len and
 * centre distance dist. */
static double conductance(double h, double mu, double len, double dist)
{
    return h * h * h / (12.0 * mu) * len / dist;
}

/* The distance of a region's edge from the film cell's centre, as a
 * fraction of the centre distance: half by default, else where the gap
 * put it, kept off zero so the conductance stays finite. */
static double edge_distance(double frac)
{
    if (frac <= 0.0)
        return 0.5;
    return frac < 0.05 ? 0.05 : (frac > 1.0 ? 1.0 : frac);
}

/* A face across between film cell c and a known pressure p_b (a boundary
 * or a fixed region; film on the south side if south). The flow out of c
 * is k dp/dn from the quadratic through p_b at the face and the two film
 * cells c, c2 beyond it: A1 (p_c - p_b) + A2 (p_c2 - p_b), with
 * A1 = k x2 / (x1 (x2 - x1)) > 0, A2 = -k x1 / (x2 (x2 - x1)) < 0 (x1, x2
 * the distances of their centres from the face). Exact for a quadratic
 * profile, where the two-point face (p_c - p_b) k / x1 is exact only for a
 * linear one: across a narrow sealing land this cuts the error constant of
 * the scheme several-fold, and the signs keep the matrix an M-matrix. The
 * lumped node's faces keep the two-point form (its row has no slot for
 * c2), and so does a cell with no second film cell behind it. */
static void three_point(struct reynolds *r, const struct film *f, int fidx,
                        int j, int c, int south)
{
    const struct grid *g = &f->g;
    int ni = r->ni, jc = south ? j - 1 : j, j2 = south ? j - 2 : j + 1;
    int c2 = c + (south ? -ni : ni);
    double h = f->h_n[fidx], k, x1, x2;

    k = h * h * h / (12.0 * r->muT[c]) * g->len_n[j];
    x1 = fabs(g->s_face[j] - g->s_c[jc]);
    if (j2 < 0 || j2 >= r->nj || f->region[c2] || (j == 0 && r->lumped)) {
        r->Gn[fidx] = k / x1;
        return;
    }
    x2 = fabs(g->s_face[j] - g->s_c[j2]);
    r->Gn[fidx] = k * x2 / (x1 * (x2 - x1));
    r->Gn2[fidx] = -k * x1 / (x2 * (x2 - x1));
    r->c2n[fidx] = c2;
}

/* Fills Ge, Ce, Gn, Cn from the film heights, viscosities and velocities.
 * A face between two film cells spans the centre distance; a face between
 * a film cell and a fixed region, a boundary or the lumped node spans the
 * half cell on the film side; a face between two fixed cells carries
 * nothing.
 * Also the magnitude of a film row, dscale, which the identity rows of
 * fixed and Guembel-cavitated cells are given so that KLU's pivots stay
 * comparable: twice the faces' conductance per film cell. It is not that
 * of the active set's rows, so an active-set iteration changes only the
 * rows of the cells it switches (sparse.h's row update). */
static void face_coefficients(struct reynolds *r, const struct film *f)
{
    const struct grid *g = &f->g;
    int ni = r->ni, nj = r->nj, i, j, nfilm = 0;
    double gsum = 0.0;

    for (j = 0; j < nj; j++) {
        for (i = 0; i < ni; i++) {
            int c = j * ni + i, e = j * ni + (i + 1) % ni;
            int fc = f->region[c] == 0, fe = f->region[e] == 0;
            double h = f->h_e[c], len = g->len_e[j], dist = g->dist_e[j];

            r->Ce[c] = (fc || fe) ? f->u_e[c] * h * len : 0.0;
            if (fc && fe)
                r->Ge[c] =
                    conductance(h, 0.5 * (r->muT[c] + r->muT[e]), len, dist);
            else if (fc || fe)
                r->Ge[c] = conductance(h, r->muT[fc ? c : e], len,
                                       edge_distance(f->edge_e[c]) * dist);
            else
                r->Ge[c] = 0.0;
            gsum += r->Ge[c];
            nfilm += fc;
        }
    }
    for (j = 0; j <= nj; j++) {
        for (i = 0; i < ni; i++) {
            int fidx = j * ni + i, cs = (j - 1) * ni + i, cn = j * ni + i;
            int fs = j > 0 && f->region[cs] == 0;
            int fn = j < nj && f->region[cn] == 0;
            double h = f->h_n[fidx], len = g->len_n[j];

            r->Cn[fidx] = (fs || fn) ? f->u_n[fidx] * h * len : 0.0;
            r->Gn2[fidx] = 0.0;
            r->c2n[fidx] = -1;
            if (fs && fn) {
                r->Gn[fidx] = conductance(h, 0.5 * (r->muT[cs] + r->muT[cn]),
                                          len, g->dist_n[j]);
            } else if (fs || fn) {
                three_point(r, f, fidx, j, fs ? cs : cn, fs);
            } else {
                r->Gn[fidx] = 0.0;
            }
            gsum += r->Gn[fidx];
        }
    }
    r->dscale = nfilm ? 2.0 * gsum / nfilm : 1.0;
    if (!(r->dscale > 0.0))
        r->dscale = 1.0;
}

void reynolds__face_of(const struct reynolds *r, const struct film *f, int c,
                       int dir, struct face *fa)
{
    int ni = r->ni, i = c % ni, j = c / ni, nb = grid_neighbour(&f->g, c, dir);
    int fidx;

    fa->nb = nb;
    fa->p_nb = fa->q_nb = 0.0;
    fa->G2 = 0.0;
    fa->c2 = -1;
    fa->dir2 = dir == DIR_N ? DIR_S : DIR_N;
    switch (dir) {
    case DIR_E:
        fa->G = r->Ge[c];
        fa->Cout = r->Ce[c];
        break;
    case DIR_W:
        fa->G = r->Ge[nb];
        fa->Cout = -r->Ce[nb];
        break;
    case DIR_N:
        fidx = (j + 1) * ni + i;
        fa->G = r->Gn[fidx];
        fa->G2 = r->Gn2[fidx];
        fa->c2 = r->c2n[fidx];
        fa->Cout = r->Cn[fidx];
        break;
    default:
        fidx = j * ni + i;
        fa->G = r->Gn[fidx];
        fa->G2 = r->Gn2[fidx];
        fa->c2 = r->c2n[fidx];
        fa->Cout = -r->Cn[fidx];
        break;
    }
    if (nb >= 0) {
        if (f->region[nb]) {
            fa->kind = NB_FIXED;
            fa->p_nb = f->p_region[f->region[nb]];
            fa->q_nb = r->qreg[f->region[nb]];
        } else {
            fa->kind = NB_FILM;
        }
    } else if (dir == DIR_S && r->lumped) {
        fa->kind = NB_LUMP;
    } else {
        fa->kind = NB_BOUNDARY;
        fa->p_nb = (dir == DIR_S) ? f->p_south : f->p_north;
        fa->q_nb = (dir == DIR_S) ? r->qsouth : r->qnorth;
    }
}

/* ---- assembly ---------------------------------------------------------- */

/* Row of a pressurised film cell: sum G (q_c - q_nb) + sum Cout theta_up
 * + A dh/dt = 0, unknown q_c. */
static void row_pressure(struct reynolds *r, const struct film *f, int c,
                         const unsigned char *st, int jfo, double *b)
{
    double diag = 0.0, rhs = -f->g.area[c / r->ni] * f->dhdt[c];
    struct face fa;
    int d;

    for (d = 0; d < NDIR; d++) {
        reynolds__face_of(r, f, c, d, &fa);
        diag += fa.G;
        switch (fa.kind) {
        case NB_FILM:
            if (jfo && st[fa.nb])
                rhs += fa.G * r->qcav;
            else
                r->s->Ax[r->s->pos[d][c]] -= fa.G;
            break;
        case NB_FIXED:
        case NB_BOUNDARY:
            rhs += (fa.G + fa.G2) * fa.q_nb;
            if (fa.c2 >= 0 && jfo && st[fa.c2])
                rhs -= fa.G2 * r->qcav;
            else if (fa.c2 >= 0)
                r->s->Ax[r->s->pos[fa.dir2][c]] += fa.G2;
            break;
        case NB_LUMP:
            r->s->Ax[r->s->pos_cL[c]] -= fa.G;
            break;
        }
        if (fa.Cout < 0.0 && fa.kind == NB_FILM && jfo && st[fa.nb])
            r->s->Ax[r->s->pos[d][c]] += fa.Cout;
        else
            rhs -= fa.Cout;
    }
    r->s->Ax[r->s->pos_d[c]] += diag;
    b[c] = rhs;
}

/* Diagonal of a JFO cavitated row: what leaves by Couette flow plus the
 * opening squeeze. Zero or less means theta cannot be found here. */
static double cavitated_diag(const struct reynolds *r, const struct film *f,
                             int c)
{
    double diag = f->g.area[c / r->ni] * f->dhdt[c];
    struct face fa;
    int d;

    for (d = 0; d < NDIR; d++) {
        reynolds__face_of(r, f, c, d, &fa);
        if (fa.Cout > 0.0)
            diag += fa.Cout;
    }
    return diag;
}

/* Row of a JFO cavitated cell: p_c = p_cav, unknown theta_c. */
static void row_cavitated(struct reynolds *r, const struct film *f, int c,
                          const unsigned char *st, double *b)
{
    double pc = r->qcav, diag = f->g.area[c / r->ni] * f->dhdt[c];
    double rhs = 0.0;
    struct face fa;
    int d;

    for (d = 0; d < NDIR; d++) {
        reynolds__face_of(r, f, c, d, &fa);
        switch (fa.kind) {
        case NB_FILM:
            if (!st[fa.nb]) {
                r->s->Ax[r->s->pos[d][c]] -= fa.G;
                rhs -= fa.G * pc;
            }
            break;
        case NB_FIXED:
        case NB_BOUNDARY:
            rhs -= fa.G * pc - (fa.G + fa.G2) * fa.q_nb;
            if (fa.c2 >= 0 && st[fa.c2])
                rhs -= fa.G2 * pc;
            else if (fa.c2 >= 0)
                r->s->Ax[r->s->pos[fa.dir2][c]] += fa.G2;
            break;
        case NB_LUMP:
            r->s->Ax[r->s->pos_cL[c]] -= fa.G;
            rhs -= fa.G * pc;
            break;
        }
        if (fa.Cout > 0.0)
            diag += fa.Cout;
        else if (fa.kind == NB_FILM && st[fa.nb])
            r->s->Ax[r->s->pos[d][c]] += fa.Cout;
        else
            rhs -= fa.Cout;
    }
    r->s->Ax[r->s->pos_d[c]] += diag;
    b[c] = rhs;
}

/* Row of the lumped south node: what the source feeds equals what leaves
 * into the film plus the squeeze of the recess. The source flow
 * G (p_src - p(q_L)) is not linear in q_L: it is linearised at qL0, and
 * settle_lump() corrects the solution to the true flow. */
static void row_lump(struct reynolds *r, const struct film *f,
                     const unsigned char *st, int jfo, double *b)
{
    const struct film_lump *L = &f->lump;
    double d0 = reynolds__dp_dq(r->a, r->qL0), p0 = p_of(r->a, r->qL0);
    double diag = L->G_m3_Pas * d0,
           rhs = L->G_m3_Pas * (L->p_src_Pa - p0 + d0 * r->qL0) -
                 L->area_m2 * L->dhdt_m_s;
    int i;

    for (i = 0; i < r->ni; i++) {
        double G = r->Gn[i], C = r->Cn[i]; /* C > 0: node to cell */

        if (f->region[i])
            continue;
        diag += G;
        if (jfo && st[i])
            rhs += G * r->qcav;
        else
            r->s->Ax[r->s->pos_Lc[i]] -= G;
        if (C < 0.0 && jfo && st[i])
            r->s->Ax[r->s->pos_Lc[i]] += C;
        else
            rhs -= C;
    }
    r->s->Ax[r->s->pos_LL] = diag;
    b[r->n] = rhs;
}

/* Assembles the matrix and main right-hand side for the active set st,
 * fixed and Guembel-cavitated cells as identity rows scaled by dscale
 * (face_coefficients()). */
static void assemble(struct reynolds *r, const struct film *f,
                     unsigned char *st, const struct film_options *o)
{
    int jfo = o->cavitation == FILM_CAV_JFO, c;
    double thr;

    memset(r->s->Ax, 0, (size_t)r->s->nnz * sizeof(double));
    for (c = 0; c < r->n; c++) {
        if (f->region[c] || (!jfo && st[c]))
            continue;
        if (jfo && st[c]) {
            thr = 1e-12 * fabs(f->g.area[c / r->ni] * f->dhdt[c]);
            if (cavitated_diag(r, f, c) <= thr)
                st[c] = 0; /* nothing leaves: the cell must fill */
        }
    }
    for (c = 0; c < r->n; c++) {
        if (f->region[c] || (!jfo && st[c]))
            continue;
        if (jfo && st[c])
            row_cavitated(r, f, c, st, r->b);
        else
            row_pressure(r, f, c, st, jfo, r->b);
    }
    for (c = 0; c < r->n; c++) {
        if (f->region[c]) {
            r->s->Ax[r->s->pos_d[c]] = r->dscale;
            r->b[c] = r->dscale * r->qreg[f->region[c]];
        } else if (!jfo && st[c]) {
            r->s->Ax[r->s->pos_d[c]] = r->dscale;
            r->b[c] = r->dscale * r->qcav;
        }
    }
    if (r->lumped)
        row_lump(r, f, st, jfo, r->b);
}

/* ---- active set -------------------------------------------------------- */

/* Net outflow of film cell c at reduced pressure field x (the LCP's w). */
double reynolds__net_outflow(const struct reynolds *r, const struct film *f,
                             int c, const double *x, double *scale)
{
    double w = f->g.area[c / r->ni] * f->dhdt[c], pc = x[c];
    struct face fa;
    int d;

    *scale = fabs(w);
    for (d = 0; d < NDIR; d++) {
        double pnb;

        reynolds__face_of(r, f, c, d, &fa);
        if (fa.kind == NB_FILM)
            pnb = x[fa.nb];
        else if (fa.kind == NB_LUMP)
            pnb = x[r->n];
        else
            pnb = fa.q_nb;
        w += fa.G * (pc - pnb) + fa.Cout;
        *scale += fabs(fa.G * (pc - pnb)) + fabs(fa.Cout);
        if (fa.c2 >= 0) {
            w += fa.G2 * (x[fa.c2] - pnb);
            *scale += fabs(fa.G2 * (x[fa.c2] - pnb));
        }
    }
    return w;
}

static double pressure_scale(const struct reynolds *r, const struct film *f,
                             const double *x)
{
    double s = fabs(r->qsouth) + fabs(r->qnorth) + fabs(r->qcav);
    int nu = r->nu;
    int k;

    for (k = 1; k < FILM_MAX_REGIONS; k++)
        if (fabs(r->qreg[k]) > s)
            s = fabs(r->qreg[k]);
    if (f->south_lumped && fabs(q_of(r->a, f->lump.p_src_Pa)) > s)
        s = fabs(q_of(r->a, f->lump.p_src_Pa));
    for (k = 0; k < nu; k++)
        if (fabs(x[k]) > s)
            s = fabs(x[k]);
    return s + 1.0;
}

/* Switches the cells that violate their complementarity condition; returns
 * how many switched. */
static int update_active_set(const struct reynolds *r, const struct film *f,
                             unsigned char *st, const double *x,
                             enum film_cavitation cav)
{
    double ptol = 1e-10 * pressure_scale(r, f, x), pcav = r->qcav;
    int c, changes = 0;

    for (c = 0; c < r->n; c++) {
        if (f->region[c])
            continue;
        if (!st[c]) {
            if (x[c] < pcav - ptol) {
                st[c] = 1;
                changes++;
            }
        } else if (cav == FILM_CAV_JFO) {
            if (x[c] > 1.0 + 1e-10) {
                st[c] = 0;
                changes++;
            }
        } else {
            double scale, w = reynolds__net_outflow(r, f, c, x, &scale);

            if (w < -1e-10 * scale) {
                st[c] = 0;
                changes++;
            }
        }
    }
    return changes;
}

/* ---- post-processing --------------------------------------------------- */

/* theta of the upwind side of a face, given who lies on either side. */
static double theta_of(const struct film *f, int c)
{
    return (c >= 0 && f->region[c] == 0) ? f->theta[c] : 1.0;
}

/* Face flows, flows per boundary and region, and the mass balance. */
static void flows(struct reynolds *r, struct film *f)
{
    int ni = r->ni, nj = r->nj, i, j, k, c;
    const double *p = r->qeff; /* the flows are linear in q */
    struct film_mass_balance *m = &f->rep.mass;
    double pL = q_of(r->a, f->p_lump);

    memset(m, 0, sizeof(*m));
    f->q_south_m3_s = f->q_north_m3_s = f->q_lump_src_m3_s = 0.0;
    for (k = 0; k < FILM_MAX_REGIONS; k++)
        f->q_region_m3_s[k] = 0.0;
    for (c = 0; c < r->n; c++) {
        int e = (c / ni) * ni + (c % ni + 1) % ni;
        int fc = f->region[c] == 0, fe = f->region[e] == 0;
        double pc = fc ? p[c] : r->qreg[f->region[c]];
        double pe = fe ? p[e] : r->qreg[f->region[e]];
        double C = r->Ce[c], th = C >= 0 ? theta_of(f, c) : theta_of(f, e);

        f->q_e[c] = (fc || fe) ? r->Ge[c] * (pc - pe) + C * th : 0.0;
        if (fc && !fe)
            f->q_region_m3_s[f->region[e]] += f->q_e[c];
        else if (fe && !fc)
            f->q_region_m3_s[f->region[c]] -= f->q_e[c];
    }
    for (j = 0; j <= nj; j++) {
        for (i = 0; i < ni; i++) {
            int fi = j * ni + i, cs = (j - 1) * ni + i, cn = j * ni + i;
            int fs = j > 0 && f->region[cs] == 0;
            int fn = j < nj && f->region[cn] == 0;
            double ps, pn, th, C = r->Cn[fi];

            if (!fs && !fn) {
                f->q_n[fi] = 0.0;
                continue;
            }
            if (j == 0)
                ps = f->south_lumped ? pL : r->qsouth;
            else
                ps = fs ? p[cs] : r->qreg[f->region[cs]];
            pn = j == nj ? r->qnorth : (fn ? p[cn] : r->qreg[f->region[cn]]);
            th = C >= 0 ? (j > 0 ? theta_of(f, cs) : 1.0)
                        : (j < nj ? theta_of(f, cn) : 1.0);
            f->q_n[fi] = r->Gn[fi] * (ps - pn) + C * th;
            if (r->c2n[fi] >= 0) /* three-point face: film on one side */
                f->q_n[fi] += fs ? r->Gn2[fi] * (p[r->c2n[fi]] - pn)
                                 : -r->Gn2[fi] * (p[r->c2n[fi]] - ps);
            if (j == 0)
                f->q_south_m3_s -= f->q_n[fi];
            else if (j == nj)
                f->q_north_m3_s += f->q_n[fi];
            else if (fs && !fn)
                f->q_region_m3_s[f->region[cn]] += f->q_n[fi];
            else if (fn && !fs)
                f->q_region_m3_s[f->region[cs]] -= f->q_n[fi];
        }
    }
    /* In and out through every boundary face, face by face. */
    for (c = 0; c < r->n; c++) {
        int e = (c / ni) * ni + (c % ni + 1) % ni;
        int fc = f->region[c] == 0, fe = f->region[e] == 0;
        double q = f->q_e[c];

        if (fc == fe)
            continue;
        if (!fc)
            q = -q; /* flow out of the film is towards the fixed cell */
        if (q > 0)
            m->out_m3_s += q;
        else
            m->in_m3_s -= q;
    }
    for (j = 0; j <= nj; j++) {
        for (i = 0; i < ni; i++) {
            int fi = j * ni + i, cs = (j - 1) * ni + i, cn = j * ni + i;
            int fs = j > 0 && f->region[cs] == 0;
            int fn = j < nj && f->region[cn] == 0;
            double q;

            if (fs == fn)
                continue;
            q = fs ? f->q_n[fi] : -f->q_n[fi];
            if (j == 0 && f->south_lumped)
                continue; /* inside the film + node control volume */
            if (q > 0)
                m->out_m3_s += q;
            else
                m->in_m3_s -= q;
        }
    }
    for (c = 0; c < r->n; c++)
        if (f->region[c] == 0)
            m->dVdt_m3_s += f->g.area[c / ni] * f->theta[c] * f->dhdt[c];
    if (f->south_lumped) {
        /* the capillary sees the physical pressures (its own viscosity
         * is in G); pL is the node's reduced pressure, for the film */
        f->q_lump_src_m3_s = f->lump.G_m3_Pas * (f->lump.p_src_Pa - f->p_lump);
        if (f->q_lump_src_m3_s > 0)
            m->in_m3_s += f->q_lump_src_m3_s;
        else
            m->out_m3_s -= f->q_lump_src_m3_s;
        m->dVdt_m3_s += f->lump.area_m2 * f->lump.dhdt_m_s;
    }
    m->imbalance_m3_s = m->in_m3_s - m->out_m3_s - m->dVdt_m3_s;
}

/* Dissipation per area (Poiseuille part per face, split between the two
 * film cells it joins; Couette part mu |du|^2 / h weighted by theta) and the
 * shear stress on the body wall, -h/2 grad p - theta mu du / h, with the
 * pressure gradient from the faces' pressures (the mean of two film cells,
 * the lumped node's, a boundary's or region's). One walk of each cell's
 * faces serves both. */
static void dissipation_and_shear(struct reynolds *r, struct film *f)
{
    int ni = r->ni, c, d;
    const struct grid *g = &f->g;

    for (c = 0; c < r->n; c++) {
        int j = c / ni;
        double h = f->h[c], A = g->area[j], gi, gj, visc, pf[NDIR];
        double phi = 0.0;
        struct face fa;

        if (f->region[c]) {
            f->phi[c] = f->tau_i[c] = f->tau_j[c] = 0.0;
            continue;
        }
        for (d = 0; d < NDIR; d++) {
            double pnb, qnb, flow;

            reynolds__face_of(r, f, c, d, &fa);
            if (fa.kind == NB_FILM) {
                pnb = r->peff[fa.nb];
                qnb = r->qeff[fa.nb];
                pf[d] = 0.5 * (r->peff[c] + pnb);
            } else if (fa.kind == NB_LUMP) {
                pnb = f->p_lump;
                qnb = q_of(r->a, pnb);
                pf[d] = pnb;
            } else {
                pnb = fa.p_nb;
                qnb = fa.q_nb;
                pf[d] = pnb;
            }
            /* the work of the Poiseuille flow through the face against its
             * pressure drop; a face between two film cells is visited
             * from both sides */
            flow = fa.G * (r->qeff[c] - qnb);
            if (fa.c2 >= 0)
                flow += fa.G2 * (r->qeff[fa.c2] - qnb);
            phi += (fa.kind == NB_FILM ? 0.5 : 1.0) * flow * (r->peff[c] - pnb);
        }
        gi = (pf[DIR_E] - pf[DIR_W]) / g->dist_e[j];
        gj = (pf[DIR_N] - pf[DIR_S]) / (g->s_face[j + 1] - g->s_face[j]);
        visc = f->theta[c] * f->mu[c] / h;
        f->phi[c] = phi / A +
                    visc * (f->du_i[c] * f->du_i[c] + f->du_j[c] * f->du_j[c]);
        f->tau_i[c] = -0.5 * h * gi - visc * f->du_i[c];
        f->tau_j[c] = -0.5 * h * gj - visc * f->du_j[c];
    }
}

/* Does anything flow into the film, compared with the flow that merely
 * circulates in it? Without a supply a cavitated JFO film is starved. */
static int supplied(const struct reynolds *r, const struct film *f)
{
    double circ = 0.0;
    int c;

    for (c = 0; c < r->n; c++)
        circ += fabs(r->Ce[c]);
    return f->rep.mass.in_m3_s > 1e-9 * circ;
}

/* ---- solve ------------------------------------------------------------- */

int reynolds__check_finite(struct film *f, const double *x, int nu)
{
    int k;

    for (k = 0; k < nu; k++) {
        if (!isfinite(x[k])) {
            snprintf(f->errmsg, sizeof(f->errmsg),
                     "Reynolds solve gave a non-finite value in cell %d", k);
            return SOLVER_ENUMERIC;
        }
    }
    return SOLVER_OK;
}

/* The known values of this solve in reduced pressure, and mu_T. */
static void set_reduced(struct reynolds *r, const struct film *f,
                        const struct fluid *fl, const struct film_options *o)
{
    int k, c;

    r->a = fl->alpha_p_1_Pa;
    r->qcav = q_of(r->a, o->p_cav_Pa);
    r->qsouth = q_of(r->a, f->p_south);
    r->qnorth = q_of(r->a, f->p_north);
    for (k = 0; k < FILM_MAX_REGIONS; k++)
        r->qreg[k] = q_of(r->a, f->p_region[k]);
    /* the temperature part only when the temperatures or the fluid moved:
     * a step's balance solves share one field (fast stepping) */
    if (!r->muT_valid || r->muT_of[0] != fl->mu0_Pa_s ||
        r->muT_of[1] != fl->k_T_1_K || r->muT_of[2] != fl->T0_C ||
        memcmp(r->muT_T, f->T, (size_t)r->n * sizeof(double))) {
        for (c = 0; c < r->n; c++)
            r->muT[c] = fluid_viscosity(fl, 0.0, f->T[c]);
        memcpy(r->muT_T, f->T, (size_t)r->n * sizeof(double));
        r->muT_of[0] = fl->mu0_Pa_s;
        r->muT_of[1] = fl->k_T_1_K;
        r->muT_of[2] = fl->T0_C;
        r->muT_valid = 1;
    }
    /* the lumped node starts from its last pressure, or its source's */
    r->qL0 = q_of(r->a, f->p_lump > 0.0 ? f->p_lump : f->lump.p_src_Pa);
}

/* Factorises the assembled matrix and solves the main right-hand side
 * into x. */
static int factor_and_solve(struct reynolds *r, struct film *f, double *x)
{
    int rc, nf;

    memcpy(r->b_saved, r->b, (size_t)r->nu * sizeof(double));
    nf = r->s->factorizations;
    rc = sparse_factor(r->s, f->errmsg, sizeof(f->errmsg));
    f->rep.factorizations += r->s->factorizations - nf;
    if (rc)
        return rc;
    if (sparse_solve(r->s, x, 1)) {
        snprintf(f->errmsg, sizeof(f->errmsg), "KLU solve failed (status %d)",
                 r->s->common.status);
        return SOLVER_ESINGULAR;
    }
    return reynolds__check_finite(f, x, r->nu);
}

/* The lumped node's true source flow on the solution x of the system
 * linearised at qL0. That system is A x = b; the true one adds
 * t(q_L) = G (p0 + d0 (q_L - qL0) - p(q_L)) to the node's row (p0, d0:
 * p and dp/dq at qL0), so its solution is x + t z with z = A^-1 e_L and
 * q_L the root of F(q) = q - x_L - z_L t(q): a scalar equation, solved by
 * Newton without another factorisation. F is increasing (F' = (S + G
 * p'(q)) / (S + G d0), S >= 0 the film's conductance seen from the node)
 * and convex (p is convex in q), and F(x_L) >= 0 (t <= 0), so Newton from
 * x_L falls monotonically onto the root. x is corrected in place and qL0
 * moved to the root. Returns 0, 1 when the root was not reached to
 * round-off (a step of 1e-15 q) in 50 steps (the caller solves again from the
 * point reached), or a SOLVER_E code: an x_L beyond the reduced pressure's
 * bound 1/a or a non-finite step is SOLVER_ENUMERIC, as the matrix linearised
 * there would be. */
static int settle_lump(struct reynolds *r, struct film *f, double *x)
{
    double G = f->lump.G_m3_Pas, d0 = reynolds__dp_dq(r->a, r->qL0);
    double p0 = p_of(r->a, r->qL0), zl, q = x[r->n], t = 0.0, d;
    int c, it, rc, done = 0;

    memset(r->zL, 0, (size_t)r->nu * sizeof(double));
    r->zL[r->n] = 1.0;
    if (sparse_solve(r->s, r->zL, 1)) {
        snprintf(f->errmsg, sizeof(f->errmsg),
                 "KLU solve of the lumped node's column failed (status %d)",
                 r->s->common.status);
        return SOLVER_ESINGULAR;
    }
    rc = reynolds__check_finite(f, r->zL, r->nu);
    if (rc)
        return rc;
    zl = r->zL[r->n];
    for (it = 0; it < 50 && !done; it++) {
        double F, dF, dq;

        t = G *
            (p0 + d0 * (q - r->qL0) - fluid_pressure_from_reduced(r->a, q, &d));
        F = q - x[r->n] - zl * t;
        dF = 1.0 - zl * G * (d0 - d);
        if (!isfinite(F) || !(dF > 0.0) || !isfinite(dF)) {
            snprintf(f->errmsg, sizeof(f->errmsg),
                     "the lumped node's pressure has no finite value "
                     "(reduced pressure %.6g, F %.3g, F' %.3g)",
                     q, F, dF);
            return SOLVER_ENUMERIC;
        }
        dq = -F / dF;
        q += dq;
        done = fabs(dq) <= 1e-15 * (fabs(q) + 1.0);
    }
    t = G * (p0 + d0 * (q - r->qL0) - fluid_pressure_from_reduced(r->a, q, &d));
    for (c = 0; c < r->nu; c++)
        x[c] += t * r->zL[c];
    rc = reynolds__check_finite(f, x, r->nu);
    if (rc)
        return rc;
    r->dL = G * (d - d0);
    r->qL0 = q;
    return done ? 0 : 1;
}

/* Pressures from the solution x. */
static int pressures(struct reynolds *r, struct film *f, const double *x,
                     const struct fluid *fl, const struct film_options *o)
{
    enum film_cavitation cav = o->cavitation;
    int jfo = cav == FILM_CAV_JFO, c;
    const unsigned char *st = f->cav;

    f->rep.rcond = r->s->rcond;
    f->rep.cavitated_cells = 0;
    for (c = 0; c < r->n; c++) {
        double pc = o->p_cav_Pa;
        int solved = 0;

        r->qeff[c] = x[c];
        if (f->region[c]) {
            f->p[c] = f->p_region[f->region[c]];
            r->qeff[c] = r->qreg[f->region[c]];
            f->theta[c] = 1.0;
        } else if (st[c]) {
            f->p[c] = pc;
            r->qeff[c] = r->qcav;
            f->theta[c] = jfo ? x[c] : 1.0;
            f->rep.cavitated_cells++;
        } else if (cav == FILM_CAV_HALF_SOMMERFELD && x[c] < r->qcav) {
            f->p[c] = pc;
            r->qeff[c] = r->qcav;
            f->theta[c] = 1.0;
            f->rep.cavitated_cells++;
        } else {
            f->p[c] = fluid_pressure_viscosity_from_reduced(
                r->a, x[c], r->muT[c], &f->mu[c]);
            f->theta[c] = 1.0;
            solved = 1;
        }
        r->peff[c] = f->p[c];
        if (!solved) /* a pressure that is set, not solved for */
            f->mu[c] = fluid_viscosity(fl, f->p[c], f->T[c]);
    }
    f->p_lump = r->lumped ? p_of(r->a, x[r->n]) : 0.0;
    return SOLVER_OK;
}

int reynolds_solve(struct reynolds *r, struct film *f, const struct fluid *fl,
                   const struct film_options *o)
{
    enum film_cavitation cav = o->cavitation;
    int jfo = cav == FILM_CAV_JFO, active = jfo || cav == FILM_CAV_GUEMBEL;
    unsigned char *st = f->cav;
    int it, rc, c, changes = 0, lump_moved = 0;
    double *x = r->b;

    r->hr_valid = 0;
    for (c = 0; c < r->n; c++)
        if (f->region[c] || !active)
            st[c] = 0;
    set_reduced(r, f, fl, o);
    face_coefficients(r, f);
    r->s->krylov = o->krylov;
    for (it = 0; it < o->max_active_set; it++) {
        assemble(r, f, st, o);
        rc = factor_and_solve(r, f, x);
        if (rc)
            return rc;
        f->rep.active_set_iterations++;
        lump_moved = 0;
        r->dL = 0.0;
        if (r->lumped && r->a != 0.0) {
            rc = settle_lump(r, f, x);
            if (rc < 0)
                return rc;
            lump_moved = rc;
        }
        changes = active ? update_active_set(r, f, st, x, cav) : 0;
        if (changes == 0 && !lump_moved)
            break;
    }
    if (changes || lump_moved) {
        snprintf(f->errmsg, sizeof(f->errmsg),
                 "cavitation active set did not settle in %d iterations "
                 "(%d cells still switching)",
                 o->max_active_set, changes);
        return SOLVER_ENOCONV;
    }
    rc = pressures(r, f, x, fl, o);
    if (rc)
        return rc;
    /* the solution, for the height responses and the unit responses,
     * which are made from it here or after the solve alike */
    memcpy(r->x_last, x, (size_t)r->nu * sizeof(double));
    f->cav_used = -1; /* no base for film_predict() unless stored */
    if (o->want_unit) {
        rc = reynolds_unit_responses(r, f, o);
        if (rc)
            return rc;
    }
    flows(r, f);
    if (jfo && f->rep.cavitated_cells > 0 && !supplied(r, f)) {
        snprintf(f->errmsg, sizeof(f->errmsg),
                 "JFO film has no supply: nothing flows in through any "
                 "boundary, so its steady film fraction is not unique (it "
                 "starves towards zero load); feed it (a pressure "
                 "difference, a fed pocket or port) or use guembel");
        return SOLVER_EILLPOSED;
    }
    dissipation_and_shear(r, f);
    return SOLVER_OK;
}

const struct sparse_stats *reynolds_stats(const struct reynolds *r)
{
    return &r->s->st;
}

int reynolds_bench_refactor_solve(struct reynolds *r)
{
    memcpy(r->b, r->b_saved, (size_t)r->nu * sizeof(double));
    return sparse_bench_refactor_solve(r->s, r->b);
}
