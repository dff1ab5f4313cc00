/*
 * store.c: the SQLite store (see store.h); the only file that includes
 * sqlite3.h.
 *
 * Connections: one writer, guarded by wmu, that every write transaction
 * uses; and a pool of readers handed out under pmu. Each connection
 * prepares its statements on first use and keeps them (the table STMTS
 * below is the whole SQL of the service apart from the migrations).
 * Invariants: a connection is used by one thread at a time; a statement
 * is reset before its connection goes back; every write is inside
 * BEGIN IMMEDIATE ... COMMIT and rolled back on any failure.
 */
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sqlite3.h>

#include "api/floats.h"
#include "store.h"

#define JOB_COLS                                                               \
    "id, seq, state, version, name, analysis, design_id, design_revision, "    \
    "attempt, max_attempts, worker, lease, lease_until_ms, "                   \
    "progress_fraction, progress_stage, progress_revolution, "                 \
    "progress_angle_deg, progress_ms, created_ms, started_ms, finished_ms, "   \
    "error_code, error_message"
#define JOB_NCOLS 23

/* WAL frames (4 KiB pages) past which store_checkpoint() truncates it */
#define STORE_WAL_MAX_FRAMES 65536

/* Maps a state column to its bit for store_job_filter.state_mask. */
#define STATE_BIT                                                              \
    "(CASE state WHEN 'queued' THEN 1 WHEN 'running' THEN 2 "                  \
    "WHEN 'cancelling' THEN 4 WHEN 'succeeded' THEN 8 WHEN 'failed' THEN 16 "  \
    "WHEN 'cancelled' THEN 32 END)"

#define DESIGN_COLS                                                            \
    "d.id, d.seq, r.revision, d.revision, r.name, r.description, "             \
    "d.created_ms, r.created_ms"

/* Clears a job's lease, leaving the rest to the statement. */
#define NO_LEASE "worker = NULL, lease = NULL, lease_until_ms = NULL"

/* How an expired or abandoned lease ends (store_job_expire). */
#define EXPIRE_SET                                                             \
    "state = CASE WHEN state = 'cancelling' THEN 'cancelled' "                 \
    "WHEN attempt >= max_attempts THEN 'failed' ELSE 'queued' END, "           \
    "error_code = CASE WHEN state = 'running' AND attempt >= max_attempts "    \
    "THEN 'lease_expired' ELSE error_code END, "                               \
    "error_message = CASE WHEN state = 'running' AND attempt >= max_attempts " \
    "THEN printf('%s on attempt %d of %d (worker %s)', ?3, attempt, "          \
    "max_attempts, worker) ELSE error_message END, "                           \
    "finished_ms = CASE WHEN state = 'cancelling' OR attempt >= max_attempts " \
    "THEN ?1 ELSE NULL END, "                                                  \
    "progress_fraction = NULL, progress_stage = NULL, "                        \
    "progress_revolution = NULL, progress_angle_deg = NULL, "                  \
    "progress_ms = NULL, version = version + 1, " NO_LEASE

/* How a lease handed back ends (store_job_finish, store_job_release):
 * queued again without counting the attempt, or cancelled if a cancel
 * was pending. ?3 is the time. */
#define RELEASE_SET                                                            \
    "state = CASE state WHEN 'cancelling' THEN 'cancelled' ELSE 'queued' "     \
    "END, finished_ms = CASE state WHEN 'cancelling' THEN ?3 ELSE NULL END, "  \
    "attempt = max(attempt - 1, 0), progress_fraction = NULL, "                \
    "progress_stage = NULL, progress_revolution = NULL, "                      \
    "progress_angle_deg = NULL, progress_ms = NULL, version = version + "      \
    "1, " NO_LEASE

#define PROGRESS_CHANGED                                                       \
    "(progress_fraction IS NOT ?4 OR progress_stage IS NOT ?5 OR "             \
    "progress_revolution IS NOT ?6 OR progress_angle_deg IS NOT ?7)"

