/*
 * harness.h: the real daemon for integration tests.
 *
 * daemon_start() fork/execs build/swashgap serve (the binary next to the
 * test runner) on 127.0.0.1 with port 0, a fresh database in the test's
 * own directory, and the URL read back from its ready file; its log goes
 * to a file in that directory, printed when a test fails. api_call() is
 * one request through server/client.c whose answer is checked against
 * api/openapi.json before the test sees it, so every response of every
 * test is checked against the document.
 */
#ifndef SWASHGAP_HARNESS_H
#define SWASHGAP_HARNESS_H

#include <stddef.h>
#include <sys/types.h>

#include <cjson/cJSON.h>

#include "server/client.h"
#include "tests/unit/tmpdir.h"

struct openapi;

struct daemon {
    pid_t pid;
    char url[128];
    char db[600];
    char log[600];
    int starts;
};

/* Starts the daemon with args (NULL-ended, after "serve"); waits until it
 * listens. Fails the test if it does not within 15 s. */
void daemon_start(struct daemon *d, const struct tmpdir *t,
                  const char *const *args);

/* Sends sig and, if wait_s > 0, waits that long for the process to end;
 * returns its exit status (or -signal), or 999 if it did not end. */
int daemon_signal(struct daemon *d, int sig, double wait_s);

/* The state letter ('R', 'S', 'Z', ...) and parent of process pid, from
 * /proc/PID/stat; 0, or -1 if there is no such process. */
int proc_stat(pid_t pid, char *state, long *ppid);

/* The pids of the daemon's children (its local workers); returns n. */
int daemon_children(const struct daemon *d, pid_t *out, int cap);

/* Runs build/swashgap with args (after argv[0]); returns its exit status
 * and its stdout (malloc'd, may be NULL). */
int swashgap_run(const char *const *args, char **out);

/* The same, with its stderr too (malloc'd, may be NULL). */
int swashgap_run_err(const char *const *args, char **out, char **err);

/* Creates a token of role in d's database (d->db must be set; the daemon
 * need not run) and writes it into out. Fails the test if it cannot. */
void token_create(const struct daemon *d, const char *role, char *out,
                  size_t size);

/* The status of one request to d with token (may be NULL) on a client of
 * its own; a 401 must carry WWW-Authenticate. */
long api_status(const struct daemon *d, const char *token, const char *method,
                const char *path, const char *body);

/* The port of d's URL. */
int daemon_port(const struct daemon *d);

/* A new TCP connection to d, from 127.0.0.src when src > 0 (the whole of
 * 127/8 is loopback, so each src is another client address), else from
 * wherever the kernel picks. Fails the test if it cannot connect. */
int daemon_connect(const struct daemon *d, int src);

/* Sends the raw bytes req[0..len) on a new connection to d and reads
 * the answer until the server closes (or 10 s pass) into out (cap bytes,
 * NUL-ended). Returns the status of its first line, 0 if there was none.
 * For what a client library would not send: broken framing. */
long raw_request(const struct daemon *d, const void *req, size_t len, char *out,
                 size_t cap);

/* Prints the daemon's log to stderr (for a failing test). */
void daemon_dump_log(const struct daemon *d);

struct api {
    struct client *c;
    struct openapi *doc;
    char url[128];
};

struct reply {
    long status;
    cJSON *json; /* the parsed body, if it was JSON */
    char content_type[96];
    struct client_response raw;
};

/* A client of d with token (may be NULL). */
void api_open(struct api *a, const struct daemon *d, const char *token);
void api_close(struct api *a);

/* One request; fails the test if no answer came or the answer is not as
 * the OpenAPI document says. body may be NULL; headers NULL-ended "K: V"
 * or NULL. ct is the request's content type (NULL: JSON). */
void api_call(struct api *a, const char *method, const char *path,
              const char *body, const char *const *headers, struct reply *r);
void api_call_ct(struct api *a, const char *method, const char *path,
                 const char *ct, const char *body, size_t len,
                 const char *const *headers, struct reply *r);
void reply_free(struct reply *r);

/* A header of the reply into buf, or NULL. */
const char *reply_header(const struct reply *r, const char *name, char *buf,
                         size_t size);

/* Member path "a/b/c" of j: string (or NULL), number (NAN if absent). */
const char *jstr(const cJSON *j, const char *path);
double jnum(const cJSON *j, const char *path);

/* Polls GET /v1/jobs/{id} until its state is one of states (comma list)
 * or timeout_s passes; returns the last state seen (static buffer). */
const char *wait_state(struct api *a, const char *id, const char *states,
                       double timeout_s);

/* Submits case_json, checks the 202, returns the job id (static per
 * call site: copy it). */
void submit(struct api *a, const char *case_json, char *id, size_t size);

/* The example case api/examples/gap-piston.json (malloc'd), optionally
 * with the piston grid set to [ni, nj] (ni 0: default) and, if
 * fail_fast, with a thermal solve limited to 2 iterations, which fails. */
char *example_case(int ni, int nj, int fail_fast);

/* A file of the source tree (e.g. "api/examples/reference-75cc.json"),
 * malloc'd; fails the test if it cannot be read. */
char *read_example(const char *rel);

/* A daemon with its own directory and a client of it. */
struct harness_fixture {
    struct tmpdir t;
    struct daemon d;
    struct api a;
};

/* Starts f's daemon with args (see daemon_start()) and opens its client;
 * fixture_down() stops it with SIGTERM (a failing stop fails the test,
 * with the log) and removes the directory. */
void fixture_up(struct harness_fixture *f, const char *const *args);
void fixture_down(struct harness_fixture *f);

/* Polls GET /v1/metrics until its text has text (a whole "name value\n"
 * line, or any part of it) or timeout_s passes; 1 if it came. For what
 * the metrics count when a request has ended, which may be after the
 * change the test waits for. */
int wait_metric(struct api *a, const char *text, double timeout_s);

/* Seconds on the monotonic clock. */
double now_s(void);

#endif
