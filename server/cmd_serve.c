/*
 * cmd_serve.c: `swashgap serve`, the daemon.
 *
 * Start-up: open and migrate the store, end the leases of the local
 * workers of an earlier daemon (they died with it), listen, start the
 * local workers, write the ready file. The main thread then supervises:
 * it waits for signals (SIGCHLD, SIGTERM, SIGINT; blocked in every
 * thread, so only it takes them) and every tick ends expired leases,
 * wakes parked connections whose wait is over, restarts dead workers and
 * checkpoints the WAL off the request path.
 *
 * Shutdown on SIGTERM or SIGINT, in this order: stop taking jobs (503)
 * and end event streams and claims; ask the local workers to hand their
 * jobs back and wait for them (the HTTP server still runs, since that is
 * how they hand back); stop accepting connections and let open requests
 * finish; stop the server; close the database (which checkpoints it).
 */
#include <errno.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "api/case.h"
#include "args.h"
#include "args_file.h"
#include "auth.h"
#include "clock.h"
#include "commands.h"
#include "digest.h"
#include "embed.h"
#include "executor.h"
#include "http.h"
#include "log.h"
#include "metrics.h"
#include "queue.h"
#include "service.h"
#include "store.h"
#include "waitlist.h"

#define TICK_MS            100
#define CHECKPOINT_EVERY_S 1.0
#define MAX_MIGRATIONS     64
#define MAX_OPTIONS        64
#define PURGE_BATCH        256

struct serve_config {
    const char *listen, *db, *auth, *ready_file, *log_level, *sync;
    int port, workers, lease_s, heartbeat_ms, max_attempts, threads;
    int max_connections, max_per_ip, timeout_s, sse_keepalive_ms;
    int grace_s, no_request_log, max_case_seconds;
    int max_queued, submit_rate, submit_burst, time_limit_s, retention_s;
    int max_db_mb, header_timeout_s, body_timeout_s, no_group_commit;
    int max_study_points;
    const char *worker_socket;
    const char *executor, *public_url, *config;
    struct executor_slurm_options slurm;
};

/* Everything the daemon holds, so that one function tears it down. */
struct daemon {
    struct service svc;
    struct http *http;
    struct executor *exec;
    const char **labels;
    char *label_text;
};

/* The options of serve: the table below, then the Slurm executor's. The
 * strings of c point into argv or into f (--config FILE). */
