/*
 * slipper_matrix.h: influence matrices for the slipper gap, and a short
 * cycle that names both parts' files, in integration tests
 * (test_slipper_matrix.c with a local worker, test_slurm.c with a Slurm
 * one).
 *
 * A slipper's file is the solver's own half-space of the case's slipper
 * grid and moduli, written by deflection_write_matrix() with its
 * pocket's column (deflection.h: byte 20 counts the extra loads), so it
 * makes the same faces as the built-in half-space; its coefficients
 * times a factor are the faces at 1/factor times the modulus. The
 * cycle's block file is case_matrix_halfspace(): the half-space's
 * coefficients without the load shares block_matrix.h scales by, as a
 * finite-element matrix has none.
 */
#ifndef SWASHGAP_SLIPPER_MATRIX_H
#define SWASHGAP_SLIPPER_MATRIX_H

#include <stddef.h>

#include "harness.h"
#include "server/digest.h"

/* The six figures of a cycle's result that slipper_matrix_assert_cycle()
 * compares: the slipper's, the piston's and the block's leakage and
 * torque loss. */
#define SLIPPER_MATRIX_FIGURES 6

/* api/examples/reference-75cc.json, elastic, on small grids (the block
 * 24 x 9, the slipper and the piston 16 x 8), in 2 degree steps,
 * isothermal and with a fluid of constant viscosity in pressure (where
 * the bronze-on-steel slipper runs: docs/validation.md, "What stops
 * it"), naming the block's matrix block_hex and the slipper's
 * slipper_hex (each unless NULL): 2 revolutions in about 5 s. malloc'd
 * JSON. */
char *slipper_matrix_cycle_case(const char *block_hex, const char *slipper_hex);

/* Every coefficient of the matrix file buf (len bytes) times factor:
 * the faces at 1/factor times the modulus. The coefficients (K and the
 * extra loads' columns) follow the header, whose length the file's own
 * nj gives (bytes 16..19: deflection.h); the header stays as it is. */
void slipper_matrix_scale(unsigned char *buf, size_t len, double factor);

/* The half-space matrix file of the slipper gap of case json (elastic:
 * a slipper gap case or a cycle), with the pocket's column, or, if
 * !pocket, without it (byte 20 then 0, the file K alone); *len bytes,
 * malloc'd. */
unsigned char *slipper_matrix_file(const char *json, int pocket, size_t *len);

/* The block's half-space matrix file of the cycle case json, on its
 * block grid (case_matrix_halfspace(), the bytes `swashgap matrix
 * --part block` writes), every coefficient times factor; *len bytes,
 * malloc'd. */
unsigned char *slipper_matrix_block_file(const char *json, double factor,
                                         size_t *len);

/* The two files of a cycle that names both (each its part's half-space
 * at twice the modulus), their sizes and their SHA-256s. */
struct slipper_matrix_files {
    unsigned char *block, *slipper;
    size_t block_len, slipper_len;
    char block_hex[DIGEST_SHA256_HEX], slipper_hex[DIGEST_SHA256_HEX];
};

/* Makes the two files of the cycle case json (slipper_matrix_cycle_case())
 * into fs and uploads them to a (201 each, else the test fails): the
 * block's half-space file at factor 0.5 and the slipper's with every
 * coefficient halved. The block's at factor 1 would be the full
 * half-space's coefficients without its load shares (a kidney loads the
 * valve plate alone: gap_elastic.h), with which this cycle stops in
 * revolution 2 at 304 deg, the block's balance stalled. Free fs with
 * slipper_matrix_files_free(). */
void slipper_matrix_cycle_files(struct api *a, const char *json,
                                struct slipper_matrix_files *fs);

void slipper_matrix_files_free(struct slipper_matrix_files *fs);

/* Fails the test unless cycle results a and b (a result summary's
 * "result") agree on Q_SK_l_min, Q_SG_l_min, Q_SB_l_min, M_SK_Nm,
 * M_SG_Nm and M_SB_Nm, each within its tol[k] relative (in that order),
 * naming what a and b are. */
void slipper_matrix_assert_cycle(const cJSON *a, const cJSON *b,
                                 const double tol[SLIPPER_MATRIX_FIGURES],
                                 const char *what_a, const char *what_b);

#endif
