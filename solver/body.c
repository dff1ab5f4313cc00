/*
 * body.c: the body interface over the three gaps (see body.h).
 *
 * What is alike in the three kinds' structs is described by a layout of
 * member offsets (where the positions, velocities, force and contact
 * components, Jacobian and summary sit), so that force, contact, summary
 * and the state accessors are written once. What differs in type (create,
 * solve, integrate, the film and the message) goes through one small table
 * of functions per kind, the only place that names each gap's API.
 */
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "body.h"
#include "errors.h"

struct body_ops {
    const char *name;
    int n_dof;
    /* offsets into union body_state and union body_result */
    size_t position, velocity;
    size_t force[BODY_MAX_DOF], contact[BODY_MAX_DOF], jac, summary;
    /* the body's length, the scale of its moments in the balance */
    double (*length)(const void *gap);
    void *(*create)(const union body_geometry *geo, int ni, int nj);
    void (*destroy)(void *gap);
    int (*solve)(void *gap, const union body_state *st, const struct fluid *fl,
                 const struct film_options *o, union body_result *res);
    void (*integrate)(const void *gap, const double *p, double p_lump,
                      double *out);
    const struct film *(*film)(const void *gap);
    struct film *(*film_mut)(void *gap);
    const char *(*errmsg)(const void *gap);
    /* elastic faces (gap_elastic.h); NULL: the kind has none */
    int (*set_elastic)(void *gap, const struct gap_elastic_options *o);
    const double *(*deflection)(const void *gap);
    struct gap_elastic *(*elastic)(void *gap);
};

/* The length across the film grid: the bushing of a piston, the land of a
 * slipper or the block face (its last face across). */
static double grid_length(const struct film *f)
{
    return f->g.s_face[f->g.nj];
}

/* ---- piston -------------------------------------------------------------- */

static void *piston_create(const union body_geometry *geo, int ni, int nj)
{
    return piston_gap_create(&geo->piston, ni, nj);
}

static void piston_destroy(void *gap)
{
    piston_gap_destroy(gap);
}

static int piston_solve(void *gap, const union body_state *st,
                        const struct fluid *fl, const struct film_options *o,
                        union body_result *res)
{
    return piston_gap_solve(gap, &st->piston, fl, o, &res->piston);
}

static void piston_integrate(const void *gap, const double *p, double p_lump,
                             double *out)
{
    (void)p_lump;
    piston_gap_integrate(gap, p, out);
}

static const struct film *piston_film(const void *gap)
{
    return piston_gap_film(gap);
}

static struct film *piston_film_mut(void *gap)
{
    return piston_gap_film_mut(gap);
}

static const char *piston_errmsg(const void *gap)
{
    return piston_gap_errmsg(gap);
}

static double piston_length(const void *gap)
{
    return grid_length(piston_gap_film(gap));
}

/* ---- slipper ------------------------------------------------------------- */

static void *slipper_create(const union body_geometry *geo, int ni, int nj)
{
    return slipper_gap_create(&geo->slipper, ni, nj);
}

static void slipper_destroy(void *gap)
{
    slipper_gap_destroy(gap);
}

static int slipper_solve(void *gap, const union body_state *st,
                         const struct fluid *fl, const struct film_options *o,
                         union body_result *res)
{
    return slipper_gap_solve(gap, &st->slipper, fl, o, &res->slipper);
}

static void slipper_integrate(const void *gap, const double *p, double p_lump,
                              double *out)
{
    slipper_gap_integrate(gap, p, p_lump, out);
}

static const struct film *slipper_film(const void *gap)
{
    return slipper_gap_film(gap);
}

static struct film *slipper_film_mut(void *gap)
{
    return slipper_gap_film_mut(gap);
}

static const char *slipper_errmsg(const void *gap)
{
    return slipper_gap_errmsg(gap);
}

static double slipper_length(const void *gap)
{
    return grid_length(slipper_gap_film(gap));
}

static int slipper_set_elastic(void *gap, const struct gap_elastic_options *o)
{
    return slipper_gap_set_elastic(gap, o);
}

static struct gap_elastic *slipper_elastic(void *gap)
{
    return slipper_gap_elastic(gap);
}