static int parse_config(int argc, char **argv, struct serve_config *c,
                        struct args_file *f)
{
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    char *pos[1];
    int npos, n = 0, m;
    struct args_opt all[MAX_OPTIONS];
    const struct args_opt opts[] = {
        {"listen", ARGS_STR, &c->listen, 0, 0,
         "address to listen on (127.0.0.1)"},
        {"port", ARGS_INT, &c->port, 0, 65535, "port (8080; 0: any free)"},
        {"db", ARGS_STR, &c->db, 0, 0, "database file (./swashgap.db)"},
        {"workers", ARGS_INT, &c->workers, 0, 256,
         "local worker processes (one per core)"},
        {"auth", ARGS_STR, &c->auth, 0, 0,
         "on, off, or auto: on unless listening on loopback (auto)"},
        {"lease-s", ARGS_INT, &c->lease_s, 1, 86400,
         "how long a worker's lease lasts without a heartbeat (30)"},
        {"heartbeat-ms", ARGS_INT, &c->heartbeat_ms, 50, 600000,
         "how often workers heartbeat (300)"},
        {"max-attempts", ARGS_INT, &c->max_attempts, 1, 100,
         "claims before a job whose leases ran out fails (3)"},
        {"threads", ARGS_INT, &c->threads, 0, 256,
         "HTTP threads (one per core)"},
        {"max-connections", ARGS_INT, &c->max_connections, 1, 100000,
         "open connections at most (1024)"},
        {"max-per-ip", ARGS_INT, &c->max_per_ip, 0, 100000,
         "open connections per client address (64; 0: no limit)"},
        {"timeout-s", ARGS_INT, &c->timeout_s, 1, 3600,
         "idle connections are closed after this (60)"},
        {"sse-keepalive-ms", ARGS_INT, &c->sse_keepalive_ms, 100, 600000,
         "comment on an idle event stream this often (15000)"},
        {"shutdown-grace-s", ARGS_INT, &c->grace_s, 0, 3600,
         "how long workers get to hand jobs back on shutdown (10)"},
        {"max-case-seconds", ARGS_INT, &c->max_case_seconds, 0, 1000000000,
         "refuse a case estimated to solve longer (14400; 0: no bound)"},
        {"max-queued", ARGS_INT, &c->max_queued, 0, 100000000,
         "queued jobs past which submissions get 503 (10000; 0: no limit)"},
        {"max-study-points", ARGS_INT, &c->max_study_points, 1, 1000000,
         "points a study may have (1000)"},
        {"submit-rate", ARGS_INT, &c->submit_rate, 0, 1000000,
         "submissions per second and token, past the burst: 429 (100; 0: "
         "no limit)"},
        {"submit-burst", ARGS_INT, &c->submit_burst, 1, 100000000,
         "submissions a token may make at once (1000)"},
        {"job-time-limit-s", ARGS_INT, &c->time_limit_s, 0, 100000000,
         "an attempt running longer fails with time_limit (86400; 0: none)"},
        {"retention-s", ARGS_INT, &c->retention_s, 0, 2000000000,
         "finished jobs not kept are purged this long after (2592000 = 30 "
         "days; 0: never)"},
        {"header-timeout-s", ARGS_INT, &c->header_timeout_s, 1, 3600,
         "a new connection's request headers must arrive within this, a "
         "kept-alive one's within --timeout-s of the last answer (20)"},
        {"body-timeout-s", ARGS_INT, &c->body_timeout_s, 1, 86400,
         "a request's body must arrive within this of its headers (120)"},
        {"worker-socket", ARGS_STR, &c->worker_socket, 0, 0,
         "a Unix socket for the local workers and health checks, a "
         "reserve no TCP flood can take (DB.sock; none: no socket)"},
        {"no-group-commit", ARGS_FLAG, &c->no_group_commit, 0, 0,
         "one transaction per submission (by default those that arrive "
         "together share one)"},
        {"max-db-mb", ARGS_INT, &c->max_db_mb, 0, 100000000,
         "the database's size limit: writes past it get 507 (0: the disk's)"},
        {"sync", ARGS_STR, &c->sync, 0, 0,
         "normal (survives crashes) or full (also power loss) (normal)"},
        {"ready-file", ARGS_STR, &c->ready_file, 0, 0,
         "write the server's URL here once it listens"},
        {"log-level", ARGS_STR, &c->log_level, 0, 0,
         "debug, info, warn or error (info)"},
        {"no-request-log", ARGS_FLAG, &c->no_request_log, 0, 0,
         "no log line per request (they are at debug level, and failed "
         "ones at warn, at most 10 a second)"},
        {"executor", ARGS_STR, &c->executor, 0, 0,
         "where workers run: local or slurm (local)"},
        {"public-url", ARGS_STR, &c->public_url, 0, 0,
         "the URL workers reach this daemon at (where it listens)"},
        {"config", ARGS_STR, &c->config, 0, 0,
         "read options from this file: \"name = value\" lines"},
    };

    memset(c, 0, sizeof(*c));
    memset(f, 0, sizeof(*f));
    for (n = 0; n < (int)(sizeof(opts) / sizeof(opts[0])); n++)
        all[n] = opts[n];
    m = executor_slurm_args(&c->slurm, all + n, MAX_OPTIONS - 1 - n);
    if (m < 0)
        return 2;
    n += m;
    all[n].name = NULL;
    if (args_file_load(argc, argv, "config", f) != 0)
        return 2;
    c->listen = "127.0.0.1";
    c->port = 8080;
    c->db = "./swashgap.db";
    c->workers = cores > 0 ? (int)cores : 1;
    c->auth = "auto";
    c->lease_s = 30;
    c->heartbeat_ms = 300;
    c->max_attempts = 3;
    c->max_connections = 1024;
    c->max_per_ip = 64;
    c->header_timeout_s = 20;
    c->body_timeout_s = 120;
    c->timeout_s = 60;
    c->sse_keepalive_ms = 15000;
    c->grace_s = 10;
    c->max_case_seconds = CASE_DEFAULT_MAX_SECONDS;
    c->max_queued = 10000;
    c->max_study_points = 1000;
    c->submit_rate = 100;
    c->submit_burst = 1000;
    c->time_limit_s = 86400;
    c->retention_s = 2592000;
    c->sync = "normal";
    c->log_level = "info";
    c->executor = "local";
    return args_parse(f->argc, f->argv, all, "serve [OPTIONS]", pos, 0, &npos);
}

