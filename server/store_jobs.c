/*
 * store_jobs.c: jobs in the store (see store.h): submission with its
 * idempotency key, listing, claims and leases, heartbeats, the end of a
 * job with its result, series and fields, cancel, expiry and hand-back;
 * and reading results back.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/floats.h"
#include "store_int.h"

static void read_job(sqlite3_stmt *st, struct job_record *j)
{
    char state[16];

    memset(j, 0, sizeof(*j));
    store__col_text(st, 0, j->id, sizeof(j->id));
    j->seq = sqlite3_column_int64(st, 1);
    store__col_text(st, 2, state, sizeof(state));
    if (job_json_state_parse(state, &j->state) != 0)
        j->state = JOB_FAILED; /* the CHECK constraint makes this moot */
    j->version = sqlite3_column_int64(st, 3);
    store__col_text(st, 4, j->name, sizeof(j->name));
    store__col_text(st, 5, j->analysis, sizeof(j->analysis));
    store__col_text(st, 6, j->design_id, sizeof(j->design_id));
    j->design_revision = sqlite3_column_int(st, 7);
    j->attempt = sqlite3_column_int(st, 8);
    j->max_attempts = sqlite3_column_int(st, 9);
    store__col_text(st, 10, j->worker, sizeof(j->worker));
    store__col_text(st, 11, j->lease, sizeof(j->lease));
    j->lease_until_ms = sqlite3_column_int64(st, 12);
    j->progress.fraction = sqlite3_column_double(st, 13);
    store__col_text(st, 14, j->progress.stage, sizeof(j->progress.stage));
    j->progress.revolution = sqlite3_column_int(st, 15);
    j->progress.shaft_angle_deg = sqlite3_column_type(st, 16) == SQLITE_NULL
                                      ? NAN
                                      : sqlite3_column_double(st, 16);
    j->progress.updated_ms = sqlite3_column_int64(st, 17);
    j->created_ms = sqlite3_column_int64(st, 18);
    j->started_ms = sqlite3_column_int64(st, 19);
    j->finished_ms = sqlite3_column_int64(st, 20);
    store__col_text(st, 21, j->error_code, sizeof(j->error_code));
    store__col_text(st, 22, j->error_message, sizeof(j->error_message));
    j->kept = sqlite3_column_int(st, 23);
    store__col_text(st, 24, j->owner, sizeof(j->owner));
    store__col_text(st, 25, j->study_id, sizeof(j->study_id));
    j->study_point = sqlite3_column_int(st, 26);
}

/* Steps a statement that returns at most one job: STORE_OK with out
 * filled (and *extra, the text column after the job's, if wanted),
 * STORE_ENOTFOUND, or an error. */
static int step_job(struct store *s, struct conn *c, sqlite3_stmt *st,
                    struct job_record *out, char **extra)
{
    int rc = sqlite3_step(st);

    if (rc == SQLITE_DONE)
        return STORE_ENOTFOUND;
    if (rc != SQLITE_ROW)
        return store__fail(s, c, rc, sqlite3_sql(st));
    read_job(st, out);
    if (extra) {
        *extra = store__col_dup(st, JOB_NCOLS);
        if (!*extra)
            return STORE_ENOMEM;
    }
    return STORE_OK;
}

/* ---- jobs ----------------------------------------------------------------
 */

/* A replay of (owner, key): STORE_OK with *found 1 and out filled if the
 * body hash matches, STORE_EMISMATCH if it does not, STORE_OK with *found
 * 0 if the key is new. */
static int find_replay(struct store *s, struct conn *c,
                       const struct store_job_new *n, struct job_record *out,
                       int *found)
{
    sqlite3_stmt *st = store__stmt(s, c, S_JOB_BY_KEY);
    char id[JOB_ID_SIZE];
    int rc;

    *found = 0;
    if (!st)
        return STORE_EIO;
    store__bind_text(st, 1, n->owner);
    store__bind_text(st, 2, n->idem_key);
    rc = sqlite3_step(st);
    if (rc == SQLITE_DONE)
        return STORE_OK;
    if (rc != SQLITE_ROW)
        return store__fail(s, c, rc, "idempotency key");
    if (sqlite3_column_bytes(st, 1) != STORE_HASH_SIZE ||
        memcmp(sqlite3_column_blob(st, 1), n->body_hash, STORE_HASH_SIZE))
        return STORE_EMISMATCH;
    store__col_text(st, 0, id, sizeof(id));
    sqlite3_reset(st);
    st = store__stmt(s, c, S_JOB_GET);
    if (!st)
        return STORE_EIO;
    store__bind_text(st, 1, id);
    *found = 1;
    return step_job(s, c, st, out, NULL);
}