#define STMTS(X)                                                               \
    X(S_BEGIN, "BEGIN IMMEDIATE")                                              \
    X(S_COMMIT, "COMMIT")                                                      \
    X(S_ROLLBACK, "ROLLBACK")                                                  \
    X(S_JOB_BY_KEY, "SELECT id, body_hash FROM jobs "                          \
                    "WHERE owner = ?1 AND idem_key = ?2")                      \
    X(S_JOB_INSERT,                                                            \
      "INSERT INTO jobs (id, state, name, analysis, case_json, design_id, "    \
      "design_revision, owner, idem_key, body_hash, max_attempts, "            \
      "created_ms) VALUES (?1, 'queued', ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, "     \
      "?10, ?11) RETURNING " JOB_COLS)                                         \
    X(S_JOB_GET, "SELECT " JOB_COLS " FROM jobs WHERE id = ?1")                \
    X(S_JOB_GET_CASE,                                                          \
      "SELECT " JOB_COLS ", case_json FROM jobs WHERE id = ?1")                \
    X(S_JOB_LIST, "SELECT " JOB_COLS " FROM jobs WHERE seq < ?1 "              \
                  "AND (?2 = 0 OR (" STATE_BIT " & ?2) != 0) "                 \
                  "AND (?3 IS NULL OR design_id = ?3) "                        \
                  "ORDER BY seq DESC LIMIT ?4")                                \
    X(S_JOB_COUNTS, "SELECT state, count(*) FROM jobs GROUP BY state")         \
    X(S_JOB_CLAIM,                                                             \
      "UPDATE jobs SET state = 'running', attempt = attempt + 1, "             \
      "worker = ?1, lease = ?2, lease_until_ms = ?3, "                         \
      "started_ms = coalesce(started_ms, ?4), version = version + 1 "          \
      "WHERE seq = (SELECT seq FROM jobs WHERE state = 'queued' "              \
      "ORDER BY seq LIMIT 1) RETURNING " JOB_COLS ", case_json")               \
    X(S_JOB_BEAT,                                                              \
      "UPDATE jobs SET lease_until_ms = ?3, "                                  \
      "version = version + " PROGRESS_CHANGED ", "                             \
      "progress_ms = CASE WHEN " PROGRESS_CHANGED " THEN ?8 "                  \
      "ELSE progress_ms END, progress_fraction = ?4, progress_stage = ?5, "    \
      "progress_revolution = ?6, progress_angle_deg = ?7 "                     \
      "WHERE id = ?1 AND lease = ?2 RETURNING " JOB_COLS)                      \
    X(S_JOB_END,                                                               \
      "UPDATE jobs SET state = ?3, finished_ms = ?4, error_code = ?5, "        \
      "error_message = ?6, version = version + 1, "                            \
      "progress_fraction = CASE WHEN ?3 = 'succeeded' THEN 1.0 "               \
      "ELSE progress_fraction END, progress_ms = CASE WHEN ?3 = 'succeeded' "  \
      "THEN ?4 ELSE progress_ms END, progress_stage = CASE WHEN ?3 = "         \
      "'succeeded' THEN 'done' ELSE progress_stage END, " NO_LEASE             \
      " WHERE id = ?1 AND lease = ?2 RETURNING " JOB_COLS)                     \
    X(S_JOB_RELEASE, "UPDATE jobs SET " RELEASE_SET                            \
                     " WHERE id = ?1 AND lease = ?2 RETURNING " JOB_COLS)      \
    X(S_JOB_RELEASE_BY_WORKER,                                                 \
      "UPDATE jobs SET " RELEASE_SET " WHERE state IN ('running', "            \
      "'cancelling') AND lease_until_ms IS NOT NULL AND worker GLOB ?1")       \
    X(S_JOB_CANCEL,                                                            \
      "UPDATE jobs SET state = CASE state WHEN 'queued' THEN 'cancelled' "     \
      "ELSE 'cancelling' END, finished_ms = CASE state WHEN 'queued' THEN "    \
      "?2 ELSE NULL END, version = version + 1 "                               \
      "WHERE id = ?1 AND state IN ('queued', 'running') RETURNING " JOB_COLS)  \
    X(S_JOB_EXPIRE,                                                            \
      "UPDATE jobs SET " EXPIRE_SET " WHERE state IN ('running', "             \
      "'cancelling') AND lease_until_ms IS NOT NULL AND "                      \
      "(lease_until_ms < ?4 OR worker GLOB ?2) "                               \
      "RETURNING " JOB_COLS)                                                   \
    X(S_JOB_GRACE,                                                             \
      "UPDATE jobs SET lease_until_ms = max(lease_until_ms, ?2) "              \
      "WHERE state IN ('running', 'cancelling') AND NOT worker GLOB ?1")       \
    X(S_RESULT_INSERT, "INSERT INTO results (job_id, summary, created_ms) "    \
                       "VALUES (?1, ?2, ?3)")                                  \
    X(S_SERIES_INSERT, "INSERT INTO series (job_id, ord, name, unit, n, "      \
                       "data) VALUES (?1, ?2, ?3, ?4, ?5, ?6)")                \
    X(S_FIELD_INSERT,                                                          \
      "INSERT INTO fields (job_id, ord, gap, quantity, unit, angle_deg, nj, "  \
      "ni, data) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)")                 \
    X(S_RESULT_GET, "SELECT summary FROM results WHERE job_id = ?1")           \
    X(S_SERIES_GET, "SELECT name, unit, n, CASE WHEN ?2 THEN NULL ELSE data "  \
                    "END FROM series WHERE job_id = ?1 ORDER BY ord")          \
    X(S_FIELDS_LIST, "SELECT gap, quantity, unit, angle_deg, nj, ni "          \
                     "FROM fields WHERE job_id = ?1 ORDER BY ord")             \
    X(S_FIELD_GET,                                                             \
      "SELECT gap, quantity, unit, angle_deg, nj, ni, data FROM fields "       \
      "WHERE job_id = ?1 AND gap = ?2 AND quantity = ?3 ORDER BY CASE WHEN "   \
      "?4 IS NULL THEN angle_deg ELSE abs(angle_deg - ?4) END, angle_deg "     \
      "LIMIT 1")                                                               \
    X(S_DESIGN_INSERT, "INSERT INTO designs (id, revision, created_ms, "       \
                       "updated_ms) VALUES (?1, 1, ?2, ?2)")                   \
    X(S_REVISION_INSERT,                                                       \
      "INSERT INTO design_revisions (design_id, revision, name, "              \
      "description, machine, created_ms) VALUES (?1, ?2, ?3, ?4, ?5, ?6)")     \
    X(S_DESIGN_GET,                                                            \
      "SELECT " DESIGN_COLS ", r.machine FROM designs d JOIN "                 \
      "design_revisions r ON r.design_id = d.id AND r.revision = CASE WHEN "   \
      "?2 > 0 THEN ?2 ELSE d.revision END WHERE d.id = ?1 AND "                \
      "d.deleted_ms IS NULL")                                                  \
    X(S_DESIGN_LATEST, "SELECT revision FROM designs WHERE id = ?1 AND "       \
                       "deleted_ms IS NULL")                                   \
    X(S_DESIGN_BUMP, "UPDATE designs SET revision = revision + 1, "            \
                     "updated_ms = ?2 WHERE id = ?1")                          \
    X(S_DESIGN_DELETE, "UPDATE designs SET deleted_ms = ?2 WHERE id = ?1")     \
    X(S_DESIGN_LIST,                                                           \
      "SELECT " DESIGN_COLS " FROM designs d JOIN design_revisions r ON "      \
      "r.design_id = d.id AND r.revision = d.revision WHERE "                  \
      "d.deleted_ms IS NULL AND d.seq < ?1 ORDER BY d.seq DESC LIMIT ?2")      \
    X(S_TOKEN_INSERT, "INSERT INTO tokens (id, hash, role, name, created_ms) " \
                      "VALUES (?1, ?2, ?3, ?4, ?5)")                           \
    X(S_TOKEN_GET, "SELECT id, role, name, hash, created_ms, "                 \
                   "coalesce(revoked_ms, 0) FROM tokens WHERE id = ?1")        \
    X(S_TOKEN_LIST, "SELECT id, role, name, hash, created_ms, "                \
                    "coalesce(revoked_ms, 0) FROM tokens ORDER BY created_ms") \
    X(S_TOKEN_REVOKE, "UPDATE tokens SET revoked_ms = ?2 WHERE id = ?1 AND "   \
                      "revoked_ms IS NULL")

enum stmt_id {
#define STMT_ENUM(name, sql) name,
    STMTS(STMT_ENUM)
#undef STMT_ENUM
        S_COUNT
};

static const char *const stmt_sql[] = {
#define STMT_SQL(name, sql) sql,
    STMTS(STMT_SQL)
#undef STMT_SQL
};

struct conn {
    sqlite3 *db;
    sqlite3_stmt *st[S_COUNT];
    unsigned char used[S_COUNT]; /* handed out since the last reset */
    struct conn *next_free;
};

struct store {
    struct conn writer;
    pthread_mutex_t wmu;  /* the writer connection */
    struct conn *readers; /* n_readers of them */
    int n_readers;
    struct conn *free_readers;
    pthread_mutex_t pmu; /* free_readers */
    pthread_cond_t pcv;
    pthread_mutex_t emu; /* errmsg */
    char errmsg[512];
};

static const struct {
    int code;
    const char *text;
} store_errors[] = {
#define STORE_ERR_ROW(name, code, text) {code, text},
    STORE_ERRORS(STORE_ERR_ROW)
#undef STORE_ERR_ROW
};

const char *store_strerror(int code)
{
    size_t k;

    for (k = 0; k < sizeof(store_errors) / sizeof(store_errors[0]); k++)
        if (store_errors[k].code == code)
            return store_errors[k].text;
    return "unknown error";
}

/* ---- errors --------------------------------------------------------------
 */

static int code_of(int sqlite_rc)
{
    switch (sqlite_rc & 0xff) {
    case SQLITE_OK:
    case SQLITE_ROW:
    case SQLITE_DONE:
        return STORE_OK;
    case SQLITE_NOMEM:
        return STORE_ENOMEM;
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
        return STORE_EBUSY;
    case SQLITE_CONSTRAINT:
        return STORE_ECONSTRAINT;
    default:
        return STORE_EIO;
    }
}

/* Sets s->errmsg (caller holds emu or is the only thread) from a format;
 * through vsnprintf, so a long message is cut without ceremony. */
