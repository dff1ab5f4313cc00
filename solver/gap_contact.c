/*
 * gap_contact.c: the contact set and pressure of a plane gap's elastic
 * faces (see gap_contact.h for the complementarity and the unknowns).
 *
 * Invariants between calls: on[c] only on film cells; p_Pa[c] = 0 where
 * on[c] = 0; cells = the count of on[].
 */
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "gap_contact.h"

int gap_contact_init(struct gap_contact *ct, int n, const struct deflection *d)
{
    size_t sz = (size_t)n;
    double diag = 0.0;
    int c;

    memset(ct, 0, sizeof(*ct));
    ct->n = n;
    ct->p_Pa = calloc(sz, sizeof(double));
    ct->p_try = calloc(sz, sizeof(double));
    ct->p_good = calloc(sz, sizeof(double));
    ct->on = calloc(sz, 1);
    ct->on_good = calloc(sz, 1);
    ct->on_try = calloc(sz, 1);
    if (!ct->p_Pa || !ct->p_try || !ct->p_good || !ct->on || !ct->on_good ||
        !ct->on_try)
        return SOLVER_ENOMEM;
    for (c = 0; c < n; c++)
        diag += deflection_coefficient(d, c, c);
    /* every diagonal is positive (a half-space, or a checked matrix) */
    ct->kappa_Pa_m = diag > 0.0 ? n / diag : 1.0;
    return SOLVER_OK;
}

void gap_contact_free(struct gap_contact *ct)
{
    free(ct->p_Pa);
    free(ct->p_try);
    free(ct->p_good);
    free(ct->on);
    free(ct->on_good);
    free(ct->on_try);
    memset(ct, 0, sizeof(*ct));
}

void gap_contact_hold(const struct gap_contact *ct, const double *h_rigid,
                      const double *w_add, double h_floor_m, double *w)
{
    int c;

    if (!ct->cells)
        return;
    for (c = 0; c < ct->n; c++)
        if (ct->on[c])
            w[c] = gap_contact_held(h_rigid, w_add, h_floor_m, c);
}

void gap_contact_trial(struct gap_contact *ct, double lambda, const double *x,
                       const double *w, const double *h_rigid,
                       const double *w_add, const unsigned char *region,
                       double h_floor_m, double *w_try)
{
    int c;

    for (c = 0; c < ct->n; c++) {
        double hold = gap_contact_held(h_rigid, w_add, h_floor_m, c);

        ct->on_try[c] = ct->on[c];
        if (ct->on[c]) {
            w_try[c] = w[c];
            ct->p_try[c] = ct->p_Pa[c] - lambda * ct->kappa_Pa_m * x[c];
            continue;
        }
        w_try[c] = w[c] + lambda * x[c];
        ct->p_try[c] = 0.0;
        if (!region[c] && w_try[c] < hold) {
            w_try[c] = hold;
            ct->on_try[c] = 1;
        }
    }
}

void gap_contact_accept(struct gap_contact *ct)
{
    int c, cells = 0;

    memcpy(ct->p_Pa, ct->p_try, (size_t)ct->n * sizeof(double));
    for (c = 0; c < ct->n; c++) {
        ct->changes += ct->on_try[c] != ct->on[c];
        ct->on[c] = ct->on_try[c];
        cells += ct->on[c];
    }
    ct->cells = cells;
}

int gap_contact_update(struct gap_contact *ct, const double *h_rigid,
                       const double *w_add, const unsigned char *region,
                       double h_floor_m, double tol_m, double *w)
{
    int c, moved = 0;

    for (c = 0; c < ct->n; c++) {
        double hold = gap_contact_held(h_rigid, w_add, h_floor_m, c);

        if (ct->on[c] && ct->p_Pa[c] < 0.0) {
            ct->on[c] = 0;
            ct->p_Pa[c] = 0.0;
            ct->cells--;
            moved++;
        } else if (!ct->on[c] && !region[c] && w[c] - hold < -tol_m) {
            ct->on[c] = 1;
            ct->p_Pa[c] = 0.0;
            w[c] = hold;
            ct->cells++;
            moved++;
        }
    }
    ct->changes += moved;
    return moved;
}

void gap_contact_save(struct gap_contact *ct)
{
    memcpy(ct->p_good, ct->p_Pa, (size_t)ct->n * sizeof(double));
    memcpy(ct->on_good, ct->on, (size_t)ct->n);
}

void gap_contact_restore(struct gap_contact *ct)
{
    int c;

    memcpy(ct->p_Pa, ct->p_good, (size_t)ct->n * sizeof(double));
    memcpy(ct->on, ct->on_good, (size_t)ct->n);
    ct->cells = 0;
    for (c = 0; c < ct->n; c++)
        ct->cells += ct->on[c];
}
