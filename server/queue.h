/*
 * queue.h: the job queue: lease policy on top of the store, and the
 * wake-ups of everyone waiting on a job.
 *
 * A worker claims a queued job (fairly: store_job_claim()) with a lease
 * of lease_ms and must heartbeat before it runs out; a heartbeat answers
 * whether the job was cancelled. A lease that runs out (queue_tick()) or whose
 * local worker process died (queue_worker_gone()) sends its job back to the
 * queue, and after max_attempts claims fails it with the reason. The
 * daemon is the only writer of the database; workers reach the queue
 * through HTTP. Every change wakes the parked claims (a job was queued)
 * and the event streams of that job, after it is committed. Thread-safe.
 */
#ifndef SWASHGAP_QUEUE_H
#define SWASHGAP_QUEUE_H

#include <stdint.h>

#include "api/job_json.h"
#include "api/worker_json.h"

struct store;
struct store_job_new;
struct store_study_new;
struct study_record;
struct metrics;
struct waitlist;

struct queue_options {
    int lease_ms;      /* how long a claim or heartbeat holds a job */
    int heartbeat_ms;  /* how often workers are told to heartbeat */
    int max_attempts;  /* claims before a job whose leases ran out fails */
    int max_queued;    /* queued jobs past which submissions are refused;
                          0: no limit */
    double rate_per_s; /* submissions per second and owner (token), with
                          a burst of rate_burst; 0: no limit */
    double rate_burst;
    int time_limit_s; /* wall-clock limit of one attempt; 0: none */
};

enum { QUEUE_OK = 0, QUEUE_EFULL = 1, QUEUE_ERATE = 2 };

struct queue;

/* claims and events are the waitlists of parked claims and event streams
 * (borrowed). Returns 0 or -1 if out of memory. */
int queue_create(struct store *s, struct metrics *m, struct waitlist *claims,
                 struct waitlist *events, const struct queue_options *o,
                 struct queue **out);
void queue_destroy(struct queue *q);

const struct queue_options *queue_options(const struct queue *q);

/* Admission of one submission by owner: QUEUE_OK (a token of owner's
 * rate is used up), QUEUE_EFULL (max_queued jobs are queued: the count
 * is refreshed every queue_tick() and raised by every submission since,
 * so it errs on the side of refusing) or QUEUE_ERATE (owner's rate is
 * used up). *retry_s gets the seconds after which trying again may
 * succeed. */
int queue_admit(struct queue *q, const char *owner, int *retry_s);

/* queue_admit() for a submission that queues n jobs at once (a study):
 * the queue must have room for all n. */
int queue_admit_n(struct queue *q, const char *owner, long long n,
                  int *retry_s);

/* Inserts a study and its points (store_study_insert()) and wakes the
 * waiting workers. */
int queue_submit_study(struct queue *q, const struct store_study_new *n,
                       struct study_record *out, int *replayed);

/* store_study_cancel(), waking the event streams of its points. */
int queue_cancel_study(struct queue *q, const char *id,
                       struct study_record *out, int *cancelled,
                       int *cancelling);

/* Inserts a job (store_job_insert()) and wakes a waiting worker. */
int queue_submit(struct queue *q, const struct store_job_new *n,
                 struct job_record *out, int *replayed);

/* Leases the oldest queued job to worker; out->lease is the secret its
 * heartbeats and result must show. STORE_ENOTFOUND if none is queued. */
int queue_claim(struct queue *q, const char *worker, struct job_record *out,
                char **case_json);

/* store_job_heartbeat() with the queue's lease time, waking the job's
 * event streams when its progress changed. */
int queue_heartbeat(struct queue *q, const char *id, const char *lease,
                    const struct job_progress *p, struct job_record *out);

/* store_job_finish(); counts the solve's duration. */
int queue_finish(struct queue *q, const char *id, const struct worker_result *r,
                 struct job_record *out);

/* store_job_cancel(). */
int queue_cancel(struct queue *q, const char *id, struct job_record *out);

/* Ends the leases that ran out, fails the attempts past the time limit,
 * refreshes the count of queued jobs, then wakes the parked connections
 * whose deadline passed. Returns the number of leases ended. */
int queue_tick(struct queue *q);

/* A local worker process named worker has died: its lease ends now, and
 * the claims it left parked are stale (queue_claim_stale()). */
int queue_worker_gone(struct queue *q, const char *worker);

/* Whether a claim by worker that began at since_s (monotonic) was left
 * by a process that died after it began: its connection may not be
 * noticed as closed while parked, and a job handed to it would wait for
 * its lease to run out. The successor of a local worker has its name,
 * but its claims begin after the death. */
int queue_claim_stale(struct queue *q, const char *worker, double since_s);

/* At shutdown, after the local workers ended: leases they still hold
 * (a claim answered as they stopped) go back to the queue uncounted. */
int queue_hand_back(struct queue *q, const char *worker_glob);

/* At start-up: leases held by local workers of an earlier daemon (names
 * matching local_glob) end now, since those processes died with it;
 * remote workers get one lease time to come back. */
int queue_recover(struct queue *q, const char *local_glob);

#endif
