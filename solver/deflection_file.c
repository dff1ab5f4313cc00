/*
 * deflection_file.c: the finite-element matrix file's format
 * (deflection.h): its little-endian fields, its size, and the grid its
 * header claims. Loading and writing a handle's matrix stay in
 * deflection.c, which owns the handle.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "deflection.h"
#include "deflection_int.h"
#include "errors.h"

uint32_t deflection__get_u32(const unsigned char *b)
{
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 |
           (uint32_t)b[3] << 24;
}

double deflection__get_f64(const unsigned char *b)
{
    uint64_t u = 0;
    double x;
    int k;

    for (k = 7; k >= 0; k--)
        u = u << 8 | b[k];
    memcpy(&x, &u, sizeof(x));
    return x;
}

void deflection__put_u32(unsigned char *b, uint32_t u)
{
    int k;

    for (k = 0; k < 4; k++)
        b[k] = (unsigned char)(u >> (8 * k));
}

void deflection__put_f64(unsigned char *b, double x)
{
    uint64_t u;
    int k;

    memcpy(&u, &x, sizeof(u));
    for (k = 0; k < 8; k++)
        b[k] = (unsigned char)(u >> (8 * k));
}

size_t deflection_matrix_bytes(int ni, int nj, int n_extra)
{
    double n = (double)ni * nj;
    double bytes = DEFLECTION_HEADER_BYTES + 8.0 * (nj + 1) + 8.0 * n * n +
                   8.0 * n_extra * n;

    if (ni < 1 || nj < 1 || n_extra < 0 || n_extra > DEFLECTION_MAX_EXTRA ||
        bytes > (double)SIZE_MAX / 2)
        return 0;
    return (size_t)bytes;
}

int deflection_matrix_grid(const void *buf, size_t len, struct grid *g,
                           int *n_extra, char *msg, size_t cap)
{
    const unsigned char *b = buf;
    uint32_t kind, ni, nj, m, j;
    double *faces;
    int rc;

    memset(g, 0, sizeof(*g));
    if (n_extra)
        *n_extra = 0;
    if (!b || len < DEFLECTION_HEADER_BYTES ||
        memcmp(b, DEFLECTION_MAGIC, 8) != 0) {
        snprintf(msg, cap, "influence matrix: %s",
                 !b || len < DEFLECTION_HEADER_BYTES
                     ? "shorter than its 32-byte header"
                     : "not a " DEFLECTION_MAGIC " file (wrong magic)");
        return SOLVER_EINVAL;
    }
    kind = deflection__get_u32(b + 8);
    ni = deflection__get_u32(b + 12);
    nj = deflection__get_u32(b + 16);
    m = deflection__get_u32(b + 20);
    if (kind != GRID_UNWRAPPED && kind != GRID_POLAR) {
        snprintf(msg, cap,
                 "influence matrix: grid kind %u (0 unwrapped, 1 polar)",
                 (unsigned)kind);
        return SOLVER_EINVAL;
    }
    if (ni < 3 || nj < 1 || ni > DEFLECTION_DENSE_MAX_CELLS ||
        nj > DEFLECTION_DENSE_MAX_CELLS ||
        ni * nj > DEFLECTION_DENSE_MAX_CELLS) {
        snprintf(msg, cap,
                 "influence matrix: grid %ux%u; at least 3x1 and at most "
                 "%d cells",
                 (unsigned)ni, (unsigned)nj, DEFLECTION_DENSE_MAX_CELLS);
        return SOLVER_EINVAL;
    }
    if (m > DEFLECTION_MAX_EXTRA) {
        snprintf(msg, cap,
                 "influence matrix: %u extra loads (the uint32 at byte 20); "
                 "at most %d",
                 (unsigned)m, DEFLECTION_MAX_EXTRA);
        return SOLVER_EINVAL;
    }
    if (len != deflection_matrix_bytes((int)ni, (int)nj, (int)m)) {
        snprintf(msg, cap,
                 "influence matrix: %zu bytes, the file of a %ux%u grid "
                 "with %u extra loads has %zu",
                 len, (unsigned)ni, (unsigned)nj, (unsigned)m,
                 deflection_matrix_bytes((int)ni, (int)nj, (int)m));
        return SOLVER_EINVAL;
    }
    if (n_extra)
        *n_extra = (int)m;
    faces = malloc((nj + 1) * sizeof(double));
    if (!faces)
        return SOLVER_ENOMEM;
    for (j = 0; j <= nj; j++)
        faces[j] =
            deflection__get_f64(b + DEFLECTION_HEADER_BYTES + 8 * (size_t)j);
    rc = kind == GRID_POLAR
             ? grid_init_polar(g, (int)ni, (int)nj, faces)
             : grid_init_unwrapped(g, (int)ni, (int)nj,
                                   deflection__get_f64(b + 24), faces);
    free(faces);
    if (rc && rc != SOLVER_ENOMEM)
        snprintf(msg, cap,
                 "influence matrix: its %ux%u grid is not a grid (faces "
                 "across not finite and increasing%s)",
                 (unsigned)ni, (unsigned)nj,
                 kind == GRID_UNWRAPPED ? ", or a radius not positive"
                                        : " from r >= 0");
    return rc;
}