static const double *slipper_deflection(const void *gap)
{
    return slipper_gap_deflection(gap);
}

/* ---- block --------------------------------------------------------------- */

static void *block_create(const union body_geometry *geo, int ni, int nj)
{
    return block_gap_create(&geo->block, ni, nj);
}

static void block_destroy(void *gap)
{
    block_gap_destroy(gap);
}

static int block_solve(void *gap, const union body_state *st,
                       const struct fluid *fl, const struct film_options *o,
                       union body_result *res)
{
    return block_gap_solve(gap, &st->block, fl, o, &res->block);
}

static void block_integrate(const void *gap, const double *p, double p_lump,
                            double *out)
{
    (void)p_lump;
    block_gap_integrate(gap, p, out);
}

static const struct film *block_film(const void *gap)
{
    return block_gap_film(gap);
}

static struct film *block_film_mut(void *gap)
{
    return block_gap_film_mut(gap);
}

static const char *block_errmsg(const void *gap)
{
    return block_gap_errmsg(gap);
}

static double block_length(const void *gap)
{
    return grid_length(block_gap_film(gap));
}

static int block_set_elastic(void *gap, const struct gap_elastic_options *o)
{
    return block_gap_set_elastic(gap, o);
}

static struct gap_elastic *block_elastic(void *gap)
{
    return block_gap_elastic(gap);
}

static const double *block_deflection(const void *gap)
{
    return block_gap_deflection(gap);
}

/* ---- the table ----------------------------------------------------------- */

#define PR(m) offsetof(struct piston_result, m)
#define SR(m) offsetof(struct slipper_result, m)
#define BR(m) offsetof(struct block_result, m)

static const struct body_ops ops[BODY_KINDS] = {
    [BODY_PISTON] = {"piston",
                     4,
                     offsetof(struct piston_state, e_m),
                     offsetof(struct piston_state, de_m_s),
                     {PR(F_x_N), PR(F_y_N), PR(M_x_Nm), PR(M_y_Nm)},
                     {PR(Fc_x_N), PR(Fc_y_N), PR(Mc_x_Nm), PR(Mc_y_Nm)},
                     PR(jac),
                     PR(s),
                     piston_length,
                     piston_create,
                     piston_destroy,
                     piston_solve,
                     piston_integrate,
                     piston_film,
                     piston_film_mut,
                     piston_errmsg,
                     NULL,
                     NULL,
                     NULL},
    [BODY_SLIPPER] = {"slipper",
                      3,
                      offsetof(struct slipper_state, h_m),
                      offsetof(struct slipper_state, dh_m_s),
                      {SR(F_z_N), SR(M_x_Nm), SR(M_y_Nm), 0},
                      {SR(Fc_z_N), SR(Mc_x_Nm), SR(Mc_y_Nm), 0},
                      SR(jac),
                      SR(s),
                      slipper_length,
                      slipper_create,
                      slipper_destroy,
                      slipper_solve,
                      slipper_integrate,
                      slipper_film,
                      slipper_film_mut,
                      slipper_errmsg,
                      slipper_set_elastic,
                      slipper_deflection,
                      slipper_elastic},
    [BODY_BLOCK] = {"block",
                    3,
                    offsetof(struct block_state, h_m),
                    offsetof(struct block_state, dh_m_s),
                    {BR(F_z_N), BR(M_x_Nm), BR(M_y_Nm), 0},
                    {BR(Fc_z_N), BR(Mc_x_Nm), BR(Mc_y_Nm), 0},
                    BR(jac),
                    BR(s),
                    block_length,
                    block_create,
                    block_destroy,
                    block_solve,
                    block_integrate,
                    block_film,
                    block_film_mut,
                    block_errmsg,
                    block_set_elastic,
                    block_deflection,
                    block_elastic},
};

const char *body_kind_name(int kind)
{
    return kind >= 0 && kind < BODY_KINDS ? ops[kind].name : "";
}

int body_kind_dof(enum body_kind kind)
{
    return ops[kind].n_dof;
}