static int parse_level(const char *s, enum log_level *l)
{
    static const char *const names[] = {"debug", "info", "warn", "error"};
    int k;

    for (k = 0; k < 4; k++) {
        if (!strcmp(s, names[k])) {
            *l = (enum log_level)k;
            return 0;
        }
    }
    return -1;
}

static int is_loopback(const char *host)
{
    return !strncmp(host, "127.", 4) || !strcmp(host, "::1") ||
           !strcmp(host, "localhost");
}

/* Whether URL (http://HOST[:PORT][/...]) names a loopback host; -1 if
 * it is not such a URL. */
static int url_is_loopback(const char *url)
{
    char host[256];
    const char *h = strstr(url, "://");
    size_t n;

    if (!h || (strncmp(url, "http://", 7) && strncmp(url, "https://", 8)))
        return -1;
    h += 3;
    if (*h == '[') {
        n = strcspn(++h, "]");
        if (h[n] != ']')
            return -1;
    } else {
        n = strcspn(h, ":/");
    }
    if (n == 0 || n >= sizeof(host))
        return -1;
    memcpy(host, h, n);
    host[n] = '\0';
    return is_loopback(host);
}

/* Writes the URL into path through a temporary file and rename, so a
 * reader never sees half of it. */
static int write_ready_file(const char *path, const char *url)
{
    char tmp[1024];
    FILE *f;
    int ok;

    snprintf(tmp, sizeof(tmp), "%s.tmp", path);
    f = fopen(tmp, "w");
    if (!f)
        return -1;
    ok = fprintf(f, "%s\n", url) > 0;
    ok &= fclose(f) == 0;
    return ok && rename(tmp, path) == 0 ? 0 : -1;
}

/* "GET /v1/jobs/{id}" for every route, for the metrics. */
static int make_labels(struct daemon *d)
{
    size_t n, k, off = 0, size;
    const struct http_route *r = http_routes(&n);

    d->labels = calloc(n, sizeof(*d->labels));
    size = n * 80;
    d->label_text = malloc(size);
    if (!d->labels || !d->label_text)
        return -1;
    for (k = 0; k < n; k++) {
        d->labels[k] = d->label_text + off;
        off += (size_t)snprintf(d->label_text + off, size - off, "%s %s",
                                r[k].method, r[k].path) +
               1;
    }
    return metrics_create((int)n, d->labels, &d->svc.metrics);
}

static int open_store(const struct serve_config *c, struct store **s)
{
    struct store_migration migs[MAX_MIGRATIONS];
    struct store_options so = {0};
    char msg[512];
    int n = embed_migrations(migs, MAX_MIGRATIONS), rc;

    if (n < 1 || n > MAX_MIGRATIONS) {
        log_msg(LOG_ERROR, "startup_failed", "bad embedded migrations");
        return -1;
    }
    so.migrations = migs;
    so.n_migrations = (size_t)n;
    so.readers = 6;
    so.sync_full = !strcmp(c->sync, "full");
    so.manual_checkpoint = 1;
    /* pages of 4 KiB, SQLite's default */
    so.max_pages = 256L * c->max_db_mb;
    so.group_commit = !c->no_group_commit;
    rc = store_open(c->db, &so, s, msg, sizeof(msg));
    if (rc != STORE_OK) {
        log_kv(LOG_ERROR, "startup_failed", "db", c->db, "error",
               store_strerror(rc), "detail", msg, NULL);
        return -1;
    }
    return 0;
}

