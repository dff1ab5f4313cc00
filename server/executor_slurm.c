/*
 * executor_slurm.c: workers as Slurm jobs (see executor.h, docs/slurm.md).
 *
 * The executor keeps one entry per Slurm job it submitted (an array task
 * is one entry, named as squeue's %i shows it: "123" or "123_4"), in the
 * state squeue last reported. Three commands run beside the main loop,
 * at most one of each at a time (subproc.h): sbatch (the batch script on
 * its stdin, the worker's token and settings in its environment, passed
 * on by --export), squeue (every poll_ms: the states of this user's jobs
 * of our job name, finished ones included, since accounting may be off)
 * and scancel (on stop).
 *
 * Invariants: an entry is submitted (sbatch answered, squeue has not
 * listed it yet), pending, running, completing (still holding its
 * allocation) or ended, and ended entries are dropped after the poll
 * that saw them end; an entry that a squeue started after its sbatch
 * answered does not list has ended ("gone"); no more than max_workers
 * entries are alive at once; a worker's lease ends when its entry ends
 * (queue_worker_gone()); the token never appears in an argv.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "args.h"
#include "clock.h"
#include "executor.h"
#include "log.h"
#include "metrics.h"
#include "queue.h"
#include "store.h"
#include "subproc.h"

#define OUT_CAP          (256 * 1024)
#define DECIDE_EVERY_S   0.25
#define MAX_BACKOFF_S    30.0
#define MAX_SBATCH_ARGS  32
#define STOP_POLL_S      0.2
#define SLURM_ID_SIZE    32
#define SLURM_ARGV_SIZE  (24 + MAX_SBATCH_ARGS)
#define WORKER_NAME_BASE "slurm-"
#define HEALTHY_S                                                              \
    60.0 /* a worker that ran this long is no failure                          \
            to back off from */

/* The batch script. It holds no value: each comes from the job's
 * environment, so nothing the daemon was given is ever parsed by a
 * shell. */
static const char batch_script[] =
    "#!/bin/sh\n"
    "# A swashgap worker, submitted by `swashgap serve --executor slurm`.\n"
    "# Its settings and token come from the job's environment.\n"
    "exec \"$SWASHGAP_EXE\" worker --name-from-slurm \\\n"
    "    --server \"$SWASHGAP_SERVER\" \\\n"
    "    --idle-exit-s \"$SWASHGAP_IDLE_EXIT_S\" \\\n"
    "    --log-level \"$SWASHGAP_LOG_LEVEL\"\n";

enum entry_state { E_SUBMITTED, E_PENDING, E_RUNNING, E_COMPLETING, E_ENDED };

struct entry {
    char id[SLURM_ID_SIZE]; /* as squeue's %i shows it */
    enum entry_state state;
    double submitted_s; /* when sbatch answered */
    double running_s;   /* when squeue first showed it running; 0 */
};

struct slurm {
    struct executor base; /* first: the interface */
    struct executor_slurm_options o;
    struct queue *q;
    struct store *store;
    struct metrics *m;
    struct entry *e; /* n alive, room for max_workers */
    int n;
    struct subproc *sbatch, *squeue;
    int sbatch_count;      /* workers the running sbatch asks for */
    double squeue_start_s; /* when the running squeue started */
    double next_squeue_s, next_decide_s, backoff_s, retry_at_s;
    int squeue_failing; /* the last squeue failed (logged once) */
    int stopping;       /* stop() cancelled the workers */
    char uid[16];
    /* the strings of o, copied */
    char *strings;
    char *sbatch_words; /* o.sbatch_args split in place */
    const char *extra[MAX_SBATCH_ARGS];
    int n_extra;
    char **envp; /* environ + the SWASHGAP_* of the job */
    char *env_text[5];
};

/* ---- options ---------------------------------------------------------- */

