/*
 * subproc.c: commands run beside the main loop (see subproc.h).
 *
 * Invariants: our ends of the pipes are non-blocking and close-on-exec;
 * the child's ends are closed in the parent right after the spawn; a
 * pipe end is -1 once it is closed; status stays SUBPROC_RUNNING until
 * waitpid() has reaped the child.
 */
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "buf.h"
#include "clock.h"
#include "subproc.h"

extern char **environ;

struct subproc {
    pid_t pid;
    int status;
    int in_fd, out_fd, err_fd; /* our ends; -1 once closed */
    const char *input;         /* borrowed; what is left to write */
    size_t input_left;
    char *input_copy;
    double started_s, timeout_s;
    struct buf out, err;
};

static void close_fd(int *fd)
{
    if (*fd >= 0)
        close(*fd);
    *fd = -1;
}

/* Reads what fd holds into b (what passes its cap is dropped); closes fd
 * at end of file or on an error other than EAGAIN. */
static void drain(int *fd, struct buf *b)
{
    char chunk[4096];

    while (*fd >= 0) {
        ssize_t n = read(*fd, chunk, sizeof(chunk));

        if (n > 0) {
            size_t room = b->cap > b->len ? b->cap - b->len : 0;

            buf_append(b, chunk, (size_t)n < room ? (size_t)n : room);
            continue;
        }
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0 && errno == EAGAIN)
            return;
        close_fd(fd);
    }
}

static void feed(struct subproc *p)
{
    while (p->in_fd >= 0 && p->input_left > 0) {
        ssize_t n = write(p->in_fd, p->input, p->input_left);

        if (n > 0) {
            p->input += n;
            p->input_left -= (size_t)n;
            continue;
        }
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0 && errno == EAGAIN)
            return;
        break; /* EPIPE: it does not read its input */
    }
    close_fd(&p->in_fd);
}

static int set_status(struct subproc *p, int wstatus)
{
    p->status = WIFEXITED(wstatus)     ? WEXITSTATUS(wstatus)
                : WIFSIGNALED(wstatus) ? -WTERMSIG(wstatus)
                                       : -1;
    return 1;
}

int subproc_poll(struct subproc *p)
{
    int wstatus;
    pid_t r;

    if (p->status != SUBPROC_RUNNING)
        return 1;
    feed(p);
    drain(&p->out_fd, &p->out);
    drain(&p->err_fd, &p->err);
    r = waitpid(p->pid, &wstatus, WNOHANG);
    if (r == p->pid) {
        /* what it wrote before it ended is in the pipes now */
        drain(&p->out_fd, &p->out);
        drain(&p->err_fd, &p->err);
        close_fd(&p->in_fd);
        close_fd(&p->out_fd);
        close_fd(&p->err_fd);
        return set_status(p, wstatus);
    }
    if (r < 0 && errno == ECHILD) { /* reaped elsewhere: status unknown */
        p->status = -1;
        return 1;
    }
    if (subproc_elapsed_s(p) > p->timeout_s) {
        kill(-p->pid, SIGKILL);
        kill(p->pid, SIGKILL);
        while (waitpid(p->pid, &wstatus, 0) < 0 && errno == EINTR)
            ;
        close_fd(&p->in_fd);
        close_fd(&p->out_fd);
        close_fd(&p->err_fd);
        p->status = SUBPROC_TIMEDOUT;
        return 1;
    }
    return 0;
}

int subproc_wait(struct subproc *p)
{
    struct timespec pause = {0, 5 * 1000000L};

    while (!subproc_poll(p))
        nanosleep(&pause, NULL);
    return p->status;
}

int subproc_status(const struct subproc *p)
{
    return p->status;
}

const char *subproc_stdout(const struct subproc *p)
{
    return p->out.data ? p->out.data : "";
}

const char *subproc_stderr(const struct subproc *p)
{
    return p->err.data ? p->err.data : "";
}

double subproc_elapsed_s(const struct subproc *p)
{
    return clock_mono_s() - p->started_s;
}

void subproc_destroy(struct subproc *p)
{
    if (!p)
        return;
    if (p->pid > 0 && p->status == SUBPROC_RUNNING) {
        kill(-p->pid, SIGKILL);
        kill(p->pid, SIGKILL);
        while (waitpid(p->pid, NULL, 0) < 0 && errno == EINTR)
            ;
    }
    close_fd(&p->in_fd);
    close_fd(&p->out_fd);
    close_fd(&p->err_fd);
    buf_free(&p->out);
    buf_free(&p->err);
    free(p->input_copy);
    free(p);
}

/* A pipe whose end `ours` (0 read, 1 write) is non-blocking; both ends
 * close on exec (the child gets its end through dup2, which clears it).
 * Only the main thread spawns, so no other exec can see them before
 * FD_CLOEXEC is set. */
static int make_pipe(int fds[2], int ours)
{
    if (pipe(fds) != 0)
        return -1;
    if (fcntl(fds[0], F_SETFD, FD_CLOEXEC) != 0 ||
        fcntl(fds[1], F_SETFD, FD_CLOEXEC) != 0 ||
        fcntl(fds[ours], F_SETFL, O_NONBLOCK) != 0) {
        close(fds[0]);
        close(fds[1]);
        return -1;
    }
    return 0;
}

