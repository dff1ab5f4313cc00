/*
 * bare_httpd.c: the baseline of the service benchmark: a libmicrohttpd
 * handler that reads one SQLite row per request and answers with it, and
 * nothing else (no routing, auth, JSON encoder, metrics or log). Its
 * requests per second under the same wrk run are what `make bench`
 * compares the service's status reads with.
 *
 * This program includes sqlite3.h although only server/store*.c may in
 * the service: a baseline that went through the store would not be bare.
 * It prints "port N" on stdout once it listens (PORT 0: any free port).
 * Modes: an epoll thread pool (one thread per core, or THREADS), the same
 * with MHD_USE_TURBO (the service's configuration), a thread per
 * connection.
 *   build/bare_httpd PORT DB pool|pool-turbo|per-connection [THREADS]
 */
#include <microhttpd.h>
#include <pthread.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define MAX_CONNS 128 /* at least the connections of a benchmark */

/* One connection per thread that asks, handed out under a mutex. */
struct pool {
    pthread_mutex_t mu;
    sqlite3 *db[MAX_CONNS];
    sqlite3_stmt *st[MAX_CONNS];
    int used[MAX_CONNS];
};

static struct pool pool = {PTHREAD_MUTEX_INITIALIZER, {0}, {0}, {0}};

static int take(void)
{
    int k;

    pthread_mutex_lock(&pool.mu);
    for (k = 0; k < MAX_CONNS && pool.used[k]; k++)
        ;
    if (k < MAX_CONNS)
        pool.used[k] = 1;
    pthread_mutex_unlock(&pool.mu);
    return k;
}

static void give(int k)
{
    pthread_mutex_lock(&pool.mu);
    pool.used[k] = 0;
    pthread_mutex_unlock(&pool.mu);
}

static enum MHD_Result answer(void *cls, struct MHD_Connection *c,
                              const char *url, const char *method,
                              const char *version, const char *upload,
                              size_t *upload_size, void **con_cls)
{
    char body[512];
    int k, n = 0;
    struct MHD_Response *r;
    enum MHD_Result rc;

    static int seen;

    (void)cls;
    (void)url;
    (void)method;
    (void)version;
    (void)upload;
    /* answer once the request is complete (the second call), as the
     * service does: an answer to the first call closes the connection */
    if (!*con_cls) {
        *con_cls = &seen;
        return MHD_YES;
    }
    if (*upload_size) {
        *upload_size = 0;
        return MHD_YES;
    }
    k = take();
    if (k == MAX_CONNS)
        return MHD_NO;
    if (sqlite3_bind_int(pool.st[k], 1, 1) == SQLITE_OK &&
        sqlite3_step(pool.st[k]) == SQLITE_ROW)
        n = snprintf(body, sizeof(body), "%s",
                     (const char *)sqlite3_column_text(pool.st[k], 0));
    sqlite3_reset(pool.st[k]);
    give(k);
    r = MHD_create_response_from_buffer((size_t)n, body, MHD_RESPMEM_MUST_COPY);
    if (!r)
        return MHD_NO;
    MHD_add_response_header(r, "Content-Type", "application/json");
    rc = MHD_queue_response(c, 200, r);
    MHD_destroy_response(r);
    return rc;
}

static int setup(const char *path)
{
    sqlite3 *db;
    int k;

    if (sqlite3_open(path, &db) != SQLITE_OK ||
        sqlite3_exec(db,
                     "PRAGMA journal_mode=WAL; CREATE TABLE IF NOT EXISTS t "
                     "(id INTEGER PRIMARY KEY, doc TEXT); INSERT OR REPLACE "
                     "INTO t VALUES (1, '{\"id\":\"j_bare\",\"state\":"
                     "\"succeeded\",\"version\":4}')",
                     NULL, NULL, NULL) != SQLITE_OK)
        return -1;
    sqlite3_close(db);
    for (k = 0; k < MAX_CONNS; k++)
        if (sqlite3_open_v2(path, &pool.db[k],
                            SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX,
                            NULL) != SQLITE_OK ||
            sqlite3_prepare_v2(pool.db[k], "SELECT doc FROM t WHERE id = ?1",
                               -1, &pool.st[k], NULL) != SQLITE_OK)
            return -1;
    return 0;
}

int main(int argc, char **argv)
{
    struct MHD_Daemon *d;
    unsigned flags;
    sigset_t set;
    int sig, per_conn, turbo;
    long threads;

    if (argc < 4) {
        fprintf(stderr, "usage: bare_httpd PORT DB "
                        "pool|pool-turbo|per-connection [THREADS]\n");
        return 2;
    }
    per_conn = !strcmp(argv[3], "per-connection");
    turbo = !strcmp(argv[3], "pool-turbo");
    threads =
        argc > 4 ? strtol(argv[4], NULL, 10) : sysconf(_SC_NPROCESSORS_ONLN);
    if (setup(argv[2]) != 0) {
        fprintf(stderr, "bare_httpd: cannot set up %s\n", argv[2]);
        return 1;
    }
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    pthread_sigmask(SIG_BLOCK, &set, NULL);
    flags =
        per_conn
            ? MHD_USE_THREAD_PER_CONNECTION | MHD_USE_INTERNAL_POLLING_THREAD
            : MHD_USE_EPOLL_INTERNAL_THREAD | (turbo ? MHD_USE_TURBO : 0);
    d = per_conn
            ? MHD_start_daemon(flags, (uint16_t)strtol(argv[1], NULL, 10), NULL,
                               NULL, answer, NULL, MHD_OPTION_CONNECTION_LIMIT,
                               1024u, MHD_OPTION_END)
            : MHD_start_daemon(flags, (uint16_t)strtol(argv[1], NULL, 10), NULL,
                               NULL, answer, NULL, MHD_OPTION_THREAD_POOL_SIZE,
                               (unsigned)(threads > 0 ? threads : 1),
                               MHD_OPTION_CONNECTION_LIMIT, 1024u,
                               MHD_OPTION_END);
    if (!d) {
        fprintf(stderr, "bare_httpd: cannot listen\n");
        return 1;
    }
    printf("port %u\n",
           (unsigned)MHD_get_daemon_info(d, MHD_DAEMON_INFO_BIND_PORT)->port);
    fflush(stdout);
    sigwait(&set, &sig);
    MHD_stop_daemon(d);
    return 0;
}