static void set_msg(struct store *s, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
static void set_msg(struct store *s, const char *fmt, ...)
{
    va_list ap;

    va_start(ap, fmt);
    vsnprintf(s->errmsg, sizeof(s->errmsg), fmt, ap);
    va_end(ap);
}

/* Records the failure of what on connection c (may be NULL) and returns
 * its store code. */
static int fail(struct store *s, struct conn *c, int sqlite_rc,
                const char *what)
{
    pthread_mutex_lock(&s->emu);
    set_msg(s, "%s: %s (%d)", what,
            c && c->db ? sqlite3_errmsg(c->db) : sqlite3_errstr(sqlite_rc),
            sqlite_rc);
    pthread_mutex_unlock(&s->emu);
    return code_of(sqlite_rc);
}

void store_errmsg(struct store *s, char *buf, size_t size)
{
    pthread_mutex_lock(&s->emu);
    snprintf(buf, size, "%s", s->errmsg);
    pthread_mutex_unlock(&s->emu);
}

/* ---- connections ---------------------------------------------------------
 */

/* The prepared statement id of c, reset and unbound, or NULL (the failure
 * recorded on s). */
static sqlite3_stmt *stmt(struct store *s, struct conn *c, enum stmt_id id)
{
    int rc;

    if (!c->st[id]) {
        rc = sqlite3_prepare_v3(c->db, stmt_sql[id], -1,
                                SQLITE_PREPARE_PERSISTENT, &c->st[id], NULL);
        if (rc != SQLITE_OK) {
            fail(s, c, rc, stmt_sql[id]);
            c->st[id] = NULL;
            return NULL;
        }
    }
    c->used[id] = 1;
    return c->st[id];
}

/* Resets (and unbinds) every statement of c handed out since the last
 * reset, so that c holds no read transaction when it goes back to its
 * pool and no statement keeps a value from an earlier call. */
static void conn_reset(struct conn *c)
{
    int k;

    for (k = 0; k < S_COUNT; k++) {
        if (c->used[k]) {
            sqlite3_reset(c->st[k]);
            sqlite3_clear_bindings(c->st[k]);
            c->used[k] = 0;
        }
    }
}

static void conn_close(struct conn *c)
{
    int k;

    if (!c->db)
        return;
    for (k = 0; k < S_COUNT; k++)
        sqlite3_finalize(c->st[k]);
    if (sqlite3_close(c->db) != SQLITE_OK)
        sqlite3_close_v2(c->db); /* leaves it to SQLite to finish */
    memset(c, 0, sizeof(*c));
}

static int exec(struct store *s, struct conn *c, const char *sql)
{
    char *err = NULL;
    int rc = sqlite3_exec(c->db, sql, NULL, NULL, &err);

    if (rc != SQLITE_OK) {
        pthread_mutex_lock(&s->emu);
        set_msg(s, "%.60s: %s", sql, err ? err : sqlite3_errstr(rc));
        pthread_mutex_unlock(&s->emu);
        sqlite3_free(err);
        return code_of(rc);
    }
    return STORE_OK;
}

static int conn_open(struct store *s, struct conn *c, const char *path,
                     const struct store_options *o)
{
    char sql[256];
    int rc;

    memset(c, 0, sizeof(*c));
    rc = sqlite3_open_v2(
        path, &c->db,
        SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, NULL);
    if (rc != SQLITE_OK) {
        rc = fail(s, c, rc, path);
        conn_close(c);
        return rc;
    }
    sqlite3_extended_result_codes(c->db, 1);
    rc = sqlite3_busy_timeout(c->db, o->busy_timeout_ms > 0 ? o->busy_timeout_ms
                                                            : 5000);
    if (rc != SQLITE_OK)
        return fail(s, c, rc, "busy_timeout");
    snprintf(sql, sizeof(sql),
             "PRAGMA foreign_keys = ON; PRAGMA synchronous = %s; "
             "PRAGMA wal_autocheckpoint = %d;",
             o->sync_full ? "FULL" : "NORMAL", o->manual_checkpoint ? 0 : 1000);
    return exec(s, c, sql);
}

static struct conn *reader_get(struct store *s)
{
    struct conn *c;

    pthread_mutex_lock(&s->pmu);
    while (!s->free_readers)
        pthread_cond_wait(&s->pcv, &s->pmu);
    c = s->free_readers;
    s->free_readers = c->next_free;
    pthread_mutex_unlock(&s->pmu);
    return c;
}

static void reader_put(struct store *s, struct conn *c)
{
    conn_reset(c);
    pthread_mutex_lock(&s->pmu);
    c->next_free = s->free_readers;
    s->free_readers = c;
    pthread_cond_signal(&s->pcv);
    pthread_mutex_unlock(&s->pmu);
}

/* ---- transactions --------------------------------------------------------
 */

static int step_done(struct store *s, struct conn *c, sqlite3_stmt *st,
                     const char *what)
{
    int rc = sqlite3_step(st);

    if (rc != SQLITE_DONE && rc != SQLITE_ROW)
        return fail(s, c, rc, what);
    return STORE_OK;
}

static int run_simple(struct store *s, struct conn *c, enum stmt_id id)
{
    sqlite3_stmt *st = stmt(s, c, id);
    int rc;

    if (!st)
        return STORE_EIO;
    rc = step_done(s, c, st, stmt_sql[id]);
    sqlite3_reset(st);
    return rc;
}

/* Takes the writer and opens BEGIN IMMEDIATE; on success the caller ends
 * with tx_end(). */
static struct conn *tx_begin(struct store *s, int *rc)
{
    pthread_mutex_lock(&s->wmu);
    *rc = run_simple(s, &s->writer, S_BEGIN);
    if (*rc != STORE_OK) {
        pthread_mutex_unlock(&s->wmu);
        return NULL;
    }
    return &s->writer;
}

/* Commits if rc is STORE_OK, else rolls back; returns the final code. */
static int tx_end(struct store *s, struct conn *c, int rc)
{
    conn_reset(c);
    if (rc == STORE_OK)
        rc = run_simple(s, c, S_COMMIT);
    if (rc != STORE_OK && !sqlite3_get_autocommit(c->db))
        run_simple(s, c, S_ROLLBACK);
    pthread_mutex_unlock(&s->wmu);
    return rc;
}

/* Begins a write transaction and hands out statement id of the writer.
 * NULL with *rc set if either fails (the transaction is then over);
 * otherwise the caller ends it with tx_end(). */
static sqlite3_stmt *tx_stmt(struct store *s, enum stmt_id id, struct conn **c,
                             int *rc)
{
    sqlite3_stmt *st;

    *c = tx_begin(s, rc);
    if (!*c)
        return NULL;
    st = stmt(s, *c, id);
    if (!st)
        *rc = tx_end(s, *c, STORE_EIO);
    return st;
}

/* ---- binding and reading -------------------------------------------------
 */

static int bind_text(sqlite3_stmt *st, int i, const char *v)
{
    if (!v)
        return sqlite3_bind_null(st, i);
    return sqlite3_bind_text(st, i, v, -1, SQLITE_STATIC);
}

static void col_text(sqlite3_stmt *st, int i, char *buf, size_t size)
{
    const unsigned char *t = sqlite3_column_text(st, i);

    snprintf(buf, size, "%s", t ? (const char *)t : "");
}

/* A malloc'd copy of text column i, or NULL (out of memory or NULL). */
static char *col_dup(sqlite3_stmt *st, int i)
{
    const unsigned char *t = sqlite3_column_text(st, i);
    int n = sqlite3_column_bytes(st, i);
    char *d;

    if (!t)
        return NULL;
    d = malloc((size_t)n + 1);
    if (d) {
        memcpy(d, t, (size_t)n);
        d[n] = '\0';
    }
    return d;
}

static void read_job(sqlite3_stmt *st, struct job_record *j)
{
    char state[16];

    memset(j, 0, sizeof(*j));
    col_text(st, 0, j->id, sizeof(j->id));
    j->seq = sqlite3_column_int64(st, 1);
    col_text(st, 2, state, sizeof(state));
    if (job_json_state_parse(state, &j->state) != 0)
        j->state = JOB_FAILED; /* the CHECK constraint makes this moot */
    j->version = sqlite3_column_int64(st, 3);
    col_text(st, 4, j->name, sizeof(j->name));
    col_text(st, 5, j->analysis, sizeof(j->analysis));
    col_text(st, 6, j->design_id, sizeof(j->design_id));
    j->design_revision = sqlite3_column_int(st, 7);
    j->attempt = sqlite3_column_int(st, 8);
    j->max_attempts = sqlite3_column_int(st, 9);
    col_text(st, 10, j->worker, sizeof(j->worker));
    col_text(st, 11, j->lease, sizeof(j->lease));
    j->lease_until_ms = sqlite3_column_int64(st, 12);
    j->progress.fraction = sqlite3_column_double(st, 13);
    col_text(st, 14, j->progress.stage, sizeof(j->progress.stage));
    j->progress.revolution = sqlite3_column_int(st, 15);
    j->progress.shaft_angle_deg = sqlite3_column_type(st, 16) == SQLITE_NULL
                                      ? NAN
                                      : sqlite3_column_double(st, 16);
    j->progress.updated_ms = sqlite3_column_int64(st, 17);
    j->created_ms = sqlite3_column_int64(st, 18);
    j->started_ms = sqlite3_column_int64(st, 19);
    j->finished_ms = sqlite3_column_int64(st, 20);
    col_text(st, 21, j->error_code, sizeof(j->error_code));
    col_text(st, 22, j->error_message, sizeof(j->error_message));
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
        return fail(s, c, rc, sqlite3_sql(st));
    read_job(st, out);
    if (extra) {
        *extra = col_dup(st, JOB_NCOLS);
        if (!*extra)
            return STORE_ENOMEM;
    }
    return STORE_OK;
}

/* ---- open, close, maintenance --------------------------------------------
 */

static int user_version(struct store *s, struct conn *c, int *v)
{
    sqlite3_stmt *st;
    int rc = sqlite3_prepare_v2(c->db, "PRAGMA user_version", -1, &st, NULL);

    if (rc != SQLITE_OK)
        return fail(s, c, rc, "user_version");
    rc = sqlite3_step(st);
    if (rc == SQLITE_ROW)
        *v = sqlite3_column_int(st, 0);
    sqlite3_finalize(st);
    return rc == SQLITE_ROW ? STORE_OK : fail(s, c, rc, "user_version");
}

static int migrate(struct store *s, const struct store_options *o)
{
    struct conn *c = &s->writer;
    char sql[64];
    int have = 0, rc;
    size_t k;

    rc = user_version(s, c, &have);
    if (rc != STORE_OK)
        return rc;
    if (o->n_migrations && have > o->migrations[o->n_migrations - 1].version) {
        set_msg(s,
                "the database is at schema version %d, newer than this "
                "program knows (%d)",
                have, o->migrations[o->n_migrations - 1].version);
        return STORE_ESCHEMA;
    }
    for (k = 0; k < o->n_migrations; k++) {
        const struct store_migration *m = &o->migrations[k];

        if (m->version <= have)
            continue;
        if (m->version != have + 1) {
            set_msg(s, "migration %s: expected version %d next", m->name,
                    have + 1);
            return STORE_ESCHEMA;
        }
        rc = exec(s, c, "BEGIN IMMEDIATE");
        if (rc == STORE_OK)
            rc = exec(s, c, m->sql);
        snprintf(sql, sizeof(sql), "PRAGMA user_version = %d", m->version);
        if (rc == STORE_OK)
            rc = exec(s, c, sql);
        if (rc == STORE_OK)
            rc = exec(s, c, "COMMIT");
        if (rc != STORE_OK) {
            char why[sizeof(s->errmsg)];

            memcpy(why, s->errmsg, sizeof(why));
            if (!sqlite3_get_autocommit(c->db))
                exec(s, c, "ROLLBACK");
            set_msg(s, "migration %s: %s", m->name, why);
            return rc == STORE_ENOMEM ? rc : STORE_ESCHEMA;
        }
        have = m->version;
    }
    return STORE_OK;
}

/* journal_mode=WAL answers with the mode it ended in. */
static int set_wal(struct store *s)
{
    sqlite3_stmt *st;
    struct conn *c = &s->writer;
    int rc =
        sqlite3_prepare_v2(c->db, "PRAGMA journal_mode = WAL", -1, &st, NULL);
    const unsigned char *mode;

    if (rc != SQLITE_OK)
        return fail(s, c, rc, "journal_mode");
    rc = sqlite3_step(st);
    mode = rc == SQLITE_ROW ? sqlite3_column_text(st, 0) : NULL;
    if (!mode || strcmp((const char *)mode, "wal")) {
        rc = rc == SQLITE_ROW ? STORE_EIO : fail(s, c, rc, "journal_mode");
        if (rc == STORE_EIO)
            set_msg(s, "the database cannot use WAL mode (got %s)",
                    mode ? (const char *)mode : "nothing");
        sqlite3_finalize(st);
        return rc;
    }
    sqlite3_finalize(st);
    return STORE_OK;
}

int store_open(const char *path, const struct store_options *opt,
               struct store **out, char *msg, size_t msz)
{
    struct store_options o = *opt;
    struct store *s;
    int rc = STORE_ENOMEM, k;

    *out = NULL;
    if (o.readers <= 0)
        o.readers = 4;
    /* no global allocation statistics: they take a mutex on every
     * allocation of every connection. Refused (and harmless) once SQLite
     * is initialised. */
    sqlite3_config(SQLITE_CONFIG_MEMSTATUS, 0);
    s = calloc(1, sizeof(*s));
    if (!s) {
        snprintf(msg, msz, "out of memory");
        return STORE_ENOMEM;
    }
    pthread_mutex_init(&s->wmu, NULL);
    pthread_mutex_init(&s->pmu, NULL);
    pthread_mutex_init(&s->emu, NULL);
    pthread_cond_init(&s->pcv, NULL);
    s->readers = calloc((size_t)o.readers, sizeof(*s->readers));
    if (!s->readers)
        goto out;
    rc = conn_open(s, &s->writer, path, &o);
    if (rc == STORE_OK)
        rc = set_wal(s);
    if (rc == STORE_OK)
        rc = migrate(s, &o);
    for (k = 0; rc == STORE_OK && k < o.readers; k++) {
        rc = conn_open(s, &s->readers[k], path, &o);
        s->n_readers = k + 1;
        s->readers[k].next_free = s->free_readers;
        s->free_readers = &s->readers[k];
    }
out:
    if (rc != STORE_OK) {
        snprintf(msg, msz, "%s",
                 rc == STORE_ENOMEM && !s->errmsg[0] ? "out of memory"
                                                     : s->errmsg);
        store_close(s);
        return rc;
    }
    *out = s;
    return STORE_OK;
}

void store_close(struct store *s)
{
    int k;

    if (!s)
        return;
    for (k = 0; k < s->n_readers; k++)
        conn_close(&s->readers[k]);
    conn_close(&s->writer); /* the last one checkpoints the WAL */
    free(s->readers);
    pthread_mutex_destroy(&s->wmu);
    pthread_mutex_destroy(&s->pmu);
    pthread_mutex_destroy(&s->emu);
    pthread_cond_destroy(&s->pcv);
    free(s);
}

int store_schema_version(struct store *s, int *version)
{
    struct conn *c = reader_get(s);
    int rc = user_version(s, c, version);

    reader_put(s, c);
    return rc;
}

int store_checkpoint(struct store *s)
{
    struct conn *c = reader_get(s);
    int n_log = 0, n_done = 0;
    int rc = sqlite3_wal_checkpoint_v2(c->db, NULL, SQLITE_CHECKPOINT_PASSIVE,
                                       &n_log, &n_done);

    if (rc != SQLITE_OK && rc != SQLITE_BUSY)
        rc = fail(s, c, rc, "checkpoint");
    else
        rc = STORE_OK;
    reader_put(s, c);
    /* Under writes that never pause, a passive checkpoint never catches
     * up with the writer, so the WAL is never restarted and grows without
     * end. Past a bound, one checkpoint with the writer held back copies
     * the little that is left and truncates the file. */
    if (rc == STORE_OK && n_log > STORE_WAL_MAX_FRAMES) {
        pthread_mutex_lock(&s->wmu);
        rc = sqlite3_wal_checkpoint_v2(s->writer.db, NULL,
                                       SQLITE_CHECKPOINT_TRUNCATE, NULL, NULL);
        rc = rc == SQLITE_OK || rc == SQLITE_BUSY
                 ? STORE_OK
                 : fail(s, &s->writer, rc, "truncating checkpoint");
        pthread_mutex_unlock(&s->wmu);
    }
    return rc;
}

int store_integrity_check(struct store *s, char *msg, size_t msz)
{
    struct conn *c = reader_get(s);
    sqlite3_stmt *st;
    int rc = sqlite3_prepare_v2(c->db, "PRAGMA integrity_check", -1, &st, NULL);

    if (rc != SQLITE_OK) {
        rc = fail(s, c, rc, "integrity_check");
        snprintf(msg, msz, "cannot run integrity_check");
        goto out;
    }
    rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
        const unsigned char *t = sqlite3_column_text(st, 0);

        snprintf(msg, msz, "%s", t ? (const char *)t : "");
        rc = t && !strcmp((const char *)t, "ok") ? STORE_OK : STORE_EIO;
    } else {
        rc = fail(s, c, rc, "integrity_check");
        snprintf(msg, msz, "integrity_check failed");
    }
    sqlite3_finalize(st);
out:
    reader_put(s, c);
    return rc;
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
    sqlite3_stmt *st = stmt(s, c, S_JOB_BY_KEY);
    char id[JOB_ID_SIZE];
    int rc;

    *found = 0;
    if (!st)
        return STORE_EIO;
    bind_text(st, 1, n->owner);
    bind_text(st, 2, n->idem_key);
    rc = sqlite3_step(st);
    if (rc == SQLITE_DONE)
        return STORE_OK;
    if (rc != SQLITE_ROW)
        return fail(s, c, rc, "idempotency key");
    if (sqlite3_column_bytes(st, 1) != STORE_HASH_SIZE ||
        memcmp(sqlite3_column_blob(st, 1), n->body_hash, STORE_HASH_SIZE))
        return STORE_EMISMATCH;
    col_text(st, 0, id, sizeof(id));
    sqlite3_reset(st);
    st = stmt(s, c, S_JOB_GET);
    if (!st)
        return STORE_EIO;
    bind_text(st, 1, id);
    *found = 1;
    return step_job(s, c, st, out, NULL);
}

