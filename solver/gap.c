/*
 * gap.c: what all three gaps report alike (see gap.h), and the plane
 * through three film heights that slipper and block share.
 */
#include <math.h>
#include <string.h>

#include "gap.h"

/* The three height points sit at 90, 210 and 330 degrees. */
static const double plane_cos[3] = {0.0, -0.86602540378443865,
                                    0.86602540378443865};
static const double plane_sin[3] = {1.0, -0.5, -0.5};

struct gap_plane gap_plane(const double h[3], double R)
{
    struct gap_plane p = {(h[0] + h[1] + h[2]) / 3.0, 0.0, 0.0};
    int k;

    for (k = 0; k < 3; k++) {
        p.b += 2.0 * h[k] * plane_cos[k] / (3.0 * R);
        p.c += 2.0 * h[k] * plane_sin[k] / (3.0 * R);
    }
    return p;
}

void gap_plane_unit(double R, double x, double y, double dhk[3])
{
    int k;

    /* h = a + b x + c y through the three points: with the points equally
     * spaced, a is their mean and (b, c) = 2/(3R) sum h_k (cos, sin). */
    for (k = 0; k < 3; k++)
        dhk[k] = (1.0 + 2.0 * (plane_cos[k] * x + plane_sin[k] * y) / R) / 3.0;
}

void gap_floor_heights(struct film *f, double h_floor_m)
{
    int c;

    /* as fmax() (a NaN height becomes the floor) without its libm call */
    for (c = 0; c < f->n; c++) {
        f->h[c] = f->h[c] > h_floor_m ? f->h[c] : h_floor_m;
        f->h_e[c] = f->h_e[c] > h_floor_m ? f->h_e[c] : h_floor_m;
    }
    for (c = 0; c < f->nf; c++)
        f->h_n[c] = f->h_n[c] > h_floor_m ? f->h_n[c] : h_floor_m;
}

double gap_contact_pressure(const double *h_geom, int c,
                            const struct film_options *o)
{
    double d = o->h_floor_m - h_geom[c];

    return d > 0.0 ? d * o->contact_stiffness_Pa_m : 0.0;
}

/* fmin() and fmax() of a cell's values into a running extreme, without
 * their libm calls (a NaN value leaves it as it was, as they do) */
static double lesser(double run, double v)
{
    return v < run ? v : run;
}

static double greater(double run, double v)
{
    return v > run ? v : run;
}

void gap_summarize(const struct film *f, const double *h_geom,
                   const struct film_options *o, double friction_power_W,
                   struct gap_summary *s)
{
    double area = 0.0, Tsum = 0.0, flow;
    int c, r, first = 1;

    memset(s, 0, sizeof(*s));
    s->rep = f->rep;
    s->power_loss_W = f->rep.energy.dissipated_W;
    s->friction_power_W = friction_power_W;
    for (c = 0; c < f->n; c++) {
        double A = f->g.area[c / f->g.ni];

        if (f->region[c])
            continue;
        if (first) {
            s->h_min_m = s->h_max_m = h_geom[c];
            s->p_max_Pa = f->p[c];
            s->T_max_C = f->T[c];
            s->mu_min_Pa_s = s->mu_max_Pa_s = f->mu[c];
            first = 0;
        }
        s->h_min_m = lesser(s->h_min_m, h_geom[c]);
        s->h_max_m = greater(s->h_max_m, h_geom[c]);
        s->p_max_Pa = greater(s->p_max_Pa, f->p[c]);
        s->T_max_C = greater(s->T_max_C, f->T[c]);
        s->mu_min_Pa_s = lesser(s->mu_min_Pa_s, f->mu[c]);
        s->mu_max_Pa_s = greater(s->mu_max_Pa_s, f->mu[c]);
        if (h_geom[c] < o->h_floor_m) {
            s->contact_depth_m =
                greater(s->contact_depth_m, o->h_floor_m - h_geom[c]);
            s->contact_area_m2 += A;
        }
        s->squeeze_power_W -= f->p[c] * f->dhdt[c] * A;
        Tsum += f->T[c] * A;
        area += A;
    }
    s->T_mean_C = area > 0.0 ? Tsum / area : 0.0;
    /* pressure work of what enters and leaves the film */
    flow = (f->south_lumped ? f->p_lump : f->p_south) * f->q_south_m3_s +
           f->p_north * f->q_north_m3_s;
    for (r = 1; r < FILM_MAX_REGIONS; r++)
        flow += f->p_region[r] * f->q_region_m3_s[r];
    s->flow_power_W = -flow;
}
