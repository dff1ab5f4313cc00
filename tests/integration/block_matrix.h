/*
 * block_matrix.h: influence matrices for the block gap in integration
 * tests (test_matrices.c, test_slurm.c): the case of
 * api/examples/gap-block.json with its half-space faces on, the matrix
 * file of those faces written by the solver's deflection_write_matrix(),
 * and its upload.
 *
 * The matrix is the solver's own half-space for the case's block grid
 * and moduli, each column j scaled by the share s_j of cell j's pressure
 * that loads the faces at the case's state (gap_elastic.h: a kidney
 * loads only the valve plate, a port only the block; a finite-element
 * matrix carries that itself, its shares are 1). So with factor 1 the
 * matrix makes the same faces as the built-in half-space; factor 2 is
 * the faces at half the modulus.
 */
#ifndef SWASHGAP_BLOCK_MATRIX_H
#define SWASHGAP_BLOCK_MATRIX_H

#include <stddef.h>

#include "harness.h"

/* The example case rel (as read_example() finds it) parsed; if
 * deformation is not NULL, with its faces elastic: machine/deformation
 * added with enabled true, given in *deformation for the matrices it
 * names. The caller deletes it or gives it to block_matrix_print(). */
cJSON *block_matrix_example(const char *rel, cJSON **deformation);

/* Case c as compact JSON (malloc'd); deletes c. */
char *block_matrix_print(cJSON *c);

/* api/examples/gap-block.json with the half-space faces on, on an ni x nj
 * block grid, and, if sha256 is not NULL, naming that matrix (malloc'd
 * JSON). */
char *block_matrix_case(int ni, int nj, const char *sha256);

/* Case json parsed (malloc'd; the caller frees it); fails the test
 * unless it is a valid case. */
struct case_model *block_matrix_model(const char *json);

/* The matrix file of the faces of case json (see above), every
 * coefficient times factor; *len its bytes. malloc'd. */
unsigned char *block_matrix_halfspace(const char *json, double factor,
                                      size_t *len);

/* PUT the file to a under name (its own SHA-256 if name is NULL);
 * returns the status, the reply in r (the caller frees it). */
long block_matrix_put(struct api *a, const void *data, size_t len,
                      const char *name, struct reply *r);

/* Flips a bit of the last coefficient of matrix sha256 in the database
 * file db, behind the running daemon's back (its immutability trigger
 * dropped), as a disk fault would: the header stays whole, so a case
 * naming it is still accepted, and the bytes no longer hash to the name. */
void block_matrix_corrupt(const char *db, const char *sha256);

/* Uploads the half-space matrix of an ni x nj block grid to a, corrupts
 * it in the database file db (block_matrix_corrupt()), submits the case
 * that names it and fails the test unless that job (its id in id) fails
 * with matrix_unavailable, the message naming the matrix and the hash of
 * the bytes the daemon sent. */
void block_matrix_corrupted_job(struct api *a, const char *db, int ni, int nj,
                                char *id, size_t cap);

/* Fails the test unless results a and b (a result summary's "result")
 * agree on the block gap's forces, moments, leakages, torque and
 * deflection within tol relative, naming what a and b are. */
void block_matrix_assert_same(const cJSON *a, const cJSON *b, double tol,
                              const char *what_a, const char *what_b);

/* Submits case_json to a, runs it, returns its result's summary
 * ("result"; the caller frees it); fails the test unless it succeeds. */
cJSON *block_matrix_run_job(struct api *a, const char *case_json);

/* Waits for job id on a to end (120 s at most) and returns its result's
 * summary ("result"; the caller frees it); fails the test, with the
 * job's own reason, unless it succeeds. */
cJSON *block_matrix_job_result(struct api *a, const char *id);

/* Fails the test unless a submission of case_json to a is a 422 whose
 * first error is at pointer with each of want (NULL-ended) in its
 * detail. */
void block_matrix_refused_at(struct api *a, const char *case_json,
                             const char *pointer, const char *const *want);

/* |a - b| / max(|a|, |b|). */
double block_matrix_rel(double a, double b);

#endif