int store_job_insert(struct store *s, const struct store_job_new *n,
                     struct job_record *out, int *replayed)
{
    int rc;
    struct conn *c = tx_begin(s, &rc);
    sqlite3_stmt *st;

    *replayed = 0;
    if (!c)
        return rc;
    if (n->idem_key) {
        rc = find_replay(s, c, n, out, replayed);
        if (rc != STORE_OK || *replayed)
            return tx_end(s, c, rc);
    }
    st = stmt(s, c, S_JOB_INSERT);
    if (!st)
        return tx_end(s, c, STORE_EIO);
    bind_text(st, 1, n->id);
    bind_text(st, 2, n->name ? n->name : "");
    bind_text(st, 3, n->analysis ? n->analysis : "");
    bind_text(st, 4, n->case_json);
    bind_text(st, 5, n->design_id);
    if (n->design_id)
        sqlite3_bind_int(st, 6, n->design_revision);
    bind_text(st, 7, n->owner);
    bind_text(st, 8, n->idem_key);
    if (n->idem_key)
        sqlite3_bind_blob(st, 9, n->body_hash, STORE_HASH_SIZE, SQLITE_STATIC);
    sqlite3_bind_int(st, 10, n->max_attempts);
    sqlite3_bind_int64(st, 11, n->now_ms);
    rc = step_job(s, c, st, out, NULL);
    if (rc == STORE_ENOTFOUND)
        rc = STORE_EIO; /* RETURNING always yields the row */
    return tx_end(s, c, rc);
}

