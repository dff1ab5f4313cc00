/*
 * energy.c: temperature field of a film and its energy balance (see
 * energy.h for the equation and the discretisation).
 *
 * Balance bookkeeping, exact for the discrete system (T' = T - T0):
 *   sum Phi A = rho cp sum_boundary q_out T'_up          (carried out)
 *             + rho cp sum_cells A theta dh/dt T'_c       (stored)
 *             - rho cp sum_cells r_c T'_c                 (mass defect)
 *             + sum_cells alpha A (T_c - T_wall)          (walls)
 * where r_c is the continuity residual of cell c, zero to round-off for a
 * mass-conserving cavitation model. The datum T0 drops out whenever the
 * flow conserves mass.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "energy.h"
#include "errors.h"
#include "sparse.h"

struct energy {
    struct sparse *s;
    double *b, *x; /* right-hand side; Gauss-Seidel's iterate */
};

/* A face of film cell c: the flow out of c, the conduction coefficient to a
 * film neighbour, and what lies across. */
struct eface {
    double q_out, K;
    int nb;       /* film neighbour, or -1 */
    double T_src; /* temperature across when it is not a film cell */
};

static void eface_of(const struct film *f, int c, int dir, double lambda,
                     struct eface *fa)
{
    const struct grid *g = &f->g;
    int ni = g->ni, i = c % ni, j = c / ni, nb = grid_neighbour(g, c, dir);
    int fi;
    double h, len, dist;

    switch (dir) {
    case GRID_E:
        fa->q_out = f->q_e[c];
        h = f->h_e[c];
        len = g->len_e[j];
        dist = g->dist_e[j];
        break;
    case GRID_W:
        fa->q_out = -f->q_e[nb];
        h = f->h_e[nb];
        len = g->len_e[j];
        dist = g->dist_e[j];
        break;
    case GRID_N:
        fi = (j + 1) * ni + i;
        fa->q_out = f->q_n[fi];
        h = f->h_n[fi];
        len = g->len_n[j + 1];
        dist = g->dist_n[j + 1];
        break;
    default:
        fi = j * ni + i;
        fa->q_out = -f->q_n[fi];
        h = f->h_n[fi];
        len = g->len_n[j];
        dist = g->dist_n[j];
        break;
    }
    fa->K = 0.0;
    fa->nb = -1;
    if (nb >= 0 && f->region[nb] == 0) {
        fa->nb = nb;
        fa->K = lambda * h * len / dist;
        fa->T_src = 0.0;
    } else if (nb >= 0) {
        fa->T_src = f->T_region[f->region[nb]];
    } else if (dir == GRID_S) {
        fa->T_src = f->south_lumped ? f->lump.T_src_C : f->T_south;
    } else {
        fa->T_src = f->T_north;
    }
}

struct energy *energy_create(const struct film *f)
{
    struct energy *e = calloc(1, sizeof(*e));

    if (!e)
        return NULL;
    e->s = sparse_create(&f->g, 0);
    e->b = malloc((size_t)f->n * sizeof(double));
    e->x = malloc((size_t)f->n * sizeof(double));
    if (!e->s || !e->b || !e->x) {
        energy_destroy(e);
        return NULL;
    }
    return e;
}

void energy_destroy(struct energy *e)
{
    if (!e)
        return;
    sparse_destroy(e->s);
    free(e->b);
    free(e->x);
    free(e);
}

/* Heat transfer coefficient to the walls per area (W/(m^2 K)). */
static double wall_alpha(const struct film *f, const struct fluid *fl,
                         const struct film_options *o, int c)
{
    if (o->walls != FILM_WALLS_ISOTHERMAL)
        return 0.0;
    return 12.0 * fl->lambda_W_mK / f->h[c];
}

