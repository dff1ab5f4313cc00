/*
 * grid.c: metrics of the structured gap grids (see grid.h).
 *
 * Unwrapped: cell (i, j) spans R*dtheta around and s_face[j..j+1] across.
 * Polar: cell centres at the mid-radius, areas dtheta*(r1^2 - r0^2)/2, so
 * that the areas of a ring add up to the exact annulus area.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "grid.h"

static int grid_alloc(struct grid *g, int ni, int nj, const double *s_face)
{
    int j;

    memset(g, 0, sizeof(*g));
    if (ni < 3 || nj < 1)
        return SOLVER_EINVAL;
    for (j = 0; j < nj; j++)
        if (!(s_face[j + 1] > s_face[j]))
            return SOLVER_EINVAL;
    g->ni = ni;
    g->nj = nj;
    g->dtheta = 2.0 * M_PI / ni;
    g->s_face = malloc((size_t)(nj + 1) * sizeof(double));
    g->s_c = malloc((size_t)nj * sizeof(double));
    g->area = malloc((size_t)nj * sizeof(double));
    g->len_e = malloc((size_t)nj * sizeof(double));
    g->dist_e = malloc((size_t)nj * sizeof(double));
    g->len_n = malloc((size_t)(nj + 1) * sizeof(double));
    g->dist_n = malloc((size_t)(nj + 1) * sizeof(double));
    g->cos_c = malloc((size_t)ni * sizeof(double));
    g->sin_c = malloc((size_t)ni * sizeof(double));
    g->cos_e = malloc((size_t)ni * sizeof(double));
    g->sin_e = malloc((size_t)ni * sizeof(double));
    if (!g->s_face || !g->s_c || !g->area || !g->len_e || !g->dist_e ||
        !g->len_n || !g->dist_n || !g->cos_c || !g->sin_c || !g->cos_e ||
        !g->sin_e) {
        grid_free(g);
        return SOLVER_ENOMEM;
    }
    memcpy(g->s_face, s_face, (size_t)(nj + 1) * sizeof(double));
    for (j = 0; j < nj; j++)
        g->s_c[j] = 0.5 * (s_face[j] + s_face[j + 1]);
    for (j = 0; j <= nj; j++) {
        if (j == 0)
            g->dist_n[j] = g->s_c[0] - s_face[0];
        else if (j == nj)
            g->dist_n[j] = s_face[nj] - g->s_c[nj - 1];
        else
            g->dist_n[j] = g->s_c[j] - g->s_c[j - 1];
    }
    for (j = 0; j < ni; j++) {
        double tc = (j + 0.5) * g->dtheta, te = (j + 1.0) * g->dtheta;

        g->cos_c[j] = cos(tc);
        g->sin_c[j] = sin(tc);
        g->cos_e[j] = cos(te);
        g->sin_e[j] = sin(te);
    }
    return SOLVER_OK;
}

int grid_init_unwrapped(struct grid *g, int ni, int nj, double radius_m,
                        const double *s_face)
{
    int rc, j;

    if (!(radius_m > 0.0)) {
        memset(g, 0, sizeof(*g));
        return SOLVER_EINVAL;
    }
    rc = grid_alloc(g, ni, nj, s_face);
    if (rc)
        return rc;
    g->kind = GRID_UNWRAPPED;
    g->radius_m = radius_m;
    for (j = 0; j < nj; j++) {
        double ds = s_face[j + 1] - s_face[j];

        g->area[j] = radius_m * g->dtheta * ds;
        g->len_e[j] = ds;
        g->dist_e[j] = radius_m * g->dtheta;
    }
    for (j = 0; j <= nj; j++)
        g->len_n[j] = radius_m * g->dtheta;
    return SOLVER_OK;
}

int grid_init_polar(struct grid *g, int ni, int nj, const double *r_face)
{
    int rc, j;

    if (!(r_face[0] >= 0.0)) {
        memset(g, 0, sizeof(*g));
        return SOLVER_EINVAL;
    }
    rc = grid_alloc(g, ni, nj, r_face);
    if (rc)
        return rc;
    g->kind = GRID_POLAR;
    for (j = 0; j < nj; j++) {
        double r0 = r_face[j], r1 = r_face[j + 1];

        g->area[j] = 0.5 * g->dtheta * (r1 * r1 - r0 * r0);
        g->len_e[j] = r1 - r0;
        g->dist_e[j] = g->s_c[j] * g->dtheta;
    }
    for (j = 0; j <= nj; j++)
        g->len_n[j] = r_face[j] * g->dtheta;
    return SOLVER_OK;
}

void grid_free(struct grid *g)
{
    free(g->s_face);
    free(g->s_c);
    free(g->area);
    free(g->len_e);
    free(g->dist_e);
    free(g->len_n);
    free(g->dist_n);
    free(g->cos_c);
    free(g->sin_c);
    free(g->cos_e);
    free(g->sin_e);
    memset(g, 0, sizeof(*g));
}

void grid_faces_uniform(double *out, int n, double a, double b)
{
    int k;

    for (k = 0; k <= n; k++)
        out[k] = a + (b - a) * k / n;
}

double grid_theta_c(const struct grid *g, int i)
{
    return (i + 0.5) * g->dtheta;
}
