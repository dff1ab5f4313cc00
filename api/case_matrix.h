/*
 * case_matrix.h: the finite-element influence matrices of the block gap
 * and of the slipper gap that a case may name
 * (machine/deformation/block_matrix_sha256, slipper_matrix_sha256; issue
 * 13): an engineer's model of the real block and valve plate, or of the
 * real slipper and swash plate, since neither is a half-space. The file
 * is the solver's format (solver/deflection.h: magic, grid, extra loads,
 * n x n doubles, then a column per extra load: none for the block, the
 * pocket's for the slipper); it is stored once by its SHA-256 (the
 * service's PUT /v1/influence-matrices/{sha256}) and named by it, so a
 * case stays small and says exactly which matrix its result came from.
 *
 * Every function that concerns one part takes its interface (CASE_BLOCK
 * or CASE_SLIPPER, case_model.h): the rules are the same for both, the
 * field, its pointer and the gap differ.
 *
 * Three checks, all by the solver's own loader (deflection_load_matrix()
 * through block_gap_set_elastic() or slipper_gap_set_elastic()), so that
 * what is accepted here is what the solver accepts:
 *   the file alone (at upload): its header, the grid it describes, its
 *   extra loads, every coefficient finite and every diagonal one
 *   positive, at most DEFLECTION_DENSE_MAX_CELLS cells;
 *   the field (case_check()): 64 lowercase hexadecimal digits, and the
 *   deformation enabled, and a case that solves that part's gap;
 *   the case against the file (case_validate_limited() with a resolver,
 *   run_case()): the file's grid is the case's grid of that gap (kind,
 *   cells, radial faces from the block's sealing lands or from the
 *   slipper's pocket radius to its outer radius) and its extra loads are
 *   the gap's (the slipper's pocket column), else an error at the
 *   field's pointer with both grids or the solver's reason.
 * Thread-safe: no state outside the arguments.
 */
#ifndef SWASHGAP_CASE_MATRIX_H
#define SWASHGAP_CASE_MATRIX_H

#include <stddef.h>

#include "case.h"
#include "solver/deflection.h"

struct case_model;

#define CASE_MATRIX_POINTER         "/machine/deformation/block_matrix_sha256"
#define CASE_SLIPPER_MATRIX_POINTER "/machine/deformation/slipper_matrix_sha256"

/* The parts whose gap may have a matrix: case_matrix_part(k) for k in
 * 0..CASE_MATRIX_PARTS-1 is CASE_BLOCK, then CASE_SLIPPER (the order
 * they are checked in). */
#define CASE_MATRIX_PARTS 2
int case_matrix_part(int k);

/* The field's pointer of part itf (CASE_BLOCK or CASE_SLIPPER). */
const char *case_matrix_pointer(int itf);

/* The SHA-256 (hex) that m names for part itf, or NULL if none. */
const char *case_matrix_sha256(const struct case_model *m, int itf);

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
 * "nj"}, "extra_loads", "href"}. malloc'd through cJSON's allocator; NULL if
 * out of memory. */
char *case_matrix_json(const char *sha256_hex, size_t bytes,
                       const struct case_matrix_info *info);

/* Checks the matrix file buf[0..len) on its own (the grid it describes
 * must be a grid: ni >= 3, faces increasing). Returns API_OK with *info,
 * API_EINVALID with the reason in msg (cap bytes), or API_ENOMEM. */
int case_matrix_check_file(const void *buf, size_t len,
                           struct case_matrix_info *info, char *msg,
                           size_t cap);

/* The header of the matrix file buf[0..len) alone into *info (its grid
 * and extra loads), without reading its coefficients: for a file already
 * checked by case_matrix_check_file() (a stored one: the same SHA-256).
 * Returns API_OK, API_EINVALID with the reason in msg (cap bytes), or
 * API_ENOMEM. */
int case_matrix_describe(const void *buf, size_t len,
                         struct case_matrix_info *info, char *msg, size_t cap);

/* The fields' own checks (called by case_check()), for each part: its
 * spelling, that machine/deformation is enabled and that the case solves
 * that part's gap. */
void case_matrix_check_field(const struct case_model *m,
                             struct api_errors *err);

/* Whether m names a matrix for part itf and solves that part's gap with
 * it (a gap analysis of interface itf, or a cycle). */
int case_matrix_used(const struct case_model *m, int itf);

/* Checks the matrix file buf[0..len) against the grid of part itf's gap
 * in m (for which case_matrix_used() holds) and its extra loads. Returns
 * API_OK, API_EINVALID with one error at case_matrix_pointer(itf) naming
 * both grids and the solver's reason, or API_ENOMEM. */
int case_matrix_check_case(const struct case_model *m, int itf, const void *buf,
                           size_t len, struct api_errors *err);

/* Whether the case json[0..len) (canonical, or any JSON) names a matrix
 * for part itf: 1 with its name in hex (cap >= CASE_SHA256_HEX + 1
 * bytes), 0 if not (or it is not JSON, or out of memory: run_case() then
 * says why). For a worker, which fetches the matrices before the run. */
int case_matrix_named(const char *json, size_t len, int itf, char *hex,
                      size_t cap);

/* Looks each of m's matrices up through lim's resolver (if any), one
 * part after the other, and checks it (case_validate_limited()): API_OK
 * (none named, no resolver, or found and matching), API_EINVALID with
 * the error at the part's pointer, or the resolver's API_ENOMEM /
 * API_EUNAVAILABLE. A part's file is checked before the next part's is
 * looked up, so a resolver may keep only the last one. */
int case_matrix_resolve(const struct case_model *m,
                        const struct case_limits *lim, struct api_errors *err);

/* The built-in half-space of part itf (CASE_BLOCK, CASE_SLIPPER) of
 * the case m, on its grid and with its moduli (machine/deformation must
 * be enabled), as a matrix file (solver/deflection.h; the slipper's with
 * its pocket's column) into *out (malloc'd, *len bytes): the grid and
 * the format an engineer's finite-element matrix must have, and a
 * baseline to compare it with. The block's file is the half-space's
 * coefficients alone: the built-in faces also share a kidney's and a
 * port's pressure between block and valve plate (gap_elastic.h), which
 * a matrix of the real parts carries in itself. Returns API_OK,
 * API_EINVALID (a gap case of another interface, deformation not
 * enabled; the error in err) or API_ENOMEM. */
int case_matrix_halfspace(const struct case_model *m, int itf,
                          unsigned char **out, size_t *len,
                          struct api_errors *err);

#endif