int executor_slurm_args(struct executor_slurm_options *o, struct args_opt *t,
                        int cap)
{
    const struct args_opt opts[] = {
        {"slurm-max-workers", ARGS_INT, &o->max_workers, 1, 1024,
         "Slurm workers at most, pending or running (4)"},
        {"slurm-partition", ARGS_STR, &o->partition, 0, 0,
         "their partition (Slurm's default)"},
        {"slurm-account", ARGS_STR, &o->account, 0, 0,
         "their account (Slurm's default)"},
        {"slurm-time", ARGS_STR, &o->time_limit, 0, 0,
         "their time limit, as sbatch --time takes it (the partition's)"},
        {"slurm-cpus", ARGS_INT, &o->cpus, 1, 1024, "CPUs per worker (1)"},
        {"slurm-mem", ARGS_STR, &o->mem, 0, 0,
         "memory per worker, as sbatch --mem takes it (Slurm's default)"},
        {"slurm-sbatch-args", ARGS_STR, &o->sbatch_args, 0, 0,
         "more sbatch options, separated by spaces"},
        {"slurm-idle-exit-s", ARGS_INT, &o->idle_exit_s, 1, 86400,
         "a worker that finds no job this long ends (60)"},
        {"slurm-job-name", ARGS_STR, &o->job_name, 0, 0,
         "the workers' Slurm job name (swashgap-worker)"},
        {"slurm-chdir", ARGS_STR, &o->chdir, 0, 0,
         "their working folder on the nodes (/tmp)"},
        {"slurm-worker-exe", ARGS_STR, &o->worker_exe, 0, 0,
         "the swashgap binary on the nodes (this one's path)"},
        {"slurm-poll-ms", ARGS_INT, &o->poll_ms, 100, 600000,
         "how often squeue is asked (1000)"},
        {"slurm-command-timeout-s", ARGS_INT, &o->command_timeout_s, 1, 600,
         "sbatch, squeue and scancel are killed after this (30)"},
    };
    int n = (int)(sizeof(opts) / sizeof(opts[0])), k;

    if (cap < n)
        return -1;
    memset(o, 0, sizeof(*o));
    o->max_workers = 4;
    o->cpus = 1;
    o->idle_exit_s = 60;
    o->job_name = "swashgap-worker";
    o->chdir = "/tmp";
    o->poll_ms = 1000;
    o->command_timeout_s = 30;
    for (k = 0; k < n; k++)
        t[k] = opts[k];
    return n;
}

/* ---- commands ---------------------------------------------------------- */

static struct subproc *run(struct slurm *s, const char *const *argv,
                           const char *input, char *const *envp)
{
    struct subproc_options so = {0};
    struct subproc *p;

    so.argv = argv;
    so.envp = envp;
    so.input = input;
    so.input_len = input ? strlen(input) : 0;
    so.timeout_s = s->o.command_timeout_s;
    so.out_cap = OUT_CAP;
    if (subproc_start(&so, &p) != 0) {
        log_kv(LOG_ERROR, "slurm_command_failed", "command", argv[0], "error",
               strerror(errno), NULL);
        return NULL;
    }
    return p;
}

/* The first line of a command's stderr, for a log line. */
static void first_line(const char *text, char *buf, size_t size)
{
    snprintf(buf, size, "%s", text);
    buf[strcspn(buf, "\n")] = '\0';
}

static void log_failure(const char *event, struct subproc *p)
{
    char why[256], status[32];
    int st = subproc_status(p);

    first_line(subproc_stderr(p), why, sizeof(why));
    if (st == SUBPROC_TIMEDOUT)
        snprintf(status, sizeof(status), "timed out");
    else
        snprintf(status, sizeof(status), st < 0 ? "signal %d" : "exit %d",
                 st < 0 ? -st : st);
    log_kv(LOG_WARN, event, "status", status, "error", why, NULL);
}

/* ---- entries ----------------------------------------------------------- */

static int alive(const struct slurm *s, int with_completing)
{
    int k, n = 0;

    for (k = 0; k < s->n; k++)
        n += s->e[k].state != E_ENDED &&
             (with_completing || s->e[k].state != E_COMPLETING);
    return n;
}

