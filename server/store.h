/*
 * store.h: the service's SQLite database: designs with immutable
 * revisions, jobs with their leases, results with their series and fields,
 * studies, the influence matrices that cases name, and bearer tokens.
 * store*.c (through store_int.h) are the only files that see SQLite.
 *
 * Invariants:
 * - WAL mode, synchronous=NORMAL, foreign_keys=ON, busy_timeout. A commit
 *   survives the death of the process (kill -9) at once; after a power
 *   loss the last commits may be lost unless the store was opened with
 *   sync_full.
 * - Every write is one BEGIN IMMEDIATE transaction on the one writer
 *   connection, serialised by a mutex, so writers of this process never
 *   meet SQLITE_BUSY; reads run on a pool of reader connections and see
 *   the last commit.
 * - Migrations (version N = file NNNN_*.sql) run at open, each in its own
 *   transaction that also sets PRAGMA user_version; a database newer than
 *   the migrations known is refused.
 * - Arrays are stored as little-endian float32 BLOBs with their shape.
 *
 * Thread safety: every function may be called from any thread, except
 * store_open() and store_close(), which must not race other calls.
 * Functions return STORE_OK or a negative STORE_E* code; the text of the
 * last failure is store_errmsg().
 */
#ifndef SWASHGAP_STORE_H
#define SWASHGAP_STORE_H

#include <stddef.h>
#include <stdint.h>

#include "api/design_json.h"
#include "api/job_json.h"
#include "api/run.h"
#include "api/study_json.h"
#include "api/worker_json.h"

#define STORE_ERRORS(X)                                                        \
    X(STORE_OK, 0, "ok")                                                       \
    X(STORE_ENOTFOUND, -1, "not found")                                        \
    X(STORE_ECONFLICT, -2, "conflicts with the current state")                 \
    X(STORE_EMISMATCH, -3, "idempotency key reused with another body")         \
    X(STORE_ECONSTRAINT, -4, "constraint violated")                            \
    X(STORE_EBUSY, -5, "database busy")                                        \
    X(STORE_ENOMEM, -6, "out of memory")                                       \
    X(STORE_EIO, -7, "database error")                                         \
    X(STORE_ESCHEMA, -8, "schema migration failed")                            \
    X(STORE_EFULL, -9, "the disk or the database size limit is full")          \
    X(STORE_EDISK, -10, "disk I/O error")

enum store_err {
#define STORE_ERR_ENUM(name, code, text) name = code,
    STORE_ERRORS(STORE_ERR_ENUM)
#undef STORE_ERR_ENUM
};

#define STORE_HASH_SIZE 32

struct store;

struct store_migration {
    int version;      /* 1, 2, ...: NNNN of the file name */
    const char *name; /* "0001_init.sql", for messages */
    const char *sql;  /* NUL-terminated */
};

struct store_options {
    int readers;           /* reader connections; 0: 4 */
    int busy_timeout_ms;   /* 0: 5000 */
    int sync_full;         /* 1: synchronous=FULL */
    int manual_checkpoint; /* 1: no auto-checkpoint on commit; the
                              owner calls store_checkpoint() */
    long max_pages;        /* > 0: PRAGMA max_page_count (a size limit;
                              writes past it fail with STORE_EFULL) */
    int group_commit;      /* 1: concurrent store_job_insert() calls share
                              one transaction (see there) */
    const struct store_migration *migrations; /* in version order */
    size_t n_migrations;
};

/* Opens (creating if needed) the database at path and migrates it. On
 * failure returns a STORE_E* code with the reason in msg (msz bytes) and
 * *out NULL. */
int store_open(const char *path, const struct store_options *o,
               struct store **out, char *msg, size_t msz);

/* Closes every connection (checkpointing the WAL); accepts NULL. */
void store_close(struct store *s);

/* The text of the last failure of any thread, copied into buf. */
void store_errmsg(struct store *s, char *buf, size_t size);

