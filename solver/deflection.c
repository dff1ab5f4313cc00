/*
 * deflection.c: influence matrices of a gap's face, their product with the
 * film pressure and the finite-element matrix file (see deflection.h for
 * the equations, the conventions and the file format; the film solve
 * coupled to the deflection is deflection_couple.c).
 *
 * Storage. A half-space matrix is kept as its block-circulant kernel
 * kern[(jt nj + js) ni + d]: the coefficient of the target cell (i, jt)
 * and the source cell (i + d mod ni, js), for every i (the grid is uniform
 * around and the kernel depends on distances only). It is symmetric in d
 * (kern[d] = kern[ni - d], mirror images), so its transform around is
 * real, and w = K q is, ring by ring, the inverse transform of
 * sum_js khat(jt, js, m) qhat(js, m).
 * The transforms are plain real DFTs, exact to round-off, no FFT library,
 * nothing to tune (ni is small: 16..96 at the default grids), laid out so
 * that gcc at -O2 (SSE2, no reassociation) vectorizes them:
 *   halved by the symmetry around: a ring's cos coefficients m = 0..ni/2
 *   come from the sums u_i = q_i + q_(ni-i) and its sin coefficients
 *   m = 1..(ni-1)/2 from the differences v_i = q_i - q_(ni-i), i up to
 *   ni/2; sin at m = 0 and ni/2 vanishes and is not computed;
 *   tabled in full: cos(2 pi i m / ni) (nc x nc) and sin(2 pi i m / ni)
 *   (ns x ns) are symmetric in i and m, so each table serves the forward
 *   and the inverse transform, read row by row, contiguously; each row is
 *   padded with zeros to a multiple of four columns;
 *   as matrix products of all rings at once with the table, four rings by
 *   four columns summed in registers (the same sums as dot products, in
 *   the same order of i: no reassociation).
 * This replaced a DFT ring by ring with a table of ni values and an index
 * i m mod ni in its innermost loop, a gather that did not vectorize: 4 to
 * 5 times the speed (docs/benchmarks.md). A ring's spectrum is one row of
 * nl = lc + ls values, the cos coefficients then the sin coefficients, the
 * sin of m in column lc + m (lc + 0 stays zero). khat holds the cos
 * transform of each kernel row (lc values: a symmetric row has no sin
 * part) times the factor of the inverse (1/ni, twice for the m that stand
 * for their conjugates ni - m), which the cos and sin coefficient of m
 * share; the kernel sum is element by element in m. It is stored in the
 * order the kernel sum reads it, in one pass: khat(jt, js, m) at
 * ((jt lc + m - m % 4) nj + 4 js + m % 4), the four columns of a block
 * for every source ring in turn (on the block's 96x36 grid the kernel,
 * 0.5 MB, comes from memory after a film solve: read in sequence it
 * costs 40 % less).
 * A dense matrix K[i n + j] is kept for a finite-element
 * matrix and, on request, for the half-space.
 * Invariants: n = ni nj; kern and khat are set together, K alone for a
 * finite-element matrix; an extra load is a half-space kernel's annulus
 * on a polar grid (extra_r its radii) or a column of a finite-element
 * matrix's file.
 */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "deflection.h"
#include "deflection_int.h"
#include "errors.h"
#include "halfspace.h"

enum source { SOURCE_NONE, SOURCE_HALFSPACE, SOURCE_MATRIX };

struct deflection {
    enum grid_kind kind;
    int ni, nj, n;
    int nc, ns;     /* cos terms m = 0..ni/2, sin terms m = 1..(ni-1)/2 */
    int lc, ls, nl; /* nc, ns + 1 padded to multiples of 4; lc + ls */
    double radius_m, dtheta;
    double *s_face, *s_c; /* nj + 1, nj */
    enum source source;
    enum deflection_product product;
    double E_prime_Pa;
    double *kern; /* nj nj ni: half-space kernel (m/Pa) */
    double *khat; /* nj nj lc: its transform around (above) */
    double *K;    /* n n: dense matrix (m/Pa) */
    int n_extra;
    double extra_r[DEFLECTION_MAX_EXTRA][2];
    double *u_extra;   /* n_extra n: influence per cell (m/Pa) */
    double *tc, *ts;   /* nc lc, ns ls: cos and sin tables (above) */
    double *cc, *sc;   /* ni: cos, sin of the cell centres' angles */
    double *q;         /* n: the load of a dense product */
    double *uv, *qhat; /* nj nl each: its workspace */
    int floating;      /* remove the best-fitting plane (polar) */
    struct halfspace_rules *rules;
    char errmsg[256];
};

int deflection__fail(struct deflection *d, int code, const char *fmt, ...)
{
    va_list ap;

    va_start(ap, fmt);
    vsnprintf(d->errmsg, sizeof(d->errmsg), fmt, ap);
    va_end(ap);
    return code;
}