/* The insertion of n inside the writer's open transaction. */
static int insert_one(struct store *s, struct conn *c,
                      const struct store_job_new *n, struct job_record *out,
                      int *replayed)
{
    sqlite3_stmt *st;
    int rc;

    *replayed = 0;
    if (n->idem_key) {
        rc = find_replay(s, c, n, out, replayed);
        if (rc != STORE_OK || *replayed)
            return rc;
    }
    st = store__stmt(s, c, S_JOB_INSERT);
    if (!st)
        return STORE_EIO;
    store__bind_text(st, 1, n->id);
    store__bind_text(st, 2, n->name ? n->name : "");
    store__bind_text(st, 3, n->analysis ? n->analysis : "");
    store__bind_text(st, 4, n->case_json);
    store__bind_text(st, 5, n->design_id);
    if (n->design_id)
        sqlite3_bind_int(st, 6, n->design_revision);
    store__bind_text(st, 7, n->owner);
    store__bind_text(st, 8, n->idem_key);
    if (n->idem_key)
        sqlite3_bind_blob(st, 9, n->body_hash, STORE_HASH_SIZE, SQLITE_STATIC);
    sqlite3_bind_int(st, 10, n->max_attempts);
    sqlite3_bind_int64(st, 11, n->now_ms);
    rc = step_job(s, c, st, out, NULL);
    return rc == STORE_ENOTFOUND ? STORE_EIO : rc; /* RETURNING yields it */
}

/* Runs a statement without results (a savepoint's) and resets it. */
static int run_one(struct store *s, struct conn *c, enum stmt_id id)
{
    sqlite3_stmt *st = store__stmt(s, c, id);
    int rc;

    if (!st)
        return STORE_EIO;
    rc = store__step_done(s, c, st, "savepoint");
    sqlite3_reset(st);
    return rc;
}

/* Resets what insert_one() used, for the next one in the same
 * transaction. */
static void reset_insert(struct conn *c)
{
    static const enum stmt_id used[] = {S_JOB_BY_KEY, S_JOB_GET, S_JOB_INSERT};
    size_t k;

    for (k = 0; k < sizeof(used) / sizeof(used[0]); k++) {
        if (c->st[used[k]]) {
            sqlite3_reset(c->st[used[k]]);
            sqlite3_clear_bindings(c->st[used[k]]);
        }
    }
}

/* Writes a batch of waiting insertions in one transaction, each in its
 * savepoint; sets every one's rc. */
static void write_batch(struct store *s, struct store__pending *batch)
{
    struct store__pending *p;
    int rc, any = 0;
    struct conn *c = store__tx_begin(s, &rc);

    for (p = batch; p; p = p->next) {
        if (!c) {
            p->rc = rc;
            continue;
        }
        p->rc = run_one(s, c, S_SAVEPOINT);
        if (p->rc == STORE_OK)
            p->rc = insert_one(s, c, p->n, p->out, p->replayed);
        reset_insert(c);
        if (p->rc != STORE_OK)
            run_one(s, c, S_ROLLBACK_TO);
        run_one(s, c, S_RELEASE);
        any |= p->rc == STORE_OK;
    }
    if (!c)
        return;
    rc = store__tx_end(s, c, any ? STORE_OK : STORE_ECONFLICT);
    for (p = batch; p && any; p = p->next)
        if (p->rc == STORE_OK && rc != STORE_OK)
            p->rc = rc; /* the commit failed: none of it happened */
}

/* Group commit: the first caller to find no transaction running becomes
 * the leader and writes what has queued up, batch after batch, until
 * nothing waits; the others sleep until their insertion is done. */
static int group_insert(struct store *s, const struct store_job_new *n,
                        struct job_record *out, int *replayed)
{
    struct store__pending me = {n, out, replayed, STORE_OK, 0, NULL};
    struct store__pending **tail, *batch;