/* The short text of a code; never NULL. */
const char *store_strerror(int code);

/* PRAGMA user_version. */
int store_schema_version(struct store *s, int *version);

/* A passive WAL checkpoint (never blocks writers); if the WAL has grown
 * past 256 MiB nonetheless, a truncating one that holds writers back for
 * as long as it takes. For the owner's housekeeping, off the request
 * path. */
int store_checkpoint(struct store *s);

/* A truncating WAL checkpoint: copies the WAL into the database and
 * empties the file (after a purge), holding writers back meanwhile. */
int store_checkpoint_truncate(struct store *s);

/* The bytes of the database file and its WAL, and the bytes free for an
 * unprivileged user on the file system that holds them. */
int store_disk(struct store *s, int64_t *db_bytes, int64_t *free_bytes);

/* PRAGMA integrity_check: STORE_OK with "ok" in msg, STORE_EIO with the
 * first problem in msg. */
int store_integrity_check(struct store *s, char *msg, size_t msz);

/* ---- jobs ---- */

struct store_job_new {
    const char *id;        /* fresh, unique */
    const char *case_json; /* canonical */
    const char *name, *analysis;
    const char *design_id; /* NULL: inline machine */
    int design_revision;
    const char *owner;              /* who submitted: token id or "anonymous" */
    const char *idem_key;           /* NULL: no Idempotency-Key */
    const unsigned char *body_hash; /* STORE_HASH_SIZE bytes, with idem_key */
    int max_attempts;
    int64_t now_ms;
};

/* Inserts a queued job, or, if (owner, idem_key) was used before with the
 * same body hash, returns that job with *replayed 1. Returns STORE_OK (out
 * filled), STORE_EMISMATCH (key reused with another body) or an error.
 * With group_commit, the insertions that arrive while one transaction is
 * being written wait and are written together in the next one, each in
 * its own savepoint (one's failure is its own); every caller returns
 * once its insertion is committed. */
int store_job_insert(struct store *s, const struct store_job_new *n,
                     struct job_record *out, int *replayed);

/* Reads job id; *case_json (if case_json is not NULL) gets its canonical
 * case, malloc'd. STORE_ENOTFOUND if there is no such job. */
int store_job_get(struct store *s, const char *id, struct job_record *out,
                  char **case_json);

struct store_job_filter {
    unsigned state_mask;   /* bit (1 << state); 0: every state */
    const char *design_id; /* NULL: any */
    const char *study_id;  /* NULL: any */
    const char *owner;     /* NULL: anyone's */
    int64_t before_seq;    /* 0: from the newest */
    int limit;             /* 1..1000 */
};

/* Up to f->limit jobs, newest first, into out (room for f->limit); *n
 * gets the count. */
int store_job_list(struct store *s, const struct store_job_filter *f,
                   struct job_record *out, int *n);

/* Counts jobs by state. */
int store_job_counts(struct store *s, int64_t counts[JOB_NSTATES]);

/* The same for the queued, running and cancelling jobs only (the others
 * are 0), read through the state index in time proportional to them:
 * cheap enough for the executor's every tick. */
int store_job_counts_active(struct store *s, int64_t counts[JOB_NSTATES]);

/* Leases a queued job to worker until now + lease_ms under the secret
 * lease (its attempt is counted): fairly, the oldest job of the lane
 * served longest ago, a lane being a study or one owner's single jobs
 * (migrations/0003_studies.sql). STORE_ENOTFOUND if none is queued.
 * *case_json gets the case, malloc'd. */
int store_job_claim(struct store *s, const char *worker, const char *lease,
                    int64_t lease_ms, int64_t now_ms, struct job_record *out,
                    char **case_json);

/* Extends the lease of job id to now + lease_ms and records progress p
 * (the version changes only when p does). STORE_ENOTFOUND: no such job;
 * STORE_ECONFLICT: lease is not the job's current lease. out gets the job
 * (its state tells a cancel). */
