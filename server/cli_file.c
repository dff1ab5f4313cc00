/*
 * cli_file.c: the one-shot commands' files (see cli_file.h).
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_file.h"
#include "commands.h"

int cli_read_file(const char *path, size_t max, const char *what, char **buf,
                  size_t *len)
{
    FILE *f = strcmp(path, "-") ? fopen(path, "rb") : stdin;
    size_t cap = 64u << 10, n = 0;
    char *b = NULL, *grown;
    int rc = 1;

    *buf = NULL;
    if (!f) {
        fprintf(stderr, "%s: %s\n", path, strerror(errno));
        return EXIT_USAGE;
    }
    for (;;) {
        size_t got;

        if (n == cap || !b) {
            if (b)
                cap *= 2;
            grown = realloc(b, cap + 1);
            if (!grown) {
                fprintf(stderr, "%s: out of memory\n", path);
                goto out;
            }
            b = grown;
        }
        got = fread(b + n, 1, cap - n, f);
        n += got;
        if (n > max) {
            if (max % ((size_t)1 << 20) == 0)
                fprintf(stderr, "%s: larger than %zu MiB: not %s\n", path,
                        max >> 20, what);
            else
                fprintf(stderr, "%s: larger than %zu bytes: not %s\n", path,
                        max, what);
            rc = EXIT_USAGE;
            goto out;
        }
        if (got == 0)
            break;
    }
    if (ferror(f)) {
        fprintf(stderr, "%s: read error\n", path);
        goto out;
    }
    b[n] = '\0';
    *buf = b;
    *len = n;
    b = NULL;
    rc = 0;
out:
    free(b);
    if (f != stdin)
        fclose(f);
    return rc;
}

void cli_print_errors(const char *path, const struct api_errors *e)
{
    int k;

    if (e->syntax) {
        fprintf(stderr, "%s:%d:%d: not JSON: %s (byte %zu)\n", path, e->line,
                e->column, e->detail, e->offset);
        return;
    }
    for (k = 0; k < e->n; k++) {
        if (e->e[k].pointer[0])
            fprintf(stderr, "%s: %s: %s\n", path, e->e[k].pointer,
                    e->e[k].detail);
        else
            fprintf(stderr, "%s: %s\n", path, e->e[k].detail);
    }
    if (e->truncated)
        fprintf(stderr, "%s: more errors not shown (the first %d are)\n", path,
                API_MAX_FIELD_ERRORS);
}

int cli_write_file(const char *path, const void *data, size_t len, int newline)
{
    size_t n = strlen(path) + 5;
    char *tmp = malloc(n);
    FILE *f = NULL;
    int rc = 1;

    if (!tmp) {
        fprintf(stderr, "%s: out of memory\n", path);
        return 1;
    }
    snprintf(tmp, n, "%s.tmp", path);
    f = fopen(tmp, "wb");
    if (!f) {
        fprintf(stderr, "%s: %s\n", tmp, strerror(errno));
        goto out;
    }
    if (fwrite(data, 1, len, f) != len || (newline && fputc('\n', f) == EOF)) {
        fprintf(stderr, "%s: write error\n", tmp);
        fclose(f);
        remove(tmp);
        goto out;
    }
    if (fclose(f) || rename(tmp, path)) {
        fprintf(stderr, "%s: %s\n", path, strerror(errno));
        remove(tmp);
        goto out;
    }
    rc = 0;
out:
    free(tmp);
    return rc;
}
