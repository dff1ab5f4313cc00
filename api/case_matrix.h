/*
 * case_matrix.h: the finite-element influence matrix of the block gap
 * that a case may name (machine/deformation/block_matrix_sha256; issue
 * 13): an engineer's model of the real block and valve plate, since a
 * block is not a half-space. The file is the solver's format
 * (solver/deflection.h: magic, grid, n x n doubles); it is stored once
 * by its SHA-256 (the service's PUT /v1/influence-matrices/{sha256}) and
 * named by it, so a case stays small and says exactly which matrix its
 * result came from.
 *
 * Three checks, all by the solver's own loader (deflection_load_matrix()
 * through block_gap_set_elastic()), so that what is accepted here is
 * what the solver accepts:
 *   the file alone (at upload): its header, the grid it describes, every
 *   coefficient finite and every diagonal one positive, at most
 *   DEFLECTION_DENSE_MAX_CELLS cells;
 *   the field (case_check()): 64 lowercase hexadecimal digits, and the
 *   deformation enabled;
 *   the case against the file (case_validate_limited() with a resolver,
 *   run_case()): the file's grid is the case's block grid (kind, cells,
 *   radial faces from the sealing lands), else an error at the field's
 *   pointer with both grids.
 * Thread-safe: no state outside the arguments.
 */
#ifndef SWASHGAP_CASE_MATRIX_H
#define SWASHGAP_CASE_MATRIX_H

#include <stddef.h>

#include "case.h"
#include "solver/deflection.h"

struct case_model;

#define CASE_MATRIX_POINTER "/machine/deformation/block_matrix_sha256"

/* The grid a matrix file describes. */
struct case_matrix_info {
    int kind;    /* enum grid_kind: 0 unwrapped, 1 polar */
    int ni, nj;  /* cells around, across */
    int n_extra; /* extra loads (columns after the matrix) */
};

/* The largest matrix file accepted: that of a grid of
 * DEFLECTION_DENSE_MAX_CELLS cells in one ring across (the most faces)
 * with DEFLECTION_MAX_EXTRA extra loads, 134 MB; case_matrix_max_bytes() is the
 * solver's count of it. */
#define CASE_MATRIX_MAX_BYTES                                                  \
    ((size_t)32 + 8 * ((size_t)DEFLECTION_DENSE_MAX_CELLS + 1) +               \
     8 * (size_t)DEFLECTION_DENSE_MAX_CELLS * DEFLECTION_DENSE_MAX_CELLS +     \
     8 * (size_t)DEFLECTION_MAX_EXTRA * DEFLECTION_DENSE_MAX_CELLS)
size_t case_matrix_max_bytes(void);

/* The description of a stored matrix, as the service answers its upload:
 * {"sha256", "bytes", "grid": {"kind": "polar" | "unwrapped", "ni",
 * "nj"}, "href"}. malloc'd through cJSON's allocator; NULL if out of
 * memory. */
char *case_matrix_json(const char *sha256_hex, size_t bytes,
                       const struct case_matrix_info *info);

/* Checks the matrix file buf[0..len) on its own (the grid it describes
 * must be a grid: ni >= 3, faces increasing). Returns API_OK with *info,
 * API_EINVALID with the reason in msg (cap bytes), or API_ENOMEM. */
int case_matrix_check_file(const void *buf, size_t len,
                           struct case_matrix_info *info, char *msg,
                           size_t cap);

/* The field's own checks (called by case_check()): its spelling and that
 * machine/deformation is enabled. */
void case_matrix_check_field(const struct case_model *m,
                             struct api_errors *err);

/* Whether m names a block matrix and solves the block gap with it (a
 * block gap analysis or a cycle). */
int case_matrix_used(const struct case_model *m);

/* Checks the matrix file buf[0..len) against the block grid of m (for
 * which case_matrix_used() holds). Returns API_OK, API_EINVALID with one
 * error at CASE_MATRIX_POINTER naming both grids, or API_ENOMEM. */
int case_matrix_check_case(const struct case_model *m, const void *buf,
                           size_t len, struct api_errors *err);

/* Whether the case json[0..len) (canonical, or any JSON) names a block
 * matrix: 1 with its name in hex (cap >= CASE_SHA256_HEX + 1 bytes), 0
 * if not (or it is not JSON, or out of memory: run_case() then says
 * why). For a worker, which fetches the matrix before the run. */
int case_matrix_named(const char *json, size_t len, char *hex, size_t cap);

/* Looks m's matrix up through lim's resolver (if any) and checks it
 * (case_validate_limited()): API_OK (no matrix named, no resolver, or
 * found and matching), API_EINVALID with the error at
 * CASE_MATRIX_POINTER, or the resolver's API_ENOMEM / API_EUNAVAILABLE. */
int case_matrix_resolve(const struct case_model *m,
                        const struct case_limits *lim, struct api_errors *err);

#endif
