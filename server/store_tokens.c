/*
 * store_tokens.c: bearer tokens in the store (see store.h): their hashes,
 * roles and revocation; auth.c decides what they allow.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "store_int.h"

/* ---- tokens --------------------------------------------------------------
 */

static void read_token(sqlite3_stmt *st, struct store_token *t, int with_hash)
{
    memset(t, 0, sizeof(*t));
    store__col_text(st, 0, t->id, sizeof(t->id));
    store__col_text(st, 1, t->role, sizeof(t->role));
    store__col_text(st, 2, t->name, sizeof(t->name));
    if (with_hash && sqlite3_column_bytes(st, 3) == STORE_HASH_SIZE)
        memcpy(t->hash, sqlite3_column_blob(st, 3), STORE_HASH_SIZE);
    t->created_ms = sqlite3_column_int64(st, 4);
    t->revoked_ms = sqlite3_column_int64(st, 5);
    t->expires_ms = sqlite3_column_int64(st, 6);
}

int store_token_insert(struct store *s, const struct store_token *t)
{
    int rc;
    struct conn *c;
    sqlite3_stmt *st = store__tx_stmt(s, S_TOKEN_INSERT, &c, &rc);

    if (!st)
        return rc;
    store__bind_text(st, 1, t->id);
    sqlite3_bind_blob(st, 2, t->hash, STORE_HASH_SIZE, SQLITE_STATIC);
    store__bind_text(st, 3, t->role);
    store__bind_text(st, 4, t->name);
    sqlite3_bind_int64(st, 5, t->created_ms);
    if (t->expires_ms > 0)
        sqlite3_bind_int64(st, 6, t->expires_ms);
    rc = store__step_done(s, c, st, "token");
    return store__tx_end(s, c, rc);
}

int store_token_get(struct store *s, const char *id, struct store_token *t)
{
    struct conn *c = store__reader_get(s);
    sqlite3_stmt *st = store__stmt(s, c, S_TOKEN_GET);
    int rc = STORE_EIO;

    if (!st)
        goto out;
    store__bind_text(st, 1, id);
    rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
        read_token(st, t, 1);
        rc = STORE_OK;
    } else {
        rc = rc == SQLITE_DONE ? STORE_ENOTFOUND
                               : store__fail(s, c, rc, "token");
    }
out:
    store__reader_put(s, c);
    return rc;
}

int store_token_list(struct store *s, struct store_token *out, int cap, int *n)
{
    struct conn *c = store__reader_get(s);
    sqlite3_stmt *st = store__stmt(s, c, S_TOKEN_LIST);
    int rc = STORE_EIO;

    *n = 0;
    if (!st)
        goto out;
    for (rc = sqlite3_step(st); rc == SQLITE_ROW && *n < cap;
         rc = sqlite3_step(st))
        read_token(st, &out[(*n)++], 0);
    rc = rc == SQLITE_DONE || rc == SQLITE_ROW
             ? STORE_OK
             : store__fail(s, c, rc, "tokens");
out:
    store__reader_put(s, c);
    return rc;
}

int store_token_revoke(struct store *s, const char *id, int64_t now_ms)
{
    int rc;
    struct conn *c;
    sqlite3_stmt *st = store__tx_stmt(s, S_TOKEN_REVOKE, &c, &rc);

    if (!st)
        return rc;
    store__bind_text(st, 1, id);
    sqlite3_bind_int64(st, 2, now_ms);
    rc = store__step_done(s, c, st, "token revoke");
    if (rc == STORE_OK && sqlite3_changes(c->db) == 0)
        rc = STORE_ENOTFOUND;
    return store__tx_end(s, c, rc);
}