    pthread_mutex_lock(&s->gmu);
    for (tail = &s->pending; *tail; tail = &(*tail)->next)
        ;
    *tail = &me;
    while (!me.done && s->leader)
        pthread_cond_wait(&s->gcv, &s->gmu);
    if (!me.done) {
        s->leader = 1;
        while (s->pending) {
            batch = s->pending;
            s->pending = NULL;
            pthread_mutex_unlock(&s->gmu);
            write_batch(s, batch);
            pthread_mutex_lock(&s->gmu);
            for (; batch; batch = batch->next)
                batch->done = 1;
            pthread_cond_broadcast(&s->gcv);
        }
        s->leader = 0;
        pthread_cond_broadcast(&s->gcv);
    }
    pthread_mutex_unlock(&s->gmu);
    return me.rc;
}

int store_job_insert(struct store *s, const struct store_job_new *n,
                     struct job_record *out, int *replayed)
{
    int rc;
    struct conn *c;

    *replayed = 0;
    if (s->group_commit)
        return group_insert(s, n, out, replayed);
    c = store__tx_begin(s, &rc);
    if (!c)
        return rc;
    rc = insert_one(s, c, n, out, replayed);
    return store__tx_end(s, c, rc);
}

int store_job_get(struct store *s, const char *id, struct job_record *out,
                  char **case_json)
{
    struct conn *c = store__reader_get(s);
    sqlite3_stmt *st =
        store__stmt(s, c, case_json ? S_JOB_GET_CASE : S_JOB_GET);
    int rc = STORE_EIO;

    if (case_json)
        *case_json = NULL;
    if (st) {
        store__bind_text(st, 1, id);
        rc = step_job(s, c, st, out, case_json);
    }
    store__reader_put(s, c);
    return rc;
}

int store_job_list(struct store *s, const struct store_job_filter *f,
                   struct job_record *out, int *n)
{
    struct conn *c = store__reader_get(s);
    sqlite3_stmt *st = store__stmt(s, c, S_JOB_LIST);
    int rc = STORE_EIO;

    *n = 0;
    if (!st)
        goto out;
    sqlite3_bind_int64(st, 1, f->before_seq > 0 ? f->before_seq : INT64_MAX);
    sqlite3_bind_int(st, 2, (int)f->state_mask);
    store__bind_text(st, 3, f->design_id);
    sqlite3_bind_int(st, 4, f->limit);
    store__bind_text(st, 5, f->study_id);
    store__bind_text(st, 6, f->owner);
    for (rc = sqlite3_step(st); rc == SQLITE_ROW && *n < f->limit;
         rc = sqlite3_step(st))
        read_job(st, &out[(*n)++]);
    rc = rc == SQLITE_DONE || rc == SQLITE_ROW
             ? STORE_OK
             : store__fail(s, c, rc, "job list");
out:
    store__reader_put(s, c);
    return rc;
}

/* counts[state] from a statement that answers (state, count) rows. */
static int count_states(struct store *s, enum stmt_id stmt,
                        int64_t counts[JOB_NSTATES])
{
    struct conn *c = store__reader_get(s);
    sqlite3_stmt *st = store__stmt(s, c, stmt);
    enum job_state state;
    char name[16];
    int rc = STORE_EIO;

    memset(counts, 0, JOB_NSTATES * sizeof(counts[0]));
    if (!st)
        goto out;
    for (rc = sqlite3_step(st); rc == SQLITE_ROW; rc = sqlite3_step(st)) {
        store__col_text(st, 0, name, sizeof(name));
        if (job_json_state_parse(name, &state) == 0)
            counts[state] = sqlite3_column_int64(st, 1);
    }
    rc = rc == SQLITE_DONE ? STORE_OK : store__fail(s, c, rc, "job counts");
out:
    store__reader_put(s, c);
    return rc;
}

int store_job_counts(struct store *s, int64_t counts[JOB_NSTATES])
{
    return count_states(s, S_JOB_COUNTS, counts);
}

int store_job_counts_active(struct store *s, int64_t counts[JOB_NSTATES])
{
    return count_states(s, S_JOB_COUNTS_ACTIVE, counts);
}

