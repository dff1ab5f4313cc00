/*
 * executor.c: the local executor (see executor.h).
 *
 * Invariants: slot k's process, while it lives, is named local-k; a slot
 * whose process died is restarted once its back-off has passed (zero for
 * a process that lived a minute, doubling up to 30 s for one that keeps
 * dying young); the job a dead process held goes back to the queue at
 * once. Between fork() and exec() the child calls only async-signal-safe
 * functions: its argv and environment are built before the fork.
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "clock.h"
#include "executor.h"
#include "log.h"
#include "metrics.h"
#include "queue.h"

#define MAX_BACKOFF_S 30.0
#define HEALTHY_S     60.0

extern char **environ;

struct slot {
    pid_t pid; /* 0: not running */
    char name[32];
    double started_s;
    double restart_at_s; /* when a dead one may start again */
    double backoff_s;
};

struct local {
    struct executor base; /* first: the interface */
    struct executor_local_options o;
    struct queue *q;
    struct metrics *m;
    struct slot *slots;
    int restarts;
    char url[256], exe[256], level[16]; /* copies of the options' */
    char socket[108];
    char token_env[128];
    char **envp; /* environ + SWASHGAP_TOKEN */
};

static int count_running(const struct local *l)
{
    int k, n = 0;

    for (k = 0; k < l->o.workers; k++)
        n += l->slots[k].pid > 0;
    return n;
}

static void spawn(struct local *l, struct slot *s)
{
    char *argv[12];
    pid_t parent = getpid(), pid;
    sigset_t none;

    argv[0] = "swashgap";
    argv[1] = "worker";
    argv[2] = "--server";
    argv[3] = l->url;
    argv[4] = "--name";
    argv[5] = s->name;
    argv[6] = "--log-level";
    argv[7] = l->level;
    argv[8] = l->socket[0] ? "--socket" : NULL;
    argv[9] = l->socket;
    argv[10] = NULL;
    sigemptyset(&none);
    pid = fork();
    if (pid == 0) {
        /* die with the daemon, whatever kills it */
        if (prctl(PR_SET_PDEATHSIG, SIGKILL) != 0 || getppid() != parent)
            _exit(127);
        sigprocmask(SIG_SETMASK, &none, NULL);
        execve(l->exe, argv, l->envp);
        _exit(127);
    }
    if (pid < 0) {
        log_msg(LOG_ERROR, "worker_spawn_failed", "%s: %s", s->name,
                strerror(errno));
        s->restart_at_s = clock_mono_s() + 1.0;
        return;
    }
    s->pid = pid;
    s->started_s = clock_mono_s();
    log_kv(LOG_INFO, "worker_spawned", "name", s->name, NULL);
}

static int local_start(struct executor *e)
{
    struct local *l = (struct local *)e;
    int k;

    for (k = 0; k < l->o.workers; k++)
        spawn(l, &l->slots[k]);
    metrics_workers(l->m, count_running(l), l->restarts);
    return 0;
}

static struct slot *slot_of(struct local *l, pid_t pid)
{
    int k;

    for (k = 0; k < l->o.workers; k++)
        if (l->slots[k].pid == pid)
            return &l->slots[k];
    return NULL;
}

/* Reaps every child that ended; returns how many. restart: the daemon
 * runs on (restart the dead), else it is stopping them. */
static int reap(struct local *l, int restart)
{
    int status, n = 0;
    pid_t pid;
    char how[48];

    for (pid = waitpid(-1, &status, WNOHANG); pid > 0;
         pid = waitpid(-1, &status, WNOHANG)) {
        struct slot *s = slot_of(l, pid);
        double lived;

        if (!s)
            continue;
        n++;
        if (WIFSIGNALED(status))
            snprintf(how, sizeof(how), "signal %d", WTERMSIG(status));
        else
            snprintf(how, sizeof(how), "exit %d", WEXITSTATUS(status));
        log_kv(restart ? LOG_WARN : LOG_INFO, "worker_ended", "name", s->name,
               "how", how, NULL);
        s->pid = 0;
        /* one that ends because stop() asked it to has its job handed
         * back; one that dies on its own costs the job an attempt */
        if (!restart) {
            queue_hand_back(l->q, s->name);
            continue;
        }
        queue_worker_gone(l->q, s->name);
        lived = clock_mono_s() - s->started_s;
        s->backoff_s = lived >= HEALTHY_S ? 0
                       : s->backoff_s > 0 ? 2 * s->backoff_s
                                          : 0.25;
        if (s->backoff_s > MAX_BACKOFF_S)
            s->backoff_s = MAX_BACKOFF_S;
        s->restart_at_s = clock_mono_s() + s->backoff_s;
        l->restarts++;
    }
    return n;
}

