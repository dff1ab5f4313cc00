/*
 * store_studies.c: studies in the store (see store.h): a study and its
 * points inserted in one transaction, read back with the counts of its
 * points, listed, cancelled, and its points read in order for its
 * results.
 *
 * A study's version is its own row's plus the sum of its points'
 * versions: every change of a point bumps that point's version, so the
 * sum grows with every change of the study and serves as its ETag and
 * event id without a write to the study's row per change of a point.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "store_int.h"

static const char *const mode_names[] = {"grid", "list"};

/* Fills the columns of STUDY_COLS; axes_json malloc'd (NULL if out of
 * memory). */
static void read_study(sqlite3_stmt *st, struct study_record *r)
{
    char mode[8];

    memset(r, 0, sizeof(*r));
    store__col_text(st, 0, r->id, sizeof(r->id));
    r->seq = sqlite3_column_int64(st, 1);
    store__col_text(st, 2, r->name, sizeof(r->name));
    store__col_text(st, 3, r->owner, sizeof(r->owner));
    store__col_text(st, 4, mode, sizeof(mode));
    r->mode = strcmp(mode, "list") ? STUDY_GRID : STUDY_LIST;
    r->n_points = sqlite3_column_int(st, 5);
    store__col_text(st, 6, r->design_id, sizeof(r->design_id));
    r->design_revision = sqlite3_column_int(st, 7);
    r->axes_json = store__col_dup(st, 8);
    r->version = sqlite3_column_int64(st, 9);
    r->created_ms = sqlite3_column_int64(st, 10);
    r->cancelled_ms = sqlite3_column_int64(st, 11);
}

/* Adds the counts, versions and progress of r's points (on c). */
static int read_counts(struct store *s, struct conn *c, struct study_record *r)
{
    sqlite3_stmt *st = store__stmt(s, c, S_STUDY_COUNTS);
    enum job_state state;
    int64_t finished = 0, open = 0;
    char name[16];
    int rc;

    if (!st)
        return STORE_EIO;
    store__bind_text(st, 1, r->id);
    for (rc = sqlite3_step(st); rc == SQLITE_ROW; rc = sqlite3_step(st)) {
        store__col_text(st, 0, name, sizeof(name));
        if (job_json_state_parse(name, &state) != 0)
            continue;
        r->counts[state] = sqlite3_column_int64(st, 1);
        r->version += sqlite3_column_int64(st, 2);
        if (state == JOB_RUNNING)
            r->running_fraction = sqlite3_column_double(st, 3);
        if (!job_json_state_terminal(state))
            open += r->counts[state];
        if (sqlite3_column_int64(st, 4) > finished)
            finished = sqlite3_column_int64(st, 4);
    }
    sqlite3_reset(st);
    if (rc != SQLITE_DONE)
        return store__fail(s, c, rc, "study counts");
    r->finished_ms = open ? 0 : finished;
    return STORE_OK;
}

/* Reads study id on c: STORE_OK, STORE_ENOTFOUND or an error. */
static int study_read(struct store *s, struct conn *c, const char *id,
                      struct study_record *out, char **base_json)
{
    sqlite3_stmt *st =
        store__stmt(s, c, base_json ? S_STUDY_GET_BASE : S_STUDY_GET);
    int rc;

    memset(out, 0, sizeof(*out));
    if (!st)
        return STORE_EIO;
    store__bind_text(st, 1, id);
    rc = sqlite3_step(st);
    if (rc == SQLITE_DONE) {
        sqlite3_reset(st);
        return STORE_ENOTFOUND;
    }
    if (rc != SQLITE_ROW)
        return store__fail(s, c, rc, "study");
    read_study(st, out);
    rc = out->axes_json ? STORE_OK : STORE_ENOMEM;
    if (rc == STORE_OK && base_json) {
        *base_json = store__col_dup(st, STUDY_NCOLS);
        rc = *base_json ? STORE_OK : STORE_ENOMEM;
    }
    sqlite3_reset(st);
    if (rc == STORE_OK)
        rc = read_counts(s, c, out);
    if (rc != STORE_OK)
        study_json_records_free(out, 1);
    return rc;
}

int store_study_get(struct store *s, const char *id, struct study_record *out,
                    char **base_json)
{
    struct conn *c = store__reader_get(s);
    int rc;

    if (base_json)
        *base_json = NULL;
    rc = study_read(s, c, id, out, base_json);
    store__reader_put(s, c);
    if (rc != STORE_OK && base_json) {
        free(*base_json);
        *base_json = NULL;
    }
    return rc;
}

