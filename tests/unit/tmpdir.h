/*
 * tmpdir.h: a fresh directory per test under $TMPDIR (or /tmp), removed
 * with everything in it at the end; tests that need files (databases,
 * logs) put them there so that no two tests, or runs, share one.
 */
#ifndef SWASHGAP_TEST_TMPDIR_H
#define SWASHGAP_TEST_TMPDIR_H

#include <stddef.h>

struct tmpdir {
    char path[512];
};

/* Creates the directory; fails the test if it cannot. */
void tmpdir_make(struct tmpdir *t);

/* Writes "<dir>/<name>" into buf. */
void tmpdir_path(const struct tmpdir *t, const char *name, char *buf,
                 size_t size);

/* Removes the directory and the files in it (one level, as tests make). */
void tmpdir_remove(struct tmpdir *t);

#endif
