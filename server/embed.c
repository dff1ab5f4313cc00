/*
 * embed.c: lookups in the embedded files (see embed.h).
 */
#include <stdlib.h>
#include <string.h>

#include "embed.h"
#include "store.h"

const struct embed_file *embed_find(const char *name)
{
    size_t k;

    for (k = 0; k < embed_nfiles; k++)
        if (!strcmp(embed_files[k].name, name))
            return &embed_files[k];
    return NULL;
}

static int by_version(const void *a, const void *b)
{
    const struct store_migration *x = a, *y = b;

    return (x->version > y->version) - (x->version < y->version);
}

int embed_migrations(struct store_migration *out, int cap)
{
    static const char prefix[] = "migrations/";
    size_t k;
    int n = 0;

    for (k = 0; k < embed_nfiles; k++) {
        const char *name = embed_files[k].name, *base;
        char *end;
        long v;

        if (strncmp(name, prefix, sizeof(prefix) - 1))
            continue;
        base = name + sizeof(prefix) - 1;
        v = strtol(base, &end, 10);
        if (end == base || *end != '_' || v < 1)
            return -1;
        if (n < cap) {
            out[n].version = (int)v;
            out[n].name = base;
            out[n].sql = (const char *)embed_files[k].data;
        }
        n++;
    }
    if (n <= cap)
        qsort(out, (size_t)n, sizeof(*out), by_version);
    return n;
}
