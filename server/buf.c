/*
 * buf.c: capped growable buffer (see buf.h). Invariant: data, when not
 * NULL, holds len bytes and a NUL, within alloc <= cap + 1 bytes.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "buf.h"

void buf_init(struct buf *b, size_t cap)
{
    b->data = NULL;
    b->len = b->alloc = 0;
    b->cap = cap;
}

static int reserve(struct buf *b, size_t n)
{
    size_t need, na;
    char *d;

    if (n > b->cap || b->len > b->cap - n)
        return BUF_ETOOBIG;
    need = b->len + n + 1;
    if (need <= b->alloc)
        return BUF_OK;
    na = b->alloc ? b->alloc : 256;
    while (na < need)
        na *= 2;
    if (na > b->cap + 1)
        na = b->cap + 1;
    d = realloc(b->data, na);
    if (!d)
        return BUF_ENOMEM;
    b->data = d;
    b->alloc = na;
    return BUF_OK;
}

int buf_append(struct buf *b, const void *data, size_t n)
{
    int rc = reserve(b, n);

    if (rc != BUF_OK)
        return rc;
    if (n)
        memcpy(b->data + b->len, data, n);
    b->len += n;
    b->data[b->len] = '\0';
    return BUF_OK;
}

int buf_printf(struct buf *b, const char *fmt, ...)
{
    va_list ap;
    int n, rc;

    va_start(ap, fmt);
    n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (n < 0)
        return BUF_ENOMEM;
    rc = reserve(b, (size_t)n);
    if (rc != BUF_OK)
        return rc;
    va_start(ap, fmt);
    vsnprintf(b->data + b->len, (size_t)n + 1, fmt, ap);
    va_end(ap);
    b->len += (size_t)n;
    return BUF_OK;
}

char *buf_take(struct buf *b)
{
    char *d = b->data;

    if (!d)
        d = calloc(1, 1);
    b->data = NULL;
    b->len = b->alloc = 0;
    return d;
}

void buf_free(struct buf *b)
{
    free(b->data);
    b->data = NULL;
    b->len = b->alloc = 0;
}
