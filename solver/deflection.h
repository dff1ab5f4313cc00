/*
 * deflection.h: elastic deflection of a gap's face from the film pressure,
 * by influence coefficients on the gap's own grid, and the film solve
 * coupled to it (elastohydrodynamics; issue 13).
 *
 * Influence matrix: w_i = sum_j K_ij (p_j - p_ref), i, j cells of the grid
 * (c = j*ni + i, grid.h), w_i the normal displacement of the face at the
 * centre of cell i (m), positive where it opens the film, from a pressure
 * p_j - p_ref (Pa) uniform on cell j; p_ref is the pressure that acts all
 * round the part (the case pressure) and so bends nothing. The film is
 *   h = h_rigid + w + w_add,
 * w_add a second deflection the caller supplies (the seam for a thermal
 * deflection). K comes from one of two sources:
 *   the elastic half-space (Boussinesq/Love), built in:
 *     K_ij = 1/(pi E') * integral over cell j of dA'/|x_i - x'|,
 *     1/E' = (1 - nu_1^2)/E_1 + (1 - nu_2^2)/E_2,
 *   the two faces of the gap each a half-space under the same pressure,
 *   their deflections added (the convention of Johnson's "Contact
 *   Mechanics" for E*; for one body on a rigid counterpart
 *   1/E' = (1 - nu^2)/E, the formulas). Cartesian cells of the
 *   unwrapped grid by Love's closed form for a rectangle, polar cells of
 *   the slipper and block grids by the sector integral of halfspace.h. On
 *   the unwrapped (periodic) grid every cell counts at its nearest image
 *   around: the half-space of a plane strip, a local model of the bore
 *   that holds where the loaded zone is small against the radius;
 *   the matrix of a finite-element model of the real part (a block is not
 *   a half-space), loaded from the binary format below and checked
 *   against the grid.
 * Products: the half-space kernel depends only on the rings of the two
 * cells and their distance around (the grids are uniform around), so K is
 * block-circulant: it is stored as nj x nj x ni coefficients and
 * w = K p is computed by a real discrete Fourier transform around
 * (DEFLECTION_PRODUCT_DFT: the kernel and its transform, 8 nj^2
 * (ni + ni/2 + 1) bytes; about nj ni^2 + nj^2 ni multiply-adds), or
 * expanded to the dense n x n
 * matrix (DEFLECTION_PRODUCT_DENSE: 8 n^2 bytes, n^2 multiply-adds; the
 * only product of a finite-element matrix). Dense is refused above
 * DEFLECTION_DENSE_MAX_CELLS (4096 cells: 134 MB).
 * Extra loads: a uniform pressure on an annulus outside the grid (the
 * slipper's pocket, whose pressure the film solves with it) adds its
 * influence u_k: w += (p_extra_k - p_ref) u_k (half-space, polar grids).
 *
 * Finite-element matrix file (all little-endian, no padding):
 *   offset 0   8 bytes   "SGDEFL01"
 *   8          uint32    grid kind: 0 unwrapped, 1 polar (enum grid_kind)
 *   12         uint32    ni (cells around)
 *   16         uint32    nj (cells across)
 *   20         uint32    m, the extra loads (0..DEFLECTION_MAX_EXTRA;
 *                        0 in the files of the block gap, 1 in those of
 *                        the slipper gap: its pocket)
 *   24         float64   radius (m) of the unwrapped grid; 0 for polar
 *   32         float64   s_face[0..nj]: the faces across (m): z of the
 *                        unwrapped grid, r of the polar grid
 *   32+8(nj+1) float64   K[n*n], row-major: K[i*n + j] = deflection (m)
 *                        at the centre of cell i per Pa on cell j
 *   then       float64   u[m*n]: u[k*n + i] = deflection (m) at the centre
 *                        of cell i per Pa of extra load k (a pressure off
 *                        the grid that the film solves with it)
 *   total 32 + 8 (nj + 1) + 8 n^2 + 8 m n bytes, n = ni nj.
 * It is accepted if kind, ni and nj equal the grid's, the radius and
 * every face lie within 1e-9 (relative to the radius and to the grid's
 * width across) of the grid's, every coefficient is finite and every
 * diagonal coefficient positive (a pressure opens the film where it acts).
 * Until the slipper's matrix, byte 20 was reserved and 0: those files
 * are the same files now, with no extra load.
 *
 * Thread safety: a handle holds the workspace of its products and of the
 * coupled solve; one handle per thread, independent handles never meet.
 * solver/ does no I/O: the caller reads the file and passes its bytes.
 */
#ifndef SWASHGAP_DEFLECTION_H
#define SWASHGAP_DEFLECTION_H

#include <stddef.h>

#include "grid.h"

#define DEFLECTION_DENSE_MAX_CELLS 4096
#define DEFLECTION_MAX_EXTRA       4
#define DEFLECTION_MAGIC           "SGDEFL01"
/* Safeguards of the coupled solve (deflection_couple()). */
#define DEFLECTION_RELAX_MIN      (1.0 / 256.0)
#define DEFLECTION_MAX_BACKTRACKS 6