static void publish(struct slurm *s)
{
    int k, pending = 0, running = 0;

    for (k = 0; k < s->n; k++) {
        pending += s->e[k].state <= E_PENDING;
        running += s->e[k].state == E_RUNNING || s->e[k].state == E_COMPLETING;
    }
    metrics_slurm_workers(s->m, pending, running);
}

static struct entry *find(struct slurm *s, const char *id)
{
    int k;

    for (k = 0; k < s->n; k++)
        if (!strcmp(s->e[k].id, id))
            return &s->e[k];
    return NULL;
}

static void worker_name(const struct entry *e, char *buf, size_t size)
{
    snprintf(buf, size, WORKER_NAME_BASE "%s", e->id);
}

/* No submission for a while, twice as long as the last time. */
static void back_off(struct slurm *s)
{
    s->backoff_s = s->backoff_s > 0 ? 2 * s->backoff_s : 1.0;
    if (s->backoff_s > MAX_BACKOFF_S)
        s->backoff_s = MAX_BACKOFF_S;
    s->retry_at_s = clock_mono_s() + s->backoff_s;
}

static void end_entry(struct slurm *s, struct entry *e,
                      enum metrics_slurm_end why)
{
    char name[64];
    int young = e->running_s <= 0 || clock_mono_s() - e->running_s < HEALTHY_S;

    worker_name(e, name, sizeof(name));
    e->state = E_ENDED;
    /* workers that keep failing young (a bad binary, an unreachable URL)
     * are submitted again ever more slowly */
    if (why == METRICS_SLURM_COMPLETED || why == METRICS_SLURM_CANCELLED ||
        !young) {
        s->backoff_s = 0;
    } else if (!s->stopping) {
        back_off(s);
    }
    metrics_slurm_ended(s->m, why);
    log_kv(why == METRICS_SLURM_COMPLETED ? LOG_INFO : LOG_WARN,
           "slurm_worker_ended", "slurm_job", e->id, "worker", name, "cause",
           metrics_slurm_end_name(why), NULL);
    /* whatever it held is nobody's now (a no-op if it held nothing); a
     * worker that stop() cancelled costs its job no attempt */
    if (s->stopping)
        queue_hand_back(s->q, name);
    else
        queue_worker_gone(s->q, name);
}

static void drop_ended(struct slurm *s)
{
    int k, j = 0;

    for (k = 0; k < s->n; k++)
        if (s->e[k].state != E_ENDED)
            s->e[j++] = s->e[k];
    s->n = j;
}

/* ---- sbatch ------------------------------------------------------------ */

static void start_sbatch(struct slurm *s, int count)
{
    const char *argv[SLURM_ARGV_SIZE];
    char cpus[32], array[48];
    int k = 0, j;

    snprintf(cpus, sizeof(cpus), "--cpus-per-task=%d", s->o.cpus);
    snprintf(array, sizeof(array), "--array=0-%d", count - 1);
    argv[k++] = "sbatch";
    argv[k++] = "--parsable";
    argv[k++] = "--job-name";
    argv[k++] = s->o.job_name;
    argv[k++] = "--chdir";
    argv[k++] = s->o.chdir;
    argv[k++] = "--export=SWASHGAP_TOKEN,SWASHGAP_SERVER,SWASHGAP_EXE,"
                "SWASHGAP_IDLE_EXIT_S,SWASHGAP_LOG_LEVEL";
    argv[k++] = "--nodes=1";
    argv[k++] = "--ntasks=1";
    argv[k++] = cpus;
    if (s->o.partition) {
        argv[k++] = "--partition";
        argv[k++] = s->o.partition;
    }
    if (s->o.account) {
        argv[k++] = "--account";
        argv[k++] = s->o.account;
    }
    if (s->o.time_limit) {
        argv[k++] = "--time";
        argv[k++] = s->o.time_limit;
    }
    if (s->o.mem) {
        argv[k++] = "--mem";
        argv[k++] = s->o.mem;
    }
    if (count > 1)
        argv[k++] = array;
    for (j = 0; j < s->n_extra; j++)
        argv[k++] = s->extra[j];
    argv[k] = NULL;
    s->sbatch = run(s, argv, batch_script, s->envp);
    s->sbatch_count = count;
    if (!s->sbatch) {
        metrics_slurm_submitted(s->m, 0);
        s->retry_at_s = clock_mono_s() + 1.0;
    }
}

