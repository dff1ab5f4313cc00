/*
 * cmd_worker.c: `swashgap worker --server URL [--token T]`: one worker
 * process (see worker.h). The token may come from the environment
 * (SWASHGAP_TOKEN), which is how the daemon hands it to its local workers,
 * so that it never shows in a process list. SIGTERM and SIGINT hand the
 * running job back and end the process. --name-from-slurm (how the
 * daemon's Slurm executor starts it) names the worker after its Slurm
 * job as squeue shows it: slurm-<job id>, or slurm-<array id>_<task> in
 * an array.
 */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "args.h"
#include "client.h"
#include "commands.h"
#include "log.h"
#include "worker.h"

static volatile sig_atomic_t stop_requested;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

/* slurm-<job id> or slurm-<array id>_<task> from Slurm's environment;
 * -1 outside a Slurm job. */
static int slurm_name(char *buf, size_t size)
{
    const char *job = getenv("SLURM_JOB_ID");
    const char *array = getenv("SLURM_ARRAY_JOB_ID");
    const char *task = getenv("SLURM_ARRAY_TASK_ID");

    if (!job || !*job)
        return -1;
    if (array && *array && task && *task)
        snprintf(buf, size, "slurm-%s_%s", array, task);
    else
        snprintf(buf, size, "slurm-%s", job);
    return 0;
}

int cmd_worker(int argc, char **argv)
{
    struct worker_options o = {0};
    const char *level = "info";
    char name[64], host[48], *pos[1];
    struct sigaction sa;
    int npos, rc, from_slurm = 0;
    const struct args_opt opts[] = {
        {"server", ARGS_STR, &o.server, 0, 0,
         "the daemon's URL, e.g. http://127.0.0.1:8080"},
        {"token", ARGS_STR, &o.token, 0, 0,
         "a worker token (default: $SWASHGAP_TOKEN)"},
        {"name", ARGS_STR, &o.name, 0, 0, "this worker's name (host-pid)"},
        {"wait-s", ARGS_INT, &o.wait_s, 1, 60,
         "how long one claim waits for a job (20)"},
        {"max-jobs", ARGS_INT, &o.max_jobs, 0, 1000000,
         "end after this many jobs (0: never)"},
        {"idle-exit-s", ARGS_INT, &o.idle_exit_s, 0, 1000000,
         "end after this long without a job (0: never)"},
        {"name-from-slurm", ARGS_FLAG, &from_slurm, 0, 0,
         "name it slurm-<job id> after its Slurm job"},
        {"socket", ARGS_STR, &o.socket, 0, 0,
         "reach the daemon through this Unix socket (the URL still names "
         "it)"},
        {"log-level", ARGS_STR, &level, 0, 0, "debug, info, warn or error"},
        {NULL, ARGS_STR, NULL, 0, 0, NULL},
    };

    o.wait_s = 20;
    rc = args_parse(argc, argv, opts, "worker --server URL [OPTIONS]", pos, 0,
                    &npos);
    if (rc)
        return rc == 1 ? 0 : EXIT_USAGE;
    if (!o.server) {
        fprintf(stderr, "swashgap worker: --server is required\n");
        return EXIT_USAGE;
    }
    if (!o.token)
        o.token = getenv("SWASHGAP_TOKEN");
    if (from_slurm) {
        if (slurm_name(name, sizeof(name)) != 0) {
            fprintf(stderr, "swashgap worker: --name-from-slurm outside a "
                            "Slurm job (no SLURM_JOB_ID)\n");
            return EXIT_USAGE;
        }
        o.name = name;
    }
    if (!o.name) {
        if (gethostname(host, sizeof(host)) != 0)
            snprintf(host, sizeof(host), "worker");
        host[sizeof(host) - 1] = '\0';
        snprintf(name, sizeof(name), "%s-%ld", host, (long)getpid());
        o.name = name;
    }
    log_setup(!strcmp(level, "debug")   ? LOG_DEBUG
              : !strcmp(level, "warn")  ? LOG_WARN
              : !strcmp(level, "error") ? LOG_ERROR
                                        : LOG_INFO,
              "worker");
    memset(&sa, 0, sizeof(sa));
    sa.sa_handler = on_signal; /* no SA_RESTART: blocking calls return */
    sigemptyset(&sa.sa_mask);
    if (sigaction(SIGTERM, &sa, NULL) != 0 ||
        sigaction(SIGINT, &sa, NULL) != 0 || client_global_init() != 0) {
        fprintf(stderr, "swashgap worker: cannot set up\n");
        return 1;
    }
    signal(SIGPIPE, SIG_IGN);
    return worker_run(&o, &stop_requested);
}