int store_job_get(struct store *s, const char *id, struct job_record *out,
                  char **case_json)
{
    struct conn *c = reader_get(s);
    sqlite3_stmt *st = stmt(s, c, case_json ? S_JOB_GET_CASE : S_JOB_GET);
    int rc = STORE_EIO;

    if (case_json)
        *case_json = NULL;
    if (st) {
        bind_text(st, 1, id);
        rc = step_job(s, c, st, out, case_json);
    }
    reader_put(s, c);
    return rc;
}

int store_job_list(struct store *s, const struct store_job_filter *f,
                   struct job_record *out, int *n)
{
    struct conn *c = reader_get(s);
    sqlite3_stmt *st = stmt(s, c, S_JOB_LIST);
    int rc = STORE_EIO;

    *n = 0;
    if (!st)
        goto out;
    sqlite3_bind_int64(st, 1, f->before_seq > 0 ? f->before_seq : INT64_MAX);
    sqlite3_bind_int(st, 2, (int)f->state_mask);
    bind_text(st, 3, f->design_id);
    sqlite3_bind_int(st, 4, f->limit);
    for (rc = sqlite3_step(st); rc == SQLITE_ROW && *n < f->limit;
         rc = sqlite3_step(st))
        read_job(st, &out[(*n)++]);
    rc = rc == SQLITE_DONE || rc == SQLITE_ROW ? STORE_OK
                                               : fail(s, c, rc, "job list");
out:
    reader_put(s, c);
    return rc;
}

int store_job_counts(struct store *s, int64_t counts[JOB_NSTATES])
{
    struct conn *c = reader_get(s);
    sqlite3_stmt *st = stmt(s, c, S_JOB_COUNTS);
    enum job_state state;
    char name[16];
    int rc = STORE_EIO;

    memset(counts, 0, JOB_NSTATES * sizeof(counts[0]));
    if (!st)
        goto out;
    for (rc = sqlite3_step(st); rc == SQLITE_ROW; rc = sqlite3_step(st)) {
        col_text(st, 0, name, sizeof(name));
        if (job_json_state_parse(name, &state) == 0)
            counts[state] = sqlite3_column_int64(st, 1);
    }
    rc = rc == SQLITE_DONE ? STORE_OK : fail(s, c, rc, "job counts");
out:
    reader_put(s, c);
    return rc;
}

