/*
 * store_designs.c: designs in the store (see store.h): a design and its
 * immutable revisions, created, read, updated against the revision the
 * writer saw, deleted and listed.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "store_int.h"

/* ---- designs -------------------------------------------------------------
 */

static void read_design(sqlite3_stmt *st, struct design_record *d)
{
    memset(d, 0, sizeof(*d));
    store__col_text(st, 0, d->id, sizeof(d->id));
    d->seq = sqlite3_column_int64(st, 1);
    d->revision = sqlite3_column_int(st, 2);
    d->latest_revision = sqlite3_column_int(st, 3);
    store__col_text(st, 4, d->name, sizeof(d->name));
    store__col_text(st, 5, d->description, sizeof(d->description));
    d->created_ms = sqlite3_column_int64(st, 6);
    d->updated_ms = sqlite3_column_int64(st, 7);
    store__col_text(st, 8, d->owner, sizeof(d->owner));
}

static int insert_revision(struct store *s, struct conn *c, const char *id,
                           int revision, const struct design_input *in,
                           int64_t now_ms)
{
    sqlite3_stmt *st = store__stmt(s, c, S_REVISION_INSERT);
    int rc;

    if (!st)
        return STORE_EIO;
    store__bind_text(st, 1, id);
    sqlite3_bind_int(st, 2, revision);
    store__bind_text(st, 3, in->name);
    store__bind_text(st, 4, in->description);
    store__bind_text(st, 5, in->machine_json);
    sqlite3_bind_int64(st, 6, now_ms);
    rc = store__step_done(s, c, st, "design revision");
    sqlite3_reset(st);
    return rc;
}

/* Reads revision of design id on connection c. */
static int design_read(struct store *s, struct conn *c, const char *id,
                       int revision, struct design_record *out,
                       char **machine_json)
{
    sqlite3_stmt *st = store__stmt(s, c, S_DESIGN_GET);
    int rc;

    if (!st)
        return STORE_EIO;
    store__bind_text(st, 1, id);
    sqlite3_bind_int(st, 2, revision);
    rc = sqlite3_step(st);
    if (rc == SQLITE_DONE)
        rc = STORE_ENOTFOUND;
    else if (rc != SQLITE_ROW)
        rc = store__fail(s, c, rc, "design");
    else
        rc = STORE_OK;
    if (rc == STORE_OK) {
        read_design(st, out);
        if (machine_json) {
            *machine_json = store__col_dup(st, DESIGN_NCOLS);
            if (!*machine_json)
                rc = STORE_ENOMEM;
        }
    }
    sqlite3_reset(st);
    return rc;
}

int store_design_create(struct store *s, const char *id,
                        const struct design_input *in, int64_t now_ms,
                        struct design_record *out)
{
    int rc;
    struct conn *c;
    sqlite3_stmt *st = store__tx_stmt(s, S_DESIGN_INSERT, &c, &rc);

    if (!st)
        return rc;
    store__bind_text(st, 1, id);
    sqlite3_bind_int64(st, 2, now_ms);
    store__bind_text(st, 3, in->owner);
    rc = store__step_done(s, c, st, "design");
    sqlite3_reset(st);
    if (rc == STORE_OK)
        rc = insert_revision(s, c, id, 1, in, now_ms);
    if (rc == STORE_OK)
        rc = design_read(s, c, id, 1, out, NULL);
    return store__tx_end(s, c, rc);
}

int store_design_get(struct store *s, const char *id, int revision,
                     struct design_record *out, char **machine_json)
{
    struct conn *c = store__reader_get(s);
    int rc;

    if (machine_json)
        *machine_json = NULL;
    rc = design_read(s, c, id, revision, out, machine_json);
    store__reader_put(s, c);
    return rc;
}

/* The latest revision of a live design id: STORE_OK, STORE_ENOTFOUND, or
 * STORE_ECONFLICT if expected is not 0 and not the latest. */
static int design_check(struct store *s, struct conn *c, const char *id,
                        int expected, int *latest)
{
    sqlite3_stmt *st = store__stmt(s, c, S_DESIGN_LATEST);
    int rc;

    if (!st)
        return STORE_EIO;
    store__bind_text(st, 1, id);
    rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
        *latest = sqlite3_column_int(st, 0);
        rc = expected && expected != *latest ? STORE_ECONFLICT : STORE_OK;
    } else {
        rc = rc == SQLITE_DONE ? STORE_ENOTFOUND
                               : store__fail(s, c, rc, "design");
    }
    sqlite3_reset(st);
    return rc;
}

static int design_write(struct store *s, struct conn *c, enum stmt_id id_st,
                        const char *id, int64_t now_ms)
{
    sqlite3_stmt *st = store__stmt(s, c, id_st);
    int rc;

    if (!st)
        return STORE_EIO;
    store__bind_text(st, 1, id);
    sqlite3_bind_int64(st, 2, now_ms);
    rc = store__step_done(s, c, st, "design");
    sqlite3_reset(st);
    return rc;
}

int store_design_update(struct store *s, const char *id, int expected,
                        const struct design_input *in, int64_t now_ms,
                        struct design_record *out)
{
    int rc, latest = 0;
    struct conn *c = store__tx_begin(s, &rc);

    if (!c)
        return rc;
    rc = design_check(s, c, id, expected, &latest);
    if (rc == STORE_OK)
        rc = design_write(s, c, S_DESIGN_BUMP, id, now_ms);
    if (rc == STORE_OK)
        rc = insert_revision(s, c, id, latest + 1, in, now_ms);
    if (rc == STORE_OK)
        rc = design_read(s, c, id, latest + 1, out, NULL);
    return store__tx_end(s, c, rc);
}

int store_design_delete(struct store *s, const char *id, int expected,
                        int64_t now_ms)
{
    int rc, latest = 0;
    struct conn *c = store__tx_begin(s, &rc);

    if (!c)
        return rc;
    rc = design_check(s, c, id, expected, &latest);
    if (rc == STORE_OK)
        rc = design_write(s, c, S_DESIGN_DELETE, id, now_ms);
    return store__tx_end(s, c, rc);
}

int store_design_list(struct store *s, int64_t before_seq, int limit,
                      struct design_record *out, int *n)
{
    return store_design_list_owner(s, NULL, before_seq, limit, out, n);
}

int store_design_list_owner(struct store *s, const char *owner,
                            int64_t before_seq, int limit,
                            struct design_record *out, int *n)
{
    struct conn *c = store__reader_get(s);
    sqlite3_stmt *st = store__stmt(s, c, S_DESIGN_LIST);
    int rc = STORE_EIO;

    *n = 0;
    if (!st)
        goto out;
    sqlite3_bind_int64(st, 1, before_seq > 0 ? before_seq : INT64_MAX);
    sqlite3_bind_int(st, 2, limit);
    store__bind_text(st, 3, owner);
    for (rc = sqlite3_step(st); rc == SQLITE_ROW && *n < limit;
         rc = sqlite3_step(st))
        read_design(st, &out[(*n)++]);
    rc = rc == SQLITE_DONE || rc == SQLITE_ROW
             ? STORE_OK
             : store__fail(s, c, rc, "designs");
out:
    store__reader_put(s, c);
    return rc;
}
