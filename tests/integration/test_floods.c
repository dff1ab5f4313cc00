/*
 * test_floods.c: the real daemon under connection floods and with
 * workers in trouble (issue 9): slow clients are cut at the header
 * deadline; a TCP listener full of idle connections leaves the local
 * workers and health checks their Unix socket; a stopped local worker is
 * replaced; a finished result whose upload the daemon cannot take yet
 * keeps its lease until it can.
 */
#include <arpa/inet.h>
#include <check.h>
#include <errno.h>
#include <netinet/in.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include "harness.h"
#include "tests/unit/suites.h"

/* Whether the server closed fd (recv sees the end, or a reset). */
static int closed_by_server(int fd)
{
    char b[256];
    ssize_t n = recv(fd, b, sizeof(b), MSG_DONTWAIT);

    return n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK);
}

#define SLOW 30

START_TEST(slow_clients_are_cut_at_the_header_deadline)
{
    struct tmpdir t;
    struct daemon d = {0};
    struct api a;
    struct reply r;
    int fds[SLOW], k, open_n = SLOW;
    double t0 = now_s(), until;
    char line[64];

    tmpdir_make(&t);
    daemon_start(&d, &t,
                 (const char *const[]){"--workers", "0", "--header-timeout-s",
                                       "2", "--timeout-s", "60", NULL});
    api_open(&a, &d, NULL);
    for (k = 0; k < SLOW; k++) {
        fds[k] = daemon_connect(&d, 2 + k % 3);
        ck_assert_int_gt(
            send(fds[k], "GET /v1/health HTTP/1.1\r\n", 25, MSG_NOSIGNAL), 0);
    }
    /* a header line every 0.3 s: each byte restarts an idle timeout, but
     * not the deadline of the headers */
    for (until = t0 + 15; open_n > 0 && now_s() < until;) {
        open_n = 0;
        for (k = 0; k < SLOW; k++) {
            if (fds[k] < 0)
                continue;
            snprintf(line, sizeof(line), "X-Slow-%d: %d\r\n", k, (int)now_s());
            if (closed_by_server(fds[k]) ||
                send(fds[k], line, strlen(line), MSG_NOSIGNAL) < 0) {
                close(fds[k]);
                fds[k] = -1;
                continue;
            }
            open_n++;
        }
        usleep(300000);
    }
    ck_assert_msg(open_n == 0, "%d slow connections still open after %.1f s",
                  open_n, now_s() - t0);
    /* and the daemon answers as before */
    api_call(&a, "GET", "/v1/health", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    reply_free(&r);
    api_close(&a);
    ck_assert_int_eq(daemon_signal(&d, SIGTERM, 20), 0);
    tmpdir_remove(&t);
}
END_TEST

#define FLOOD_PER_IP 10
#define FLOOD_IPS    4

START_TEST(a_full_tcp_listener_leaves_workers_and_health_their_socket)
{
    struct tmpdir t;
    struct daemon d = {0};
    struct api a, u;
    struct reply r;
    struct client *c;
    struct client_request q = {.method = "GET", .path = "/v1/health"};
    struct client_response resp;
    char *quick = example_case(0, 0, 0), id[64], sock[700];
    int fds[FLOOD_PER_IP * FLOOD_IPS], k, answered;

    tmpdir_make(&t);
    daemon_start(&d, &t,
                 (const char *const[]){"--workers", "1", "--max-connections",
                                       "40", "--max-per-ip", "10", NULL});
    api_open(&a, &d, NULL);
    /* fill the TCP listener: 10 idle connections from each of 4
     * addresses, each address at its limit, all at the global one */
    for (k = 0; k < FLOOD_PER_IP * FLOOD_IPS; k++)
        fds[k] = daemon_connect(&d, 2 + k / FLOOD_PER_IP);
    usleep(300000);
    c = client_create(d.url, NULL, NULL);
    q.timeout_ms = 1500;
    answered = client_do(c, &q, &resp) == 0 && resp.status == 200;
    client_response_free(&resp);
    client_destroy(c);
    ck_assert_msg(!answered, "the TCP listener still took a connection");
    /* the Unix socket next to the database answers, and the local worker
     * runs a job through it */
    snprintf(sock, sizeof(sock), "%s.sock", d.db);
    api_open(&u, &d, NULL);
    ck_assert_int_eq(client_set_unix_socket(u.c, sock), 0);
    api_call(&u, "GET", "/v1/health", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    reply_free(&r);
    submit(&u, quick, id, sizeof(id));
    ck_assert_str_eq(wait_state(&u, id, "succeeded,failed", 30), "succeeded");
    for (k = 0; k < FLOOD_PER_IP * FLOOD_IPS; k++)
        close(fds[k]);
    api_close(&u);
    api_close(&a);
    ck_assert_int_eq(daemon_signal(&d, SIGTERM, 20), 0);
    free(quick);
    tmpdir_remove(&t);
}
END_TEST

START_TEST(a_stopped_local_worker_is_replaced)
{
    struct tmpdir t;
    struct daemon d = {0};
    struct api a;
    char *quick = example_case(0, 0, 0), id[64];
    pid_t before[4], now[4];
    int n = 0;
    double until;

    tmpdir_make(&t);
    daemon_start(&d, &t, (const char *const[]){"--workers", "1", NULL});
    api_open(&a, &d, NULL);
    for (until = now_s() + 10; now_s() < until && n != 1; usleep(20000))
        n = daemon_children(&d, before, 4);
    ck_assert_int_eq(n, 1);
    ck_assert_int_eq(kill(before[0], SIGSTOP), 0);
    for (until = now_s() + 30; now_s() < until; usleep(50000)) {
        n = daemon_children(&d, now, 4);
        if (n == 1 && now[0] != before[0])
            break;
    }
    ck_assert_msg(n == 1 && now[0] != before[0],
                  "the stopped worker %ld was not replaced", (long)before[0]);
    submit(&a, quick, id, sizeof(id));
    ck_assert_str_eq(wait_state(&a, id, "succeeded,failed", 30), "succeeded");
    api_close(&a);
    ck_assert_int_eq(daemon_signal(&d, SIGTERM, 20), 0);
    free(quick);
    tmpdir_remove(&t);
}
END_TEST

START_TEST(an_upload_the_daemon_cannot_take_yet_keeps_its_lease)
{
    struct tmpdir t;
    struct daemon d = {0};
    struct api a;
    struct reply r;
    char *slow = example_case(256, 128, 0), *quick = example_case(0, 0, 0);
    char *out = NULL, token[128], id[64], port[16], path[128];
    const char *mk[] = {"token", "create", "--role", "worker",
                        "--db",  NULL,     NULL};
    const char *limited[] = {
        "--workers",    "0", "--lease-s",     "2", "--max-db-mb", "1",
        "--max-queued", "0", "--submit-rate", "0", NULL};
    pid_t w;
    int k, status;
    long s = 202;
    double until;

    tmpdir_make(&t);
    tmpdir_path(&t, "svc.db", d.db, sizeof(d.db));
    mk[5] = d.db;
    ck_assert_int_eq(swashgap_run(mk, &out), 0);
    snprintf(token, sizeof(token), "%.*s", (int)strcspn(out, "\n"), out);
    free(out);
    daemon_start(&d, &t, limited);
    api_open(&a, &d, NULL);
    submit(&a, slow, id, sizeof(id));
    /* fill the database to its limit behind the job */
    for (k = 0; k < 5000 && s == 202; k++) {
        api_call(&a, "POST", "/v1/jobs", quick, NULL, &r);
        s = r.status;
        reply_free(&r);
    }
    ck_assert_int_eq(s, 507);
    /* a remote worker runs it; its result does not fit */
    w = fork();
    ck_assert_int_ge(w, 0);
    if (w == 0) {
        char bin[4096];
        ssize_t n = readlink("/proc/self/exe", bin, sizeof(bin) - 16);

        if (n <= 0)
            _exit(127);
        bin[n] = '\0';
        memcpy(strrchr(bin, '/') + 1, "swashgap", 9);
        setenv("SWASHGAP_TOKEN", token, 1);
        freopen("/dev/null", "w", stderr);
        execl(bin, "swashgap", "worker", "--server", d.url, "--name",
              "remote-1", NULL);
        _exit(127);
    }
    ck_assert_str_eq(wait_state(&a, id, "running", 30), "running");
    /* the solve is over and its upload refused (507) ... */
    ck_assert_msg(wait_metric(&a,
                              "route=\"PUT /v1/worker/jobs/{id}/result\","
                              "status=\"507\"}",
                              120),
                  "the upload was never refused");
    /* ... and three lease times later still its attempt 1 */
    sleep(6);
    snprintf(path, sizeof(path), "/v1/jobs/%s", id);
    api_call(&a, "GET", path, NULL, NULL, &r);
    ck_assert_str_eq(jstr(r.json, "state"), "running");
    ck_assert_double_eq(jnum(r.json, "attempt"), 1);
    reply_free(&r);
    /* room again: the same daemon on the same port without the limit */
    api_close(&a);
    ck_assert_int_eq(daemon_signal(&d, SIGTERM, 20), 0);
    snprintf(port, sizeof(port), "%d", daemon_port(&d));
    daemon_start(&d, &t,
                 (const char *const[]){"--workers", "0", "--lease-s", "2",
                                       "--port", port, NULL});
    api_open(&a, &d, NULL);
    for (until = now_s() + 60; now_s() < until; usleep(100000)) {
        api_call(&a, "GET", path, NULL, NULL, &r);
        s = !strcmp(jstr(r.json, "state"), "succeeded");
        if (s)
            ck_assert_double_eq(jnum(r.json, "attempt"), 1);
        reply_free(&r);
        if (s)
            break;
    }
    ck_assert_msg(s, "the result never arrived");
    kill(w, SIGTERM);
    ck_assert_int_eq(waitpid(w, &status, 0), w);
    api_close(&a);
    ck_assert_int_eq(daemon_signal(&d, SIGTERM, 20), 0);
    free(slow);
    free(quick);
    tmpdir_remove(&t);
}
END_TEST

Suite *floods_suite(void)
{
    Suite *s = suite_create("floods");
    TCase *tc = tcase_create("daemon");

    tcase_set_timeout(tc, 180);
    tcase_add_test(tc, slow_clients_are_cut_at_the_header_deadline);
    tcase_add_test(tc,
                   a_full_tcp_listener_leaves_workers_and_health_their_socket);
    tcase_add_test(tc, a_stopped_local_worker_is_replaced);
    tcase_add_test(tc, an_upload_the_daemon_cannot_take_yet_keeps_its_lease);
    suite_add_tcase(s, tc);
    return s;
}
