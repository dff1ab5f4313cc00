/*
 * digest.c: libsodium's random bytes, BLAKE2b, SHA-256 and sodium_memcmp
 * (see digest.h).
 */
#include <sodium.h>

#include "digest.h"

static const char base32[] = "abcdefghijklmnopqrstuvwxyz234567";

int digest_init(void)
{
    return sodium_init() < 0 ? -1 : 0;
}

void digest_random_id(char *buf, size_t size, const char *prefix, int nchars)
{
    unsigned char r[64];
    size_t n = 0;
    int k;

    while (prefix && *prefix && n + 1 < size)
        buf[n++] = *prefix++;
    if (nchars > (int)sizeof(r))
        nchars = (int)sizeof(r);
    randombytes_buf(r, (size_t)nchars);
    for (k = 0; k < nchars && n + 1 < size; k++)
        buf[n++] = base32[r[k] & 31];
    buf[n] = '\0';
    sodium_memzero(r, sizeof(r));
}

void digest_time_id(char *buf, size_t size, const char *prefix, int64_t ms,
                    int nrand)
{
    char head[64];
    size_t n;
    int k;

    n = (size_t)snprintf(head, sizeof(head), "%s", prefix ? prefix : "");
    for (k = 8; k >= 0 && n < sizeof(head) - 1; k--)
        head[n++] = base32[((uint64_t)ms >> (5 * k)) & 31];
    head[n] = '\0';
    digest_random_id(buf, size, head, nrand);
}

void digest_hash(const void *data, size_t n, unsigned char *out)
{
    /* cannot fail for these sizes: out and key lengths are within range */
    crypto_generichash(out, DIGEST_SIZE, data, n, NULL, 0);
}

void digest_sha256_hex(const void *data, size_t n, char *hex)
{
    unsigned char h[crypto_hash_sha256_BYTES];

    crypto_hash_sha256(h, data, n);
    sodium_bin2hex(hex, DIGEST_SHA256_HEX, h, sizeof(h));
}

int digest_equal(const void *a, const void *b, size_t n)
{
    return sodium_memcmp(a, b, n) == 0;
}