/* The attributes of the child: its own process group, no blocked
 * signal, the signals the daemon handles or ignores at their default. */
static int child_attr(posix_spawnattr_t *a)
{
    static const int reset[] = {SIGPIPE, SIGINT,  SIGTERM, SIGCHLD,
                                SIGHUP,  SIGQUIT, SIGUSR1, SIGUSR2};
    sigset_t none, def;
    size_t k;

    sigemptyset(&none);
    sigemptyset(&def);
    for (k = 0; k < sizeof(reset) / sizeof(reset[0]); k++)
        sigaddset(&def, reset[k]);
    if (posix_spawnattr_init(a) != 0)
        return -1;
    if (posix_spawnattr_setflags(a, POSIX_SPAWN_SETPGROUP |
                                        POSIX_SPAWN_SETSIGMASK |
                                        POSIX_SPAWN_SETSIGDEF) != 0 ||
        posix_spawnattr_setpgroup(a, 0) != 0 ||
        posix_spawnattr_setsigmask(a, &none) != 0 ||
        posix_spawnattr_setsigdefault(a, &def) != 0) {
        posix_spawnattr_destroy(a);
        return -1;
    }
    return 0;
}

static int spawn(struct subproc *p, const struct subproc_options *o, int in[2],
                 int out[2], int err[2])
{
    posix_spawn_file_actions_t fa;
    posix_spawnattr_t attr;
    int rc;

    if (child_attr(&attr) != 0)
        return ENOMEM;
    rc = posix_spawn_file_actions_init(&fa);
    if (rc == 0) {
        if (in[0] >= 0)
            rc = posix_spawn_file_actions_adddup2(&fa, in[0], 0);
        else
            rc = posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY,
                                                  0);
        if (rc == 0)
            rc = posix_spawn_file_actions_adddup2(&fa, out[1], 1);
        if (rc == 0)
            rc = posix_spawn_file_actions_adddup2(&fa, err[1], 2);
        if (rc == 0)
            rc = posix_spawnp(&p->pid, o->argv[0], &fa, &attr,
                              (char *const *)o->argv,
                              o->envp ? o->envp : environ);
        posix_spawn_file_actions_destroy(&fa);
    }
    posix_spawnattr_destroy(&attr);
    return rc;
}

int subproc_start(const struct subproc_options *o, struct subproc **out)
{
    struct subproc *p = calloc(1, sizeof(*p));
    int in[2] = {-1, -1}, po[2] = {-1, -1}, pe[2] = {-1, -1}, rc = ENOMEM;

    *out = NULL;
    if (!p) {
        errno = ENOMEM;
        return -1;
    }
    p->in_fd = p->out_fd = p->err_fd = -1;
    p->status = SUBPROC_RUNNING;
    buf_init(&p->out, o->out_cap);
    buf_init(&p->err, o->out_cap);
    if (o->input && o->input_len > 0) {
        p->input_copy = malloc(o->input_len);
        if (!p->input_copy)
            goto fail;
        memcpy(p->input_copy, o->input, o->input_len);
        p->input = p->input_copy;
        p->input_left = o->input_len;
    }
    if ((p->input && make_pipe(in, 1) != 0) || make_pipe(po, 0) != 0 ||
        make_pipe(pe, 0) != 0) {
        rc = errno;
        goto fail;
    }
    rc = spawn(p, o, in, po, pe);
    if (rc != 0)
        goto fail;
    p->started_s = clock_mono_s();
    p->timeout_s = o->timeout_s;
    p->in_fd = in[1];
    p->out_fd = po[0];
    p->err_fd = pe[0];
    close_fd(&in[0]);
    close_fd(&po[1]);
    close_fd(&pe[1]);
    feed(p);
    *out = p;
    return 0;
fail:
    close_fd(&in[0]);
    close_fd(&in[1]);
    close_fd(&po[0]);
    close_fd(&po[1]);
    close_fd(&pe[0]);
    close_fd(&pe[1]);
    p->pid = 0;
    subproc_destroy(p);
    errno = rc;
    return -1;
}

char **subproc_env(char *const *base, const char *const *set)
{
    char *const *from = base ? base : environ;
    size_t n = 0, m = 0, k, j, len;
    char **env;

    while (from && from[n])
        n++;
    while (set && set[m])
        m++;
    env = calloc(n + m + 1, sizeof(*env));
    if (!env)
        return NULL;
    for (k = 0; k < n; k++)
        env[k] = from[k];
    for (j = 0; j < m; j++) {
        const char *eq = strchr(set[j], '=');

        len = eq ? (size_t)(eq - set[j]) + 1 : strlen(set[j]);
        for (k = 0; k < n; k++)
            if (!strncmp(env[k], set[j], len))
                break;
        env[k] = (char *)set[j];
        if (k == n)
            n++;
    }
    return env;
}