struct body *body_create(enum body_kind kind, const union body_geometry *geo,
                         int ni, int nj)
{
    struct body *b;
    int k;

    if ((int)kind < 0 || kind >= BODY_KINDS)
        return NULL;
    b = calloc(1, sizeof(*b));
    if (!b)
        return NULL;
    b->kind = kind;
    b->ops = &ops[kind];
    b->n_dof = b->ops->n_dof;
    b->gap = b->ops->create(geo, ni, nj);
    if (!b->gap) {
        free(b);
        return NULL;
    }
    /* forces first, then moments: the piston has two of each, the plane
     * bodies one force and two moments */
    for (k = 0; k < b->n_dof; k++)
        b->unit[k] = k < b->n_dof - 2 ? 1.0 : b->ops->length(b->gap);
    return b;
}

void body_destroy(struct body *b)
{
    if (!b)
        return;
    b->ops->destroy(b->gap);
    free(b);
}

double *body_position(struct body *b)
{
    return (double *)((char *)&b->st + b->ops->position);
}

double *body_velocity(struct body *b)
{
    return (double *)((char *)&b->st + b->ops->velocity);
}

static double result_at(const struct body *b, size_t off)
{
    return *(const double *)((const char *)&b->res + off);
}

int body_solve(struct body *b, const struct fluid *fl,
               const struct film_options *o)
{
    union body_result r;
    int rc = b->ops->solve(b->gap, &b->st, fl, o, &r);

    /* a trial that fails (a squeeze the film cannot carry) leaves the
     * last good result, whose friction and flows the loads use */
    if (rc == SOLVER_OK) {
        b->res = r;
        b->solved = 1;
        b->film_solves += body_summary(b)->deflection_iterations;
    }
    return rc;
}

int body_confirm(struct body *b, const struct fluid *fl,
                 const struct film_options *o)
{
    struct film_options oc = *o;
    double J[BODY_MAX_DOF * BODY_MAX_DOF];
    double *Jres = (double *)((char *)&b->res + b->ops->jac);
    size_t sz = (size_t)b->n_dof * (size_t)b->n_dof * sizeof(double);
    int rc;

    if (!b->solved)
        return body_solve(b, fl, o);
    memcpy(J, Jres, sz);
    oc.want_unit = 0;
    rc = body_solve(b, fl, &oc);
    if (rc == SOLVER_OK)
        memcpy(Jres, J, sz);
    return rc;
}

void body_force(const struct body *b, double *force, double *jac)
{
    const double *J = (const double *)((const char *)&b->res + b->ops->jac);
    int i, k, n = b->n_dof;

    for (i = 0; i < n; i++) {
        force[i] =
            result_at(b, b->ops->force[i]) + result_at(b, b->ops->contact[i]);
        for (k = 0; k < n; k++)
            jac[i * n + k] = J[i * n + k];
    }
}

void body_integrate(const struct body *b, const double *p, double p_lump,
                    double *out)
{
    b->ops->integrate(b->gap, p, p_lump, out);
}

void body_contact(const struct body *b, double *fc)
{
    int i;

    for (i = 0; i < b->n_dof; i++)
        fc[i] = result_at(b, b->ops->contact[i]);
}

const struct film *body_film(const struct body *b)
{
    return b->ops->film(b->gap);
}

struct film *body_film_mut(struct body *b)
{
    return b->ops->film_mut(b->gap);
}

const struct gap_summary *body_summary(const struct body *b)
{
    return (const struct gap_summary *)((const char *)&b->res +
                                        b->ops->summary);
}

const char *body_errmsg(const struct body *b)
{
    return b->ops->errmsg(b->gap);
}

int body_set_elastic(struct body *b, const struct gap_elastic_options *o)
{
    if (!b->ops->set_elastic)
        return o ? SOLVER_EINVAL : SOLVER_OK;
    b->solved = 0;
    return b->ops->set_elastic(b->gap, o);
}

struct gap_elastic *body_elastic(struct body *b)
{
    return b->ops->elastic ? b->ops->elastic(b->gap) : NULL;
}

const double *body_deflection(const struct body *b)
{
    return b->ops->deflection ? b->ops->deflection(b->gap) : NULL;
}
