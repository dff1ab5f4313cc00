/*
 * testrepo.h: paths of files in the source tree and the build folder, found
 * from the test binary itself (build/test_unit or build-asan/test_unit), so
 * that the tests do not depend on the directory they are started from.
 */
#ifndef SWASHGAP_TESTREPO_H
#define SWASHGAP_TESTREPO_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* The folder of the running test binary, without a trailing slash. */
static inline int test_build_dir(char *buf, size_t n)
{
    ssize_t len = readlink("/proc/self/exe", buf, n - 1);
    char *slash;

    if (len <= 0)
        return -1;
    buf[len] = '\0';
    slash = strrchr(buf, '/');
    if (!slash)
        return -1;
    *slash = '\0';
    return 0;
}

/* rel (e.g. "api/examples/gap-piston.json") in the source tree, the parent
 * of the build folder. */
static inline int test_repo_path(char *buf, size_t n, const char *rel)
{
    char dir[4096], *slash;

    if (test_build_dir(dir, sizeof(dir)))
        return -1;
    slash = strrchr(dir, '/');
    if (!slash)
        return -1;
    *slash = '\0';
    return snprintf(buf, n, "%s/%s", dir, rel) < (int)n ? 0 : -1;
}

/* The whole file into a malloc'd, NUL-terminated buffer; NULL on error. */
static inline char *test_read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *buf = NULL;
    long size;

    if (!f)
        return NULL;
    if (fseek(f, 0, SEEK_END) == 0 && (size = ftell(f)) >= 0 &&
        fseek(f, 0, SEEK_SET) == 0) {
        buf = malloc((size_t)size + 1);
        if (buf && fread(buf, 1, (size_t)size, f) != (size_t)size) {
            free(buf);
            buf = NULL;
        }
        if (buf) {
            buf[size] = '\0';
            if (len)
                *len = (size_t)size;
        }
    }
    fclose(f);
    return buf;
}

#endif