int deflection__cells(const struct deflection *d)
{
    return d->n;
}

int deflection__has_matrix(const struct deflection *d)
{
    return d->source != SOURCE_NONE;
}

int deflection_composite_modulus(const struct deflection_body *a,
                                 const struct deflection_body *b,
                                 double *E_prime_Pa)
{
    const struct deflection_body *body[2] = {a, b};
    double c = 0.0;
    int k;

    for (k = 0; k < 2; k++) {
        if (!body[k])
            continue;
        if (!(body[k]->E_Pa > 0.0) || !(body[k]->nu > -1.0) ||
            !(body[k]->nu <= 0.5))
            return SOLVER_EINVAL;
        if (!isinf(body[k]->E_Pa))
            c += (1.0 - body[k]->nu * body[k]->nu) / body[k]->E_Pa;
    }
    if (!(c > 0.0))
        return SOLVER_EINVAL;
    *E_prime_Pa = 1.0 / c;
    return SOLVER_OK;
}

struct deflection *deflection_create(const struct grid *g)
{
    struct deflection *d;
    int j, k, m;

    if (!g || g->ni < 3 || g->nj < 1 || !g->s_face ||
        (g->kind != GRID_UNWRAPPED && g->kind != GRID_POLAR))
        return NULL;
    if (g->kind == GRID_UNWRAPPED && !(g->radius_m > 0.0))
        return NULL;
    if (g->kind == GRID_POLAR && !(g->s_face[0] >= 0.0))
        return NULL;
    for (j = 0; j < g->nj; j++)
        if (!(g->s_face[j + 1] > g->s_face[j]))
            return NULL;
    if ((double)g->ni * g->nj > 1e8)
        return NULL;
    d = calloc(1, sizeof(*d));
    if (!d)
        return NULL;
    d->kind = g->kind;
    d->ni = g->ni;
    d->nj = g->nj;
    d->n = g->ni * g->nj;
    d->nc = g->ni / 2 + 1;
    d->ns = (g->ni - 1) / 2;
    d->lc = (d->nc + 3) / 4 * 4;
    d->ls = (d->ns + 4) / 4 * 4;
    d->nl = d->lc + d->ls;
    d->radius_m = g->kind == GRID_UNWRAPPED ? g->radius_m : 0.0;
    d->dtheta = 2.0 * M_PI / g->ni;
    d->s_face = malloc((size_t)(d->nj + 1) * sizeof(double));
    d->s_c = malloc((size_t)d->nj * sizeof(double));
    d->tc = calloc((size_t)d->nc * d->lc, sizeof(double));
    d->ts = calloc((size_t)d->ns * d->ls, sizeof(double));
    d->cc = malloc((size_t)d->ni * sizeof(double));
    d->sc = malloc((size_t)d->ni * sizeof(double));
    d->q = malloc((size_t)d->n * sizeof(double));
    d->uv = calloc((size_t)d->nj * d->nl, sizeof(double));
    d->qhat = calloc((size_t)d->nj * d->nl, sizeof(double));
    d->rules = malloc(sizeof(*d->rules));
    if (!d->s_face || !d->s_c || !d->tc || !d->ts || !d->cc || !d->sc ||
        !d->q || !d->uv || !d->qhat || !d->rules) {
        deflection_destroy(d);
        return NULL;
    }
    memcpy(d->s_face, g->s_face, (size_t)(d->nj + 1) * sizeof(double));
    for (j = 0; j < d->nj; j++)
        d->s_c[j] = 0.5 * (d->s_face[j] + d->s_face[j + 1]);
    for (k = 0; k < d->ni; k++) {
        d->cc[k] = cos((k + 0.5) * d->dtheta);
        d->sc[k] = sin((k + 0.5) * d->dtheta);
    }
    /* the angles reduced to one turn exactly (i m mod ni); the padding
     * columns stay zero */
    for (k = 0; k < d->nc; k++)
        for (m = 0; m < d->nc; m++)
            d->tc[k * d->lc + m] = cos(2.0 * M_PI * (k * m % d->ni) / d->ni);
    for (k = 1; k <= d->ns; k++)
        for (m = 1; m <= d->ns; m++)
            d->ts[(k - 1) * d->ls + m] =
                sin(2.0 * M_PI * (k * m % d->ni) / d->ni);
    halfspace_rules_init(d->rules);
    return d;
}

static void drop_matrix(struct deflection *d)
{
    free(d->kern);
    free(d->khat);
    free(d->K);
    free(d->u_extra);
    d->kern = d->khat = d->K = d->u_extra = NULL;
    d->n_extra = 0;
    d->source = SOURCE_NONE;
}

void deflection_destroy(struct deflection *d)
{
    if (!d)
        return;
    drop_matrix(d);
    free(d->s_face);
    free(d->s_c);
    free(d->tc);
    free(d->ts);
    free(d->cc);
    free(d->sc);
    free(d->q);
    free(d->uv);
    free(d->qhat);
    free(d->rules);
    free(d);
}

