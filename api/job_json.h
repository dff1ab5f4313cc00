/*
 * job_json.h: the job, the service's unit of work, and its JSON forms.
 *
 * A job is one canonical case (case_validate()) on its way through the
 * queue. Its states and the moves between them:
 *
 *   queued --claim--> running --result--> succeeded | failed
 *     |                 |  \--lease lost, attempts left--> queued
 *     |                 |  \--lease lost, none left-----> failed
 *     |               cancel
 *     |                 v
 *     \--cancel--> cancelling --worker stops / lease lost--> cancelled
 *                  (a queued job goes straight to cancelled)
 *
 * succeeded, failed and cancelled are terminal. Every change bumps the
 * job's version, which is its ETag and the id of its server-sent events.
 * The records are filled by the store and encoded here; nothing in this
 * header touches the database or HTTP. Thread-safe.
 */
#ifndef SWASHGAP_JOB_JSON_H
#define SWASHGAP_JOB_JSON_H

#include <stddef.h>
#include <stdint.h>

#include "case.h"

#define JOB_STATES(X)                                                          \
    X(JOB_QUEUED, "queued")                                                    \
    X(JOB_RUNNING, "running")                                                  \
    X(JOB_CANCELLING, "cancelling")                                            \
    X(JOB_SUCCEEDED, "succeeded")                                              \
    X(JOB_FAILED, "failed")                                                    \
    X(JOB_CANCELLED, "cancelled")

enum job_state {
#define JOB_STATE_ENUM(name, text) name,
    JOB_STATES(JOB_STATE_ENUM)
#undef JOB_STATE_ENUM
        JOB_NSTATES
};

#define JOB_ID_SIZE   32  /* "j_" + 20 base32 characters, with room */
#define JOB_NAME_SIZE 520 /* a case name: 128 characters of UTF-8 */

struct job_progress {
    double fraction;        /* 0..1 of the whole run */
    int revolution;         /* shaft revolution (from 1); 0: not given */
    double shaft_angle_deg; /* within the revolution; NAN: not given */
    char stage[96];         /* the solver's own words */
    int64_t updated_ms;     /* 0: no progress reported yet */
};

struct job_record {
    char id[JOB_ID_SIZE];
    int64_t seq; /* submission order, for paging */
    enum job_state state;
    int64_t version;             /* bumped by every change: ETag, event id */
    char name[JOB_NAME_SIZE];    /* the case's "name" */
    char analysis[16];           /* the case's "analysis" */
    char design_id[JOB_ID_SIZE]; /* "": inline machine */
    int design_revision;
    int attempt; /* claims so far (hand-backs not counted) */
    int max_attempts;
    char worker[64]; /* holder of the lease, or the worker that ended
                        the job; "" when none */
    char lease[40];  /* the lease's secret: never encoded here */
    int64_t lease_until_ms;
    struct job_progress progress;
    int64_t created_ms, started_ms, finished_ms; /* 0: not yet */
    char error_code[32]; /* failed: "solve_failed", "lease_expired" */
    char error_message[1024];
    int kept;                   /* 1: the retention never purges it */
    char owner[32];             /* who submitted it: a token id, or
                                   "anonymous" */
    char study_id[JOB_ID_SIZE]; /* "": not a point of a study */
    int study_point;            /* its index in the study */
};

/* The state's name ("queued"); "unknown" out of range. */
const char *job_json_state_name(enum job_state s);

/* Sets *s from its name; returns 0, or -1 for an unknown name. */
int job_json_state_parse(const char *name, enum job_state *s);

/* 1 for succeeded, failed and cancelled. */
int job_json_state_terminal(enum job_state s);

/* The job as the API shows it. case_json (a canonical case, may be NULL)
 * is embedded as "case" when given. Returns malloc'd JSON or NULL if out
 * of memory. */
char *job_json_encode(const struct job_record *j, const char *case_json);

/* {"jobs": [...], "next_page_token": "..." or null}. next_page_token may
 * be NULL. Returns malloc'd JSON or NULL if out of memory. */
char *job_json_encode_list(const struct job_record *j, size_t n,
                           const char *next_page_token);

/* What a submission names besides its case. */
struct job_submit {
    int has_design; /* 1: {"design": ...} instead of "machine" */
    char design_id[JOB_ID_SIZE];
    int design_revision; /* 0: the latest revision */
};

/* Reads a submission: either a case, or a case whose "machine" is
 * replaced by "design": "d_..." or {"id": "d_...", "revision": 3}. Only
 * the "design" member is checked here; the rest is case_validate()'s.
 * Returns API_OK, API_EINVALID (err: syntax or /design errors) or
 * API_ENOMEM. */
int job_json_submit_parse(const char *body, size_t len, struct job_submit *s,
                          struct api_errors *err);

/* The case of a submission that named a design: body without "design",
 * with machine_json (a JSON object) as "machine". Returns API_OK with
 * *case_json malloc'd, or API_EINVALID if body is not a JSON object, or
 * API_ENOMEM. */
int job_json_submit_with_machine(const char *body, size_t len,
                                 const char *machine_json, char **case_json);

/* Reads "name" and "analysis" of a canonical case into name (size
 * name_size) and analysis (size an_size); absent ones become "".
 * Returns API_OK, API_EINVALID (not a JSON object) or API_ENOMEM. */
int job_json_case_info(const char *case_json, size_t len, char *name,
                       size_t name_size, char *analysis, size_t an_size);

#endif