/* The Slurm executor, its workers connecting to url with the daemon's
 * worker token; the leases of its workers of an earlier daemon end now,
 * since their token died with it. */
static struct executor *
slurm_executor(struct daemon *d, const struct serve_config *c, const char *url)
{
    struct executor_slurm_options so = c->slurm;
    char exe[4096];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 1);

    if (queue_recover(d->svc.queue, "slurm-*") != 0)
        log_msg(LOG_WARN, "recover_failed", "leases of old Slurm workers");
    exe[n > 0 ? n : 0] = '\0';
    if (!so.worker_exe)
        so.worker_exe = exe;
    so.server_url = url;
    so.token = auth_slurm_token(d->svc.auth);
    so.log_level = c->log_level;
    if (url_is_loopback(url) == 1)
        log_kv(LOG_WARN, "slurm_loopback_url", "url", url, "note",
               "only workers on this host can reach it; see --public-url",
               NULL);
    return executor_slurm_create(&so, d->svc.queue, d->svc.store,
                                 d->svc.metrics);
}

static int start(struct daemon *d, const struct serve_config *c, int auth_on,
                 char *url, size_t usz)
{
    struct queue_options qo = {
        c->lease_s * 1000, c->heartbeat_ms, c->max_attempts, c->max_queued,
        c->submit_rate,    c->submit_burst, c->time_limit_s};
    struct http_options ho = {0};
    struct executor_local_options eo = {0};
    char msg[256], wurl[128], sock[4096];
    const char *wh;
    int v6 = strchr(c->listen, ':') != NULL;

    if (open_store(c, &d->svc.store) != 0)
        return -1;
    if (auth_create(d->svc.store, auth_on, &d->svc.auth) != 0 ||
        make_labels(d) != 0 || waitlist_create(&d->svc.claims) != 0 ||
        waitlist_create(&d->svc.events) != 0 ||
        queue_create(d->svc.store, d->svc.metrics, d->svc.claims, d->svc.events,
                     &qo, &d->svc.queue) != 0) {
        log_msg(LOG_ERROR, "startup_failed", "out of memory");
        return -1;
    }
    d->svc.sse_keepalive_ms = c->sse_keepalive_ms;
    d->svc.max_study_points = c->max_study_points;
    d->svc.max_case_seconds = c->max_case_seconds;
    if (queue_recover(d->svc.queue, "local-*") != 0)
        log_msg(LOG_WARN, "recover_failed", "leases of old local workers");
    ho.host = c->listen;
    ho.port = c->port;
    ho.threads = c->threads;
    ho.max_connections = c->max_connections;
    ho.max_per_ip = c->max_per_ip;
    ho.timeout_s = c->timeout_s;
    /* headers only (bodies go to our own buffer); libmicrohttpd clears
     * the whole pool for every request, so bigger is slower */
    ho.conn_memory = 16 * 1024;
    ho.log_requests = !c->no_request_log;
    ho.header_timeout_s = c->header_timeout_s;
    ho.body_timeout_s = c->body_timeout_s;
    if (!c->worker_socket)
        snprintf(sock, sizeof(sock), "%s.sock", c->db);
    else
        snprintf(sock, sizeof(sock), "%s",
                 strcmp(c->worker_socket, "none") ? c->worker_socket : "");
    ho.unix_path = sock[0] ? sock : NULL;
    if (http_start(&d->svc, &ho, &d->http, msg, sizeof(msg)) != 0) {
        log_kv(LOG_ERROR, "startup_failed", "error", msg, NULL);
        return -1;
    }
    snprintf(url, usz, v6 ? "http://[%s]:%d" : "http://%s:%d", c->listen,
             http_port(d->http));
    /* workers reach a wildcard address through loopback */
    wh = !strcmp(c->listen, "0.0.0.0") ? "127.0.0.1"
         : !strcmp(c->listen, "::")    ? "::1"
                                       : c->listen;
    snprintf(wurl, sizeof(wurl), v6 ? "http://[%s]:%d" : "http://%s:%d", wh,
             http_port(d->http));
    eo.workers = c->workers;
    eo.exe = "/proc/self/exe";
    eo.server_url = wurl;
    eo.token = auth_local_token(d->svc.auth);
    eo.log_level = c->log_level;
    eo.socket = http_unix_path(d->http);
    if (!strcmp(c->executor, "slurm"))
        d->exec = slurm_executor(d, c, c->public_url ? c->public_url : wurl);
    else
        d->exec = executor_local_create(&eo, d->svc.queue, d->svc.metrics);
    if (!d->exec || d->exec->ops->start(d->exec) != 0) {
        log_msg(LOG_ERROR, "startup_failed", "cannot start the workers");
        return -1;
    }
    return 0;
}