int store_job_claim(struct store *s, const char *worker, const char *lease,
                    int64_t lease_ms, int64_t now_ms, struct job_record *out,
                    char **case_json)
{
    int rc;
    struct conn *c;
    sqlite3_stmt *st = tx_stmt(s, S_JOB_CLAIM, &c, &rc);

    *case_json = NULL;
    if (!st)
        return rc;
    bind_text(st, 1, worker);
    bind_text(st, 2, lease);
    sqlite3_bind_int64(st, 3, now_ms + lease_ms);
    sqlite3_bind_int64(st, 4, now_ms);
    rc = step_job(s, c, st, out, case_json);
    if (rc != STORE_OK && *case_json) {
        free(*case_json);
        *case_json = NULL;
    }
    /* nothing queued: nothing changed, and the empty commit is cheap */
    rc = tx_end(s, c, rc == STORE_ENOTFOUND ? STORE_OK : rc);
    if (rc == STORE_OK && !*case_json)
        rc = STORE_ENOTFOUND;
    return rc;
}

/* After an update by (id, lease) matched nothing: STORE_ENOTFOUND if the
 * job does not exist, else STORE_ECONFLICT (the lease is not current). */
static int lease_miss(struct store *s, struct conn *c, const char *id,
                      struct job_record *out)
{
    sqlite3_stmt *st = stmt(s, c, S_JOB_GET);
    int rc;

    if (!st)
        return STORE_EIO;
    bind_text(st, 1, id);
    rc = step_job(s, c, st, out, NULL);
    return rc == STORE_OK ? STORE_ECONFLICT : rc;
}

int store_job_heartbeat(struct store *s, const char *id, const char *lease,
                        const struct job_progress *p, int64_t lease_ms,
                        int64_t now_ms, struct job_record *out)
{
    int rc;
    struct conn *c;
    sqlite3_stmt *st = tx_stmt(s, S_JOB_BEAT, &c, &rc);

    if (!st)
        return rc;
    bind_text(st, 1, id);
    bind_text(st, 2, lease);
    sqlite3_bind_int64(st, 3, now_ms + lease_ms);
    sqlite3_bind_double(st, 4, p->fraction);
    bind_text(st, 5, p->stage);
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
    return tx_end(s, c, rc);
}

static int insert_arrays(struct store *s, struct conn *c, const char *id,
                         const struct run_array *a, size_t n, int field)
{
    sqlite3_stmt *st = stmt(s, c, field ? S_FIELD_INSERT : S_SERIES_INSERT);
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
        bind_text(st, i++, id);
        sqlite3_bind_int64(st, i++, (sqlite3_int64)k);
        if (field)
            bind_text(st, i++, a[k].gap);
        bind_text(st, i++, a[k].quantity);
        bind_text(st, i++, a[k].unit);
        if (field) {
            sqlite3_bind_double(st, i++, a[k].angle_deg);
            sqlite3_bind_int(st, i++, a[k].shape[0]);
            sqlite3_bind_int(st, i++, a[k].shape[1]);
        } else {
            sqlite3_bind_int64(st, i++, (sqlite3_int64)a[k].n);
        }
        sqlite3_bind_blob64(st, i, le, 4 * a[k].n, SQLITE_STATIC);
        rc = step_done(s, c, st, field ? "field" : "series");
        sqlite3_reset(st);
    }
    free(le);
    return rc;
}

static int insert_result(struct store *s, struct conn *c, const char *id,
                         const struct worker_result *r, int64_t now_ms)
{
    sqlite3_stmt *st = stmt(s, c, S_RESULT_INSERT);
    int rc;

    if (!st)
        return STORE_EIO;
    bind_text(st, 1, id);
    bind_text(st, 2, r->summary_json);
    sqlite3_bind_int64(st, 3, now_ms);
    rc = step_done(s, c, st, "result");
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
    struct conn *c = tx_begin(s, &rc);
    sqlite3_stmt *st;

    if (!c)
        return rc;
    if (r->outcome == WORKER_RELEASED) {
        st = stmt(s, c, S_JOB_RELEASE);
        if (!st)
            return tx_end(s, c, STORE_EIO);
        bind_text(st, 1, id);
        bind_text(st, 2, r->lease);
        sqlite3_bind_int64(st, 3, now_ms);
    } else {
        st = stmt(s, c, S_JOB_END);
        if (!st)
            return tx_end(s, c, STORE_EIO);
        bind_text(st, 1, id);
        bind_text(st, 2, r->lease);
        bind_text(st, 3, end_state[r->outcome]);
        sqlite3_bind_int64(st, 4, now_ms);
        if (r->outcome == WORKER_FAILED) {
            bind_text(st, 5, r->error_code);
            bind_text(st, 6, r->error_message);
        }
    }
    rc = step_job(s, c, st, out, NULL);
    sqlite3_reset(st);
    if (rc == STORE_ENOTFOUND)
        rc = lease_miss(s, c, id, out);
    else if (rc == STORE_OK && r->outcome == WORKER_SUCCEEDED)
        rc = insert_result(s, c, id, r, now_ms);
    return tx_end(s, c, rc);
}

int store_job_cancel(struct store *s, const char *id, int64_t now_ms,
                     struct job_record *out)
{
    int rc;
    struct conn *c;
    sqlite3_stmt *st = tx_stmt(s, S_JOB_CANCEL, &c, &rc);

    if (!st)
        return rc;
    bind_text(st, 1, id);
    sqlite3_bind_int64(st, 2, now_ms);
    rc = step_job(s, c, st, out, NULL);
    sqlite3_reset(st);
    if (rc == STORE_ENOTFOUND) {
        st = stmt(s, c, S_JOB_GET);
        if (!st)
            return tx_end(s, c, STORE_EIO);
        bind_text(st, 1, id);
        rc = step_job(s, c, st, out, NULL);
        if (rc == STORE_OK && out->state != JOB_CANCELLING)
            rc = STORE_ECONFLICT;
    }
    return tx_end(s, c, rc);
}

int store_job_expire(struct store *s, int64_t now_ms, const char *worker_glob,
                     const char *reason, store_job_fn fn, void *ctx, int *n)
{
    int rc, count = 0, step;
    struct conn *c;
    sqlite3_stmt *st = tx_stmt(s, S_JOB_EXPIRE, &c, &rc);
    struct job_record j;

    if (n)
        *n = 0;
    if (!st)
        return rc;
    sqlite3_bind_int64(st, 1, now_ms);
    bind_text(st, 2, worker_glob);
    bind_text(st, 3, reason);
    /* with a glob, only the named workers' leases, expired or not */
    sqlite3_bind_int64(st, 4, worker_glob ? INT64_MIN : now_ms);
    for (step = sqlite3_step(st); step == SQLITE_ROW; step = sqlite3_step(st)) {
        read_job(st, &j);
        if (fn)
            fn(ctx, &j);
        count++;
    }
    rc = step == SQLITE_DONE ? STORE_OK : fail(s, c, step, "expire leases");
    if (n)
        *n = count;
    return tx_end(s, c, rc);
}

int store_job_release(struct store *s, const char *worker_glob, int64_t now_ms,
                      int *n)
{
    int rc;
    struct conn *c;
    sqlite3_stmt *st = tx_stmt(s, S_JOB_RELEASE_BY_WORKER, &c, &rc);

    *n = 0;
    if (!st)
        return rc;
    bind_text(st, 1, worker_glob);
    sqlite3_bind_int64(st, 3, now_ms);
    rc = step_done(s, c, st, "release leases");
    *n = rc == STORE_OK ? sqlite3_changes(c->db) : 0;
    return tx_end(s, c, rc);
}

int store_job_lease_grace(struct store *s, const char *local_glob,
                          int64_t until_ms)
{
    int rc;
    struct conn *c;
    sqlite3_stmt *st = tx_stmt(s, S_JOB_GRACE, &c, &rc);

    if (!st)
        return rc;
    bind_text(st, 1, local_glob);
    sqlite3_bind_int64(st, 2, until_ms);
    rc = step_done(s, c, st, "lease grace");
    return tx_end(s, c, rc);
}