const char *deflection_errmsg(const struct deflection *d)
{
    return d->errmsg;
}

/* ---- the half-space kernel ------------------------------------------- */

/* Integral of 1/|x - x'| over cell (di, js) seen from the point at angle
 * theta (rad) and s across; di is the cell's index around, its angle
 * relative to the point taken at the nearest image on the unwrapped grid. */
static double cell_integral(const struct deflection *d, double theta, double s,
                            int i, int js)
{
    double th0 = i * d->dtheta - theta, th1 = th0 + d->dtheta;

    if (d->kind == GRID_POLAR)
        return halfspace_sector(d->rules, s, d->s_face[js], d->s_face[js + 1],
                                th0, th1);
    /* the nearest image of the cell's centre around */
    {
        double mid = 0.5 * (th0 + th1), R = d->radius_m;
        double shift = 2.0 * M_PI * floor((mid + M_PI) / (2.0 * M_PI));

        return halfspace_rect(R * (th0 - shift), R * (th1 - shift),
                              d->s_face[js] - s, d->s_face[js + 1] - s);
    }
}

/* The integral over the full annulus r0..r1 seen from radius s. */
static double annulus_integral(const struct deflection *d, double s, double r0,
                               double r1)
{
    return halfspace_sector(d->rules, s, r0, r1, -M_PI, M_PI);
}

/* out[r lo + m] = sum_(i < len) in[r li + i] t[i lt + m] for every row
 * r < nr and column m < lt: the rows of in times the table t (len rows of
 * lt, a multiple of 4). Four rows by four columns are summed in named
 * scalars (gcc keeps them in eight SSE2 registers: enough independent
 * sums to hide the adds' latency; an array of sums it keeps in memory)
 * while the table's rows stream through, in the order of i (the same sums
 * as a loop of dot products). Past the last full four, the last row
 * stands in for the missing ones: its results, computed again, are
 * written again to the same place. */
static void ring_product(const double *in, int li, int nr, int len,
                         const double *t, int lt, double *out, int lo)
{
    int r, m, i, k;

    for (r = 0; r < nr; r += 4) {
        const double *a[4];
        double *o[4];

        for (k = 0; k < 4; k++) {
            int rk = r + k < nr ? r + k : nr - 1;

            a[k] = in + (size_t)rk * li;
            o[k] = out + (size_t)rk * lo;
        }
        for (m = 0; m < lt; m += 4) {
            double a0 = 0.0, a1 = 0.0, a2 = 0.0, a3 = 0.0;
            double b0 = 0.0, b1 = 0.0, b2 = 0.0, b3 = 0.0;
            double c0 = 0.0, c1 = 0.0, c2 = 0.0, c3 = 0.0;
            double d0 = 0.0, d1 = 0.0, d2 = 0.0, d3 = 0.0;
            const double *tr = t + m;

            for (i = 0; i < len; i++, tr += lt) {
                double x = a[0][i], y = a[1][i], z = a[2][i], u = a[3][i];

                a0 += x * tr[0];
                a1 += x * tr[1];
                a2 += x * tr[2];
                a3 += x * tr[3];
                b0 += y * tr[0];
                b1 += y * tr[1];
                b2 += y * tr[2];
                b3 += y * tr[3];
                c0 += z * tr[0];
                c1 += z * tr[1];
                c2 += z * tr[2];
                c3 += z * tr[3];
                d0 += u * tr[0];
                d1 += u * tr[1];
                d2 += u * tr[2];
                d3 += u * tr[3];
            }
            o[0][m] = a0;
            o[0][m + 1] = a1;
            o[0][m + 2] = a2;
            o[0][m + 3] = a3;
            o[1][m] = b0;
            o[1][m + 1] = b1;
            o[1][m + 2] = b2;
            o[1][m + 3] = b3;
            o[2][m] = c0;
            o[2][m + 1] = c1;
            o[2][m + 2] = c2;
            o[2][m + 3] = c3;
            o[3][m] = d0;
            o[3][m + 1] = d1;
            o[3][m + 2] = d2;
            o[3][m + 3] = d3;
        }
    }
}

/* The rings' sums and differences (header) of the nr rings of p less
 * p_ref: row r of d->uv gets u_i = q_i + q_(ni-i), i = 0..ni/2 (q_0 and
 * q_(ni/2) alone), at columns 0..nc-1 and v_i = q_i - q_(ni-i), i =
 * 1..ns, at columns lc + i, q = p - p_ref (the load itself: no pass of
 * its own over the cells). */
