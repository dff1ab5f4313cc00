/*
 * worker_json.h: the messages between the daemon and its workers.
 *
 *   POST /v1/worker/claim            {"worker": "local-1", "wait_s": 20}
 *     200 {"job_id", "lease", "attempt", "lease_s", "heartbeat_ms", "case"}
 *     204 nothing to do within wait_s
 *   POST /v1/worker/jobs/{id}/heartbeat
 *        {"lease", "progress": {"fraction", "stage", "revolution"?,
 *                               "shaft_angle_deg"?}}
 *     200 {"state", "cancel": bool, "lease_expires_at"}
 *   PUT  /v1/worker/jobs/{id}/result
 *        {"lease", "outcome": "succeeded", "summary": {...},
 *         "series": [{"name", "unit", "shape": [n, 1], "data"}],
 *         "fields": [{"gap", "quantity", "unit", "angle_deg",
 *                     "shape": [nj, ni], "data"}]}
 *        {"lease", "outcome": "failed", "error": {"code", "message"}}
 *        {"lease", "outcome": "cancelled"}   a cancel was obeyed
 *        {"lease", "outcome": "released"}    handed back unfinished
 *
 * "data" is base64 (RFC 4648) of the little-endian float32 values, row-
 * major with the last shape index fastest. Both sides are here, so the
 * format is defined once. Thread-safe.
 */
#ifndef SWASHGAP_WORKER_JSON_H
#define SWASHGAP_WORKER_JSON_H

#include <stddef.h>

#include "job_json.h"
#include "run.h"

#define WORKER_NAME_SIZE  64
#define WORKER_LEASE_SIZE 40
#define WORKER_MAX_ARRAYS 4096
#define WORKER_MAX_VALUES (1L << 26) /* per array: 256 MiB of float32 */

#define WORKER_OUTCOMES(X)                                                     \
    X(WORKER_SUCCEEDED, "succeeded")                                           \
    X(WORKER_FAILED, "failed")                                                 \
    X(WORKER_CANCELLED, "cancelled")                                           \
    X(WORKER_RELEASED, "released")

enum worker_outcome {
#define WORKER_OUTCOME_ENUM(name, text) name,
    WORKER_OUTCOMES(WORKER_OUTCOME_ENUM)
#undef WORKER_OUTCOME_ENUM
        WORKER_NOUTCOMES
};

/* --- claim --- */

struct worker_claim {
    char worker[WORKER_NAME_SIZE];
    int wait_s; /* 0..60: how long to wait for a job */
};

char *worker_json_claim_encode(const struct worker_claim *c);
int worker_json_claim_parse(const char *body, size_t len,
                            struct worker_claim *c, struct api_errors *err);

/* What a claim hands out. case_json is malloc'd by the parser. */
struct worker_assignment {
    char job_id[JOB_ID_SIZE];
    char lease[WORKER_LEASE_SIZE];
    int attempt;
    int lease_s;
    int heartbeat_ms;
    char *case_json;
};

/* The 200 answer to a claim of job j (its lease, attempt) with its case. */
char *worker_json_assignment_encode(const struct job_record *j,
                                    const char *case_json, int lease_s,
                                    int heartbeat_ms);
/* Returns API_OK, API_EINVALID or API_ENOMEM; free a->case_json after. */
int worker_json_assignment_parse(const char *text, size_t len,
                                 struct worker_assignment *a);

/* --- heartbeat --- */

char *worker_json_beat_encode(const char *lease, const struct job_progress *p);
/* Fills lease and p (updated_ms left 0: the daemon stamps it). Returns
 * API_OK, API_EINVALID (err) or API_ENOMEM. */
int worker_json_beat_parse(const char *body, size_t len, char *lease,
                           struct job_progress *p, struct api_errors *err);

/* The answer: the job's state and whether to stop. */
char *worker_json_beat_reply_encode(const struct job_record *j);
/* Sets *cancel; returns API_OK or API_EINVALID. */
int worker_json_beat_reply_parse(const char *text, size_t len, int *cancel);

/* Reads "revolution R, A deg" at the start of a solver stage text (the
 * form run.h's hook uses for the cycle analysis) into *revolution and
 * *angle_deg; leaves them unchanged and returns 0 if the text has another
 * form, 1 if it matched. */
int worker_json_stage_parse(const char *stage, int *revolution,
                            double *angle_deg);

/* --- result --- */

struct worker_result {
    char lease[WORKER_LEASE_SIZE];
    enum worker_outcome outcome;
    char *summary_json;       /* succeeded (or failed: a cycle's partial
                                 result, may be NULL): JSON object */
    struct run_array *series; /* succeeded, failed with a summary: rank 1 */
    size_t n_series;
    struct run_array *fields; /* succeeded: rank 2 */
    size_t n_fields;
    char error_code[32]; /* failed */
    char error_message[1024];
};

/* The upload of one outcome. o is used for WORKER_SUCCEEDED, e for
 * WORKER_FAILED, with o too if it is a failed cycle's partial output
 * (either may be NULL otherwise). Returns malloc'd JSON or
 * NULL if out of memory. */
char *worker_json_result_encode(const char *lease, enum worker_outcome oc,
                                const struct run_output *o,
                                const struct run_error *e);

/* Reads an upload into r (free it with worker_json_result_free() in every
 * case). Returns API_OK, API_EINVALID (err names the field) or
 * API_ENOMEM. */
int worker_json_result_parse(const char *body, size_t len,
                             struct worker_result *r, struct api_errors *err);

void worker_json_result_free(struct worker_result *r);

/* Frees n arrays and their data; accepts NULL. */
void worker_json_arrays_free(struct run_array *a, size_t n);

#endif
