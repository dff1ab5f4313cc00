/*
 * dense.h: the LU factorisation of a small dense matrix in place, by
 * Gaussian elimination with partial pivoting, and its solve: the motion
 * solver's force Jacobian (at most BODY_MAX_DOF unknowns) and the row
 * updates' capacitance matrix (sparse.c, at most SPARSE_ROWS_MAX). Row i
 * of the matrix starts at A + i ld.
 */
#ifndef SWASHGAP_DENSE_H
#define SWASHGAP_DENSE_H

/* P A = L U in place (L's unit diagonal implied, its multipliers below
 * the diagonal, U on and above), the row swapped with row j at step j in
 * piv[j]. Returns 0, or -1 (A partly factorised) at the first pivot whose
 * magnitude is not above min_pivot or not finite. */
int dense_lu(int n, int ld, double *A, int *piv, double min_pivot);

/* b = A^-1 b on the factors of dense_lu(). */
void dense_lu_solve(int n, int ld, const double *A, const int *piv, double *b);

#endif
