/*
 * floats.h: float32 arrays as little-endian bytes, the one byte order of
 * every stored field and series and of the octet-stream responses, so that
 * a database or a download moves between machines unchanged. Thread-safe.
 */
#ifndef SWASHGAP_FLOATS_H
#define SWASHGAP_FLOATS_H

#include <stddef.h>

/* Writes n floats as 4n little-endian bytes into out. */
void floats_to_le(const float *v, size_t n, unsigned char *out);

/* Reads 4n little-endian bytes into n floats. */
void floats_from_le(const unsigned char *in, size_t n, float *v);

#endif