int store_job_heartbeat(struct store *s, const char *id, const char *lease,
                        const struct job_progress *p, int64_t lease_ms,
                        int64_t now_ms, struct job_record *out);

/* Ends the attempt holding lease with the worker's outcome r: succeeded
 * (result, series and fields stored with the state change, in one
 * transaction), failed (with r's error), cancelled, or released (back to
 * the queue, the attempt not counted; cancelled if a cancel was pending).
 * STORE_ENOTFOUND, STORE_ECONFLICT (lease lost) or STORE_ECONSTRAINT (the
 * result's arrays repeat a name). A failed outcome that carries a
 * summary (a cycle's partial result) is stored with its series as a
 * result is. out gets the job after the change; a job that ended (not
 * released) keeps the worker's name. */
int store_job_finish(struct store *s, const char *id,
                     const struct worker_result *r, int64_t now_ms,
                     struct job_record *out);

/* Cancels job id: a queued job becomes cancelled, a running one
 * cancelling (its worker learns it from its next heartbeat); a cancelling
 * or cancelled one is left as it is (STORE_OK, out filled), so a cancel is
 * idempotent. STORE_ECONFLICT if the job succeeded or failed. */
int store_job_cancel(struct store *s, const char *id, int64_t now_ms,
                     struct job_record *out);

/* Called for every job whose lease store_job_expire() took away. */
typedef void (*store_job_fn)(void *ctx, const struct job_record *j);

/* Takes the lease from every running or cancelling job whose lease ran
 * out before now_ms, or, if worker_glob is not NULL, whose worker matches
 * it (GLOB pattern): cancelling jobs become cancelled, others go back to
 * the queue, or fail with the code "lease_expired" and a message naming
 * reason once max_attempts are used. fn (may be NULL) sees each job
 * after its change; *n (may be NULL) gets their number. */
int store_job_expire(struct store *s, int64_t now_ms, const char *worker_glob,
                     const char *reason, store_job_fn fn, void *ctx, int *n);

/* Hands back every lease held by a worker matching worker_glob, as a
 * WORKER_RELEASED outcome would: queued again, the attempt not counted
 * (cancelled if a cancel was pending). For leases the daemon's own
 * shutdown interrupted. *n gets their number. */
int store_job_release(struct store *s, const char *worker_glob, int64_t now_ms,
                      int *n);

/* Extends to at least until_ms the leases of running jobs whose worker
 * does not match local_glob: a daemon that restarts gives remote workers
 * time to reach it again before their leases are judged. */
int store_job_lease_grace(struct store *s, const char *local_glob,
                          int64_t until_ms);

/* Cancels every queued or running job whose state is in state_mask (a
 * store_job_filter mask; only its queued and running bits count) and,
 * if design_id is not NULL, that ran on that design: queued ones become
 * cancelled, running ones cancelling. *cancelled and *cancelling get how
 * many. One transaction. */
int store_job_cancel_many(struct store *s, unsigned state_mask,
                          const char *design_id, int64_t now_ms, int *cancelled,
                          int *cancelling);

/* The same, of owner's jobs only (NULL: anyone's). */
int store_job_cancel_many_owner(struct store *s, unsigned state_mask,
                                const char *design_id, const char *owner,
                                int64_t now_ms, int *cancelled,
                                int *cancelling);

/* Sets whether job id is kept (the retention never purges it); out gets
 * the job. STORE_ENOTFOUND if there is no such job. */
int store_job_keep(struct store *s, const char *id, int keep,
                   struct job_record *out);

/* The number of queued jobs (an index range: cheap while the queue is
 * bounded). */
int store_job_queued(struct store *s, int64_t *n);