/* The job id of `sbatch --parsable`'s answer ("123" or "123;cluster"),
 * or -1. */
static long parse_job_id(const char *out)
{
    char *end;
    long id;

    errno = 0;
    id = strtol(out, &end, 10);
    if (errno || end == out || id <= 0 ||
        (*end != '\0' && *end != ';' && *end != '\n'))
        return -1;
    return id;
}

static void sbatch_done(struct slurm *s)
{
    long id = subproc_status(s->sbatch) == 0
                  ? parse_job_id(subproc_stdout(s->sbatch))
                  : -1;
    char count[16], ids[96];
    int k;

    if (id < 0) {
        log_failure("slurm_submit_failed", s->sbatch);
        metrics_slurm_submitted(s->m, 0);
        back_off(s);
    } else {
        for (k = 0; k < s->sbatch_count && s->n < s->o.max_workers; k++) {
            struct entry *e = &s->e[s->n++];

            if (s->sbatch_count > 1)
                snprintf(e->id, sizeof(e->id), "%ld_%d", id, k);
            else
                snprintf(e->id, sizeof(e->id), "%ld", id);
            e->state = E_SUBMITTED;
            e->submitted_s = clock_mono_s();
        }
        if (s->sbatch_count > 1)
            snprintf(ids, sizeof(ids), "%ld_[0-%d]", id, s->sbatch_count - 1);
        else
            snprintf(ids, sizeof(ids), "%ld", id);
        snprintf(count, sizeof(count), "%d", s->sbatch_count);
        log_kv(LOG_INFO, "slurm_submitted", "slurm_job", ids, "workers", count,
               NULL);
        metrics_slurm_submitted(s->m, s->sbatch_count);
    }
    subproc_destroy(s->sbatch);
    s->sbatch = NULL;
}

/* Submits workers when the jobs that want one outnumber the workers. */
static void decide(struct slurm *s)
{
    int64_t counts[JOB_NSTATES];
    int64_t want;
    int have = alive(s, 0), room = s->o.max_workers - alive(s, 1);

    if (room <= 0 || clock_mono_s() < s->retry_at_s ||
        store_job_counts_active(s->store, counts) != STORE_OK)
        return;
    want = counts[JOB_QUEUED] + counts[JOB_RUNNING] + counts[JOB_CANCELLING];
    if (want <= have)
        return;
    start_sbatch(s, want - have < room ? (int)(want - have) : room);
}

/* ---- squeue ------------------------------------------------------------ */

static void start_squeue(struct slurm *s)
{
    const char *argv[] = {
        "squeue", "--noheader", "--array",     "--states=all",   "--user",
        s->uid,   "--name",     s->o.job_name, "--format=%i %T", NULL};

    s->squeue = run(s, argv, NULL, NULL);
    s->squeue_start_s = clock_mono_s();
}

static const struct {
    const char *state;
    enum metrics_slurm_end why;
} final_states[] = {
    {"COMPLETED", METRICS_SLURM_COMPLETED},
    {"FAILED", METRICS_SLURM_FAILED},
    {"CANCELLED", METRICS_SLURM_CANCELLED},
    {"TIMEOUT", METRICS_SLURM_TIMEOUT},
    {"NODE_FAIL", METRICS_SLURM_NODE_FAIL},
    {"OUT_OF_MEMORY", METRICS_SLURM_OUT_OF_MEMORY},
    {"PREEMPTED", METRICS_SLURM_PREEMPTED},
    {"BOOT_FAIL", METRICS_SLURM_OTHER},
    {"DEADLINE", METRICS_SLURM_OTHER},
    {"REVOKED", METRICS_SLURM_OTHER},
    {"SPECIAL_EXIT", METRICS_SLURM_OTHER},
};

