/*
 * base64.c: RFC 4648 section 4 (see base64.h).
 *
 * Invariant: decoding accepts exactly what encoding produces: length a
 * multiple of 4, '=' only as the last one or two characters, no spaces.
 */
#include "base64.h"

static const char alphabet[] =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

size_t base64_encoded_size(size_t n)
{
    return 4 * ((n + 2) / 3) + 1;
}

size_t base64_encode(const void *src, size_t n, char *dst)
{
    const unsigned char *s = src;
    size_t i, o = 0;

    for (i = 0; i + 2 < n; i += 3) {
        unsigned v = (unsigned)s[i] << 16 | (unsigned)s[i + 1] << 8 | s[i + 2];

        dst[o++] = alphabet[v >> 18];
        dst[o++] = alphabet[(v >> 12) & 63];
        dst[o++] = alphabet[(v >> 6) & 63];
        dst[o++] = alphabet[v & 63];
    }
    if (i < n) {
        unsigned v = (unsigned)s[i] << 16;

        if (i + 1 < n)
            v |= (unsigned)s[i + 1] << 8;
        dst[o++] = alphabet[v >> 18];
        dst[o++] = alphabet[(v >> 12) & 63];
        dst[o++] = i + 1 < n ? alphabet[(v >> 6) & 63] : '=';
        dst[o++] = '=';
    }
    dst[o] = '\0';
    return o;
}

static int value_of(char c)
{
    if (c >= 'A' && c <= 'Z')
        return c - 'A';
    if (c >= 'a' && c <= 'z')
        return c - 'a' + 26;
    if (c >= '0' && c <= '9')
        return c - '0' + 52;
    if (c == '+')
        return 62;
    if (c == '/')
        return 63;
    return -1;
}

long base64_decode(const char *text, size_t len, unsigned char *dst, size_t cap)
{
    size_t i, o = 0;

    if (len % 4)
        return -1;
    for (i = 0; i < len; i += 4) {
        int a = value_of(text[i]), b = value_of(text[i + 1]);
        int c = value_of(text[i + 2]), d = value_of(text[i + 3]);
        int last = i + 4 == len;
        int pad = 0;

        if (last && text[i + 3] == '=') {
            pad = text[i + 2] == '=' ? 2 : 1;
            if (pad == 2)
                c = 0;
            d = 0;
        }
        if (a < 0 || b < 0 || c < 0 || d < 0)
            return -1;
        if (o + 3 - (size_t)pad > cap)
            return -1;
        dst[o++] = (unsigned char)(a << 2 | b >> 4);
        if (pad < 2)
            dst[o++] = (unsigned char)((b & 15) << 4 | c >> 2);
        if (pad < 1)
            dst[o++] = (unsigned char)((c & 3) << 6 | d);
        /* canonical: the bits dropped by padding must be zero */
        if ((pad == 2 && (b & 15)) || (pad == 1 && (c & 3)))
            return -1;
    }
    return (long)o;
}
