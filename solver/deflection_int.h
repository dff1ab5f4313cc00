/*
 * deflection_int.h: what deflection.c (the influence matrix) gives
 * deflection_couple.c (the coupled fixed point), and what
 * deflection_file.c (the matrix file's format) gives deflection.c, beyond
 * deflection.h. Private to those files.
 */
#ifndef SWASHGAP_DEFLECTION_INT_H
#define SWASHGAP_DEFLECTION_INT_H

#include <stdint.h>

#include "deflection.h"

/* Writes the printf-like message into the handle's errmsg; returns code. */
int deflection__fail(struct deflection *d, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* The cells of the face (ni nj). */
int deflection__cells(const struct deflection *d);

/* 1 once a half-space or a finite-element matrix is set. */
int deflection__has_matrix(const struct deflection *d);

/* The matrix file (deflection.h): its header's bytes, then the nj + 1
 * faces across and the coefficients, all little-endian. */
#define DEFLECTION_HEADER_BYTES 32
uint32_t deflection__get_u32(const unsigned char *b);
double deflection__get_f64(const unsigned char *b);
void deflection__put_u32(unsigned char *b, uint32_t u);
void deflection__put_f64(unsigned char *b, double x);

#endif