/* ---- results -------------------------------------------------------------
 */

int store_result_get(struct store *s, const char *id, char **summary_json)
{
    struct conn *c = reader_get(s);
    sqlite3_stmt *st = stmt(s, c, S_RESULT_GET);
    int rc = STORE_EIO;

    *summary_json = NULL;
    if (!st)
        goto out;
    bind_text(st, 1, id);
    rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
        *summary_json = col_dup(st, 0);
        rc = *summary_json ? STORE_OK : STORE_ENOMEM;
    } else {
        rc = rc == SQLITE_DONE ? STORE_ENOTFOUND : fail(s, c, rc, "result");
    }
out:
    reader_put(s, c);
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
    struct conn *c = reader_get(s);
    sqlite3_stmt *st = stmt(s, c, S_SERIES_GET);
    size_t cap = 0;
    int rc = STORE_EIO, step = SQLITE_DONE;
    char name[48];

    *out = NULL;
    *n = 0;
    if (!st)
        goto out;
    bind_text(st, 1, id);
    sqlite3_bind_int(st, 2, meta_only);
    rc = STORE_OK;
    for (step = sqlite3_step(st); rc == STORE_OK && step == SQLITE_ROW;
         step = sqlite3_step(st)) {
        struct run_array *a;

        col_text(st, 0, name, sizeof(name));
        if (!name_wanted(name, names, n_names))
            continue;
        a = push_array(out, n, &cap);
        if (!a) {
            rc = STORE_ENOMEM;
            break;
        }
        memcpy(a->quantity, name, sizeof(a->quantity));
        col_text(st, 1, a->unit, sizeof(a->unit));
        a->rank = 1;
        a->n = (size_t)sqlite3_column_int64(st, 2);
        a->shape[0] = (int)a->n;
        a->shape[1] = 1;
        if (!meta_only)
            rc = read_blob(st, 3, a);
    }
    if (rc == STORE_OK && step != SQLITE_DONE)
        rc = fail(s, c, step, "series");
out:
    reader_put(s, c);
    if (rc != STORE_OK) {
        worker_json_arrays_free(*out, *n);
        *out = NULL;
        *n = 0;
    }
    return rc;
}

static void read_field_meta(sqlite3_stmt *st, struct run_array *a)
{
    col_text(st, 0, a->gap, sizeof(a->gap));
    col_text(st, 1, a->quantity, sizeof(a->quantity));
    col_text(st, 2, a->unit, sizeof(a->unit));
    a->angle_deg = sqlite3_column_double(st, 3);
    a->rank = 2;
    a->shape[0] = sqlite3_column_int(st, 4);
    a->shape[1] = sqlite3_column_int(st, 5);
    a->n = (size_t)a->shape[0] * (size_t)a->shape[1];
}

int store_fields_list(struct store *s, const char *id, struct run_array **out,
                      size_t *n)
{
    struct conn *c = reader_get(s);
    sqlite3_stmt *st = stmt(s, c, S_FIELDS_LIST);
    size_t cap = 0;
    int rc = STORE_EIO, step = SQLITE_DONE;

    *out = NULL;
    *n = 0;
    if (!st)
        goto out;
    bind_text(st, 1, id);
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
        rc = fail(s, c, step, "fields");
out:
    reader_put(s, c);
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
    struct conn *c = reader_get(s);
    sqlite3_stmt *st = stmt(s, c, S_FIELD_GET);
    int rc = STORE_EIO;

    memset(out, 0, sizeof(*out));
    if (!st)
        goto out;
    bind_text(st, 1, id);
    bind_text(st, 2, gap);
    bind_text(st, 3, quantity);
    if (isfinite(angle_deg))
        sqlite3_bind_double(st, 4, angle_deg);
    rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
        read_field_meta(st, out);
        rc = read_blob(st, 6, out);
    } else {
        rc = rc == SQLITE_DONE ? STORE_ENOTFOUND : fail(s, c, rc, "field");
    }
out:
    reader_put(s, c);
    return rc;
}

/* ---- designs -------------------------------------------------------------
 */

static void read_design(sqlite3_stmt *st, struct design_record *d)
{
    memset(d, 0, sizeof(*d));
    col_text(st, 0, d->id, sizeof(d->id));
    d->seq = sqlite3_column_int64(st, 1);
    d->revision = sqlite3_column_int(st, 2);
    d->latest_revision = sqlite3_column_int(st, 3);
    col_text(st, 4, d->name, sizeof(d->name));
    col_text(st, 5, d->description, sizeof(d->description));
    d->created_ms = sqlite3_column_int64(st, 6);
    d->updated_ms = sqlite3_column_int64(st, 7);
}

static int insert_revision(struct store *s, struct conn *c, const char *id,
                           int revision, const struct design_input *in,
                           int64_t now_ms)
{
    sqlite3_stmt *st = stmt(s, c, S_REVISION_INSERT);
    int rc;

    if (!st)
        return STORE_EIO;
    bind_text(st, 1, id);
    sqlite3_bind_int(st, 2, revision);
    bind_text(st, 3, in->name);
    bind_text(st, 4, in->description);
    bind_text(st, 5, in->machine_json);
    sqlite3_bind_int64(st, 6, now_ms);
    rc = step_done(s, c, st, "design revision");
    sqlite3_reset(st);
    return rc;
}