static void fold_rings(struct deflection *d, const double *p, double p_ref,
                       int nr)
{
    int ni = d->ni, r, i;

    for (r = 0; r < nr; r++) {
        const double *pr = p + (size_t)r * ni;
        double *u = d->uv + (size_t)r * d->nl, *v = u + d->lc;

        u[0] = pr[0] - p_ref;
        for (i = 1; i <= d->ns; i++) {
            double a = pr[i] - p_ref, b = pr[ni - i] - p_ref;

            u[i] = a + b;
            v[i] = a - b;
        }
        if (ni % 2 == 0)
            u[ni / 2] = pr[ni / 2] - p_ref;
    }
}

/* khat from kern: the cos transform of each kernel row (its sin transform
 * vanishes: the row is symmetric), times the inverse's factor: 1/ni, twice
 * for every m but 0 and ni/2 (their conjugates m' = ni - m fold onto
 * them); the sin coefficient of m takes the same. The nj rows of one
 * target ring at a time, through the product's workspace. */
static void transform_kernel(struct deflection *d)
{
    int ni = d->ni, nj = d->nj, lc = d->lc, jt, js, m;

    for (jt = 0; jt < nj; jt++) {
        double *kh = d->khat + (size_t)jt * nj * lc;

        fold_rings(d, d->kern + (size_t)jt * nj * ni, 0.0, nj);
        ring_product(d->uv, d->nl, nj, d->nc, d->tc, lc, d->qhat, d->nl);
        for (js = 0; js < nj; js++)
            for (m = 0; m < lc; m++)
                kh[(m / 4 * nj + js) * 4 + m % 4] =
                    d->qhat[js * d->nl + m] *
                    ((m == 0 || 2 * m == ni) ? 1.0 : 2.0) / ni;
    }
}

static void expand_dense(struct deflection *d)
{
    int ni = d->ni, nj = d->nj, n = d->n, it, jt, is, js;

    for (jt = 0; jt < nj; jt++)
        for (it = 0; it < ni; it++) {
            double *row = d->K + (size_t)(jt * ni + it) * n;

            for (js = 0; js < nj; js++) {
                const double *kr = d->kern + (size_t)(jt * nj + js) * ni;

                for (is = 0; is < ni; is++)
                    row[js * ni + is] = kr[(is - it + ni) % ni];
            }
        }
}

int deflection_set_halfspace(struct deflection *d, double E_prime_Pa,
                             enum deflection_product product)
{
    int ni = d->ni, nj = d->nj, jt, js, k;
    double scale;

    d->errmsg[0] = '\0';
    drop_matrix(d);
    if (!(E_prime_Pa > 0.0) || isinf(E_prime_Pa))
        return deflection__fail(
            d, SOLVER_EINVAL,
            "composite modulus %g Pa: must be positive and finite", E_prime_Pa);
    if (product != DEFLECTION_PRODUCT_DFT &&
        product != DEFLECTION_PRODUCT_DENSE)
        return deflection__fail(d, SOLVER_EINVAL, "unknown product %d",
                                (int)product);
    if (product == DEFLECTION_PRODUCT_DENSE &&
        d->n > DEFLECTION_DENSE_MAX_CELLS)
        return deflection__fail(
            d, SOLVER_EINVAL,
            "dense influence matrix of %d cells: above %d (%.0f MB); "
            "use the DFT product",
            d->n, DEFLECTION_DENSE_MAX_CELLS, 8.0 * d->n * (double)d->n / 1e6);
    d->kern = malloc((size_t)nj * nj * ni * sizeof(double));
    d->khat = malloc((size_t)nj * nj * d->lc * sizeof(double));
    if (product == DEFLECTION_PRODUCT_DENSE)
        d->K = malloc((size_t)d->n * d->n * sizeof(double));
    if (!d->kern || !d->khat ||
        (product == DEFLECTION_PRODUCT_DENSE && !d->K)) {
        drop_matrix(d);
        return deflection__fail(d, SOLVER_ENOMEM,
                                "influence matrix of %d cells", d->n);
    }
    scale = 1.0 / (M_PI * E_prime_Pa);
    for (jt = 0; jt < nj; jt++) {
        /* the target is cell (0, jt), its centre at angle dtheta/2 */
        double th = 0.5 * d->dtheta, s = d->s_c[jt];

        for (js = 0; js < nj; js++) {
            double *kr = d->kern + (size_t)(jt * nj + js) * ni;

            for (k = 0; k <= ni / 2; k++)
                kr[k] = scale * cell_integral(d, th, s, k, js);
            for (k = ni / 2 + 1; k < ni; k++)
                kr[k] = kr[ni - k]; /* the mirror image, exactly */
        }
    }
    transform_kernel(d);
    if (product == DEFLECTION_PRODUCT_DENSE)
        expand_dense(d);
    d->source = SOURCE_HALFSPACE;
    d->product = product;
    d->E_prime_Pa = E_prime_Pa;
    return SOLVER_OK;
}

