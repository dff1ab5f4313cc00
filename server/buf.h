/*
 * buf.h: a growable byte buffer with a hard cap, for request bodies and
 * generated text. The contents are always NUL-terminated (the NUL is not
 * counted in len), so text can be handed on as a C string. Not
 * thread-safe: one owner at a time.
 */
#ifndef SWASHGAP_BUF_H
#define SWASHGAP_BUF_H

#include <stddef.h>

#define BUF_OK      0
#define BUF_ETOOBIG (-1) /* the cap would be exceeded: nothing appended */
#define BUF_ENOMEM  (-2)

struct buf {
    char *data; /* NULL until the first append */
    size_t len;
    size_t alloc;
    size_t cap; /* most bytes it may hold */
};

/* An empty buffer that may grow to cap bytes. */
void buf_init(struct buf *b, size_t cap);

/* Appends n bytes; BUF_OK, BUF_ETOOBIG or BUF_ENOMEM. */
int buf_append(struct buf *b, const void *data, size_t n);

/* Appends formatted text; same returns. */
int buf_printf(struct buf *b, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* Hands the contents (malloc'd, NUL-terminated; "" if empty) to the
 * caller and leaves b empty; NULL if out of memory. */
char *buf_take(struct buf *b);

/* Frees the contents; b may be used again after buf_init(). */
void buf_free(struct buf *b);

#endif
