/*
 * store_int.h: what the files of the store share (store.c, store_jobs.c,
 * store_designs.c, store_tokens.c, store_studies.c, store_matrices.c)
 * and nothing else includes: the SQL of every statement, the connections, and
 * the helpers of store.c that run statements inside transactions. Not
 * thread-safe by itself: a connection belongs to one thread between
 * store__reader_get()/store__reader_put() or store__tx_begin()/store__tx_end().
 */
#ifndef SWASHGAP_STORE_INT_H
#define SWASHGAP_STORE_INT_H

#include <pthread.h>
#include <stddef.h>

#include <sqlite3.h>

#include "store.h"
#include "store_sql_matrices.h"
#include "store_sql_studies.h"

#define JOB_COLS                                                               \
    "id, seq, state, version, name, analysis, design_id, design_revision, "    \
    "attempt, max_attempts, worker, lease, lease_until_ms, "                   \
    "progress_fraction, progress_stage, progress_revolution, "                 \
    "progress_angle_deg, progress_ms, created_ms, started_ms, finished_ms, "   \
    "error_code, error_message, kept, owner, study_id, study_point"
#define JOB_NCOLS 27

/* Maps a state column to its bit for store_job_filter.state_mask. */
#define STATE_BIT                                                              \
    "(CASE state WHEN 'queued' THEN 1 WHEN 'running' THEN 2 "                  \
    "WHEN 'cancelling' THEN 4 WHEN 'succeeded' THEN 8 WHEN 'failed' THEN 16 "  \
    "WHEN 'cancelled' THEN 32 END)"

#define DESIGN_COLS                                                            \
    "d.id, d.seq, r.revision, d.revision, r.name, r.description, "             \
    "d.created_ms, r.created_ms, d.owner"
#define DESIGN_NCOLS 9

/* Clears a job's lease, leaving the rest to the statement. */
#define NO_LEASE                                                               \
    "worker = NULL, lease = NULL, lease_until_ms = NULL, claimed_ms = NULL"
/* Clears the lease of a job its worker ended, which keeps the worker's
 * name (a Slurm worker's carries its job id): every statement that
 * looks a lease up by worker also asks for a running job. */
#define END_LEASE "lease = NULL, lease_until_ms = NULL, claimed_ms = NULL"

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

/* Fair claiming (migrations/0003_studies.sql): the oldest queued job of
 * the lane served longest ago; NULL if the lanes hold no queued job. */
#define FAIR_PICK                                                              \
    "(SELECT s FROM (SELECT l.served AS sv, (SELECT min(seq) FROM jobs q "     \
    "WHERE q.lane = l.lane AND q.state = 'queued') AS s FROM lanes l) "        \
    "WHERE s IS NOT NULL ORDER BY sv, s LIMIT 1)"