/* Moves entry e to what squeue said of it. */
static void apply_state(struct slurm *s, struct entry *e, const char *state)
{
    size_t k;
    char name[64];

    for (k = 0; k < sizeof(final_states) / sizeof(final_states[0]); k++) {
        if (!strcmp(state, final_states[k].state)) {
            end_entry(s, e, final_states[k].why);
            return;
        }
    }
    if (!strcmp(state, "PENDING") || !strncmp(state, "REQUEUE", 7)) {
        e->state = E_PENDING;
    } else if (!strcmp(state, "COMPLETING")) {
        e->state = E_COMPLETING;
    } else if (e->state != E_RUNNING) {
        /* RUNNING, CONFIGURING, SUSPENDED, ...: it holds an allocation */
        e->state = E_RUNNING;
        e->running_s = clock_mono_s();
        worker_name(e, name, sizeof(name));
        log_kv(LOG_INFO, "slurm_worker_started", "slurm_job", e->id, "worker",
               name, NULL);
    }
}

/* Applies one squeue answer: lines "ID STATE". */
static void apply_squeue(struct slurm *s, const char *text)
{
    char *copy = strdup(text), *line, *next, *sp;
    char *seen = calloc((size_t)(s->n > 0 ? s->n : 1), 1);
    int k;

    if (!copy || !seen) {
        free(copy);
        free(seen);
        return;
    }
    for (line = copy; line && *line; line = next) {
        struct entry *e;

        next = strchr(line, '\n');
        if (next)
            *next++ = '\0';
        sp = strchr(line, ' ');
        if (!sp)
            continue;
        *sp = '\0';
        e = find(s, line);
        if (!e || e->state == E_ENDED)
            continue;
        seen[e - s->e] = 1;
        apply_state(s, e, sp + 1);
    }
    for (k = 0; k < s->n; k++)
        if (!seen[k] && s->e[k].state != E_ENDED &&
            s->e[k].submitted_s < s->squeue_start_s)
            end_entry(s, &s->e[k], METRICS_SLURM_GONE);
    drop_ended(s);
    free(seen);
    free(copy);
}

static void squeue_done(struct slurm *s)
{
    if (subproc_status(s->squeue) == 0) {
        if (s->squeue_failing)
            log_kv(LOG_INFO, "slurm_squeue_recovered", NULL);
        s->squeue_failing = 0;
        apply_squeue(s, subproc_stdout(s->squeue));
    } else if (!s->squeue_failing) {
        log_failure("slurm_squeue_failed", s->squeue);
        s->squeue_failing = 1;
    }
    subproc_destroy(s->squeue);
    s->squeue = NULL;
}

/* ---- the interface ----------------------------------------------------- */

static int slurm_start(struct executor *e)
{
    struct slurm *s = (struct slurm *)e;

    /* one squeue at start-up: is Slurm there at all? */
    start_squeue(s);
    if (!s->squeue)
        return -1;
    if (subproc_wait(s->squeue) != 0) {
        log_failure("slurm_unavailable", s->squeue);
        subproc_destroy(s->squeue);
        s->squeue = NULL;
        return -1;
    }
    subproc_destroy(s->squeue);
    s->squeue = NULL;
    log_kv(LOG_INFO, "slurm_executor", "server", s->o.server_url, "job_name",
           s->o.job_name, "worker_exe", s->o.worker_exe, NULL);
    publish(s);
    return 0;
}

static void slurm_poll(struct executor *e)
{
    struct slurm *s = (struct slurm *)e;
    double now = clock_mono_s();

    if (s->sbatch && subproc_poll(s->sbatch))
        sbatch_done(s);
    if (s->squeue && subproc_poll(s->squeue))
        squeue_done(s);
    if (!s->squeue && now >= s->next_squeue_s) {
        start_squeue(s);
        s->next_squeue_s = now + 1e-3 * s->o.poll_ms;
    }
    if (!s->sbatch && now >= s->next_decide_s) {
        decide(s);
        s->next_decide_s = now + DECIDE_EVERY_S;
    }
    publish(s);
}

