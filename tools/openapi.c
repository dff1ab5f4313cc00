/*
 * openapi.c: `build/openapi FILE` regenerates the parts of the OpenAPI
 * document that come from the code's tables (api/openapi_gen.h) and
 * rewrites FILE through FILE.tmp and a rename; `--check FILE` only says
 * whether FILE is current (exit 0) or stale (exit 1). `make openapi`
 * runs it on api/openapi.json; a unit test fails while it is stale.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/case.h"
#include "api/openapi_gen.h"

/* The whole file (malloc'd, NUL-terminated) and its length, or NULL. */
static char *read_all(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *buf = NULL, *grown;
    size_t cap = 0, n = 0, got;

    if (!f)
        return NULL;
    do {
        if (n + 1 >= cap) {
            cap = cap ? 2 * cap : 1 << 16;
            grown = realloc(buf, cap);
            if (!grown) {
                free(buf);
                fclose(f);
                return NULL;
            }
            buf = grown;
        }
        got = fread(buf + n, 1, cap - n - 1, f);
        n += got;
    } while (got > 0);
    if (ferror(f)) {
        free(buf);
        buf = NULL;
    } else {
        buf[n] = '\0';
        *len = n;
    }
    fclose(f);
    return buf;
}

int main(int argc, char **argv)
{
    int check = argc == 3 && !strcmp(argv[1], "--check");
    const char *path = argv[argc - 1];
    char tmp[4096], *text, *out = NULL;
    size_t len;
    FILE *f;
    int rc;

    if (argc != 2 && !check) {
        fprintf(stderr, "usage: openapi [--check] FILE\n");
        return 2;
    }
    text = read_all(path, &len);
    if (!text) {
        fprintf(stderr, "openapi: cannot read %s\n", path);
        return 2;
    }
    rc = openapi_gen_update(text, len, &out);
    if (rc != API_OK) {
        fprintf(stderr, "openapi: %s: %s\n", path,
                rc == API_EINVALID ? "not an OpenAPI document"
                                   : "out of memory");
        free(text);
        return 2;
    }
    rc = strcmp(text, out) != 0;
    free(text);
    if (check || !rc) {
        if (rc)
            fprintf(stderr, "openapi: %s is stale: run make openapi\n", path);
        free(out);
        return rc;
    }
    snprintf(tmp, sizeof(tmp), "%s.tmp", path);
    f = fopen(tmp, "wb");
    if (!f || fputs(out, f) == EOF || fclose(f) || rename(tmp, path)) {
        fprintf(stderr, "openapi: cannot write %s\n", path);
        free(out);
        return 2;
    }
    printf("openapi: %s regenerated\n", path);
    free(out);
    return 0;
}