/* One body's elasticity: Young's modulus (Pa; INFINITY for a rigid body)
 * and Poisson's ratio (-1 < nu <= 0.5). */
struct deflection_body {
    double E_Pa;
    double nu;
};

enum deflection_product {
    DEFLECTION_PRODUCT_DFT,  /* block-circulant, by DFT around */
    DEFLECTION_PRODUCT_DENSE /* the n x n matrix */
};

/* The composite modulus E' of two bodies: 1/E' = (1 - nu_a^2)/E_a +
 * (1 - nu_b^2)/E_b; b NULL is a rigid counterpart. Returns 0 and E' in
 * *E_prime_Pa, or SOLVER_EINVAL for a modulus not positive, a ratio out of
 * (-1, 0.5], or two rigid bodies (nothing deflects). */
int deflection_composite_modulus(const struct deflection_body *a,
                                 const struct deflection_body *b,
                                 double *E_prime_Pa);

/* Creates a handle for the grid g (its geometry is copied; g stays the
 * caller's) with no influence matrix yet. Returns NULL if out of memory
 * or if g is not a valid grid. */
struct deflection *deflection_create(const struct grid *g);

/* Frees the handle; accepts NULL. */
void deflection_destroy(struct deflection *d);

/* Why the last failing call failed ("" after a success). */
const char *deflection_errmsg(const struct deflection *d);

/* Builds the half-space influence matrix for the composite modulus
 * E_prime_Pa, replacing any matrix and extra load the handle had, with
 * the given product. Returns 0, SOLVER_EINVAL (E' not positive and
 * finite; dense above DEFLECTION_DENSE_MAX_CELLS) or SOLVER_ENOMEM. */
int deflection_set_halfspace(struct deflection *d, double E_prime_Pa,
                             enum deflection_product product);

/* Adds a uniform-pressure load on the annulus r0_m <= r <= r1_m (full
 * circle, same centre as the polar grid) and returns its index k >= 0, the
 * index of p_extra_Pa[] that carries its pressure; or SOLVER_EINVAL (no
 * half-space matrix, not a polar grid, r0 < 0 or r1 <= r0, more than
 * DEFLECTION_MAX_EXTRA loads) or SOLVER_ENOMEM. */
int deflection_add_annulus(struct deflection *d, double r0_m, double r1_m);

/* Loads a finite-element influence matrix from the len bytes at buf (the
 * format above; copied), replacing any matrix and extra load with the
 * file's (deflection_extra_loads() says how many). Returns 0,
 * SOLVER_EINVAL with the reason in deflection_errmsg() (a short or long
 * buffer, a wrong magic, a grid that is not the handle's: which field and
 * both values, a coefficient not finite, a diagonal not positive, more
 * than DEFLECTION_DENSE_MAX_CELLS cells) or SOLVER_ENOMEM. */
int deflection_load_matrix(struct deflection *d, const void *buf, size_t len);

/* The grid a matrix file's header describes into g (grid_free() it) and
 * its extra loads into *n_extra (unless NULL), for a caller that has no
 * gap yet to check the file against: the header's checks that keep a
 * hostile file from a large allocation (the magic, the kind, at most
 * DEFLECTION_DENSE_MAX_CELLS cells and DEFLECTION_MAX_EXTRA extra loads,
 * the length of such a file), then the grid's own. Returns 0,
 * SOLVER_EINVAL with the reason in msg (cap bytes) or SOLVER_ENOMEM. */
int deflection_matrix_grid(const void *buf, size_t len, struct grid *g,
                           int *n_extra, char *msg, size_t cap);

/* Size in bytes of the matrix file of an ni x nj grid with n_extra extra
 * loads (0 if n_extra is out of 0..DEFLECTION_MAX_EXTRA or the size would
 * not fit in a size_t). */
size_t deflection_matrix_bytes(int ni, int nj, int n_extra);

/* The extra loads the handle has (deflection_add_annulus(), or a matrix
 * file's columns). */
int deflection_extra_loads(const struct deflection *d);

/* Writes the handle's matrix (dense, whatever its product), its extra
 * loads' columns and its grid in the file format into buf (cap bytes, at
 * least deflection_matrix_bytes() of its grid and extra loads).
 * Returns 0 or SOLVER_EINVAL (no matrix, cap too small). */
int deflection_write_matrix(const struct deflection *d, void *buf, size_t cap);

/* A floating reference (on != 0): deflection_apply() and the coupled
 * solve return the deflection less the plane a + b x + c y that fits it
 * best over the face (least squares weighted by the cells' areas, the
 * cells' centres at mid-radius), so that it has no mean and no tilt. The
 * position of a part that floats on the film (a slipper, the block)
 * absorbs any plane added to its face, so the film h = h_rigid + w is the
 * same for any choice of that plane; this choice keeps the part's
 * position the mean plane of its film. w_add is added after it, as given;
 * deflection_point() and deflection_coefficient() stay those of K alone.
 * Returns 0 or SOLVER_EINVAL (not a polar grid). */
int deflection_set_floating(struct deflection *d, int on);