int store_job_claim(struct store *s, const char *worker, const char *lease,
                    int64_t lease_ms, int64_t now_ms, struct job_record *out,
                    char **case_json)
{
    int rc;
    struct conn *c;
    sqlite3_stmt *st = store__tx_stmt(s, S_JOB_CLAIM, &c, &rc);

    *case_json = NULL;
    if (!st)
        return rc;
    store__bind_text(st, 1, worker);
    store__bind_text(st, 2, lease);
    sqlite3_bind_int64(st, 3, now_ms + lease_ms);
    sqlite3_bind_int64(st, 4, now_ms);
    rc = step_job(s, c, st, out, case_json);
    if (rc != STORE_OK && *case_json) {
        free(*case_json);
        *case_json = NULL;
    }
    /* nothing queued: nothing changed, and the empty commit is cheap */
    rc = store__tx_end(s, c, rc == STORE_ENOTFOUND ? STORE_OK : rc);
    if (rc == STORE_OK && !*case_json)
        rc = STORE_ENOTFOUND;
    return rc;
}

/* After an update by (id, lease) matched nothing: STORE_ENOTFOUND if the
 * job does not exist, else STORE_ECONFLICT (the lease is not current). */
static int lease_miss(struct store *s, struct conn *c, const char *id,
                      struct job_record *out)
{
    sqlite3_stmt *st = store__stmt(s, c, S_JOB_GET);
    int rc;

    if (!st)
        return STORE_EIO;
    store__bind_text(st, 1, id);
    rc = step_job(s, c, st, out, NULL);
    return rc == STORE_OK ? STORE_ECONFLICT : rc;
}

int store_job_heartbeat(struct store *s, const char *id, const char *lease,
                        const struct job_progress *p, int64_t lease_ms,
                        int64_t now_ms, struct job_record *out)
{
    int rc;
    struct conn *c;
    sqlite3_stmt *st = store__tx_stmt(s, S_JOB_BEAT, &c, &rc);

    if (!st)
        return rc;
    store__bind_text(st, 1, id);
    store__bind_text(st, 2, lease);
    sqlite3_bind_int64(st, 3, now_ms + lease_ms);
    sqlite3_bind_double(st, 4, p->fraction);
    store__bind_text(st, 5, p->stage);
    if (p->revolution > 0)
        sqlite3_bind_int(st, 6, p->revolution);
    if (isfinite(p->shaft_angle_deg))
        sqlite3_bind_double(st, 7, p->shaft_angle_deg);
    sqlite3_bind_int64(st, 8, now_ms);
    rc = step_job(s, c, st, out, NULL);
    if (rc == STORE_ENOTFOUND) {
        sqlite3_reset(st);
        rc = lease_miss(s, c, id, out);
    }
    return store__tx_end(s, c, rc);
}

static int insert_arrays(struct store *s, struct conn *c, const char *id,
                         const struct run_array *a, size_t n, int field)
{
    sqlite3_stmt *st =
        store__stmt(s, c, field ? S_FIELD_INSERT : S_SERIES_INSERT);
    unsigned char *le = NULL;
    size_t cap = 0, k;
    int rc = STORE_OK, i;

    if (!st)
        return STORE_EIO;
    for (k = 0; k < n && rc == STORE_OK; k++) {
        if (4 * a[k].n > cap) {
            free(le);
            cap = 4 * a[k].n;
            le = malloc(cap);
            if (!le)
                return STORE_ENOMEM;
        }
        floats_to_le(a[k].data, a[k].n, le);
        i = 1;
        store__bind_text(st, i++, id);
        sqlite3_bind_int64(st, i++, (sqlite3_int64)k);
        if (field)
            store__bind_text(st, i++, a[k].gap);
        store__bind_text(st, i++, a[k].quantity);
        store__bind_text(st, i++, a[k].unit);
        if (field) {
            sqlite3_bind_double(st, i++, a[k].angle_deg);
            sqlite3_bind_int(st, i++, a[k].shape[0]);
            sqlite3_bind_int(st, i++, a[k].shape[1]);
        } else {
            sqlite3_bind_int64(st, i++, (sqlite3_int64)a[k].n);
        }
        sqlite3_bind_blob64(st, i, le, 4 * a[k].n, SQLITE_STATIC);
        rc = store__step_done(s, c, st, field ? "field" : "series");
        sqlite3_reset(st);
    }
    free(le);
    return rc;
}