int deflection_add_annulus(struct deflection *d, double r0_m, double r1_m)
{
    double *u;
    int k = d->n_extra, j;

    d->errmsg[0] = '\0';
    if (d->source != SOURCE_HALFSPACE || d->kind != GRID_POLAR)
        return deflection__fail(
            d, SOLVER_EINVAL,
            "an annulus load needs a half-space matrix on a polar "
            "grid");
    if (!(r0_m >= 0.0) || !(r1_m > r0_m) || isinf(r1_m))
        return deflection__fail(d, SOLVER_EINVAL,
                                "annulus %g..%g m: need 0 <= r0 < r1", r0_m,
                                r1_m);
    if (k >= DEFLECTION_MAX_EXTRA)
        return deflection__fail(d, SOLVER_EINVAL, "more than %d extra loads",
                                DEFLECTION_MAX_EXTRA);
    u = realloc(d->u_extra, (size_t)(k + 1) * d->n * sizeof(double));
    if (!u)
        return deflection__fail(d, SOLVER_ENOMEM, "extra load");
    d->u_extra = u;
    u += (size_t)k * d->n;
    for (j = 0; j < d->nj; j++) {
        double uj =
            annulus_integral(d, d->s_c[j], r0_m, r1_m) / (M_PI * d->E_prime_Pa);
        int i;

        for (i = 0; i < d->ni; i++)
            u[j * d->ni + i] = uj;
    }
    d->extra_r[k][0] = r0_m;
    d->extra_r[k][1] = r1_m;
    d->n_extra = k + 1;
    return k;
}

/* ---- the file of a finite-element matrix ------------------------------ */

/* Whether the grid a file's header claims, fg, is the gap's, to 1e-9 of
 * its width (and radius): 0, or SOLVER_EINVAL naming what differs. */
static int same_grid(struct deflection *d, const struct grid *fg)
{
    double width = d->s_face[d->nj] - d->s_face[0];
    int j;

    if (fg->kind != d->kind)
        return deflection__fail(
            d, SOLVER_EINVAL,
            "influence matrix: grid kind %d, the gap's grid is %d "
            "(0 unwrapped, 1 polar)",
            (int)fg->kind, (int)d->kind);
    if (fg->ni != d->ni || fg->nj != d->nj)
        return deflection__fail(
            d, SOLVER_EINVAL,
            "influence matrix: grid %dx%d, the gap's grid is %dx%d", fg->ni,
            fg->nj, d->ni, d->nj);
    if (d->kind == GRID_UNWRAPPED &&
        !(fabs(fg->radius_m - d->radius_m) <= 1e-9 * d->radius_m))
        return deflection__fail(
            d, SOLVER_EINVAL,
            "influence matrix: radius %.9g m, the gap's is %.9g m",
            fg->radius_m, d->radius_m);
    for (j = 0; j <= d->nj; j++)
        if (!(fabs(fg->s_face[j] - d->s_face[j]) <= 1e-9 * width))
            return deflection__fail(d, SOLVER_EINVAL,
                                    "influence matrix: face %d across at "
                                    "%.9g m, the gap's at %.9g m",
                                    j, fg->s_face[j], d->s_face[j]);
    return SOLVER_OK;
}

int deflection_load_matrix(struct deflection *d, const void *buf, size_t len)
{
    const unsigned char *b = buf;
    struct grid fg;
    char why[sizeof(d->errmsg)];
    double *K, *u = NULL;
    size_t k, n;
    int rc, m;

    d->errmsg[0] = '\0';
    if (!b || len < DEFLECTION_HEADER_BYTES)
        return deflection__fail(
            d, SOLVER_EINVAL,
            "influence matrix: %zu bytes, shorter than its header",
            b ? len : 0);
    /* the header's own checks (deflection_file.c: magic, kind, at most
     * DEFLECTION_DENSE_MAX_CELLS cells, the length of such a file), then
     * its grid against the gap's */
    rc = deflection_matrix_grid(buf, len, &fg, &m, why, sizeof(why));
    if (rc)
        return deflection__fail(
            d, rc, "%s",
            rc == SOLVER_ENOMEM ? "influence matrix: out of memory" : why);
    rc = same_grid(d, &fg);
    grid_free(&fg);
    if (rc)
        return rc;
    n = (size_t)d->n;
    K = malloc(n * n * sizeof(double));
    if (m > 0)
        u = malloc((size_t)m * n * sizeof(double));
    if (!K || (m > 0 && !u)) {
        free(K);
        free(u);
        return deflection__fail(d, SOLVER_ENOMEM,
                                "influence matrix of %d cells", d->n);
    }
    b += DEFLECTION_HEADER_BYTES + 8 * (size_t)(d->nj + 1);
    for (k = 0; k < n * n; k++) {
        K[k] = deflection__get_f64(b + 8 * k);
        if (!isfinite(K[k])) {
            free(K);
            free(u);
            return deflection__fail(
                d, SOLVER_EINVAL, "influence matrix: K[%zu][%zu] is not finite",
                k / n, k % n);
        }
    }
    b += 8 * n * n;
    for (k = 0; k < (size_t)m * n; k++) {
        u[k] = deflection__get_f64(b + 8 * k);
        if (!isfinite(u[k])) {
            free(K);
            free(u);
            return deflection__fail(d, SOLVER_EINVAL,
                                    "influence matrix: the column of extra "
                                    "load %zu is not finite at cell %zu",
                                    k / n, k % n);
        }
    }
    for (k = 0; k < n; k++) {
        if (!(K[k * n + k] > 0.0)) {
            double v = K[k * n + k];

            free(K);
            free(u);
            return deflection__fail(
                d, SOLVER_EINVAL,
                "influence matrix: K[%zu][%zu] = %g m/Pa is not "
                "positive (a pressure must open the film where it "
                "acts)",
                k, k, v);
        }
    }
    drop_matrix(d);
    d->K = K;
    d->u_extra = u;
    d->n_extra = m;
    d->source = SOURCE_MATRIX;
    d->product = DEFLECTION_PRODUCT_DENSE;
    return SOLVER_OK;
}

