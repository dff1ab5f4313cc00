/*
 * embed.h: files built into the binary (tools/embed.sh writes the table
 * at build time): the migrations and the OpenAPI document. Each is
 * NUL-terminated, so text files can be used as C strings. Read-only and
 * thread-safe.
 */
#ifndef SWASHGAP_EMBED_H
#define SWASHGAP_EMBED_H

#include <stddef.h>

struct embed_file {
    const char *name;          /* its path in the source tree */
    const unsigned char *data; /* size bytes, then a NUL */
    size_t size;
};

extern const struct embed_file embed_files[];
extern const size_t embed_nfiles;

/* The file embedded under name, or NULL. */
const struct embed_file *embed_find(const char *name);

/* The migrations (files "migrations/NNNN_*.sql") in version order, as
 * store_open() wants them: fills up to cap entries of out and returns how
 * many there are (or -1 if a name has no number). out's strings point
 * into the embedded data. */
struct store_migration;
int embed_migrations(struct store_migration *out, int cap);

#endif
