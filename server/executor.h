/*
 * executor.h: where workers come from.
 *
 * The daemon never runs a solve itself; an executor makes sure worker
 * processes exist that claim jobs over HTTP. The interface is small on
 * purpose, so that the local executor (processes the daemon forks and
 * supervises) can be joined by a Slurm one, which would, from poll(),
 * submit `sbatch --array=1-N` jobs running `swashgap worker --server URL`
 * with a worker token when the queue is deeper than the workers it
 * already has, and scancel them on stop(). Both report dead workers to
 * the queue through queue_worker_gone() (local) or simply let their
 * leases run out (remote).
 *
 * Every call comes from the daemon's main thread.
 */
#ifndef SWASHGAP_EXECUTOR_H
#define SWASHGAP_EXECUTOR_H

struct queue;
struct metrics;

struct executor;

struct executor_ops {
    const char *name;
    /* Starts the workers; 0 or -1. */
    int (*start)(struct executor *e);
    /* Notices workers that ended, and starts their successors. */
    void (*poll)(struct executor *e);
    /* Asks every worker to hand its job back and end (SIGTERM), waits up
     * to grace_s, then kills what is left. */
    void (*stop)(struct executor *e, double grace_s);
    void (*destroy)(struct executor *e);
};

struct executor {
    const struct executor_ops *ops;
};

struct executor_local_options {
    int workers;            /* processes; 0: none (external workers) */
    const char *exe;        /* the swashgap binary: /proc/self/exe */
    const char *server_url; /* what the workers connect to */
    const char *token;      /* their bearer token (passed in the
                               environment, not on the command line) */
    const char *log_level;  /* passed on as --log-level */
};

/* The local executor: o->workers child processes named local-1 ... that
 * die with the daemon (PR_SET_PDEATHSIG) and are restarted when they die
 * before it, with a back-off when they die young. Returns NULL if out of
 * memory. */
struct executor *executor_local_create(const struct executor_local_options *o,
                                       struct queue *q, struct metrics *m);

#endif
