/*
 * store_matrices.c: influence matrices in the store (see store.h): put
 * once under their SHA-256, sized, read. The coefficients go in and out
 * through SQLite's incremental blob I/O in pieces of BLOB_PIECE bytes,
 * straight between the caller's buffer and the pages: neither the insert
 * nor the read makes a record-sized copy. Rows are immutable (triggers in
 * migrations/0004_influence_matrices.sql), so a blob handle opened on one
 * cannot see it change.
 */
#include <stdlib.h>
#include <string.h>

#include "store_int.h"

#define BLOB_PIECE (1 << 20)

/* Writes or reads len bytes of row seq's data through one blob handle. */
static int blob_io(struct store *s, struct conn *c, sqlite3_int64 seq,
                   void *data, size_t len, int write)
{
    sqlite3_blob *b = NULL;
    size_t off;
    int rc = sqlite3_blob_open(c->db, "main", "influence_matrices", "data", seq,
                               write, &b);

    for (off = 0; rc == SQLITE_OK && off < len; off += BLOB_PIECE) {
        int n = (int)(len - off < BLOB_PIECE ? len - off : BLOB_PIECE);

        rc = write ? sqlite3_blob_write(b, (char *)data + off, n, (int)off)
                   : sqlite3_blob_read(b, (char *)data + off, n, (int)off);
    }
    if (rc != SQLITE_OK)
        rc = store__fail(s, c, rc, "influence matrix data");
    sqlite3_blob_close(b);
    return rc == SQLITE_OK ? STORE_OK : rc;
}

int store_matrix_put(struct store *s, const struct store_matrix_new *n,
                     int *created)
{
    struct conn *c;
    sqlite3_stmt *st;
    sqlite3_int64 seq = 0;
    int rc;

    *created = 0;
    if (n->len > (size_t)0x7fffffff)
        return STORE_ECONSTRAINT; /* SQLite's blob offsets are ints */
    st = store__tx_stmt(s, S_MATRIX_INSERT, &c, &rc);
    if (!st)
        return rc;
    store__bind_text(st, 1, n->sha256);
    sqlite3_bind_int(st, 2, n->grid_kind);
    sqlite3_bind_int(st, 3, n->ni);
    sqlite3_bind_int(st, 4, n->nj);
    sqlite3_bind_int64(st, 5, (sqlite3_int64)n->len);
    store__bind_text(st, 6, n->owner);
    sqlite3_bind_int64(st, 7, n->now_ms);
    rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
        seq = sqlite3_column_int64(st, 0);
        rc = sqlite3_step(st);
    }
    rc = rc == SQLITE_DONE ? STORE_OK
                           : store__fail(s, c, rc, "influence matrix");
    sqlite3_reset(st);
    if (rc == STORE_OK && seq > 0) {
        rc = blob_io(s, c, seq, (void *)n->data, n->len, 1);
        *created = rc == STORE_OK;
    }
    rc = store__tx_end(s, c, rc);
    if (rc != STORE_OK)
        *created = 0;
    return rc;
}

/* Row seq and what is stored of matrix sha256 on connection c. */
static int find(struct store *s, struct conn *c, const char *sha256,
                sqlite3_int64 *seq, struct store_matrix_row *out)
{
    sqlite3_stmt *st = store__stmt(s, c, S_MATRIX_FIND);
    int rc;

    if (!st)
        return STORE_EIO;
    store__bind_text(st, 1, sha256);
    rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
        *seq = sqlite3_column_int64(st, 0);
        out->bytes = (size_t)sqlite3_column_int64(st, 1);
        out->grid_kind = sqlite3_column_int(st, 2);
        out->ni = sqlite3_column_int(st, 3);
        out->nj = sqlite3_column_int(st, 4);
        rc = STORE_OK;
    } else {
        rc = rc == SQLITE_DONE ? STORE_ENOTFOUND
                               : store__fail(s, c, rc, "influence matrix");
    }
    sqlite3_reset(st);
    return rc;
}

int store_matrix_find(struct store *s, const char *sha256,
                      struct store_matrix_row *out)
{
    struct conn *c = store__reader_get(s);
    sqlite3_int64 seq;
    int rc = find(s, c, sha256, &seq, out);

    store__reader_put(s, c);
    return rc;
}

int store_matrix_get(struct store *s, const char *sha256, void **data,
                     size_t *len)
{
    struct conn *c = store__reader_get(s);
    struct store_matrix_row row;
    sqlite3_int64 seq;
    int rc = find(s, c, sha256, &seq, &row);

    *data = NULL;
    *len = 0;
    if (rc == STORE_OK) {
        *len = row.bytes;
        *data = malloc(row.bytes ? row.bytes : 1);
        rc = *data ? blob_io(s, c, seq, *data, row.bytes, 0) : STORE_ENOMEM;
    }
    store__reader_put(s, c);
    if (rc != STORE_OK) {
        free(*data);
        *data = NULL;
        *len = 0;
    }
    return rc;
}