static int insert_result(struct store *s, struct conn *c, const char *id,
                         const struct worker_result *r, int64_t now_ms)
{
    sqlite3_stmt *st = store__stmt(s, c, S_RESULT_INSERT);
    int rc;

    if (!st)
        return STORE_EIO;
    store__bind_text(st, 1, id);
    store__bind_text(st, 2, r->summary_json);
    sqlite3_bind_int64(st, 3, now_ms);
    rc = store__step_done(s, c, st, "result");
    sqlite3_reset(st);
    if (rc == STORE_OK)
        rc = insert_arrays(s, c, id, r->series, r->n_series, 0);
    if (rc == STORE_OK)
        rc = insert_arrays(s, c, id, r->fields, r->n_fields, 1);
    return rc;
}

int store_job_finish(struct store *s, const char *id,
                     const struct worker_result *r, int64_t now_ms,
                     struct job_record *out)
{
    static const char *const end_state[] = {"succeeded", "failed", "cancelled",
                                            NULL};
    int rc;
    struct conn *c = store__tx_begin(s, &rc);
    sqlite3_stmt *st;

    if (!c)
        return rc;
    if (r->outcome == WORKER_RELEASED) {
        st = store__stmt(s, c, S_JOB_RELEASE);
        if (!st)
            return store__tx_end(s, c, STORE_EIO);
        store__bind_text(st, 1, id);
        store__bind_text(st, 2, r->lease);
        sqlite3_bind_int64(st, 3, now_ms);
    } else {
        st = store__stmt(s, c, S_JOB_END);
        if (!st)
            return store__tx_end(s, c, STORE_EIO);
        store__bind_text(st, 1, id);
        store__bind_text(st, 2, r->lease);
        store__bind_text(st, 3, end_state[r->outcome]);
        sqlite3_bind_int64(st, 4, now_ms);
        if (r->outcome == WORKER_FAILED) {
            store__bind_text(st, 5, r->error_code);
            store__bind_text(st, 6, r->error_message);
        }
    }
    rc = step_job(s, c, st, out, NULL);
    sqlite3_reset(st);
    if (rc == STORE_ENOTFOUND)
        rc = lease_miss(s, c, id, out);
    else if (rc == STORE_OK &&
             (r->outcome == WORKER_SUCCEEDED ||
              (r->outcome == WORKER_FAILED && r->summary_json)))
        rc = insert_result(s, c, id, r, now_ms); /* failed: partial */
    return store__tx_end(s, c, rc);
}

int store_job_cancel(struct store *s, const char *id, int64_t now_ms,
                     struct job_record *out)
{
    int rc;
    struct conn *c;
    sqlite3_stmt *st = store__tx_stmt(s, S_JOB_CANCEL, &c, &rc);

    if (!st)
        return rc;
    store__bind_text(st, 1, id);
    sqlite3_bind_int64(st, 2, now_ms);
    rc = step_job(s, c, st, out, NULL);
    sqlite3_reset(st);
    if (rc == STORE_ENOTFOUND) {
        st = store__stmt(s, c, S_JOB_GET);
        if (!st)
            return store__tx_end(s, c, STORE_EIO);
        store__bind_text(st, 1, id);
        rc = step_job(s, c, st, out, NULL);
        /* cancelling or cancelled already: nothing to do, and no error,
         * so that a retried cancel gets the same answer */
        if (rc == STORE_OK && out->state != JOB_CANCELLING &&
            out->state != JOB_CANCELLED)
            rc = STORE_ECONFLICT;
    }
    return store__tx_end(s, c, rc);
}

int store_job_expire(struct store *s, int64_t now_ms, const char *worker_glob,
                     const char *reason, store_job_fn fn, void *ctx, int *n)
{
    int rc, count = 0, step;
    struct conn *c;
    sqlite3_stmt *st = store__tx_stmt(s, S_JOB_EXPIRE, &c, &rc);
    struct job_record j;

    if (n)
        *n = 0;
    if (!st)
        return rc;
    sqlite3_bind_int64(st, 1, now_ms);
    store__bind_text(st, 2, worker_glob);
    store__bind_text(st, 3, reason);
    /* with a glob, only the named workers' leases, expired or not */
    sqlite3_bind_int64(st, 4, worker_glob ? INT64_MIN : now_ms);
    for (step = sqlite3_step(st); step == SQLITE_ROW; step = sqlite3_step(st)) {
        read_job(st, &j);
        if (fn)
            fn(ctx, &j);
        count++;
    }
    rc = step == SQLITE_DONE ? STORE_OK
                             : store__fail(s, c, step, "expire leases");
    if (n)
        *n = count;
    return store__tx_end(s, c, rc);
}