/* A replay of (owner, key) inside the writer's transaction: *id gets the
 * study it made (found), or STORE_EMISMATCH. */
static int find_replay(struct store *s, struct conn *c,
                       const struct store_study_new *n, char *id, size_t size,
                       int *found)
{
    sqlite3_stmt *st = store__stmt(s, c, S_STUDY_BY_KEY);
    int rc;

    *found = 0;
    if (!st)
        return STORE_EIO;
    store__bind_text(st, 1, n->owner);
    store__bind_text(st, 2, n->idem_key);
    rc = sqlite3_step(st);
    if (rc == SQLITE_DONE)
        rc = STORE_OK;
    else if (rc != SQLITE_ROW)
        rc = store__fail(s, c, rc, "idempotency key");
    else if (sqlite3_column_bytes(st, 1) != STORE_HASH_SIZE ||
             memcmp(sqlite3_column_blob(st, 1), n->body_hash, STORE_HASH_SIZE))
        rc = STORE_EMISMATCH;
    else {
        store__col_text(st, 0, id, size);
        *found = 1;
        rc = STORE_OK;
    }
    sqlite3_reset(st);
    return rc;
}

static int insert_study(struct store *s, struct conn *c,
                        const struct store_study_new *n)
{
    sqlite3_stmt *st = store__stmt(s, c, S_STUDY_INSERT);
    int rc;

    if (!st)
        return STORE_EIO;
    store__bind_text(st, 1, n->id);
    store__bind_text(st, 2, n->name);
    store__bind_text(st, 3, n->owner);
    store__bind_text(st, 4, mode_names[n->mode]);
    store__bind_text(st, 5, n->base_json);
    store__bind_text(st, 6, n->axes_json);
    sqlite3_bind_int(st, 7, n->n_points);
    store__bind_text(st, 8, n->design_id);
    if (n->design_id)
        sqlite3_bind_int(st, 9, n->design_revision);
    store__bind_text(st, 10, n->idem_key);
    if (n->idem_key)
        sqlite3_bind_blob(st, 11, n->body_hash, STORE_HASH_SIZE, SQLITE_STATIC);
    sqlite3_bind_int64(st, 12, n->now_ms);
    rc = store__step_done(s, c, st, "study");
    sqlite3_reset(st);
    return rc;
}

static int insert_points(struct store *s, struct conn *c,
                         const struct store_study_new *n)
{
    sqlite3_stmt *st = store__stmt(s, c, S_STUDY_JOB_INSERT);
    int rc = STORE_OK, k;

    if (!st)
        return STORE_EIO;
    for (k = 0; k < n->n_points && rc == STORE_OK; k++) {
        store__bind_text(st, 1, n->job_ids[k]);
        store__bind_text(st, 2, n->cases[k]);
        store__bind_text(st, 3, n->design_id);
        if (n->design_id)
            sqlite3_bind_int(st, 4, n->design_revision);
        else
            sqlite3_bind_null(st, 4);
        store__bind_text(st, 5, n->owner);
        sqlite3_bind_int(st, 6, n->max_attempts);
        sqlite3_bind_int64(st, 7, n->now_ms);
        store__bind_text(st, 8, n->id);
        sqlite3_bind_int(st, 9, k);
        rc = store__step_done(s, c, st, "study point");
        sqlite3_reset(st);
    }
    return rc;
}

int store_study_insert(struct store *s, const struct store_study_new *n,
                       struct study_record *out, int *replayed)
{
    char id[JOB_ID_SIZE];
    int rc;
    struct conn *c = store__tx_begin(s, &rc);

    *replayed = 0;
    memset(out, 0, sizeof(*out));
    if (!c)
        return rc;
    snprintf(id, sizeof(id), "%s", n->id);
    if (n->idem_key)
        rc = find_replay(s, c, n, id, sizeof(id), replayed);
    if (rc == STORE_OK && !*replayed)
        rc = insert_study(s, c, n);
    if (rc == STORE_OK && !*replayed)
        rc = insert_points(s, c, n);
    if (rc == STORE_OK)
        rc = study_read(s, c, id, out, NULL);
    return store__tx_end(s, c, rc);
}

int store_study_list(struct store *s, const struct store_study_filter *f,
                     struct study_record *out, int *n)
{
    struct conn *c = store__reader_get(s);
    sqlite3_stmt *st = store__stmt(s, c, S_STUDY_LIST);
    int rc = STORE_EIO, k;

