/*
 * floats.c: float32 <-> little-endian bytes (see floats.h). The byte order
 * is assembled with shifts, so the code is right on any host; compilers
 * reduce it to a copy on little-endian ones.
 */
#include <stdint.h>
#include <string.h>

#include "floats.h"

void floats_to_le(const float *v, size_t n, unsigned char *out)
{
    size_t k;
    uint32_t u;

    for (k = 0; k < n; k++) {
        memcpy(&u, &v[k], 4);
        out[4 * k] = (unsigned char)(u & 0xff);
        out[4 * k + 1] = (unsigned char)((u >> 8) & 0xff);
        out[4 * k + 2] = (unsigned char)((u >> 16) & 0xff);
        out[4 * k + 3] = (unsigned char)(u >> 24);
    }
}

void floats_from_le(const unsigned char *in, size_t n, float *v)
{
    size_t k;
    uint32_t u;

    for (k = 0; k < n; k++) {
        u = (uint32_t)in[4 * k] | (uint32_t)in[4 * k + 1] << 8 |
            (uint32_t)in[4 * k + 2] << 16 | (uint32_t)in[4 * k + 3] << 24;
        memcpy(&v[k], &u, 4);
    }
}