int store_job_release(struct store *s, const char *worker_glob, int64_t now_ms,
                      int *n)
{
    int rc;
    struct conn *c;
    sqlite3_stmt *st = store__tx_stmt(s, S_JOB_RELEASE_BY_WORKER, &c, &rc);

    *n = 0;
    if (!st)
        return rc;
    store__bind_text(st, 1, worker_glob);
    sqlite3_bind_int64(st, 3, now_ms);
    rc = store__step_done(s, c, st, "release leases");
    *n = rc == STORE_OK ? sqlite3_changes(c->db) : 0;
    return store__tx_end(s, c, rc);
}

int store_job_lease_grace(struct store *s, const char *local_glob,
                          int64_t until_ms)
{
    int rc;
    struct conn *c;
    sqlite3_stmt *st = store__tx_stmt(s, S_JOB_GRACE, &c, &rc);

    if (!st)
        return rc;
    store__bind_text(st, 1, local_glob);
    sqlite3_bind_int64(st, 2, until_ms);
    rc = store__step_done(s, c, st, "lease grace");
    return store__tx_end(s, c, rc);
}

/* ---- results -------------------------------------------------------------
 */

int store_result_get(struct store *s, const char *id, char **summary_json)
{
    struct conn *c = store__reader_get(s);
    sqlite3_stmt *st = store__stmt(s, c, S_RESULT_GET);
    int rc = STORE_EIO;

    *summary_json = NULL;
    if (!st)
        goto out;
    store__bind_text(st, 1, id);
    rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
        *summary_json = store__col_dup(st, 0);
        rc = *summary_json ? STORE_OK : STORE_ENOMEM;
    } else {
        rc = rc == SQLITE_DONE ? STORE_ENOTFOUND
                               : store__fail(s, c, rc, "result");
    }
out:
    store__reader_put(s, c);
    return rc;
}

/* Fills a->data from a BLOB column of 4 a->n bytes. */
static int read_blob(sqlite3_stmt *st, int col, struct run_array *a)
{
    const void *b = sqlite3_column_blob(st, col);

    if ((size_t)sqlite3_column_bytes(st, col) != 4 * a->n || !b)
        return STORE_EIO;
    a->data = malloc(4 * a->n);
    if (!a->data)
        return STORE_ENOMEM;
    floats_from_le(b, a->n, a->data);
    return STORE_OK;
}

static int name_wanted(const char *name, const char *const *names, size_t n)
{
    size_t k;

    if (!names)
        return 1;
    for (k = 0; k < n; k++)
        if (!strcmp(name, names[k]))
            return 1;
    return 0;
}

/* Grows *a (holding *n, room for *cap) by one zeroed element. */
static struct run_array *push_array(struct run_array **a, size_t *n,
                                    size_t *cap)
{
    struct run_array *g;

    if (*n == *cap) {
        size_t nc = *cap ? 2 * *cap : 8;

        g = realloc(*a, nc * sizeof(*g));
        if (!g)
            return NULL;
        *a = g;
        *cap = nc;
    }
    g = &(*a)[(*n)++];
    memset(g, 0, sizeof(*g));
    return g;
}

int store_series_get(struct store *s, const char *id, const char *const *names,
                     size_t n_names, int meta_only, struct run_array **out,
                     size_t *n)
{
    struct conn *c = store__reader_get(s);
    sqlite3_stmt *st = store__stmt(s, c, S_SERIES_GET);
    size_t cap = 0;
    int rc = STORE_EIO, step = SQLITE_DONE;
    char name[48];

    *out = NULL;
    *n = 0;
    if (!st)
        goto out;
    store__bind_text(st, 1, id);
    sqlite3_bind_int(st, 2, meta_only);
    rc = STORE_OK;
    for (step = sqlite3_step(st); rc == STORE_OK && step == SQLITE_ROW;
         step = sqlite3_step(st)) {
        struct run_array *a;

        store__col_text(st, 0, name, sizeof(name));
        if (!name_wanted(name, names, n_names))
            continue;
        a = push_array(out, n, &cap);
        if (!a) {
            rc = STORE_ENOMEM;
            break;
        }
        memcpy(a->quantity, name, sizeof(a->quantity));
        store__col_text(st, 1, a->unit, sizeof(a->unit));
        a->rank = 1;
        a->n = (size_t)sqlite3_column_int64(st, 2);
        a->shape[0] = (int)a->n;
        a->shape[1] = 1;
        if (!meta_only)
            rc = read_blob(st, 3, a);
    }
    if (rc == STORE_OK && step != SQLITE_DONE)
        rc = store__fail(s, c, step, "series");
out:
    store__reader_put(s, c);
    if (rc != STORE_OK) {
        worker_json_arrays_free(*out, *n);
        *out = NULL;
        *n = 0;
    }
    return rc;
}