#define STMTS(X)                                                               \
    X(S_BEGIN, "BEGIN IMMEDIATE")                                              \
    X(S_COMMIT, "COMMIT")                                                      \
    X(S_ROLLBACK, "ROLLBACK")                                                  \
    X(S_SAVEPOINT, "SAVEPOINT one_job")                                        \
    X(S_RELEASE, "RELEASE one_job")                                            \
    X(S_ROLLBACK_TO, "ROLLBACK TO one_job")                                    \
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
                  "AND (?5 IS NULL OR study_id = ?5) "                         \
                  "AND (?6 IS NULL OR owner = ?6) "                            \
                  "ORDER BY seq DESC LIMIT ?4")                                \
    X(S_JOB_COUNTS, "SELECT state, count(*) FROM jobs GROUP BY state")         \
    X(S_JOB_COUNTS_ACTIVE,                                                     \
      "SELECT state, count(*) FROM jobs WHERE state IN ('queued', "            \
      "'running', 'cancelling') GROUP BY state")                               \
    X(S_JOB_CLAIM,                                                             \
      "UPDATE jobs SET state = 'running', attempt = attempt + 1, "             \
      "worker = ?1, lease = ?2, lease_until_ms = ?3, claimed_ms = ?4, "        \
      "started_ms = coalesce(started_ms, ?4), version = version + 1 "          \
      "WHERE seq = coalesce(" FAIR_PICK ", (SELECT seq FROM jobs WHERE "       \
      "state = 'queued' ORDER BY seq LIMIT 1)) RETURNING " JOB_COLS            \
      ", case_json")                                                           \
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
      "'succeeded' THEN 'done' ELSE progress_stage END, " END_LEASE            \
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
    X(S_JOB_CANCEL_MANY,                                                       \
      "UPDATE jobs SET state = CASE state WHEN 'queued' THEN 'cancelled' "     \
      "ELSE 'cancelling' END, finished_ms = CASE state WHEN 'queued' THEN "    \
      "?2 ELSE NULL END, version = version + 1 "                               \
      "WHERE state IN ('queued', 'running') AND (" STATE_BIT " & ?1) != 0 "    \
      "AND (?3 IS NULL OR design_id = ?3) AND (?4 IS NULL OR owner = ?4) "     \
      "RETURNING state")                                                       \
    X(S_JOB_KEEP, "UPDATE jobs SET kept = ?2, version = version + 1 WHERE "    \
                  "id = ?1 RETURNING " JOB_COLS)                               \
    X(S_JOB_QUEUED, "SELECT count(*) FROM jobs WHERE state = 'queued'")        \
    X(S_JOB_TIME_LIMIT,                                                        \
      "UPDATE jobs SET state = 'failed', error_code = 'time_limit', "          \
      "error_message = printf('attempt %d ran past the time limit of %d s "    \
      "(worker %s)', attempt, ?2, worker), finished_ms = ?1, "                 \
      "version = version + 1, " NO_LEASE " WHERE state = 'running' AND "       \
      "claimed_ms IS NOT NULL AND claimed_ms < ?1 - 1000 * ?2 "                \
      "RETURNING " JOB_COLS)                                                   \
    X(S_PURGE_PICK,                                                            \
      "SELECT id FROM jobs WHERE finished_ms < ?1 AND kept = 0 AND state IN "  \
      "('succeeded', 'failed', 'cancelled') ORDER BY finished_ms LIMIT ?2")    \
    X(S_PURGE_FIELDS, "DELETE FROM fields WHERE job_id = ?1")                  \
    X(S_PURGE_SERIES, "DELETE FROM series WHERE job_id = ?1")                  \
    X(S_PURGE_RESULT, "DELETE FROM results WHERE job_id = ?1")                 \
    X(S_PURGE_JOB, "DELETE FROM jobs WHERE id = ?1")                           \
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
                       "updated_ms, owner) VALUES (?1, 1, ?2, ?2, ?3)")        \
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
      "d.deleted_ms IS NULL AND d.seq < ?1 AND (?3 IS NULL OR d.owner = ?3) "  \
      "ORDER BY d.seq DESC LIMIT ?2")                                          \
    X(S_TOKEN_INSERT, "INSERT INTO tokens (id, hash, role, name, created_ms, " \
                      "expires_ms) VALUES (?1, ?2, ?3, ?4, ?5, ?6)")           \
    X(S_TOKEN_GET, "SELECT id, role, name, hash, created_ms, "                 \
                   "coalesce(revoked_ms, 0), coalesce(expires_ms, 0) FROM "    \
                   "tokens WHERE id = ?1")                                     \
    X(S_TOKEN_LIST, "SELECT id, role, name, hash, created_ms, "                \
                    "coalesce(revoked_ms, 0), coalesce(expires_ms, 0) FROM "   \
                    "tokens ORDER BY created_ms")                              \
    X(S_TOKEN_REVOKE, "UPDATE tokens SET revoked_ms = ?2 WHERE id = ?1 AND "   \
                      "revoked_ms IS NULL")                                    \
    STUDY_STMTS(X)                                                             \
    MATRIX_STMTS(X)

enum stmt_id {
#define STMT_ENUM(name, sql) name,
    STMTS(STMT_ENUM)
#undef STMT_ENUM
        S_COUNT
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
    /* group commit of submissions (store_jobs.c): those waiting for the
     * next transaction, and whether a leader is running one */
    int group_commit;
    pthread_mutex_t gmu;
    pthread_cond_t gcv;
    struct store__pending *pending;
    int leader;
};

/* A submission waiting for its group's transaction (on its caller's
 * stack). */
struct store__pending {
    const struct store_job_new *n;
    struct job_record *out;
    int *replayed;
    int rc, done;
    struct store__pending *next;
};

/* Records the failure of what on connection c (may be NULL) and returns
 * its store code. */
int store__fail(struct store *s, struct conn *c, int sqlite_rc,
                const char *what);

/* The prepared statement id of c, reset and unbound, or NULL (the failure
 * recorded on s). */
sqlite3_stmt *store__stmt(struct store *s, struct conn *c, enum stmt_id id);

/* A reader connection from the pool (waits for one), and its return. */
struct conn *store__reader_get(struct store *s);
void store__reader_put(struct store *s, struct conn *c);

/* Steps st once: STORE_OK on a row or the end, else the failure of what. */
int store__step_done(struct store *s, struct conn *c, sqlite3_stmt *st,
                     const char *what);

/* Takes the writer and opens BEGIN IMMEDIATE; on success the caller ends
 * with store__tx_end(). */
struct conn *store__tx_begin(struct store *s, int *rc);

/* Commits if rc is STORE_OK, else rolls back; returns the final code. */
int store__tx_end(struct store *s, struct conn *c, int rc);

/* Begins a write transaction and hands out statement id of the writer.
 * NULL with *rc set if either fails (the transaction is then over);
 * otherwise the caller ends it with store__tx_end(). */
sqlite3_stmt *store__tx_stmt(struct store *s, enum stmt_id id, struct conn **c,
                             int *rc);

/* Binds text v (NULL binds NULL), reads text column i into buf (empty for
 * NULL), or a malloc'd copy of it (NULL if out of memory or NULL). */
int store__bind_text(sqlite3_stmt *st, int i, const char *v);
void store__col_text(sqlite3_stmt *st, int i, char *buf, size_t size);
char *store__col_dup(sqlite3_stmt *st, int i);

#endif