int deflection_write_matrix(const struct deflection *d, void *buf, size_t cap)
{
    unsigned char *b = buf;
    size_t n = (size_t)d->n, i, j;
    int k;

    if (d->source == SOURCE_NONE ||
        cap < deflection_matrix_bytes(d->ni, d->nj, d->n_extra))
        return SOLVER_EINVAL;
    memcpy(b, DEFLECTION_MAGIC, 8);
    deflection__put_u32(b + 8, (uint32_t)d->kind);
    deflection__put_u32(b + 12, (uint32_t)d->ni);
    deflection__put_u32(b + 16, (uint32_t)d->nj);
    deflection__put_u32(b + 20, (uint32_t)d->n_extra);
    deflection__put_f64(b + 24, d->radius_m);
    for (k = 0; k <= d->nj; k++)
        deflection__put_f64(b + DEFLECTION_HEADER_BYTES + 8 * (size_t)k,
                            d->s_face[k]);
    b += DEFLECTION_HEADER_BYTES + 8 * (size_t)(d->nj + 1);
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++)
            deflection__put_f64(b + 8 * (i * n + j),
                                deflection_coefficient(d, (int)i, (int)j));
    b += 8 * n * n;
    for (i = 0; i < (size_t)d->n_extra * n; i++)
        deflection__put_f64(b + 8 * i, d->u_extra[i]);
    return SOLVER_OK;
}

/* ---- products ---------------------------------------------------------- */

static void product_dense(const struct deflection *d, const double *q,
                          double *w)
{
    size_t n = (size_t)d->n, i, j;

    for (i = 0; i < n; i++) {
        const double *row = d->K + i * n;
        double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;

        for (j = 0; j + 3 < n; j += 4) {
            s0 += row[j] * q[j];
            s1 += row[j + 1] * q[j + 1];
            s2 += row[j + 2] * q[j + 2];
            s3 += row[j + 3] * q[j + 3];
        }
        for (; j < n; j++)
            s0 += row[j] * q[j];
        w[i] = (s0 + s1) + (s2 + s3);
    }
}

/* what[jt nl + m] = sum_js khat(jt, js, m) qhat[js nl + m], the cos and
 * the sin coefficient of m alike (the kernel's factor is the same): the
 * kernel sum, element by element, for two target rings at a time (they
 * share the loads of qhat) and four columns (their cos and their sin
 * columns, m < ls <= lc, share the loads of khat), in registers. An odd
 * last ring is done as a pair with itself, as in ring_product(). */