static void read_field_meta(sqlite3_stmt *st, struct run_array *a)
{
    store__col_text(st, 0, a->gap, sizeof(a->gap));
    store__col_text(st, 1, a->quantity, sizeof(a->quantity));
    store__col_text(st, 2, a->unit, sizeof(a->unit));
    a->angle_deg = sqlite3_column_double(st, 3);
    a->rank = 2;
    a->shape[0] = sqlite3_column_int(st, 4);
    a->shape[1] = sqlite3_column_int(st, 5);
    a->n = (size_t)a->shape[0] * (size_t)a->shape[1];
}

int store_fields_list(struct store *s, const char *id, struct run_array **out,
                      size_t *n)
{
    struct conn *c = store__reader_get(s);
    sqlite3_stmt *st = store__stmt(s, c, S_FIELDS_LIST);
    size_t cap = 0;
    int rc = STORE_EIO, step = SQLITE_DONE;

    *out = NULL;
    *n = 0;
    if (!st)
        goto out;
    store__bind_text(st, 1, id);
    rc = STORE_OK;
    for (step = sqlite3_step(st); step == SQLITE_ROW; step = sqlite3_step(st)) {
        struct run_array *a = push_array(out, n, &cap);

        if (!a) {
            rc = STORE_ENOMEM;
            break;
        }
        read_field_meta(st, a);
    }
    if (rc == STORE_OK && step != SQLITE_DONE)
        rc = store__fail(s, c, step, "fields");
out:
    store__reader_put(s, c);
    if (rc != STORE_OK) {
        worker_json_arrays_free(*out, *n);
        *out = NULL;
        *n = 0;
    }
    return rc;
}

int store_field_get(struct store *s, const char *id, const char *gap,
                    const char *quantity, double angle_deg,
                    struct run_array *out)
{
    struct conn *c = store__reader_get(s);
    sqlite3_stmt *st = store__stmt(s, c, S_FIELD_GET);
    int rc = STORE_EIO;

    memset(out, 0, sizeof(*out));
    if (!st)
        goto out;
    store__bind_text(st, 1, id);
    store__bind_text(st, 2, gap);
    store__bind_text(st, 3, quantity);
    if (isfinite(angle_deg))
        sqlite3_bind_double(st, 4, angle_deg);
    rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
        read_field_meta(st, out);
        rc = read_blob(st, 6, out);
    } else {
        rc = rc == SQLITE_DONE ? STORE_ENOTFOUND
                               : store__fail(s, c, rc, "field");
    }
out:
    store__reader_put(s, c);
    return rc;
}

/* ---- admission, limits, retention ---------------------------------------
 */

int store_job_cancel_many(struct store *s, unsigned state_mask,
                          const char *design_id, int64_t now_ms, int *cancelled,
                          int *cancelling)
{
    return store_job_cancel_many_owner(s, state_mask, design_id, NULL, now_ms,
                                       cancelled, cancelling);
}

int store_job_cancel_many_owner(struct store *s, unsigned state_mask,
                                const char *design_id, const char *owner,
                                int64_t now_ms, int *cancelled, int *cancelling)
{
    int rc, step;
    struct conn *c;
    sqlite3_stmt *st = store__tx_stmt(s, S_JOB_CANCEL_MANY, &c, &rc);
    char state[16];

    *cancelled = *cancelling = 0;
    if (!st)
        return rc;
    sqlite3_bind_int(st, 1, (int)state_mask);
    sqlite3_bind_int64(st, 2, now_ms);
    store__bind_text(st, 3, design_id);
    store__bind_text(st, 4, owner);
    for (step = sqlite3_step(st); step == SQLITE_ROW; step = sqlite3_step(st)) {
        store__col_text(st, 0, state, sizeof(state));
        if (!strcmp(state, "cancelled"))
            (*cancelled)++;
        else
            (*cancelling)++;
    }
    rc =
        step == SQLITE_DONE ? STORE_OK : store__fail(s, c, step, "cancel many");
    return store__tx_end(s, c, rc);
}