/* Reads revision of design id on connection c. */
static int design_read(struct store *s, struct conn *c, const char *id,
                       int revision, struct design_record *out,
                       char **machine_json)
{
    sqlite3_stmt *st = stmt(s, c, S_DESIGN_GET);
    int rc;

    if (!st)
        return STORE_EIO;
    bind_text(st, 1, id);
    sqlite3_bind_int(st, 2, revision);
    rc = sqlite3_step(st);
    if (rc == SQLITE_DONE)
        rc = STORE_ENOTFOUND;
    else if (rc != SQLITE_ROW)
        rc = fail(s, c, rc, "design");
    else
        rc = STORE_OK;
    if (rc == STORE_OK) {
        read_design(st, out);
        if (machine_json) {
            *machine_json = col_dup(st, 8);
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
    sqlite3_stmt *st = tx_stmt(s, S_DESIGN_INSERT, &c, &rc);

    if (!st)
        return rc;
    bind_text(st, 1, id);
    sqlite3_bind_int64(st, 2, now_ms);
    rc = step_done(s, c, st, "design");
    sqlite3_reset(st);
    if (rc == STORE_OK)
        rc = insert_revision(s, c, id, 1, in, now_ms);
    if (rc == STORE_OK)
        rc = design_read(s, c, id, 1, out, NULL);
    return tx_end(s, c, rc);
}

int store_design_get(struct store *s, const char *id, int revision,
                     struct design_record *out, char **machine_json)
{
    struct conn *c = reader_get(s);
    int rc;

    if (machine_json)
        *machine_json = NULL;
    rc = design_read(s, c, id, revision, out, machine_json);
    reader_put(s, c);
    return rc;
}

/* The latest revision of a live design id: STORE_OK, STORE_ENOTFOUND, or
 * STORE_ECONFLICT if expected is not 0 and not the latest. */
static int design_check(struct store *s, struct conn *c, const char *id,
                        int expected, int *latest)
{
    sqlite3_stmt *st = stmt(s, c, S_DESIGN_LATEST);
    int rc;

    if (!st)
        return STORE_EIO;
    bind_text(st, 1, id);
    rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
        *latest = sqlite3_column_int(st, 0);
        rc = expected && expected != *latest ? STORE_ECONFLICT : STORE_OK;
    } else {
        rc = rc == SQLITE_DONE ? STORE_ENOTFOUND : fail(s, c, rc, "design");
    }
    sqlite3_reset(st);
    return rc;
}

static int design_write(struct store *s, struct conn *c, enum stmt_id id_st,
                        const char *id, int64_t now_ms)
{
    sqlite3_stmt *st = stmt(s, c, id_st);
    int rc;

    if (!st)
        return STORE_EIO;
    bind_text(st, 1, id);
    sqlite3_bind_int64(st, 2, now_ms);
    rc = step_done(s, c, st, "design");
    sqlite3_reset(st);
    return rc;
}

int store_design_update(struct store *s, const char *id, int expected,
                        const struct design_input *in, int64_t now_ms,
                        struct design_record *out)
{
    int rc, latest = 0;
    struct conn *c = tx_begin(s, &rc);

    if (!c)
        return rc;
    rc = design_check(s, c, id, expected, &latest);
    if (rc == STORE_OK)
        rc = design_write(s, c, S_DESIGN_BUMP, id, now_ms);
    if (rc == STORE_OK)
        rc = insert_revision(s, c, id, latest + 1, in, now_ms);
    if (rc == STORE_OK)
        rc = design_read(s, c, id, latest + 1, out, NULL);
    return tx_end(s, c, rc);
}

int store_design_delete(struct store *s, const char *id, int expected,
                        int64_t now_ms)
{
    int rc, latest = 0;
    struct conn *c = tx_begin(s, &rc);

    if (!c)
        return rc;
    rc = design_check(s, c, id, expected, &latest);
    if (rc == STORE_OK)
        rc = design_write(s, c, S_DESIGN_DELETE, id, now_ms);
    return tx_end(s, c, rc);
}

int store_design_list(struct store *s, int64_t before_seq, int limit,
                      struct design_record *out, int *n)
{
    struct conn *c = reader_get(s);
    sqlite3_stmt *st = stmt(s, c, S_DESIGN_LIST);
    int rc = STORE_EIO;

    *n = 0;
    if (!st)
        goto out;
    sqlite3_bind_int64(st, 1, before_seq > 0 ? before_seq : INT64_MAX);
    sqlite3_bind_int(st, 2, limit);
    for (rc = sqlite3_step(st); rc == SQLITE_ROW && *n < limit;
         rc = sqlite3_step(st))
        read_design(st, &out[(*n)++]);
    rc = rc == SQLITE_DONE || rc == SQLITE_ROW ? STORE_OK
                                               : fail(s, c, rc, "designs");
out:
    reader_put(s, c);
    return rc;
}

/* ---- tokens --------------------------------------------------------------
 */

static void read_token(sqlite3_stmt *st, struct store_token *t, int with_hash)
{
    memset(t, 0, sizeof(*t));
    col_text(st, 0, t->id, sizeof(t->id));
    col_text(st, 1, t->role, sizeof(t->role));
    col_text(st, 2, t->name, sizeof(t->name));
    if (with_hash && sqlite3_column_bytes(st, 3) == STORE_HASH_SIZE)
        memcpy(t->hash, sqlite3_column_blob(st, 3), STORE_HASH_SIZE);
    t->created_ms = sqlite3_column_int64(st, 4);
    t->revoked_ms = sqlite3_column_int64(st, 5);
}

int store_token_insert(struct store *s, const struct store_token *t)
{
    int rc;
    struct conn *c;
    sqlite3_stmt *st = tx_stmt(s, S_TOKEN_INSERT, &c, &rc);

    if (!st)
        return rc;
    bind_text(st, 1, t->id);
    sqlite3_bind_blob(st, 2, t->hash, STORE_HASH_SIZE, SQLITE_STATIC);
    bind_text(st, 3, t->role);
    bind_text(st, 4, t->name);
    sqlite3_bind_int64(st, 5, t->created_ms);
    rc = step_done(s, c, st, "token");
    return tx_end(s, c, rc);
}

int store_token_get(struct store *s, const char *id, struct store_token *t)
{
    struct conn *c = reader_get(s);
    sqlite3_stmt *st = stmt(s, c, S_TOKEN_GET);
    int rc = STORE_EIO;

    if (!st)
        goto out;
    bind_text(st, 1, id);
    rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
        read_token(st, t, 1);
        rc = STORE_OK;
    } else {
        rc = rc == SQLITE_DONE ? STORE_ENOTFOUND : fail(s, c, rc, "token");
    }
out:
    reader_put(s, c);
    return rc;
}

int store_token_list(struct store *s, struct store_token *out, int cap, int *n)
{
    struct conn *c = reader_get(s);
    sqlite3_stmt *st = stmt(s, c, S_TOKEN_LIST);
    int rc = STORE_EIO;

    *n = 0;
    if (!st)
        goto out;
    for (rc = sqlite3_step(st); rc == SQLITE_ROW && *n < cap;
         rc = sqlite3_step(st))
        read_token(st, &out[(*n)++], 0);
    rc = rc == SQLITE_DONE || rc == SQLITE_ROW ? STORE_OK
                                               : fail(s, c, rc, "tokens");
out:
    reader_put(s, c);
    return rc;
}

int store_token_revoke(struct store *s, const char *id, int64_t now_ms)
{
    int rc;
    struct conn *c;
    sqlite3_stmt *st = tx_stmt(s, S_TOKEN_REVOKE, &c, &rc);

    if (!st)
        return rc;
    bind_text(st, 1, id);
    sqlite3_bind_int64(st, 2, now_ms);
    rc = step_done(s, c, st, "token revoke");
    if (rc == STORE_OK && sqlite3_changes(c->db) == 0)
        rc = STORE_ENOTFOUND;
    return tx_end(s, c, rc);
}

/* ---- fault injection -----------------------------------------------------
 */

static sqlite3_mem_methods fault_base;
static atomic_long fault_countdown; /* > 0: allocations left before failing */
static atomic_int fault_on;

static int fault_hit(void)
{
    if (!atomic_load(&fault_on))
        return 0;
    return atomic_fetch_sub(&fault_countdown, 1) <= 1;
}

static void *fault_malloc(int n)
{
    return fault_hit() ? NULL : fault_base.xMalloc(n);
}

static void *fault_realloc(void *p, int n)
{
    return fault_hit() ? NULL : fault_base.xRealloc(p, n);
}

int store_fault_inject(long n)
{
    static sqlite3_mem_methods m;
    int rc;

    if (n <= 0) {
        atomic_store(&fault_on, 0);
        return STORE_OK;
    }
    if (!fault_base.xMalloc) {
        rc = sqlite3_shutdown();
        if (rc == SQLITE_OK)
            rc = sqlite3_config(SQLITE_CONFIG_GETMALLOC, &fault_base);
        m = fault_base;
        m.xMalloc = fault_malloc;
        m.xRealloc = fault_realloc;
        if (rc == SQLITE_OK)
            rc = sqlite3_config(SQLITE_CONFIG_MALLOC, &m);
        if (rc == SQLITE_OK)
            rc = sqlite3_initialize();
        if (rc != SQLITE_OK)
            return STORE_EIO;
    }
    atomic_store(&fault_countdown, n);
    atomic_store(&fault_on, 1);
    return STORE_OK;
}