/* Fails every running job whose current attempt was claimed more than
 * limit_s ago, with the code "time_limit" and a message naming the
 * limit; its lease ends, so the worker's next heartbeat is refused and
 * it stops. fn (may be NULL) sees each job after the change; *n gets how
 * many. */
int store_job_time_limit(struct store *s, int64_t now_ms, int limit_s,
                         store_job_fn fn, void *ctx, int *n);

/* Deletes up to limit finished jobs (succeeded, failed, cancelled) that
 * finished before before_ms and are not kept, with their results, series
 * and fields, oldest first, in one transaction; *n gets how many. */
int store_job_purge(struct store *s, int64_t before_ms, int limit, int *n);

/* ---- results ---- */

/* The summary of job id (malloc'd JSON). STORE_ENOTFOUND if none. */
int store_result_get(struct store *s, const char *id, char **summary_json);

/* The series of job id whose names are in names (n_names of them; all if
 * names is NULL), in stored order, with data unless meta_only. *out is
 * malloc'd (free with worker_json_arrays_free()); names not stored are
 * skipped, so the caller compares counts. */
int store_series_get(struct store *s, const char *id, const char *const *names,
                     size_t n_names, int meta_only, struct run_array **out,
                     size_t *n);

/* The descriptions (data NULL) of the fields of job id. */
int store_fields_list(struct store *s, const char *id, struct run_array **out,
                      size_t *n);

/* The field (gap, quantity) of job id nearest to angle_deg (the first
 * stored angle if angle_deg is NAN). STORE_ENOTFOUND if there is none.
 * out->data is malloc'd. */
int store_field_get(struct store *s, const char *id, const char *gap,
                    const char *quantity, double angle_deg,
                    struct run_array *out);

/* ---- designs ---- */

/* Creates design id at revision 1. */
int store_design_create(struct store *s, const char *id,
                        const struct design_input *in, int64_t now_ms,
                        struct design_record *out);

/* Reads revision (0: the latest) of design id; *machine_json (if not
 * NULL) gets its machine, malloc'd. STORE_ENOTFOUND if the design does
 * not exist, was deleted, or has no such revision. */
int store_design_get(struct store *s, const char *id, int revision,
                     struct design_record *out, char **machine_json);

/* Adds revision expected + 1 (expected 0: whatever the latest is).
 * STORE_ECONFLICT if the latest revision is not expected. */
int store_design_update(struct store *s, const char *id, int expected,
                        const struct design_input *in, int64_t now_ms,
                        struct design_record *out);

/* Deletes design id (its revisions stay, for the jobs that name them).
 * expected 0, or STORE_ECONFLICT unless it is the latest revision. */
int store_design_delete(struct store *s, const char *id, int expected,
                        int64_t now_ms);

/* Up to limit designs (latest revisions), newest first, seq < before_seq
 * (0: from the newest). */
int store_design_list(struct store *s, int64_t before_seq, int limit,
                      struct design_record *out, int *n);

/* The same, of owner's designs only (NULL: anyone's). */
int store_design_list_owner(struct store *s, const char *owner,
                            int64_t before_seq, int limit,
                            struct design_record *out, int *n);

/* ---- studies (store_studies.c) ---- */

struct store_study_new {
    const char *id, *name, *owner;
    enum study_mode mode;
    const char *base_json, *axes_json; /* canonical */
    const char *design_id;             /* NULL: inline machine */
    int design_revision;
    const char *idem_key;           /* NULL: no Idempotency-Key */
    const unsigned char *body_hash; /* STORE_HASH_SIZE bytes, with idem_key */
    int n_points;
    char *const *cases;                 /* n_points canonical cases */
    const char (*job_ids)[JOB_ID_SIZE]; /* n_points fresh job ids */
    int max_attempts;
    int64_t now_ms;
};

/* Inserts the study and its points, queued, in one transaction; or, if
 * (owner, idem_key) was used before with the same body hash, reads that
 * study with *replayed 1 (STORE_EMISMATCH with another body). out gets
 * the study (free its axes with study_json_records_free()). */
