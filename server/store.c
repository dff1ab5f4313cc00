/*
 * store.c: the SQLite store (see store.h): connections, transactions,
 * errors, opening and migrating the database, maintenance, and the
 * allocation fault injector. The jobs and their results are in
 * store_jobs.c, designs in store_designs.c, tokens in store_tokens.c;
 * store_int.h is what they share, and these four are the only files that
 * see SQLite.
 *
 * Connections: one writer, guarded by wmu, that every write transaction
 * uses; and a pool of readers handed out under pmu. Each connection
 * prepares its statements on first use and keeps them (the table STMTS
 * of store_int.h is the whole SQL of the service apart from the
 * migrations). Invariants: a connection is used by one thread at a time;
 * a statement is reset before its connection goes back; every write is
 * inside BEGIN IMMEDIATE ... COMMIT and rolled back on any failure.
 */
#include <pthread.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/statvfs.h>

#include "store_int.h"

/* WAL frames (4 KiB pages) past which store_checkpoint() truncates it */
#define STORE_WAL_MAX_FRAMES 65536

static const char *const stmt_sql[] = {
#define STMT_SQL(name, sql) sql,
    STMTS(STMT_SQL)
#undef STMT_SQL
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
    case SQLITE_FULL:
        return STORE_EFULL;
    case SQLITE_IOERR:
        return STORE_EDISK;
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
int store__fail(struct store *s, struct conn *c, int sqlite_rc,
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
sqlite3_stmt *store__stmt(struct store *s, struct conn *c, enum stmt_id id)
{
    int rc;

    if (!c->st[id]) {
        rc = sqlite3_prepare_v3(c->db, stmt_sql[id], -1,
                                SQLITE_PREPARE_PERSISTENT, &c->st[id], NULL);
        if (rc != SQLITE_OK) {
            store__fail(s, c, rc, stmt_sql[id]);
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
        rc = store__fail(s, c, rc, path);
        conn_close(c);
        return rc;
    }
    sqlite3_extended_result_codes(c->db, 1);
    rc = sqlite3_busy_timeout(c->db, o->busy_timeout_ms > 0 ? o->busy_timeout_ms
                                                            : 5000);
    if (rc != SQLITE_OK)
        return store__fail(s, c, rc, "busy_timeout");
    snprintf(sql, sizeof(sql),
             "PRAGMA foreign_keys = ON; PRAGMA synchronous = %s; "
             "PRAGMA wal_autocheckpoint = %d;",
             o->sync_full ? "FULL" : "NORMAL", o->manual_checkpoint ? 0 : 1000);
    return exec(s, c, sql);
}

struct conn *store__reader_get(struct store *s)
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

void store__reader_put(struct store *s, struct conn *c)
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

int store__step_done(struct store *s, struct conn *c, sqlite3_stmt *st,
                     const char *what)
{
    int rc = sqlite3_step(st);

    if (rc != SQLITE_DONE && rc != SQLITE_ROW)
        return store__fail(s, c, rc, what);
    return STORE_OK;
}

static int run_simple(struct store *s, struct conn *c, enum stmt_id id)
{
    sqlite3_stmt *st = store__stmt(s, c, id);
    int rc;

    if (!st)
        return STORE_EIO;
    rc = store__step_done(s, c, st, stmt_sql[id]);
    sqlite3_reset(st);
    return rc;
}

/* Takes the writer and opens BEGIN IMMEDIATE; on success the caller ends
 * with store__tx_end(). */
struct conn *store__tx_begin(struct store *s, int *rc)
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
int store__tx_end(struct store *s, struct conn *c, int rc)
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
 * otherwise the caller ends it with store__tx_end(). */
sqlite3_stmt *store__tx_stmt(struct store *s, enum stmt_id id, struct conn **c,
                             int *rc)
{
    sqlite3_stmt *st;

    *c = store__tx_begin(s, rc);
    if (!*c)
        return NULL;
    st = store__stmt(s, *c, id);
    if (!st)
        *rc = store__tx_end(s, *c, STORE_EIO);
    return st;
}

/* ---- binding and reading -------------------------------------------------
 */

int store__bind_text(sqlite3_stmt *st, int i, const char *v)
{
    if (!v)
        return sqlite3_bind_null(st, i);
    return sqlite3_bind_text(st, i, v, -1, SQLITE_STATIC);
}

void store__col_text(sqlite3_stmt *st, int i, char *buf, size_t size)
{
    const unsigned char *t = sqlite3_column_text(st, i);

    snprintf(buf, size, "%s", t ? (const char *)t : "");
}

/* A malloc'd copy of text column i, or NULL (out of memory or NULL). */
char *store__col_dup(sqlite3_stmt *st, int i)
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

/* ---- open, close, maintenance --------------------------------------------
 */

static int user_version(struct store *s, struct conn *c, int *v)
{
    sqlite3_stmt *st;
    int rc = sqlite3_prepare_v2(c->db, "PRAGMA user_version", -1, &st, NULL);

    if (rc != SQLITE_OK)
        return store__fail(s, c, rc, "user_version");
    rc = sqlite3_step(st);
    if (rc == SQLITE_ROW)
        *v = sqlite3_column_int(st, 0);
    sqlite3_finalize(st);
    return rc == SQLITE_ROW ? STORE_OK : store__fail(s, c, rc, "user_version");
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
        return store__fail(s, c, rc, "journal_mode");
    rc = sqlite3_step(st);
    mode = rc == SQLITE_ROW ? sqlite3_column_text(st, 0) : NULL;
    if (!mode || strcmp((const char *)mode, "wal")) {
        rc = rc == SQLITE_ROW ? STORE_EIO
                              : store__fail(s, c, rc, "journal_mode");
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
    pthread_mutex_init(&s->gmu, NULL);
    pthread_cond_init(&s->gcv, NULL);
    s->group_commit = o.group_commit;
    s->readers = calloc((size_t)o.readers, sizeof(*s->readers));
    if (!s->readers)
        goto out;
    rc = conn_open(s, &s->writer, path, &o);
    if (rc == STORE_OK)
        rc = set_wal(s);
    if (rc == STORE_OK)
        rc = migrate(s, &o);
    if (rc == STORE_OK && o.max_pages > 0) {
        char sql[64];

        snprintf(sql, sizeof(sql), "PRAGMA max_page_count = %ld", o.max_pages);
        rc = exec(s, &s->writer, sql);
    }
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
    pthread_mutex_destroy(&s->gmu);
    pthread_cond_destroy(&s->gcv);
    free(s);
}

int store_schema_version(struct store *s, int *version)
{
    struct conn *c = store__reader_get(s);
    int rc = user_version(s, c, version);

    store__reader_put(s, c);
    return rc;
}

int store_checkpoint(struct store *s)
{
    struct conn *c = store__reader_get(s);
    int n_log = 0, n_done = 0;
    int rc = sqlite3_wal_checkpoint_v2(c->db, NULL, SQLITE_CHECKPOINT_PASSIVE,
                                       &n_log, &n_done);

    if (rc != SQLITE_OK && rc != SQLITE_BUSY)
        rc = store__fail(s, c, rc, "checkpoint");
    else
        rc = STORE_OK;
    store__reader_put(s, c);
    /* Under writes that never pause, a passive checkpoint never catches
     * up with the writer, so the WAL is never restarted and grows without
     * end. Past a bound, one checkpoint with the writer held back copies
     * the little that is left and truncates the file. */
    if (rc == STORE_OK && n_log > STORE_WAL_MAX_FRAMES)
        rc = store_checkpoint_truncate(s);
    return rc;
}

int store_checkpoint_truncate(struct store *s)
{
    int rc;

    pthread_mutex_lock(&s->wmu);
    rc = sqlite3_wal_checkpoint_v2(s->writer.db, NULL,
                                   SQLITE_CHECKPOINT_TRUNCATE, NULL, NULL);
    rc = rc == SQLITE_OK || rc == SQLITE_BUSY
             ? STORE_OK
             : store__fail(s, &s->writer, rc, "truncating checkpoint");
    pthread_mutex_unlock(&s->wmu);
    return rc;
}

int store_disk(struct store *s, int64_t *db_bytes, int64_t *free_bytes)
{
    const char *path = sqlite3_db_filename(s->writer.db, "main");
    char wal[4096];
    struct statvfs fs;
    struct stat st;

    *db_bytes = *free_bytes = 0;
    if (!path || !*path)
        return STORE_EIO;
    if (stat(path, &st) == 0)
        *db_bytes += st.st_size;
    snprintf(wal, sizeof(wal), "%s-wal", path);
    if (stat(wal, &st) == 0)
        *db_bytes += st.st_size;
    if (statvfs(path, &fs) != 0)
        return STORE_EIO;
    *free_bytes = (int64_t)fs.f_bavail * (int64_t)fs.f_frsize;
    return STORE_OK;
}

int store_integrity_check(struct store *s, char *msg, size_t msz)
{
    struct conn *c = store__reader_get(s);
    sqlite3_stmt *st;
    int rc = sqlite3_prepare_v2(c->db, "PRAGMA integrity_check", -1, &st, NULL);

    if (rc != SQLITE_OK) {
        rc = store__fail(s, c, rc, "integrity_check");
        snprintf(msg, msz, "cannot run integrity_check");
        goto out;
    }
    rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
        const unsigned char *t = sqlite3_column_text(st, 0);

        snprintf(msg, msz, "%s", t ? (const char *)t : "");
        rc = t && !strcmp((const char *)t, "ok") ? STORE_OK : STORE_EIO;
    } else {
        rc = store__fail(s, c, rc, "integrity_check");
        snprintf(msg, msz, "integrity_check failed");
    }
    sqlite3_finalize(st);
out:
    store__reader_put(s, c);
    return rc;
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