    *n = 0;
    if (!st)
        goto out;
    sqlite3_bind_int64(st, 1, f->before_seq > 0 ? f->before_seq : INT64_MAX);
    store__bind_text(st, 2, f->owner);
    store__bind_text(st, 3, f->design_id);
    sqlite3_bind_int(st, 4, f->limit);
    for (rc = sqlite3_step(st); rc == SQLITE_ROW && *n < f->limit;
         rc = sqlite3_step(st))
        read_study(st, &out[(*n)++]);
    rc = rc == SQLITE_DONE || rc == SQLITE_ROW
             ? STORE_OK
             : store__fail(s, c, rc, "study list");
    sqlite3_reset(st);
    for (k = 0; rc == STORE_OK && k < *n; k++)
        rc = out[k].axes_json ? read_counts(s, c, &out[k]) : STORE_ENOMEM;
out:
    store__reader_put(s, c);
    if (rc != STORE_OK) {
        study_json_records_free(out, (size_t)*n);
        *n = 0;
    }
    return rc;
}

int store_study_cancel(struct store *s, const char *id, int64_t now_ms,
                       struct study_record *out, int *cancelled,
                       int *cancelling)
{
    sqlite3_stmt *st;
    char state[16];
    int rc, step;
    struct conn *c = store__tx_begin(s, &rc);

    *cancelled = *cancelling = 0;
    memset(out, 0, sizeof(*out));
    if (!c)
        return rc;
    rc = study_read(s, c, id, out, NULL);
    if (rc == STORE_OK && !out->cancelled_ms &&
        job_json_state_terminal(study_json_state(out)))
        rc = STORE_ECONFLICT; /* out shows why */
    if (rc != STORE_OK)
        return store__tx_end(s, c, rc);
    study_json_records_free(out, 1);
    st = store__stmt(s, c, S_STUDY_CANCEL_JOBS);
    if (!st)
        return store__tx_end(s, c, STORE_EIO);
    store__bind_text(st, 1, id);
    sqlite3_bind_int64(st, 2, now_ms);
    for (step = sqlite3_step(st); step == SQLITE_ROW; step = sqlite3_step(st)) {
        store__col_text(st, 0, state, sizeof(state));
        if (!strcmp(state, "cancelled"))
            (*cancelled)++;
        else
            (*cancelling)++;
    }
    sqlite3_reset(st);
    rc = step == SQLITE_DONE ? STORE_OK
                             : store__fail(s, c, step, "cancel study");
    st = rc == STORE_OK ? store__stmt(s, c, S_STUDY_MARK_CANCELLED) : NULL;
    if (rc == STORE_OK && !st)
        rc = STORE_EIO;
    if (st) {
        store__bind_text(st, 1, id);
        sqlite3_bind_int64(st, 2, now_ms);
        rc = store__step_done(s, c, st, "cancel study");
        sqlite3_reset(st);
    }
    if (rc == STORE_OK)
        rc = study_read(s, c, id, out, NULL);
    return store__tx_end(s, c, rc);
}

int store_study_points(struct store *s, const char *id, store_point_fn fn,
                       void *ctx)
{
    struct conn *c = store__reader_get(s);
    sqlite3_stmt *st = store__stmt(s, c, S_STUDY_POINTS);
    struct study_point_row r;
    int rc = STORE_EIO, step = SQLITE_DONE;

    if (!st)
        goto out;
    store__bind_text(st, 1, id);
    rc = STORE_OK;
    for (step = sqlite3_step(st); step == SQLITE_ROW; step = sqlite3_step(st)) {
        const char *state = (const char *)sqlite3_column_text(st, 2);

        memset(&r, 0, sizeof(r));
        r.point = sqlite3_column_int(st, 0);
        r.job_id = (const char *)sqlite3_column_text(st, 1);
        if (!state || job_json_state_parse(state, &r.state) != 0)
            r.state = JOB_FAILED;
        r.error_code = (const char *)sqlite3_column_text(st, 3);
        r.error_message = (const char *)sqlite3_column_text(st, 4);
        r.summary_json = (const char *)sqlite3_column_text(st, 5);
        if (!r.job_id || !r.error_code || !r.error_message) {
            rc = STORE_ENOMEM;
            break;
        }
        if (fn(ctx, &r))
            break;
    }
    if (rc == STORE_OK && step != SQLITE_DONE && step != SQLITE_ROW)
        rc = store__fail(s, c, step, "study points");
out:
    store__reader_put(s, c);
    return rc;
}
