/*
 * deflection_int.h: what deflection.c (the influence matrix) gives
 * deflection_couple.c (the coupled fixed point) beyond deflection.h.
 * Private to those two files.
 */
#ifndef SWASHGAP_DEFLECTION_INT_H
#define SWASHGAP_DEFLECTION_INT_H

#include "deflection.h"

/* Writes the printf-like message into the handle's errmsg; returns code. */
int deflection__fail(struct deflection *d, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* The cells of the face (ni nj). */
int deflection__cells(const struct deflection *d);

/* 1 once a half-space or a finite-element matrix is set. */
int deflection__has_matrix(const struct deflection *d);

#endif
