/*
 * digest.h: random identifiers, hashes and constant-time comparison, all
 * from libsodium (the maintained crypto library the service relies on;
 * this file is its only user).
 *
 * digest_init() must succeed once before any other call (cmd_*.c call it
 * at start-up); after that everything is thread-safe.
 */
#ifndef SWASHGAP_DIGEST_H
#define SWASHGAP_DIGEST_H

#include <stddef.h>
#include <stdint.h>

#define DIGEST_SIZE 32

/* Initialises libsodium; 0 on success, -1 if it cannot. */
int digest_init(void);

/* Writes prefix followed by nchars random lowercase base32 characters
 * (5 random bits each) into buf (size bytes; must hold them and a NUL). */
void digest_random_id(char *buf, size_t size, const char *prefix, int nchars);

/* An identifier that sorts by creation time: prefix, 9 base32 characters
 * of ms (milliseconds since the epoch, most significant first; good for
 * 1,000 years), then nrand random ones. Ids made one after another land
 * next to each other in an index, so inserting them touches one page, not
 * a random one. */
void digest_time_id(char *buf, size_t size, const char *prefix, int64_t ms,
                    int nrand);

/* BLAKE2b-256 of data[0..n) into out (DIGEST_SIZE bytes). */
void digest_hash(const void *data, size_t n, unsigned char *out);

/* SHA-256 of data[0..n) as 64 lowercase hexadecimal digits and a NUL
 * into hex (DIGEST_SHA256_HEX bytes): the name of an influence matrix,
 * what sha256sum prints for its file. */
#define DIGEST_SHA256_HEX 65
void digest_sha256_hex(const void *data, size_t n, char *hex);

/* 1 if a and b (n bytes each) are equal, compared in constant time. */
int digest_equal(const void *a, const void *b, size_t n);

#endif