int store_job_keep(struct store *s, const char *id, int keep,
                   struct job_record *out)
{
    int rc;
    struct conn *c;
    sqlite3_stmt *st = store__tx_stmt(s, S_JOB_KEEP, &c, &rc);

    if (!st)
        return rc;
    store__bind_text(st, 1, id);
    sqlite3_bind_int(st, 2, keep ? 1 : 0);
    rc = step_job(s, c, st, out, NULL);
    return store__tx_end(s, c, rc);
}

int store_job_queued(struct store *s, int64_t *n)
{
    struct conn *c = store__reader_get(s);
    sqlite3_stmt *st = store__stmt(s, c, S_JOB_QUEUED);
    int rc = STORE_EIO;

    *n = 0;
    if (st) {
        rc = sqlite3_step(st);
        if (rc == SQLITE_ROW)
            *n = sqlite3_column_int64(st, 0);
        rc = rc == SQLITE_ROW ? STORE_OK : store__fail(s, c, rc, "queued");
    }
    store__reader_put(s, c);
    return rc;
}

int store_job_time_limit(struct store *s, int64_t now_ms, int limit_s,
                         store_job_fn fn, void *ctx, int *n)
{
    int rc, step;
    struct conn *c;
    sqlite3_stmt *st = store__tx_stmt(s, S_JOB_TIME_LIMIT, &c, &rc);
    struct job_record j;

    *n = 0;
    if (!st)
        return rc;
    sqlite3_bind_int64(st, 1, now_ms);
    sqlite3_bind_int(st, 2, limit_s);
    for (step = sqlite3_step(st); step == SQLITE_ROW; step = sqlite3_step(st)) {
        read_job(st, &j);
        if (fn)
            fn(ctx, &j);
        (*n)++;
    }
    rc = step == SQLITE_DONE ? STORE_OK : store__fail(s, c, step, "time limit");
    return store__tx_end(s, c, rc);
}

/* Deletes job id with its result, series and fields. */
static int purge_one(struct store *s, struct conn *c, const char *id)
{
    static const enum stmt_id order[] = {S_PURGE_FIELDS, S_PURGE_SERIES,
                                         S_PURGE_RESULT, S_PURGE_JOB};
    size_t k;
    int rc = STORE_OK;

    for (k = 0; k < sizeof(order) / sizeof(order[0]) && rc == STORE_OK; k++) {
        sqlite3_stmt *st = store__stmt(s, c, order[k]);

        if (!st)
            return STORE_EIO;
        store__bind_text(st, 1, id);
        rc = store__step_done(s, c, st, "purge");
        sqlite3_reset(st);
    }
    return rc;
}

int store_job_purge(struct store *s, int64_t before_ms, int limit, int *n)
{
    int rc, step, k, count = 0;
    struct conn *c;
    sqlite3_stmt *st = store__tx_stmt(s, S_PURGE_PICK, &c, &rc);
    char(*ids)[JOB_ID_SIZE];

    *n = 0;
    if (!st)
        return rc;
    ids = malloc((size_t)limit * sizeof(*ids));
    if (!ids)
        return store__tx_end(s, c, STORE_ENOMEM);
    sqlite3_bind_int64(st, 1, before_ms);
    sqlite3_bind_int(st, 2, limit);
    for (step = sqlite3_step(st); step == SQLITE_ROW && count < limit;
         step = sqlite3_step(st))
        store__col_text(st, 0, ids[count++], sizeof(ids[0]));
    rc = step == SQLITE_DONE || step == SQLITE_ROW
             ? STORE_OK
             : store__fail(s, c, step, "purge");
    sqlite3_reset(st);
    for (k = 0; k < count && rc == STORE_OK; k++)
        rc = purge_one(s, c, ids[k]);
    free(ids);
    rc = store__tx_end(s, c, rc);
    if (rc == STORE_OK)
        *n = count;
    return rc;
}
