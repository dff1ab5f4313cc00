/*
 * worker.h: `swashgap worker`, the process that runs jobs.
 *
 * A worker is an HTTP client of the daemon and nothing else: it claims a
 * job (long-polling while the queue is empty), runs the canonical case
 * with run_case(), heartbeats every heartbeat_ms with the solver's
 * progress, stops the solve when the heartbeat's answer says the job was
 * cancelled, and uploads the outcome (see api/worker_json.h). Local
 * workers are started by the daemon; on a cluster the same program runs
 * from an sbatch array with the daemon's URL and a worker token.
 */
#ifndef SWASHGAP_WORKER_H
#define SWASHGAP_WORKER_H

#include <signal.h>

struct worker_options {
    const char *server; /* "http://127.0.0.1:8080" */
    const char *token;  /* a worker (or admin) token */
    const char *name;   /* unique among the daemon's workers */
    int wait_s;         /* how long one claim waits for a job */
    int max_jobs;       /* stop after this many; 0: never */
    int idle_exit_s;    /* stop after this long without a job (the
                           daemon unreachable counts); 0: never */
    const char *socket; /* NULL, or the daemon's Unix socket, which every
                           request then goes through (a local worker's
                           reserve against TCP floods) */
};

/* Runs until *stop becomes nonzero (SIGTERM: the running job is handed
 * back to the queue), max_jobs are done, idle_exit_s passed since the
 * start or the last job without a job coming, or the daemon refuses the
 * worker's token. Returns the exit code: 0, or 1 if refused. Must run
 * after client_global_init(). */
int worker_run(const struct worker_options *o, volatile sig_atomic_t *stop);

#endif