int store_study_insert(struct store *s, const struct store_study_new *n,
                       struct study_record *out, int *replayed);

/* Reads study id with its counts; *base_json (if not NULL) gets its
 * canonical base, malloc'd. STORE_ENOTFOUND if there is none. */
int store_study_get(struct store *s, const char *id, struct study_record *out,
                    char **base_json);

struct store_study_filter {
    const char *owner;     /* NULL: anyone's */
    const char *design_id; /* NULL: any */
    int64_t before_seq;    /* 0: from the newest */
    int limit;             /* 1..1000 */
};

/* Up to f->limit studies with their counts, newest first. */
int store_study_list(struct store *s, const struct store_study_filter *f,
                     struct study_record *out, int *n);

/* Cancels the points of study id that have not finished (as
 * store_job_cancel() does) and marks the study cancelled; *cancelled and
 * *cancelling get how many points became so. STORE_ECONFLICT if every
 * point had finished and the study was not cancelled before (a cancel is
 * idempotent); out gets the study after the change. */
int store_study_cancel(struct store *s, const char *id, int64_t now_ms,
                       struct study_record *out, int *cancelled,
                       int *cancelling);

/* Called for every point of a study, in point order; the row's texts
 * live until it returns. Nonzero stops. */
typedef int (*store_point_fn)(void *ctx, const struct study_point_row *r);

int store_study_points(struct store *s, const char *id, store_point_fn fn,
                       void *ctx);

/* ---- influence matrices (store_matrices.c) ---- */

/* A finite-element influence matrix file (api/case_matrix.h), checked,
 * under the SHA-256 of its bytes. */
struct store_matrix_new {
    const char *sha256; /* 64 lowercase hexadecimal digits */
    int grid_kind, ni, nj;
    const void *data; /* borrowed for the call */
    size_t len;
    const char *owner;
    int64_t now_ms;
};

/* Stores the matrix unless one of the same SHA-256 is stored already (the
 * same bytes): STORE_OK with *created 1 or 0, or an error (STORE_EFULL
 * when the disk or the size limit is full). Matrices are never changed
 * or deleted. */
int store_matrix_put(struct store *s, const struct store_matrix_new *n,
                     int *created);

/* What is stored of a matrix besides its bytes. */
struct store_matrix_row {
    size_t bytes;
    int grid_kind, ni, nj;
};

/* Whether matrix sha256 is stored: STORE_OK with out filled, or
 * STORE_ENOTFOUND; reads no coefficient. */
int store_matrix_find(struct store *s, const char *sha256,
                      struct store_matrix_row *out);

/* Reads matrix sha256 into *data (malloc'd, *len bytes; the caller frees
 * it): STORE_OK, STORE_ENOTFOUND or an error. */
int store_matrix_get(struct store *s, const char *sha256, void **data,
                     size_t *len);

/* ---- tokens ---- */

struct store_token {
    char id[32];
    char role[16];
    char name[64];
    unsigned char hash[STORE_HASH_SIZE];
    int64_t created_ms, revoked_ms; /* revoked_ms 0: valid */
    int64_t expires_ms;             /* 0: never */
};

int store_token_insert(struct store *s, const struct store_token *t);
/* STORE_ENOTFOUND if there is no token id. */
int store_token_get(struct store *s, const char *id, struct store_token *t);
/* Up to cap tokens (hash zeroed), oldest first. */
int store_token_list(struct store *s, struct store_token *out, int cap, int *n);
int store_token_revoke(struct store *s, const char *id, int64_t now_ms);

/* ---- fault injection (tests only) ---- */

/* Makes SQLite's nth allocation from now, and every one after it, fail
 * (n <= 0: stop failing). Reinitialises SQLite, so call it while no store
 * is open. Returns STORE_OK or STORE_EIO. */
int store_fault_inject(long n);

#endif
