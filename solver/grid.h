/*
 * grid.h: the structured finite-volume grids the gap films live on.
 *
 * Every gap is periodic around (index i, ni cells of equal angle) and
 * bounded across (index j, nj cells between faces s_face[0..nj]):
 *   GRID_UNWRAPPED  the piston gap unrolled on a cylinder of radius R:
 *                   around x = R*phi, across s = z (axial), paper eq. 1;
 *   GRID_POLAR      slipper and block gaps: around theta, across s = r.
 * Cell (i, j) has index c = j*ni + i. Its "east" face lies between i and
 * i+1 (periodic), its "south" face at s_face[j] and its "north" face at
 * s_face[j+1]. The faces across are stored one ring per face position,
 * f = j*ni + i for j = 0..nj. Metrics depend on j only.
 * Invariants: ni >= 3, nj >= 1, s_face strictly increasing, s_face[0] >= 0
 * for polar grids (r = 0 is allowed: its faces have zero length).
 */
#ifndef SWASHGAP_GRID_H
#define SWASHGAP_GRID_H

enum grid_kind { GRID_UNWRAPPED, GRID_POLAR };

struct grid {
    enum grid_kind kind;
    int ni, nj;
    double radius_m; /* GRID_UNWRAPPED: radius of the cylinder */
    double dtheta;   /* 2*pi/ni */
    double *s_face;  /* nj+1 face positions across (m) */
    double *s_c;     /* nj cell centres across (m) */
    double *area;    /* nj cell areas (m^2) */
    double *len_e;   /* nj length of the faces around (m) */
    double *dist_e;  /* nj distance between centres around (m) */
    double *len_n;   /* nj+1 length of the faces across (m) */
    double *dist_n;  /* nj+1 distance between centres across; half a cell
                        at the two boundaries (m) */
    double *cos_c;   /* ni cos(theta) at cell centres */
    double *sin_c;   /* ni sin(theta) at cell centres */
    double *cos_e;   /* ni cos(theta) at east faces */
    double *sin_e;   /* ni sin(theta) at east faces */
};

/* Fills g for an unwrapped cylinder of radius radius_m and axial faces
 * s_face[0..nj] (copied). Returns 0, SOLVER_EINVAL for a bad shape or
 * SOLVER_ENOMEM; on error g holds nothing to free. */
int grid_init_unwrapped(struct grid *g, int ni, int nj, double radius_m,
                        const double *s_face);

/* Fills g for a polar grid with radial faces r_face[0..nj] (copied). */
int grid_init_polar(struct grid *g, int ni, int nj, const double *r_face);

/* Frees what grid_init_* allocated; accepts a zeroed or freed grid. */
void grid_free(struct grid *g);

/* Writes n+1 uniformly spaced faces from a to b into out[0..n]. */
void grid_faces_uniform(double *out, int n, double a, double b);

/* Directions of the four faces of a cell. */
enum { GRID_E, GRID_W, GRID_N, GRID_S, GRID_NDIR };

/* The neighbour of cell c across its face in direction dir, or -1 beyond
 * the south or north boundary. Inline: every face lookup of the Reynolds
 * and energy assembly asks it. */
static inline int grid_neighbour(const struct grid *g, int c, int dir)
{
    int ni = g->ni, i = c % ni, j = c / ni;

    switch (dir) {
    case GRID_E:
        return j * ni + (i + 1) % ni;
    case GRID_W:
        return j * ni + (i + ni - 1) % ni;
    case GRID_N:
        return j + 1 < g->nj ? c + ni : -1;
    default:
        return j > 0 ? c - ni : -1;
    }
}

/* Cell centre angle (rad) of index i. */
double grid_theta_c(const struct grid *g, int i);

#endif
