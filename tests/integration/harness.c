/*
 * harness.c: the daemon under test and a checked client (see harness.h).
 */
#include <check.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "harness.h"
#include "openapi_check.h"
#include "tests/unit/testrepo.h"

double now_s(void)
{
    struct timespec ts;

    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void binary(char *buf, size_t n)
{
    ck_assert_int_eq(test_build_dir(buf, n), 0);
    strncat(buf, "/swashgap", n - strlen(buf) - 1);
    ck_assert_msg(access(buf, X_OK) == 0, "%s is not built", buf);
}

static char *slurp(const char *path)
{
    size_t len;

    return test_read_file(path, &len);
}

void daemon_dump_log(const struct daemon *d)
{
    char *log = slurp(d->log);

    fprintf(stderr, "---- %s ----\n%s\n---- end ----\n", d->log,
            log ? log : "(none)");
    free(log);
}

int daemon_connect(const struct daemon *d, int src)
{
    struct sockaddr_in me, to;
    int fd = socket(AF_INET, SOCK_STREAM, 0);

    ck_assert_int_ge(fd, 0);
    if (src > 0) {
        memset(&me, 0, sizeof(me));
        me.sin_family = AF_INET;
        me.sin_addr.s_addr = htonl(0x7f000000u | (unsigned)src);
        ck_assert_int_eq(bind(fd, (struct sockaddr *)&me, sizeof(me)), 0);
    }
    memset(&to, 0, sizeof(to));
    to.sin_family = AF_INET;
    to.sin_port = htons((uint16_t)daemon_port(d));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ck_assert_int_eq(connect(fd, (struct sockaddr *)&to, sizeof(to)), 0);
    return fd;
}

/* Daemons started and not yet reaped: a test that fails half-way (or a
 * runner without fork) must not leave them running. */
#define MAX_LIVE 16
static pid_t live[MAX_LIVE];

static void kill_leftovers(void)
{
    int k;

    for (k = 0; k < MAX_LIVE; k++)
        if (live[k] > 0 && kill(live[k], SIGKILL) == 0)
            waitpid(live[k], NULL, 0);
}

static void track(pid_t pid, int on)
{
    static int registered;
    int k;

    if (!registered && atexit(kill_leftovers) == 0)
        registered = 1;
    for (k = 0; k < MAX_LIVE; k++) {
        if (on && live[k] <= 0) {
            live[k] = pid;
            return;
        }
        if (!on && live[k] == pid) {
            live[k] = 0;
            return;
        }
    }
}

void daemon_start(struct daemon *d, const struct tmpdir *t,
                  const char *const *args)
{
    char bin[4096], ready[700];
    const char *argv[48];
    double until;
    int k = 0, fd;
    char *url;

    binary(bin, sizeof(bin));
    if (!d->db[0])
        tmpdir_path(t, "svc.db", d->db, sizeof(d->db));
    d->starts++;
    snprintf(ready, sizeof(ready), "%s/ready-%d", t->path, d->starts);
    tmpdir_path(t, "daemon.log", d->log, sizeof(d->log));
    argv[k++] = bin;
    argv[k++] = "serve";
    argv[k++] = "--port";
    argv[k++] = "0";
    argv[k++] = "--db";
    argv[k++] = d->db;
    argv[k++] = "--ready-file";
    argv[k++] = ready;
    while (args && *args && k < 46)
        argv[k++] = *args++;
    argv[k] = NULL;
    d->pid = fork();
    ck_assert_int_ge(d->pid, 0);
    if (d->pid == 0) {
        fd = open(d->log, O_WRONLY | O_CREAT | O_APPEND, 0644);
        if (fd < 0 || dup2(fd, 2) < 0 || dup2(fd, 1) < 0)
            _exit(127);
        execv(bin, (char *const *)argv);
        _exit(127);
    }
    track(d->pid, 1);
    for (until = now_s() + 15; now_s() < until;) {
        int status;

        url = slurp(ready);
        if (url)
            break;
        if (waitpid(d->pid, &status, WNOHANG) == d->pid) {
            track(d->pid, 0);
            daemon_dump_log(d);
            ck_abort_msg("the daemon ended at start-up (status %d)", status);
        }
        usleep(10000);
    }
    ck_assert_msg(url != NULL, "the daemon did not become ready");
    url[strcspn(url, "\n")] = '\0';
    snprintf(d->url, sizeof(d->url), "%s", url);
    free(url);
}

int daemon_signal(struct daemon *d, int sig, double wait_s)
{
    double until = now_s() + wait_s;
    int status;

    if (d->pid <= 0)
        return 999;
    kill(d->pid, sig);
    if (wait_s <= 0)
        return 999;
    while (now_s() < until) {
        if (waitpid(d->pid, &status, WNOHANG) == d->pid) {
            track(d->pid, 0);
            d->pid = 0;
            return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
        }
        usleep(5000);
    }
    return 999;
}

int proc_stat(pid_t pid, char *state, long *ppid)
{
    char path[64], line[512], *close = NULL;
    FILE *f;
    int rc = -1;

    snprintf(path, sizeof(path), "/proc/%ld/stat", (long)pid);
    f = fopen(path, "r");
    if (!f)
        return -1;
    /* "pid (comm) S ppid ...": comm may hold spaces and ')' */
    if (fgets(line, sizeof(line), f))
        close = strrchr(line, ')');
    if (close && sscanf(close + 2, "%c %ld", state, ppid) == 2)
        rc = 0;
    fclose(f);
    return rc;
}

int daemon_children(const struct daemon *d, pid_t *out, int cap)
{
    DIR *dir = opendir("/proc");
    struct dirent *e;
    int n = 0;

    if (!dir)
        return 0;
    for (e = readdir(dir); e && n < cap; e = readdir(dir)) {
        pid_t pid;
        long ppid;
        char state;

        if (e->d_name[0] < '0' || e->d_name[0] > '9')
            continue;
        pid = (pid_t)strtol(e->d_name, NULL, 10);
        if (proc_stat(pid, &state, &ppid) == 0 && ppid == d->pid)
            out[n++] = pid;
    }
    closedir(dir);
    return n;
}

int swashgap_run_err(const char *const *args, char **out, char **err)
{
    char bin[4096], path[] = "/tmp/swashgap-run-XXXXXX";
    char epath[] = "/tmp/swashgap-err-XXXXXX";
    const char *argv[32];
    int k = 0, status, fd = mkstemp(path), efd = mkstemp(epath);
    pid_t pid;

    binary(bin, sizeof(bin));
    ck_assert_int_ge(fd, 0);
    ck_assert_int_ge(efd, 0);
    argv[k++] = bin;
    while (args && *args && k < 30)
        argv[k++] = *args++;
    argv[k] = NULL;
    pid = fork();
    ck_assert_int_ge(pid, 0);
    if (pid == 0) {
        if (dup2(fd, 1) < 0 || dup2(efd, 2) < 0)
            _exit(127);
        execv(bin, (char *const *)argv);
        _exit(127);
    }
    ck_assert_int_eq(waitpid(pid, &status, 0), pid);
    close(fd);
    close(efd);
    if (out)
        *out = slurp(path);
    if (err)
        *err = slurp(epath);
    unlink(path);
    unlink(epath);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

int swashgap_run(const char *const *args, char **out)
{
    return swashgap_run_err(args, out, NULL);
}

int daemon_port(const struct daemon *d)
{
    const char *colon = strrchr(d->url, ':');

    return colon ? (int)strtol(colon + 1, NULL, 10) : -1;
}

long raw_request(const struct daemon *d, const void *req, size_t len, char *out,
                 size_t cap)
{
    struct timeval tv = {10, 0};
    size_t n = 0;
    ssize_t got;
    int fd = daemon_connect(d, 0);
    long status = 0;

    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    /* a server may answer (and close) before it read all of a big body */
    for (size_t off = 0; off < len;) {
        got = send(fd, (const char *)req + off, len - off, MSG_NOSIGNAL);
        if (got <= 0)
            break;
        off += (size_t)got;
    }
    while (n + 1 < cap && (got = recv(fd, out + n, cap - 1 - n, 0)) > 0)
        n += (size_t)got;
    out[n] = '\0';
    close(fd);
    if (!strncmp(out, "HTTP/1.1 ", 9))
        status = strtol(out + 9, NULL, 10);
    return status;
}

void api_open(struct api *a, const struct daemon *d, const char *token)
{
    memset(a, 0, sizeof(*a));
    snprintf(a->url, sizeof(a->url), "%s", d->url);
    a->c = client_create(d->url, token, NULL);
    a->doc = openapi_load();
    ck_assert_ptr_nonnull(a->c);
    ck_assert_msg(a->doc != NULL, "cannot read api/openapi.json");
}

void api_close(struct api *a)
{
    client_destroy(a->c);
    openapi_free(a->doc);
}

void api_call_ct(struct api *a, const char *method, const char *path,
                 const char *ct, const char *body, size_t len,
                 const char *const *headers, struct reply *r)
{
    struct client_request q = {.method = method, .path = path};
    char msg[512], p[512];
    int rc;

    memset(r, 0, sizeof(*r));
    q.body = body;
    q.len = len;
    q.content_type = ct;
    q.headers = headers;
    q.timeout_ms = 60000;
    rc = client_do(a->c, &q, &r->raw);
    ck_assert_msg(rc == 0, "%s %s: %s", method, path, r->raw.error);
    r->status = r->raw.status;
    if (!client_header(&r->raw, "Content-Type", r->content_type,
                       sizeof(r->content_type)))
        r->content_type[0] = '\0';
    snprintf(p, sizeof(p), "%s", path);
    p[strcspn(p, "?")] = '\0';
    if (!strncmp(p, "/v1/", 4) && openapi_template(a->doc, p) &&
        (r->status != 405 ||
         openapi_has(a->doc, method, openapi_template(a->doc, p)))) {
        rc = openapi_check(a->doc, method, p, r->status, r->content_type,
                           r->raw.body.data ? r->raw.body.data : "",
                           r->raw.body.len, msg, sizeof(msg));
        ck_assert_msg(rc == 0, "OpenAPI: %s; body %.300s", msg,
                      r->raw.body.data ? r->raw.body.data : "");
    } else {
        /* an undocumented path or method must answer with a problem */
        ck_assert_str_eq(r->content_type, "application/problem+json");
        rc = openapi_check_schema(a->doc, "Problem", r->raw.body.data, msg,
                                  sizeof(msg));
        ck_assert_msg(rc == 0, "OpenAPI: %s", msg);
    }
    if (strstr(r->content_type, "json"))
        r->json = cJSON_ParseWithLength(r->raw.body.data, r->raw.body.len);
}

void api_call(struct api *a, const char *method, const char *path,
              const char *body, const char *const *headers, struct reply *r)
{
    api_call_ct(a, method, path, NULL, body, body ? strlen(body) : 0, headers,
                r);
}

void reply_free(struct reply *r)
{
    cJSON_Delete(r->json);
    client_response_free(&r->raw);
    memset(r, 0, sizeof(*r));
}

const char *reply_header(const struct reply *r, const char *name, char *buf,
                         size_t size)
{
    return client_header(&r->raw, name, buf, size);
}

static const cJSON *member(const cJSON *j, const char *path)
{
    char buf[256], *p = buf, *slash;

    snprintf(buf, sizeof(buf), "%s", path);
    while (j && p) {
        slash = strchr(p, '/');
        if (slash)
            *slash = '\0';
        j = cJSON_IsArray(j) ? cJSON_GetArrayItem(j, (int)strtol(p, NULL, 10))
                             : cJSON_GetObjectItemCaseSensitive(j, p);
        p = slash ? slash + 1 : NULL;
    }
    return j;
}

const char *jstr(const cJSON *j, const char *path)
{
    const cJSON *m = member(j, path);

    return cJSON_IsString(m) ? m->valuestring : NULL;
}

double jnum(const cJSON *j, const char *path)
{
    const cJSON *m = member(j, path);

    return cJSON_IsNumber(m) ? m->valuedouble : NAN;
}

const char *wait_state(struct api *a, const char *id, const char *states,
                       double timeout_s)
{
    static char last[32];
    char path[128];
    double until = now_s() + timeout_s;
    struct reply r;

    snprintf(path, sizeof(path), "/v1/jobs/%s", id);
    do {
        const char *s;
        size_t n;

        api_call(a, "GET", path, NULL, NULL, &r);
        ck_assert_int_eq(r.status, 200);
        s = jstr(r.json, "state");
        snprintf(last, sizeof(last), "%s", s ? s : "");
        reply_free(&r);
        n = strlen(last);
        for (const char *p = states; *p;) {
            size_t m = strcspn(p, ",");

            if (m == n && !strncmp(p, last, n))
                return last;
            p += m + (p[m] == ',');
        }
        usleep(20000);
    } while (now_s() < until);
    return last;
}

void submit(struct api *a, const char *case_json, char *id, size_t size)
{
    struct reply r;
    char loc[128];

    api_call(a, "POST", "/v1/jobs", case_json, NULL, &r);
    ck_assert_msg(r.status == 202, "submit: %ld %s", r.status, r.raw.body.data);
    snprintf(id, size, "%s", jstr(r.json, "id"));
    ck_assert_ptr_nonnull(reply_header(&r, "Location", loc, sizeof(loc)));
    ck_assert_ptr_nonnull(strstr(loc, id));
    reply_free(&r);
}

char *read_example(const char *rel)
{
    char path[4096], *text;

    ck_assert_int_eq(test_repo_path(path, sizeof(path), rel), 0);
    text = slurp(path);
    ck_assert_msg(text != NULL, "cannot read %s", path);
    return text;
}

char *example_case(int ni, int nj, int fail_fast)
{
    char *text = read_example("api/examples/gap-piston.json"), *out;
    cJSON *c, *num, *grid, *g;

    c = cJSON_Parse(text);
    free(text);
    ck_assert_ptr_nonnull(c);
    num = cJSON_GetObjectItemCaseSensitive(c, "numerics");
    if (ni > 0) {
        grid = cJSON_AddObjectToObject(num, "grid");
        g = cJSON_AddArrayToObject(grid, "piston");
        cJSON_AddItemToArray(g, cJSON_CreateNumber(ni));
        cJSON_AddItemToArray(g, cJSON_CreateNumber(nj));
    }
    if (fail_fast) {
        cJSON_DeleteItemFromObjectCaseSensitive(num, "thermal");
        cJSON_AddTrueToObject(num, "thermal");
        cJSON_AddNumberToObject(num, "max_iterations", 2);
    }
    out = cJSON_PrintUnformatted(c);
    cJSON_Delete(c);
    ck_assert_ptr_nonnull(out);
    return out;
}

void fixture_up(struct harness_fixture *f, const char *const *args)
{
    memset(f, 0, sizeof(*f));
    tmpdir_make(&f->t);
    daemon_start(&f->d, &f->t, args);
    api_open(&f->a, &f->d, NULL);
}

void fixture_down(struct harness_fixture *f)
{
    int rc;

    api_close(&f->a);
    rc = daemon_signal(&f->d, SIGTERM, 20);
    if (rc != 0)
        daemon_dump_log(&f->d);
    ck_assert_msg(rc == 0, "the daemon ended with %d after SIGTERM", rc);
    tmpdir_remove(&f->t);
}

int wait_metric(struct api *a, const char *text, double timeout_s)
{
    double until = now_s() + timeout_s;
    struct reply r;
    int found;

    do {
        api_call(a, "GET", "/v1/metrics", NULL, NULL, &r);
        found = r.status == 200 && strstr(r.raw.body.data, text) != NULL;
        reply_free(&r);
        if (!found)
            usleep(50000);
    } while (!found && now_s() < until);
    return found;
}

void token_create(const struct daemon *d, const char *role, char *out,
                  size_t size)
{
    char *text = NULL;
    const char *args[] = {"token", "create", "--role", role,
                          "--db",  d->db,    NULL};

    ck_assert_int_eq(swashgap_run(args, &text), 0);
    ck_assert_ptr_nonnull(text);
    text[strcspn(text, "\n")] = '\0';
    snprintf(out, size, "%s", text);
    free(text);
}

long api_status(const struct daemon *d, const char *token, const char *method,
                const char *path, const char *body)
{
    struct api a;
    struct reply r;
    char v[64];
    long s;

    api_open(&a, d, token);
    api_call(&a, method, path, body, NULL, &r);
    s = r.status;
    if (s == 401)
        ck_assert_ptr_nonnull(
            reply_header(&r, "WWW-Authenticate", v, sizeof(v)));
    reply_free(&r);
    api_close(&a);
    return s;
}