static void log_ids(const char *const *ids, int n, const char *signal_opt)
{
    char list[1024];
    size_t off = 0;
    int k;

    list[0] = '\0';
    for (k = 0; k < n && off < sizeof(list); k++)
        off += (size_t)snprintf(list + off, sizeof(list) - off, "%s%s",
                                k ? "," : "", ids[k]);
    log_kv(LOG_INFO, "slurm_cancel", "slurm_jobs", list, "signal",
           signal_opt ? signal_opt + 9 : "TERM", NULL);
}

/* Cancels every job with a live entry: the array ids ("123" of
 * "123_4") once each. */
static void cancel_all(struct slurm *s, const char *signal_opt)
{
    const char **argv = calloc((size_t)s->n + 4, sizeof(*argv));
    char(*ids)[SLURM_ID_SIZE] = calloc((size_t)s->n + 1, sizeof(*ids));
    struct subproc *p;
    int k, j, n = 0, a = 0;

    if (!argv || !ids)
        goto out;
    argv[a++] = "scancel";
    if (signal_opt)
        argv[a++] = signal_opt;
    for (k = 0; k < s->n; k++) {
        if (s->e[k].state == E_ENDED)
            continue;
        snprintf(ids[n], sizeof(ids[n]), "%s", s->e[k].id);
        ids[n][strcspn(ids[n], "_")] = '\0';
        for (j = 0; j < n && strcmp(ids[j], ids[n]); j++)
            ;
        if (j == n)
            argv[a++] = ids[n++];
    }
    argv[a] = NULL;
    if (n == 0)
        goto out;
    log_ids(&argv[signal_opt ? 2 : 1], n, signal_opt);
    p = run(s, argv, NULL, NULL);
    if (p && subproc_wait(p) != 0)
        log_failure("slurm_cancel_failed", p);
    subproc_destroy(p);
out:
    free(argv);
    free(ids);
}

static void slurm_stop(struct executor *e, double grace_s)
{
    struct slurm *s = (struct slurm *)e;
    struct timespec pause = {0, (long)(STOP_POLL_S * 1e9)};
    double until;

    /* an sbatch under way may be making a job: learn its id first */
    if (s->sbatch) {
        subproc_wait(s->sbatch);
        sbatch_done(s);
    }
    subproc_destroy(s->squeue);
    s->squeue = NULL;
    s->stopping = 1;
    cancel_all(s, NULL);
    until = clock_mono_s() + grace_s;
    while (alive(s, 1) > 0 && clock_mono_s() < until) {
        nanosleep(&pause, NULL);
        start_squeue(s);
        if (!s->squeue)
            break;
        subproc_wait(s->squeue);
        squeue_done(s);
    }
    if (alive(s, 1) > 0) {
        log_kv(LOG_WARN, "slurm_workers_left", "note",
               "still ending after the grace time; sent SIGKILL", NULL);
        cancel_all(s, "--signal=KILL");
    }
    /* a claim answered as a worker stopped: its job never ran */
    queue_hand_back(s->q, WORKER_NAME_BASE "*");
    publish(s);
}

static void slurm_destroy(struct executor *e)
{
    struct slurm *s = (struct slurm *)e;
    int k;

    if (!s)
        return;
    subproc_destroy(s->sbatch);
    subproc_destroy(s->squeue);
    free(s->e);
    free(s->envp);
    for (k = 0; k < 5; k++) {
        if (s->env_text[k]) {
            memset(s->env_text[k], 0, strlen(s->env_text[k]));
            free(s->env_text[k]);
        }
    }
    free(s->sbatch_words);
    free(s->strings);
    free(s);
}

