/*
 * base64.h: RFC 4648 base64 (standard alphabet, with padding), for the
 * float arrays a worker uploads inside its JSON result. Thread-safe.
 */
#ifndef SWASHGAP_BASE64_H
#define SWASHGAP_BASE64_H

#include <stddef.h>

/* Bytes needed to encode n bytes, with the terminating NUL. */
size_t base64_encoded_size(size_t n);

/* Encodes src[0..n) into dst, which holds base64_encoded_size(n) bytes;
 * NUL-terminates it and returns the text length. */
size_t base64_encode(const void *src, size_t n, char *dst);

/* Decodes text[0..len) into dst (room for cap bytes). Returns the number
 * of bytes written, or -1 if the text is not canonical padded base64 or
 * does not fit. */
long base64_decode(const char *text, size_t len, unsigned char *dst,
                   size_t cap);

#endif