/* w = K (p - p_ref) + sum_k (p_extra_k - p_ref) u_k + w_add, n values
 * each (p_extra_Pa and w_add_m may be NULL: no extra loads, nothing to
 * add). w must not alias p. Returns 0, SOLVER_EINVAL (no matrix; extra
 * loads but p_extra NULL) or SOLVER_ENUMERIC (a deflection not finite). */
int deflection_apply(struct deflection *d, const double *p_Pa,
                     const double *p_extra_Pa, double p_ref_Pa,
                     const double *w_add_m, double *w_m);

/* K_ij (m/Pa): the deflection at the centre of cell i per Pa on cell j;
 * 0 without a matrix or for indices out of range. */
double deflection_coefficient(const struct deflection *d, int i, int j);

/* The half-space deflection (m) at any point of the face, angle theta_rad
 * around (x = R theta on the unwrapped grid) and s_m across, of the
 * pressure p (uniform on each cell) and the extra loads: what
 * deflection_apply() gives at the cell centres, anywhere (O(n) sector
 * integrals: for tests and results, not inside iterations). Returns 0 or
 * SOLVER_EINVAL (no half-space matrix; extra loads but p_extra NULL). */
int deflection_point(const struct deflection *d, const double *p_Pa,
                     const double *p_extra_Pa, double p_ref_Pa,
                     double theta_rad, double s_m, double *w_m);

/* Interpolates a field at the cell centres (n values) to the east faces
 * (w_e_m, n: the mean of the two cells) and to the faces across (w_n_m,
 * ni (nj + 1): linear in s between the two cells, extrapolated linearly
 * from the two nearest cells at the boundaries; the cell's own value for
 * nj = 1): second order, what a film's face heights need. */
void deflection_faces(const struct deflection *d, const double *w_m,
                      double *w_e_m, double *w_n_m);

/* Bytes of influence coefficients the handle holds. */
size_t deflection_bytes(const struct deflection *d);

/* ---- the film coupled to the deflection ------------------------------ */

/* Solves the film for the heights h_m (n values at the cell centres,
 * h_rigid + w_m) and writes the pressure (Pa) on the face into p_Pa (n);
 * w_m (n) is the deflection in h_m, for the face heights
 * (deflection_faces()). p_extra_Pa (one per extra load, preset to p_ref)
 * takes the pressure of each extra load (the pocket's). Returns 0 or a
 * negative SOLVER_E code with the reason in msg (cap bytes). */
typedef int (*deflection_film_fn)(void *ctx, const double *h_m,
                                  const double *w_m, double *p_Pa,
                                  double *p_extra_Pa, char *msg, size_t cap);

struct deflection_coupling {
    double tol_m;       /* converged when max |K p - w| <= tol_m */
    int max_iter;       /* film solves */
    double relax;       /* 0 < relax <= 1: the step w += relax (K p - w) */
    int anderson_depth; /* 0: relaxed fixed point; 1..ANDERSON_MAX_DEPTH:
                           Anderson acceleration of it */
    double p_ref_Pa;    /* the pressure that bends nothing */
};

struct deflection_coupling_report {
    int iterations;          /* film solves */
    double relax;            /* the relaxation it ended with */
    double change_m;         /* max |K p - w| of the last one */
    double w_min_m, w_max_m; /* the deflection w + w_add returned */
};

/* tol 1e-11 m (1e-6 of a 10 um film), 60 iterations, relax 1, Anderson
 * depth 5, p_ref 0. */
void deflection_coupling_default(struct deflection_coupling *o);

/* Iterates w = K (p(h_rigid + w + w_add) - p_ref) + ... (the extra
 * loads) to a fixed point: each iteration solves the film once (film()),
 * applies K to its pressure and steps w by relaxation, accelerated by
 * Anderson mixing (anderson.h) on the relaxed map. Safeguards: a change
 * that grows in two iterations running halves the relaxation (down to
 * DEFLECTION_RELAX_MIN) and restarts Anderson's history; a film that
 * fails at a trial deflection (after one that it solved) sends w halfway
 * back to that one, with the same, up to DEFLECTION_MAX_BACKTRACKS times
 * (each retry counts as an iteration). w_m (n) holds the
 * starting deflection on entry (zeros, or the last state's) and, on
 * return, the deflection the film was last solved with; p_Pa (n) that
 * solve's pressure, consistent with it; K p differs from w_m by at most
 * rep->change_m <= o->tol_m. w_add_m (n, the thermal seam) may be NULL.
 * Returns 0; SOLVER_ENOCONV (not converged in o->max_iter solves: the
 * count and the last change in the message); SOLVER_ENUMERIC (a
 * deflection not finite); SOLVER_EINVAL (no matrix, bad options); or the
 * film's code with its message, prefixed by the iteration. The report is
 * filled in every case. */
int deflection_couple(struct deflection *d, const double *h_rigid_m,
                      const double *w_add_m, deflection_film_fn film, void *ctx,
                      const struct deflection_coupling *o, double *w_m,
                      double *p_Pa, struct deflection_coupling_report *rep);

#endif