/* Waits for a signal or the next tick; returns the signal or 0. */
static int wait_signal(const sigset_t *set, int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    siginfo_t info;
    int sig = sigtimedwait(set, &info, &ts);

    return sig > 0 ? sig : 0;
}

/* The retention: purges finished jobs older than retention_s that are
 * not kept, in batches, then truncates the WAL the deletes grew. */
static void purge(struct daemon *d, int retention_s)
{
    int64_t before = clock_now_ms() - 1000LL * retention_s;
    int n = 0, total = 0, rc;
    char count[24];

    do {
        rc = store_job_purge(d->svc.store, before, PURGE_BATCH, &n);
        total += n;
    } while (rc == STORE_OK && n == PURGE_BATCH);
    if (rc != STORE_OK)
        log_kv(LOG_WARN, "purge_failed", "error", store_strerror(rc), NULL);
    if (total == 0)
        return;
    snprintf(count, sizeof(count), "%d", total);
    log_kv(LOG_INFO, "jobs_purged", "count", count, NULL);
    if (store_checkpoint_truncate(d->svc.store) != STORE_OK)
        log_msg(LOG_WARN, "checkpoint_failed", "after the purge");
}

static void supervise(struct daemon *d, const struct serve_config *c,
                      const sigset_t *set)
{
    double next_checkpoint = clock_mono_s() + CHECKPOINT_EVERY_S;
    /* a purge every half retention time, at least every minute */
    double purge_every = c->retention_s / 2.0 < 1    ? 1
                         : c->retention_s / 2.0 > 60 ? 60
                                                     : c->retention_s / 2.0;
    double next_purge = clock_mono_s();
    int sig, cut;

    for (;;) {
        sig = wait_signal(set, TICK_MS);
        if (sig == SIGTERM || sig == SIGINT) {
            log_kv(LOG_INFO, "shutdown", "signal",
                   sig == SIGTERM ? "SIGTERM" : "SIGINT", NULL);
            return;
        }
        d->exec->ops->poll(d->exec);
        queue_tick(d->svc.queue);
        cut = http_sweep(d->http);
        if (cut > 0) {
            char n[16];

            snprintf(n, sizeof(n), "%d", cut);
            log_kv(LOG_INFO, "connections_cut", "count", n, "why",
                   "request not received in time", NULL);
        }
        if (clock_mono_s() >= next_checkpoint) {
            if (store_checkpoint(d->svc.store) != STORE_OK)
                log_msg(LOG_WARN, "checkpoint_failed", "WAL checkpoint");
            next_checkpoint = clock_mono_s() + CHECKPOINT_EVERY_S;
        }
        if (c->retention_s > 0 && clock_mono_s() >= next_purge) {
            purge(d, c->retention_s);
            next_purge = clock_mono_s() + purge_every;
        }
    }
}

static void drain(struct daemon *d, const struct serve_config *c)
{
    double until;
    struct timespec pause = {0, 20 * 1000000L};

    if (!d->svc.queue)
        return; /* start-up failed before anything ran */
    atomic_store(&d->svc.draining, 1);
    waitlist_wake_all(d->svc.claims);
    waitlist_wake_all(d->svc.events);
    if (d->exec)
        d->exec->ops->stop(d->exec, c->grace_s);
    /* a claim answered as a worker stopped: its job never ran */
    queue_hand_back(d->svc.queue, "local-*");
    if (!d->http)
        return;
    http_quiesce(d->http);
    until = clock_mono_s() + 5.0;
    while (http_connections(d->http) > 0 && clock_mono_s() < until) {
        waitlist_wake_all(d->svc.claims);
        waitlist_wake_all(d->svc.events);
        nanosleep(&pause, NULL);
    }
    waitlist_wake_all(d->svc.claims);
    waitlist_wake_all(d->svc.events);
}

