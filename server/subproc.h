/*
 * subproc.h: a command run beside the daemon's main loop, never through
 * a shell.
 *
 * subproc_start() spawns argv[0] (looked up in PATH) with posix_spawnp,
 * in a process group of its own, with every signal unblocked and at its
 * default disposition, the given input on its stdin and its stdout and
 * stderr read into buffers of a capped size (what is past the cap is read
 * and dropped, so the command never blocks on a full pipe).
 * subproc_poll() moves whatever the pipes hold without blocking and reaps
 * the command once it ended; a command that outlives its timeout is
 * killed (SIGKILL to its group) and reported as SUBPROC_TIMEDOUT.
 *
 * Invariant: the child is reaped by waitpid() on its own pid only, so
 * another supervisor's children are never taken. Not thread-safe: one
 * owner (the daemon's main thread).
 */
#ifndef SWASHGAP_SUBPROC_H
#define SWASHGAP_SUBPROC_H

#include <stddef.h>

#define SUBPROC_RUNNING  (-1000) /* subproc_status() before the end */
#define SUBPROC_TIMEDOUT (-1001) /* killed at its timeout */

struct subproc;

struct subproc_options {
    const char *const *argv; /* NULL-ended; argv[0] is looked up in PATH */
    char *const *envp;       /* its environment; NULL: the daemon's */
    const char *input;       /* written to its stdin, then closed (NULL:
                                nothing) */
    size_t input_len;
    double timeout_s; /* killed after this long */
    size_t out_cap;   /* bytes kept of stdout and of stderr each */
};

/* Spawns the command; *out owns it (subproc_destroy). Returns 0, or -1
 * with errno set (the command could not be spawned: not found, no
 * memory, no pipes). */
int subproc_start(const struct subproc_options *o, struct subproc **out);

/* Reads what the command wrote, feeds it its input, reaps it when it has
 * ended and kills it past its timeout. Never blocks. Returns 1 once the
 * command has ended (its status and output are final), else 0. */
int subproc_poll(struct subproc *p);

/* subproc_poll() until the command ends (at the latest at its timeout,
 * when it is killed). Returns subproc_status(). */
int subproc_wait(struct subproc *p);

/* Its exit code (0..255), -N if signal N ended it, SUBPROC_TIMEDOUT, or
 * SUBPROC_RUNNING while it runs. */
int subproc_status(const struct subproc *p);

/* What it wrote on stdout and stderr so far (NUL-terminated, never
 * NULL, borrowed until subproc_destroy()). */
const char *subproc_stdout(const struct subproc *p);
const char *subproc_stderr(const struct subproc *p);

/* Seconds since it was spawned. */
double subproc_elapsed_s(const struct subproc *p);

/* Kills a command that still runs (SIGKILL to its group), reaps it and
 * frees everything. Accepts NULL. */
void subproc_destroy(struct subproc *p);

/* A copy of environ (or of base, if not NULL) in which each "NAME=value"
 * of set (NULL-ended) replaces the variable of that name or is added.
 * The strings are borrowed from both: free() only the array. NULL if out
 * of memory. */
char **subproc_env(char *const *base, const char *const *set);

#endif
