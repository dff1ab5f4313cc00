/*
 * tmpdir.c: per-test directories (see tmpdir.h).
 */
#include <check.h>
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "tmpdir.h"

void tmpdir_make(struct tmpdir *t)
{
    const char *base = getenv("TMPDIR");

    snprintf(t->path, sizeof(t->path), "%s/swashgap-svc-XXXXXX",
             base && *base ? base : "/tmp");
    ck_assert_msg(mkdtemp(t->path) != NULL, "mkdtemp %s", t->path);
}

void tmpdir_path(const struct tmpdir *t, const char *name, char *buf,
                 size_t size)
{
    snprintf(buf, size, "%s/%s", t->path, name);
}

void tmpdir_remove(struct tmpdir *t)
{
    DIR *d = opendir(t->path);
    struct dirent *e;
    char p[1024];

    if (!d)
        return;
    for (e = readdir(d); e; e = readdir(d)) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
            continue;
        snprintf(p, sizeof(p), "%s/%s", t->path, e->d_name);
        unlink(p);
    }
    closedir(d);
    rmdir(t->path);
}