static void kernel_sum(const struct deflection *d, double *what)
{
    int nj = d->nj, nl = d->nl, lc = d->lc, jt, js, m;

    for (jt = 0; jt < nj; jt += 2) {
        int j1 = jt + 1 < nj ? jt + 1 : jt;

        for (m = 0; m < lc; m += 4) {
            const double *k = d->khat + ((size_t)jt * lc + m) * nj;
            const double *l = d->khat + ((size_t)j1 * lc + m) * nj;
            const double *x = d->qhat + m, *y = x + lc;
            double c0 = 0.0, c1 = 0.0, c2 = 0.0, c3 = 0.0;
            double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
            double e0 = 0.0, e1 = 0.0, e2 = 0.0, e3 = 0.0;
            double t0 = 0.0, t1 = 0.0, t2 = 0.0, t3 = 0.0;
            double *o = what + (size_t)jt * nl + m;
            double *q = what + (size_t)j1 * nl + m;

            if (m < d->ls)
                for (js = 0; js < nj; js++, k += 4, l += 4, x += nl, y += nl) {
                    c0 += k[0] * x[0];
                    c1 += k[1] * x[1];
                    c2 += k[2] * x[2];
                    c3 += k[3] * x[3];
                    e0 += l[0] * x[0];
                    e1 += l[1] * x[1];
                    e2 += l[2] * x[2];
                    e3 += l[3] * x[3];
                    s0 += k[0] * y[0];
                    s1 += k[1] * y[1];
                    s2 += k[2] * y[2];
                    s3 += k[3] * y[3];
                    t0 += l[0] * y[0];
                    t1 += l[1] * y[1];
                    t2 += l[2] * y[2];
                    t3 += l[3] * y[3];
                }
            else /* the cos columns past the sin ones */
                for (js = 0; js < nj; js++, k += 4, l += 4, x += nl) {
                    c0 += k[0] * x[0];
                    c1 += k[1] * x[1];
                    c2 += k[2] * x[2];
                    c3 += k[3] * x[3];
                    e0 += l[0] * x[0];
                    e1 += l[1] * x[1];
                    e2 += l[2] * x[2];
                    e3 += l[3] * x[3];
                }
            o[0] = c0;
            o[1] = c1;
            o[2] = c2;
            o[3] = c3;
            q[0] = e0;
            q[1] = e1;
            q[2] = e2;
            q[3] = e3;
            if (m < d->ls) {
                o[lc] = s0;
                o[lc + 1] = s1;
                o[lc + 2] = s2;
                o[lc + 3] = s3;
                q[lc] = t0;
                q[lc + 1] = t1;
                q[lc + 2] = t2;
                q[lc + 3] = t3;
            }
        }
    }
}

/* w = K (p - p_ref): the rings folded into sums and differences, their
 * cos and sin transforms (all rings at once), the kernel sum, the inverse
 * transforms (the same tables: they are symmetric) and the halves
 * unfolded: w_i = a_i + b_i, w_(ni-i) = a_i - b_i, a the cos part, b the
 * sin part. */
static void product_dft(struct deflection *d, const double *p, double p_ref,
                        double *w)
{
    int ni = d->ni, nj = d->nj, nl = d->nl, lc = d->lc, j, i;

    fold_rings(d, p, p_ref, nj);
    ring_product(d->uv, nl, nj, d->nc, d->tc, lc, d->qhat, nl);
    ring_product(d->uv + lc + 1, nl, nj, d->ns, d->ts, d->ls, d->qhat + lc, nl);
    kernel_sum(d, d->uv);
    ring_product(d->uv, nl, nj, d->nc, d->tc, lc, d->qhat, nl);
    ring_product(d->uv + lc + 1, nl, nj, d->ns, d->ts, d->ls, d->qhat + lc, nl);
    for (j = 0; j < nj; j++) {
        const double *a = d->qhat + (size_t)j * nl, *b = a + lc;
        double *wr = w + (size_t)j * ni;

        wr[0] = a[0];
        for (i = 1; i <= d->ns; i++) {
            wr[i] = a[i] + b[i];
            wr[ni - i] = a[i] - b[i];
        }
        if (ni % 2 == 0)
            wr[ni / 2] = a[ni / 2];
    }
}

int deflection_set_floating(struct deflection *d, int on)
{
    d->errmsg[0] = '\0';
    if (on && d->kind != GRID_POLAR)
        return deflection__fail(
            d, SOLVER_EINVAL,
            "a floating reference needs a polar grid (a plane face)");
    d->floating = on != 0;
    return SOLVER_OK;
}

/* Subtracts from w the plane a + b x + c y that fits it best over the
 * face, weighted by the cells' areas. Around a uniform polar grid the
 * sums of cos, sin and cos sin vanish and those of cos^2 and sin^2 are
 * ni/2 (ni >= 3), so the normal equations are diagonal. */
static void remove_plane(const struct deflection *d, double *w)
{
    double sA = 0.0, sAr2 = 0.0, a = 0.0, b = 0.0, c = 0.0;
    int ni = d->ni, i, j;

    /* ring by ring: a ring's three sums, then its area and radius once */
    for (j = 0; j < d->nj; j++) {
        double A = 0.5 * d->dtheta *
                   (d->s_face[j + 1] * d->s_face[j + 1] -
                    d->s_face[j] * d->s_face[j]),
               r = d->s_c[j];
        const double *wr = w + (size_t)j * ni;
        double s0 = 0.0, s1 = 0.0, s2 = 0.0;

        for (i = 0; i < ni; i++) {
            s0 += wr[i];
            s1 += wr[i] * d->cc[i];
            s2 += wr[i] * d->sc[i];
        }
        a += A * s0;
        b += A * r * s1;
        c += A * r * s2;
        sA += A * ni;
        sAr2 += A * r * r * 0.5 * ni;
    }
    a /= sA;
    b /= sAr2;
    c /= sAr2;
    for (j = 0; j < d->nj; j++) {
        double br = b * d->s_c[j], cr = c * d->s_c[j];
        double *wr = w + (size_t)j * ni;

        for (i = 0; i < ni; i++)
            wr[i] -= a + br * d->cc[i] + cr * d->sc[i];
    }
}