static void assemble(struct energy *e, const struct film *f,
                     const struct fluid *fl, const struct film_options *o)
{
    struct sparse *s = e->s;
    double rcp = fl->rho0_kg_m3 * fl->cp_J_kgK, dsum = 0.0;
    int c, d, nfilm = 0;

    memset(s->Ax, 0, (size_t)s->nnz * sizeof(double));
    for (c = 0; c < f->n; c++) {
        double A = f->g.area[c / f->g.ni], alpha, diag, rhs, sp;
        struct eface fa;

        if (f->region[c])
            continue;
        /* Couette heating mu |du|^2 / h falls as the film heats, d/dT =
         * -k_T times itself: taken implicitly (Patankar's source
         * linearisation), it damps the temperature-viscosity feedback that
         * a plain fixed point on mu lets oscillate. */
        sp = fl->k_T_1_K * f->theta[c] * f->mu[c] *
             (f->du_i[c] * f->du_i[c] + f->du_j[c] * f->du_j[c]) / f->h[c] * A;
        rhs = f->phi[c] * A + sp * f->T[c];
        diag = sp;
        for (d = 0; d < GRID_NDIR; d++) {
            eface_of(f, c, d, fl->lambda_W_mK, &fa);
            if (fa.q_out < 0.0) {
                double F = -rcp * fa.q_out;

                diag += F;
                if (fa.nb >= 0)
                    s->Ax[s->pos[d][c]] -= F;
                else
                    rhs += F * fa.T_src;
            }
            if (fa.nb >= 0) {
                diag += fa.K;
                s->Ax[s->pos[d][c]] -= fa.K;
            }
        }
        alpha = wall_alpha(f, fl, o, c);
        diag += alpha * A;
        rhs += alpha * A * o->wall_T_C;
        s->Ax[s->pos_d[c]] += diag;
        e->b[c] = rhs;
        dsum += diag;
        nfilm++;
    }
    dsum = nfilm && dsum > 0.0 ? dsum / nfilm : 1.0;
    for (c = 0; c < f->n; c++) {
        if (f->region[c]) {
            s->Ax[s->pos_d[c]] = dsum;
            e->b[c] = dsum * f->T_region[f->region[c]];
        }
    }
}

void energy_balance(struct film *f, const struct fluid *fl,
                    const struct film_options *o)
{
    struct film_energy_balance *eb = &f->rep.energy;
    double rcp = fl->rho0_kg_m3 * fl->cp_J_kgK, T0 = fl->T0_C;
    int c, d;

    memset(eb, 0, sizeof(*eb));
    for (c = 0; c < f->n; c++) {
        double A = f->g.area[c / f->g.ni], Tc = f->T[c] - T0;
        double store = A * f->theta[c] * f->dhdt[c], r = store;
        struct eface fa;

        if (f->region[c])
            continue;
        eb->dissipated_W += f->phi[c] * A;
        for (d = 0; d < GRID_NDIR; d++) {
            eface_of(f, c, d, 0.0, &fa);
            r += fa.q_out;
            if (fa.nb < 0)
                eb->convected_W +=
                    rcp * fa.q_out * (fa.q_out > 0 ? Tc : fa.T_src - T0);
        }
        eb->convected_W += rcp * store * Tc;
        eb->defect_W -= rcp * r * Tc;
        eb->walls_W += wall_alpha(f, fl, o, c) * A * (f->T[c] - o->wall_T_C);
    }
    eb->imbalance_W =
        eb->dissipated_W - eb->convected_W - eb->walls_W - eb->defect_W;
}

void energy_dissipation(struct film *f)
{
    struct film_energy_balance *eb = &f->rep.energy;
    int c;

    memset(eb, 0, sizeof(*eb));
    for (c = 0; c < f->n; c++)
        if (!f->region[c])
            eb->dissipated_W += f->phi[c] * f->g.area[c / f->g.ni];
}

const struct sparse_stats *energy_stats(const struct energy *e)
{
    return &e->s->st;
}

int energy_solve(struct energy *e, struct film *f, const struct fluid *fl,
                 const struct film_options *o)
{
    const double *T = e->b; /* the solution: KLU's in place, or the sweeps' */
    int c, rc, nf;

    assemble(e, f, fl, o);
    e->s->krylov = o->krylov;
    /* from the last field, which a cycle's next step or a coupled
     * iteration moves little: a few sweeps where the walls are held, the
     * factorisation where they are not (adiabatic: only conduction along
     * the film makes the matrix dominant) */
    memcpy(e->x, f->T, (size_t)f->n * sizeof(double));
    if (sparse_gauss_seidel(e->s, e->b, e->x) >= 0) {
        T = e->x;
    } else {
        nf = e->s->factorizations;
        rc = sparse_factor(e->s, f->errmsg, sizeof(f->errmsg));
        f->rep.factorizations += e->s->factorizations - nf;
        if (rc)
            return rc;
        if (sparse_solve(e->s, e->b, 1)) {
            snprintf(f->errmsg, sizeof(f->errmsg),
                     "energy equation: KLU solve failed (status %d)",
                     e->s->common.status);
            return SOLVER_ESINGULAR;
        }
    }
    for (c = 0; c < f->n; c++) {
        if (!isfinite(T[c])) {
            snprintf(f->errmsg, sizeof(f->errmsg),
                     "energy equation gave a non-finite temperature in "
                     "cell %d",
                     c);
            return SOLVER_ENUMERIC;
        }
        f->T[c] = T[c];
    }
    energy_balance(f, fl, o);
    return SOLVER_OK;
}