/* The state letter of process pid from /proc/PID/stat ('R', 'S', 'T'
 * for stopped, ...), or 0 if it cannot be read. */
static char proc_state(pid_t pid)
{
    char path[64], line[512], *close = NULL, state = 0;
    FILE *f;

    snprintf(path, sizeof(path), "/proc/%ld/stat", (long)pid);
    f = fopen(path, "r");
    if (!f)
        return 0;
    /* "pid (comm) S ...": comm may hold spaces and ')' */
    if (fgets(line, sizeof(line), f))
        close = strrchr(line, ')');
    if (close && close[1] == ' ')
        state = close[2];
    fclose(f);
    return state;
}

/* A worker that was stopped (SIGSTOP, or a debugger: 'T', 't') neither
 * heartbeats nor answers, yet a parked claim of its could be handed a
 * job: it is killed, so that reap() gives its job back and a successor
 * starts. */
static void kill_stopped(struct local *l)
{
    int k;
    char st;

    for (k = 0; k < l->o.workers; k++) {
        if (l->slots[k].pid <= 0)
            continue;
        st = proc_state(l->slots[k].pid);
        if (st == 'T' || st == 't') {
            log_kv(LOG_WARN, "worker_stopped", "name", l->slots[k].name,
                   "action", "killed and replaced", NULL);
            kill(l->slots[k].pid, SIGKILL);
        }
    }
}

static void local_poll(struct executor *e)
{
    struct local *l = (struct local *)e;
    double now;
    int k;

    kill_stopped(l);
    reap(l, 1);
    now = clock_mono_s();
    for (k = 0; k < l->o.workers; k++)
        if (l->slots[k].pid == 0 && now >= l->slots[k].restart_at_s)
            spawn(l, &l->slots[k]);
    metrics_workers(l->m, count_running(l), l->restarts);
}

static void local_stop(struct executor *e, double grace_s)
{
    struct local *l = (struct local *)e;
    double until = clock_mono_s() + grace_s;
    struct timespec pause = {0, 20 * 1000000L};
    int k;

    for (k = 0; k < l->o.workers; k++)
        if (l->slots[k].pid > 0)
            kill(l->slots[k].pid, SIGTERM);
    while (count_running(l) > 0 && clock_mono_s() < until) {
        reap(l, 0);
        nanosleep(&pause, NULL);
    }
    for (k = 0; k < l->o.workers; k++) {
        if (l->slots[k].pid > 0) {
            log_kv(LOG_WARN, "worker_killed", "name", l->slots[k].name, NULL);
            kill(l->slots[k].pid, SIGKILL);
        }
    }
    while (count_running(l) > 0) {
        if (waitpid(-1, NULL, 0) < 0 && errno == ECHILD)
            break;
        reap(l, 0);
    }
    metrics_workers(l->m, 0, l->restarts);
}

static void local_destroy(struct executor *e)
{
    struct local *l = (struct local *)e;

    if (!l)
        return;
    free(l->slots);
    free(l->envp);
    memset(l->token_env, 0, sizeof(l->token_env));
    free(l);
}

static const struct executor_ops local_ops = {"local", local_start, local_poll,
                                              local_stop, local_destroy};

struct executor *executor_local_create(const struct executor_local_options *o,
                                       struct queue *q, struct metrics *m)
{
    struct local *l = calloc(1, sizeof(*l));
    size_t n = 0, k;

    if (!l)
        return NULL;
    l->base.ops = &local_ops;
    l->o = *o;
    snprintf(l->url, sizeof(l->url), "%s", o->server_url);
    snprintf(l->socket, sizeof(l->socket), "%s", o->socket ? o->socket : "");
    snprintf(l->exe, sizeof(l->exe), "%s", o->exe);
    snprintf(l->level, sizeof(l->level), "%s",
             o->log_level ? o->log_level : "info");
    l->q = q;
    l->m = m;
    l->slots =
        calloc((size_t)(o->workers > 0 ? o->workers : 1), sizeof(*l->slots));
    while (environ && environ[n])
        n++;
    l->envp = calloc(n + 2, sizeof(char *));
    if (!l->slots || !l->envp) {
        local_destroy(&l->base);
        return NULL;
    }
    for (k = 0; k < n; k++)
        if (strncmp(environ[k], "SWASHGAP_TOKEN=", 15))
            l->envp[k] = environ[k];
        else
            l->envp[k] = "SWASHGAP_UNUSED=";
    snprintf(l->token_env, sizeof(l->token_env), "SWASHGAP_TOKEN=%s", o->token);
    l->envp[n] = l->token_env;
    for (k = 0; k < (size_t)o->workers; k++)
        snprintf(l->slots[k].name, sizeof(l->slots[k].name), "local-%zu",
                 k + 1);
    return &l->base;
}