int deflection_apply(struct deflection *d, const double *p_Pa,
                     const double *p_extra_Pa, double p_ref_Pa,
                     const double *w_add_m, double *w_m)
{
    int n = d->n, c, k;

    if (d->source == SOURCE_NONE)
        return deflection__fail(d, SOLVER_EINVAL, "no influence matrix");
    if (d->n_extra > 0 && !p_extra_Pa)
        return deflection__fail(d, SOLVER_EINVAL,
                                "%d extra loads but no pressure", d->n_extra);
    if (d->product == DEFLECTION_PRODUCT_DENSE) {
        for (c = 0; c < n; c++)
            d->q[c] = p_Pa[c] - p_ref_Pa;
        product_dense(d, d->q, w_m);
    } else {
        product_dft(d, p_Pa, p_ref_Pa, w_m);
    }
    for (k = 0; k < d->n_extra; k++) {
        const double *u = d->u_extra + (size_t)k * n;
        double dp = p_extra_Pa[k] - p_ref_Pa;

        for (c = 0; c < n; c++)
            w_m[c] += dp * u[c];
    }
    if (d->floating)
        remove_plane(d, w_m);
    if (w_add_m)
        for (c = 0; c < n; c++)
            w_m[c] += w_add_m[c];
    for (c = 0; c < n; c++)
        if (!isfinite(w_m[c]))
            return deflection__fail(
                d, SOLVER_ENUMERIC,
                "deflection of cell %d (ring %d) is not finite", c, c / d->ni);
    return SOLVER_OK;
}

int deflection_extra_loads(const struct deflection *d)
{
    return d->n_extra;
}

double deflection_coefficient(const struct deflection *d, int i, int j)
{
    int ni = d->ni;

    if (i < 0 || j < 0 || i >= d->n || j >= d->n)
        return 0.0;
    if (d->K)
        return d->K[(size_t)i * d->n + j];
    if (!d->kern)
        return 0.0;
    return d->kern[(size_t)((i / ni) * d->nj + j / ni) * ni +
                   (j % ni - i % ni + ni) % ni];
}

int deflection_point(const struct deflection *d, const double *p_Pa,
                     const double *p_extra_Pa, double p_ref_Pa,
                     double theta_rad, double s_m, double *w_m)
{
    double sum = 0.0;
    int i, j, k;

    if (d->source != SOURCE_HALFSPACE)
        return SOLVER_EINVAL;
    if (d->n_extra > 0 && !p_extra_Pa)
        return SOLVER_EINVAL;
    for (j = 0; j < d->nj; j++)
        for (i = 0; i < d->ni; i++)
            sum += (p_Pa[j * d->ni + i] - p_ref_Pa) *
                   cell_integral(d, theta_rad, s_m, i, j);
    for (k = 0; k < d->n_extra; k++)
        sum += (p_extra_Pa[k] - p_ref_Pa) *
               annulus_integral(d, s_m, d->extra_r[k][0], d->extra_r[k][1]);
    *w_m = sum / (M_PI * d->E_prime_Pa);
    return SOLVER_OK;
}

void deflection_faces(const struct deflection *d, const double *w_m,
                      double *w_e_m, double *w_n_m)
{
    int ni = d->ni, nj = d->nj, i, j;

    for (j = 0; j < nj; j++) {
        const double *wr = w_m + (size_t)j * ni;
        double *we = w_e_m + (size_t)j * ni;

        /* the last face closes the ring: no index mod ni in the loop */
        for (i = 0; i + 1 < ni; i++)
            we[i] = 0.5 * (wr[i] + wr[i + 1]);
        we[ni - 1] = 0.5 * (wr[ni - 1] + wr[0]);
    }
    for (j = 0; j <= nj; j++) {
        /* the two cells the face value is interpolated from */
        int ja = j == 0 ? 0 : (j == nj ? nj - 2 : j - 1), jb = ja + 1;
        double t;

        if (nj == 1) {
            for (i = 0; i < ni; i++)
                w_n_m[j * ni + i] = w_m[i];
            continue;
        }
        t = (d->s_face[j] - d->s_c[ja]) / (d->s_c[jb] - d->s_c[ja]);
        for (i = 0; i < ni; i++)
            w_n_m[j * ni + i] =
                w_m[ja * ni + i] + t * (w_m[jb * ni + i] - w_m[ja * ni + i]);
    }
}

size_t deflection_bytes(const struct deflection *d)
{
    size_t b = 0, nj = (size_t)d->nj;

    if (d->kern)
        b += nj * nj * (size_t)d->ni * sizeof(double);
    if (d->khat)
        b += nj * nj * (size_t)d->lc * sizeof(double);
    if (d->K)
        b += (size_t)d->n * (size_t)d->n * sizeof(double);
    return b;
}