static const struct executor_ops slurm_ops = {"slurm", slurm_start, slurm_poll,
                                              slurm_stop, slurm_destroy};

/* Copies the strings of o into one block, pointing o's fields at it. */
static int copy_strings(struct slurm *s)
{
    const char **f[] = {&s->o.partition,  &s->o.account,    &s->o.time_limit,
                        &s->o.mem,        &s->o.job_name,   &s->o.chdir,
                        &s->o.worker_exe, &s->o.server_url, &s->o.log_level};
    size_t n = sizeof(f) / sizeof(f[0]), k, size = 0, off = 0;

    for (k = 0; k < n; k++)
        size += *f[k] ? strlen(*f[k]) + 1 : 0;
    s->strings = malloc(size + 1);
    if (!s->strings)
        return -1;
    for (k = 0; k < n; k++) {
        size_t len;

        if (!*f[k])
            continue;
        len = strlen(*f[k]) + 1;
        memcpy(s->strings + off, *f[k], len);
        *f[k] = s->strings + off;
        off += len;
    }
    return 0;
}

/* Splits o.sbatch_args at spaces and tabs into s->extra. */
static int split_extra(struct slurm *s, const char *args)
{
    char *p;

    if (!args)
        return 0;
    s->sbatch_words = strdup(args);
    if (!s->sbatch_words)
        return -1;
    for (p = s->sbatch_words; *p;) {
        p += strspn(p, " \t");
        if (!*p)
            break;
        if (s->n_extra == MAX_SBATCH_ARGS) {
            log_msg(LOG_WARN, "slurm_sbatch_args",
                    "more than %d: the rest "
                    "is dropped",
                    MAX_SBATCH_ARGS);
            break;
        }
        s->extra[s->n_extra++] = p;
        p += strcspn(p, " \t");
        if (*p)
            *p++ = '\0';
    }
    return 0;
}

static char *env_pair(const char *name, const char *value)
{
    size_t n = strlen(name) + strlen(value) + 2;
    char *p = malloc(n);

    if (p)
        snprintf(p, n, "%s=%s", name, value);
    return p;
}

static int make_env(struct slurm *s)
{
    char idle[16];
    const char *set[6];
    int k;

    snprintf(idle, sizeof(idle), "%d", s->o.idle_exit_s);
    s->env_text[0] = env_pair("SWASHGAP_TOKEN", s->o.token ? s->o.token : "");
    s->env_text[1] = env_pair("SWASHGAP_SERVER", s->o.server_url);
    s->env_text[2] = env_pair("SWASHGAP_EXE", s->o.worker_exe);
    s->env_text[3] = env_pair("SWASHGAP_IDLE_EXIT_S", idle);
    s->env_text[4] = env_pair("SWASHGAP_LOG_LEVEL",
                              s->o.log_level ? s->o.log_level : "info");
    for (k = 0; k < 5; k++) {
        if (!s->env_text[k])
            return -1;
        set[k] = s->env_text[k];
    }
    set[5] = NULL;
    s->envp = subproc_env(NULL, set);
    return s->envp ? 0 : -1;
}

struct executor *executor_slurm_create(const struct executor_slurm_options *o,
                                       struct queue *q, struct store *st,
                                       struct metrics *m)
{
    struct slurm *s = calloc(1, sizeof(*s));

    if (!s)
        return NULL;
    s->base.ops = &slurm_ops;
    s->o = *o;
    s->q = q;
    s->store = st;
    s->m = m;
    snprintf(s->uid, sizeof(s->uid), "%ld", (long)getuid());
    s->e = calloc((size_t)(o->max_workers > 0 ? o->max_workers : 1),
                  sizeof(*s->e));
    if (!s->e || copy_strings(s) != 0 || split_extra(s, o->sbatch_args) != 0 ||
        make_env(s) != 0) {
        slurm_destroy(&s->base);
        return NULL;
    }
    s->o.token = NULL; /* only its copy in the environment is kept */
    s->o.sbatch_args = NULL;
    return &s->base;
}
