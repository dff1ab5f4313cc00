/*
 * executor.h: where workers come from.
 *
 * The daemon never runs a solve itself; an executor makes sure worker
 * processes exist that claim jobs over HTTP. Two exist: the local one
 * (processes the daemon forks and supervises, executor.c) and the Slurm
 * one (executor_slurm.c, docs/slurm.md), which from poll() submits
 * workers as Slurm jobs (`sbatch`, an array when it needs several) when
 * the jobs outnumber its workers, follows them with squeue and cancels
 * them on stop(); its workers end themselves when they find no job for a
 * while, so an idle service holds no allocation. Both end the lease of a
 * worker whose process or Slurm job ended through queue_worker_gone().
 *
 * Every call comes from the daemon's main thread.
 */
#ifndef SWASHGAP_EXECUTOR_H
#define SWASHGAP_EXECUTOR_H

struct queue;
struct metrics;
struct store;
struct args_opt;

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
    const char *socket;     /* NULL, or the daemon's Unix socket: passed
                               on as --socket */
};

/* The local executor: o->workers child processes named local-1 ... that
 * die with the daemon (PR_SET_PDEATHSIG) and are restarted when they die
 * before it, with a back-off when they die young. Returns NULL if out of
 * memory. */
struct executor *executor_local_create(const struct executor_local_options *o,
                                       struct queue *q, struct metrics *m);

struct executor_slurm_options {
    int max_workers;       /* Slurm jobs at most, pending or running */
    int idle_exit_s;       /* a worker without a job this long ends */
    int cpus;              /* --cpus-per-task of each worker */
    int poll_ms;           /* how often squeue is asked */
    int command_timeout_s; /* sbatch, squeue, scancel killed after this */
    const char *partition, *account; /* NULL: Slurm's default */
    const char *time_limit;          /* --time, e.g. "60" or "1:00:00" */
    const char *mem;                 /* --mem, e.g. "2G" */
    const char *sbatch_args;         /* more sbatch options, split at
                                        spaces (no quoting) */
    const char *job_name;            /* --job-name, and squeue's filter */
    const char *chdir;      /* the workers' working folder on the nodes */
    const char *worker_exe; /* the swashgap binary on the nodes */
    const char *server_url; /* the daemon's URL as the nodes reach it */
    const char *token;      /* the workers' token (role worker; passed in
                               the job's environment, never on a command
                               line) */
    const char *log_level;  /* passed on as --log-level */
};

/* Fills o with the defaults and table (room for cap entries) with the
 * options of `swashgap serve` that set it (--slurm-max-workers ...), the
 * table's own strings borrowed from static storage. Returns how many
 * entries were written, or -1 if cap is too small. */
int executor_slurm_args(struct executor_slurm_options *o,
                        struct args_opt *table, int cap);

/* The Slurm executor: from poll(), when the jobs queued or running
 * outnumber its workers that are pending or running in Slurm, submits
 * the difference (at most o->max_workers in all) with one `sbatch
 * --parsable` (an array when it needs more than one); a worker is named
 * slurm-<job id> (slurm-<array id>_<task> in an array), its name in the
 * jobs it runs and in the log. The commands run as subprocesses that
 * never hold up the main loop (subproc.h). A worker whose Slurm job
 * ended loses its lease at once (queue_worker_gone()). stop() cancels
 * every job it submitted (scancel), waits up to grace_s for them to end
 * and hands back the leases they still hold. The strings of o are
 * copied. Returns NULL if out of memory. */
struct executor *executor_slurm_create(const struct executor_slurm_options *o,
                                       struct queue *q, struct store *s,
                                       struct metrics *m);

#endif