static void teardown(struct daemon *d)
{
    http_stop(d->http);
    if (d->exec)
        d->exec->ops->destroy(d->exec);
    queue_destroy(d->svc.queue);
    waitlist_destroy(d->svc.claims);
    waitlist_destroy(d->svc.events);
    metrics_destroy(d->svc.metrics);
    auth_destroy(d->svc.auth);
    store_close(d->svc.store);
    free(d->labels);
    free(d->label_text);
}

/* Checks what the option table cannot: the executor and the workers'
 * URL. 0, or 2 after printing the error. */
static int check_config(const struct serve_config *c)
{
    if (strcmp(c->executor, "local") && strcmp(c->executor, "slurm")) {
        fprintf(stderr, "swashgap serve: --executor is local or slurm\n");
        return 2;
    }
    if (c->public_url && url_is_loopback(c->public_url) < 0) {
        fprintf(stderr,
                "swashgap serve: --public-url wants http://HOST[:PORT]\n");
        return 2;
    }
    return 0;
}

/* The daemon, from its checked options. */
static int serve(const struct serve_config *cp)
{
    struct serve_config c = *cp;
    struct daemon d;
    enum log_level level;
    sigset_t set;
    char url[160];
    int rc, auth_on, public_lo;

    if (parse_level(c.log_level, &level) != 0 ||
        (strcmp(c.sync, "normal") && strcmp(c.sync, "full")) ||
        (strcmp(c.auth, "on") && strcmp(c.auth, "off") &&
         strcmp(c.auth, "auto"))) {
        fprintf(stderr, "swashgap serve: bad --log-level, --sync or --auth\n");
        return EXIT_USAGE;
    }
    /* workers told to come through a non-loopback address come from the
     * network, as do clients of a non-loopback listener */
    public_lo = !c.public_url || url_is_loopback(c.public_url) == 1;
    auth_on = !strcmp(c.auth, "on") || (!strcmp(c.auth, "auto") &&
                                        (!is_loopback(c.listen) || !public_lo));
    if (!auth_on && (!is_loopback(c.listen) || !public_lo)) {
        fprintf(stderr,
                "swashgap serve: a non-loopback address (%s) needs "
                "--auth on\n",
                !is_loopback(c.listen) ? c.listen : c.public_url);
        return EXIT_USAGE;
    }
    log_setup(level, "serve");
    if (digest_init() != 0) {
        log_msg(LOG_ERROR, "startup_failed", "libsodium cannot start");
        return 1;
    }
    /* before any thread exists, so that every thread inherits the mask */
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGCHLD);
    signal(SIGPIPE, SIG_IGN);
    if (pthread_sigmask(SIG_BLOCK, &set, NULL) != 0)
        return 1;
    memset(&d, 0, sizeof(d));
    rc = start(&d, &c, auth_on, url, sizeof(url));
    if (rc == 0 && c.ready_file && write_ready_file(c.ready_file, url) != 0) {
        log_kv(LOG_ERROR, "startup_failed", "ready_file", c.ready_file, "error",
               strerror(errno), NULL);
        rc = -1;
    }
    if (rc == 0) {
        log_kv(LOG_INFO, "listening", "url", url, "db", c.db, "auth",
               auth_on ? "on" : "off", NULL);
        supervise(&d, &c, &set);
    }
    drain(&d, &c);
    teardown(&d);
    log_kv(LOG_INFO, "stopped", NULL);
    return rc == 0 ? 0 : 1;
}

int cmd_serve(int argc, char **argv)
{
    struct serve_config c;
    struct args_file f;
    int rc = parse_config(argc, argv, &c, &f);

    if (rc == 0)
        rc = check_config(&c);
    if (rc == 0)
        rc = serve(&c);
    else
        rc = rc == 1 ? 0 : EXIT_USAGE;
    args_file_free(&f);
    return rc;
}
