/*
 * test_slurm.c: the Slurm executor against a real one-node Slurm
 * (munged, slurmctld, slurmd from Debian's packages, started in a scratch
 * folder by tools/slurm_cluster.sh, no systemd): jobs run on Slurm
 * workers named after their Slurm jobs, a worker cancelled with scancel
 * mid-job has its job run again and succeed once, a stopped daemon
 * leaves no Slurm job behind, an idle one holds none after its workers'
 * idle time, a block gap whose faces are an uploaded influence matrix
 * runs on a Slurm worker as `swashgap solve --block-matrix` runs it
 * here, and a cycle naming both a block and a slipper matrix runs there
 * as `swashgap solve --block-matrix --slipper-matrix` runs it here. The
 * worker token is in no command line and no squeue or scontrol output.
 *
 * The cluster is started once for the "cluster" test case (an unchecked
 * fixture, in the runner's process) while the runner holds the lock
 * /tmp/swashgap-slurm.lock, since Slurm's ports are fixed and another
 * test run on this host may want them. Where Slurm cannot run (not
 * installed, not root, a Slurm of the host's own on the ports) every
 * test of the case says so and passes; a cluster that should start and
 * does not fails them.
 *
 * The "options" case needs no Slurm: worker --idle-exit-s, serve
 * --config, --public-url and the names reserved for Slurm workers.
 */
#include <check.h>
#include <errno.h>
#include <fcntl.h>
#include <regex.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <unistd.h>

#include "block_matrix.h"
#include "harness.h"
#include "server/digest.h"
#include "slipper_matrix.h"
#include "server/subproc.h"
#include "tests/unit/suites.h"
#include "tests/unit/testcase.h"
#include "tests/unit/testrepo.h"

#define LOCK_PATH   "/tmp/swashgap-slurm.lock"
#define LOCK_WAIT_S 900.0
#define SLOW_NI     256
#define SLOW_NJ     128
#define BLOCK_NI    48 /* the block grid of test_matrices.c */
#define BLOCK_NJ    18

/* ---- the cluster (runner's process) ---------------------------------- */

static struct {
    int ready;      /* 1 up, 0 cannot run here (skip), -1 failed */
    char why[1024]; /* what stopped it */
    char dir[256];  /* its scratch folder */
    char conf[300]; /* SLURM_CONF */
    int lock_fd;
} cluster = {.lock_fd = -1};

/* Runs argv (argv[0] from PATH) to its end; returns its status and, if
 * out is not NULL, its stdout and stderr (static, one call's worth). */
static int command(const char *const *argv, double timeout_s, const char **out,
                   const char **err)
{
    static char o[64 * 1024], e[16 * 1024];
    struct subproc_options so = {0};
    struct subproc *p;
    int st;

    so.argv = argv;
    so.timeout_s = timeout_s;
    so.out_cap = sizeof(o) - 1;
    if (subproc_start(&so, &p) != 0) {
        snprintf(e, sizeof(e), "%s: %s", argv[0], strerror(errno));
        o[0] = '\0';
        st = -999;
    } else {
        st = subproc_wait(p);
        snprintf(o, sizeof(o), "%s", subproc_stdout(p));
        snprintf(e, sizeof(e), "%s", subproc_stderr(p));
        subproc_destroy(p);
    }
    if (out)
        *out = o;
    if (err)
        *err = e;
    return st;
}

static int cluster_script(const char *verb, const char **err)
{
    char script[4096];
    const char *argv[] = {"sh", script, verb, cluster.dir, NULL};

    if (test_repo_path(script, sizeof(script), "tools/slurm_cluster.sh"))
        return -1;
    return command(argv, 120, NULL, err);
}

static int take_lock(void)
{
    double until = now_s() + LOCK_WAIT_S;
    int said = 0;

    cluster.lock_fd = open(LOCK_PATH, O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (cluster.lock_fd < 0)
        return -1;
    while (flock(cluster.lock_fd, LOCK_EX | LOCK_NB) != 0) {
        if (errno != EWOULDBLOCK || now_s() > until)
            return -1;
        if (!said++)
            fprintf(stderr,
                    "slurm: waiting for %s (another test run "
                    "uses the cluster)\n",
                    LOCK_PATH);
        usleep(200000);
    }
    return 0;
}

static void cluster_up(void)
{
    const char *err = "";
    char tmpl[] = "/tmp/swashgap-slurm-XXXXXX";
    int st;

    if (take_lock() != 0) {
        cluster.ready = -1;
        snprintf(cluster.why, sizeof(cluster.why), "cannot lock %s: %s",
                 LOCK_PATH, strerror(errno));
        return;
    }
    if (!mkdtemp(tmpl)) {
        cluster.ready = -1;
        snprintf(cluster.why, sizeof(cluster.why), "mkdtemp: %s",
                 strerror(errno));
        return;
    }
    snprintf(cluster.dir, sizeof(cluster.dir), "%s", tmpl);
    snprintf(cluster.conf, sizeof(cluster.conf), "%s/slurm.conf", tmpl);
    st = cluster_script("start", &err);
    cluster.ready = st == 0 ? 1 : st == 3 ? 0 : -1;
    snprintf(cluster.why, sizeof(cluster.why), "%s", err);
    if (cluster.ready == 1)
        setenv("SLURM_CONF", cluster.conf, 1);
}

static void cluster_down(void)
{
    const char *err;
    const char *rm[] = {"rm", "-rf", cluster.dir, NULL};

    if (cluster.dir[0]) {
        if (cluster_script("stop", &err) != 0)
            fprintf(stderr, "slurm: stopping the cluster: %s\n", err);
        command(rm, 30, NULL, NULL);
    }
    unsetenv("SLURM_CONF");
    if (cluster.lock_fd >= 0)
        close(cluster.lock_fd); /* releases the lock */
    cluster.lock_fd = -1;
    cluster.dir[0] = '\0';
}

/* 1 if the test may go on; 0 (after saying why) if Slurm cannot run
 * here; fails the test if the cluster should have started. */
static int cluster_ready(void)
{
    if (cluster.ready == 0)
        fprintf(stderr, "SKIP slurm test: Slurm cannot run here: %s",
                cluster.why);
    ck_assert_msg(cluster.ready >= 0, "the Slurm cluster did not start: %s",
                  cluster.why);
    return cluster.ready == 1;
}

/* ---- helpers ----------------------------------------------------------- */

/* The ids of the Slurm jobs in the states (squeue's -t list) that exist
 * now, one a line. */
static const char *squeue_ids(const char *states)
{
    const char *out, *err;
    char opt[64];
    const char *argv[] = {"squeue", "--noheader",  "--array",
                          opt,      "--format=%i", NULL};
    int st;

    snprintf(opt, sizeof(opt), "--states=%s", states);
    st = command(argv, 30, &out, &err);
    ck_assert_msg(st == 0, "squeue: %d %s", st, err);
    return out;
}

/* The jobs that hold or wait for an allocation. */
static const char *active_jobs(void)
{
    return squeue_ids("PENDING,RUNNING,COMPLETING,SUSPENDED,CONFIGURING");
}

/* The state squeue shows for Slurm job id ("123_4"), into buf. */
static const char *slurm_state(const char *id, char *buf, size_t size)
{
    const char *out, *err, *p;
    const char *argv[] = {"squeue",       "--noheader",     "--array",
                          "--states=all", "--format=%i %T", NULL};
    size_t n = strlen(id);

    ck_assert_int_eq(command(argv, 30, &out, &err), 0);
    buf[0] = '\0';
    for (p = out; *p; p += strcspn(p, "\n") + (p[strcspn(p, "\n")] != 0)) {
        if (!strncmp(p, id, n) && p[n] == ' ') {
            snprintf(buf, size, "%.*s", (int)strcspn(p + n + 1, "\n"),
                     p + n + 1);
            break;
        }
    }
    return buf;
}

static void assert_slurm_name(const char *worker)
{
    regex_t re;
    int rc;

    ck_assert_int_eq(
        regcomp(&re, "^slurm-[0-9]+(_[0-9]+)?$", REG_EXTENDED | REG_NOSUB), 0);
    rc = regexec(&re, worker ? worker : "", 0, NULL, 0);
    regfree(&re);
    ck_assert_msg(rc == 0, "worker '%s' is not named after a Slurm job",
                  worker ? worker : "(null)");
}

/* The short cycle: the reference pump of api/examples/reference-75cc.json
 * on coarse grids, isothermal, 6 degree steps, 2 revolutions (at most 4)
 * settled to 50 %: under a second here, and a real result. */
static char *short_cycle(void)
{
    char *ref = read_example("api/examples/reference-75cc.json");
    char *c = test_case_edit(
        ref, "/name", "\"short cycle\"", "/numerics/thermal", "false",
        "/numerics/grid",
        "{\"piston\": [16, 8], \"slipper\": [16, 8], \"block\": [24, 9]}",
        "/numerics/step_deg", "6", "/numerics/revolutions", "2",
        "/numerics/max_revolutions", "4", "/numerics/periodic_tolerance", "0.5",
        "/numerics/fields_every_deg", "60", NULL);

    free(ref);
    return c;
}

/* A metric's value in the exposition, or -1 if it is not there. */
static double metric(struct api *a, const char *name)
{
    struct reply r;
    const char *p;
    double v = -1;
    size_t n = strlen(name);

    api_call(a, "GET", "/v1/metrics", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    for (p = r.raw.body.data; p && *p; p = strchr(p, '\n'), p = p ? p + 1 : p)
        if (!strncmp(p, name, n) && p[n] == ' ')
            v = strtod(p + n + 1, NULL);
    reply_free(&r);
    return v;
}

/* How often text occurs in the daemon's log. */
static int log_count(const struct daemon *d, const char *text)
{
    size_t len;
    char *log = test_read_file(d->log, &len);
    const char *p;
    int n = 0;

    ck_assert_ptr_nonnull(log);
    for (p = strstr(log, text); p; p = strstr(p + 1, text))
        n++;
    free(log);
    return n;
}

/* Prints the daemon's log and the workers' (slurm-*.out in t). */
static void dump_all(const struct daemon *d, const struct tmpdir *t)
{
    const char *argv[] = {"sh", "-c", "tail -n 20 \"$0\"/slurm-*.out", t->path,
                          NULL};
    const char *out, *err;

    daemon_dump_log(d);
    command(argv, 10, &out, &err);
    fprintf(stderr, "---- workers ----\n%s%s\n", out, err);
}

struct fixture {
    struct tmpdir t;
    struct daemon d;
    struct api a;
};

static void up(struct fixture *f, const char *max_workers, const char *idle_s)
{
    memset(f, 0, sizeof(*f));
    tmpdir_make(&f->t);
    daemon_start(&f->d, &f->t,
                 (const char *const[]){
                     "--executor", "slurm", "--slurm-max-workers", max_workers,
                     "--slurm-idle-exit-s", idle_s, "--slurm-chdir", f->t.path,
                     "--slurm-cpus", "1", "--slurm-mem", "256M", "--slurm-time",
                     "10", "--slurm-poll-ms", "250", "--no-request-log", NULL});
    api_open(&f->a, &f->d, NULL);
}

static void down(struct fixture *f)
{
    int rc;

    api_close(&f->a);
    rc = daemon_signal(&f->d, SIGTERM, 60);
    if (rc != 0)
        dump_all(&f->d, &f->t);
    ck_assert_msg(rc == 0, "the daemon ended with %d after SIGTERM", rc);
    tmpdir_remove(&f->t);
}

static cJSON *get_job(struct api *a, const char *id, struct reply *r)
{
    char path[128];

    snprintf(path, sizeof(path), "/v1/jobs/%s", id);
    api_call(a, "GET", path, NULL, NULL, r);
    ck_assert_int_eq(r->status, 200);
    return r->json;
}

/* Whether any process's command line holds text. */
static int in_a_command_line(const char *text)
{
    const char *argv[] = {"sh", "-c",
                          "cat /proc/[0-9]*/cmdline 2>/dev/null | tr '\\0' "
                          "' '",
                          NULL};
    const char *out, *err;

    ck_assert_int_eq(command(argv, 30, &out, &err), 0);
    return strstr(out, text) != NULL;
}

/* ---- the cluster tests --------------------------------------------------- */

START_TEST(jobs_run_on_slurm_workers)
{
    struct fixture f;
    struct reply r;
    char *gap = example_case(0, 0, 0), *cycle = short_cycle();
    char ids[22][64], state[64];
    const char *out, *err, *w;
    const char *scontrol[] = {"scontrol", "show", "job", NULL};
    const char *squeue_all[] = {"squeue", "--noheader", "--states=all",
                                "--format=%all", NULL};
    int k, ok;

    if (!cluster_ready())
        return;
    up(&f, "2", "5");
    for (k = 0; k < 22; k++)
        submit(&f.a, k < 20 ? gap : cycle, ids[k], sizeof(ids[k]));
    for (k = 0, ok = 1; k < 22 && ok; k++)
        ok = !strcmp(wait_state(&f.a, ids[k], "succeeded,failed", 120),
                     "succeeded");
    if (!ok)
        dump_all(&f.d, &f.t);
    ck_assert_msg(ok, "job %d did not succeed", k - 1);
    for (k = 0; k < 22; k++) {
        get_job(&f.a, ids[k], &r);
        w = jstr(r.json, "worker");
        assert_slurm_name(w);
        /* a real Slurm job of that id ran it */
        ck_assert_msg(slurm_state(w + 6, state, sizeof(state))[0],
                      "squeue does not know %s", w);
        ck_assert_int_ge(log_count(&f.d, w), 2); /* submitted, claimed */
        reply_free(&r);
    }
    ck_assert_double_ge(metric(&f.a, "swashgap_slurm_workers_submitted_total"),
                        1);
    ck_assert_double_le(metric(&f.a, "swashgap_slurm_workers_submitted_total"),
                        22);
    /* the token: in no command line, in nothing Slurm shows of a job */
    ck_assert(!in_a_command_line("swg_slurm"));
    ck_assert_int_eq(command(scontrol, 30, &out, &err), 0);
    ck_assert_ptr_null(strstr(out, "swg_"));
    ck_assert_int_eq(command(squeue_all, 30, &out, &err), 0);
    ck_assert_ptr_null(strstr(out, "swg_"));
    free(gap);
    free(cycle);
    down(&f);
}
END_TEST

START_TEST(scancelled_worker_job_runs_again_and_succeeds_once)
{
    struct fixture f;
    struct reply r;
    char *slow = example_case(SLOW_NI, SLOW_NJ, 0), id[64], worker[64];
    char claimed[128], finished[160];
    const char *cancel[] = {"scancel", worker + 6, NULL};
    const char *err;

    if (!cluster_ready())
        return;
    up(&f, "2", "30");
    submit(&f.a, slow, id, sizeof(id));
    ck_assert_str_eq(wait_state(&f.a, id, "running", 60), "running");
    get_job(&f.a, id, &r);
    snprintf(worker, sizeof(worker), "%s", jstr(r.json, "worker"));
    reply_free(&r);
    assert_slurm_name(worker);
    usleep(300000); /* mid-job */
    ck_assert_msg(command(cancel, 30, NULL, &err) == 0, "scancel: %s", err);
    if (strcmp(wait_state(&f.a, id, "succeeded,failed", 120), "succeeded"))
        dump_all(&f.d, &f.t);
    get_job(&f.a, id, &r);
    ck_assert_str_eq(jstr(r.json, "state"), "succeeded");
    assert_slurm_name(jstr(r.json, "worker"));
    ck_assert_str_ne(jstr(r.json, "worker"), worker); /* another one ran it */
    reply_free(&r);
    /* claimed twice, succeeded once */
    snprintf(claimed, sizeof(claimed), "event=job_claimed job=%s ", id);
    snprintf(finished, sizeof(finished),
             "event=job_finished job=%s state=succeeded", id);
    ck_assert_int_eq(log_count(&f.d, claimed), 2);
    ck_assert_int_eq(log_count(&f.d, finished), 1);
    /* the daemon saw its worker's Slurm job end as cancelled */
    for (double until = now_s() + 10; now_s() < until;)
        if (metric(&f.a, "swashgap_slurm_workers_ended_total{cause="
                         "\"cancelled\"}") >= 1)
            break;
        else
            usleep(100000);
    ck_assert_double_ge(metric(&f.a, "swashgap_slurm_workers_ended_total{"
                                     "cause=\"cancelled\"}"),
                        1);
    free(slow);
    down(&f);
}
END_TEST

START_TEST(stopped_daemon_leaves_no_slurm_job)
{
    struct fixture f;
    struct reply r;
    char *slow = example_case(SLOW_NI, SLOW_NJ, 0), ids[3][64];
    const char *left;
    double until;
    int k, rc;

    if (!cluster_ready())
        return;
    /* three workers on two CPUs: two run, one waits */
    up(&f, "3", "30");
    for (k = 0; k < 3; k++)
        submit(&f.a, slow, ids[k], sizeof(ids[k]));
    ck_assert_str_eq(wait_state(&f.a, ids[0], "running", 60), "running");
    for (until = now_s() + 20; now_s() < until;)
        if (metric(&f.a, "swashgap_slurm_workers_submitted_total") >= 3)
            break;
        else
            usleep(100000);
    ck_assert_double_eq(metric(&f.a, "swashgap_slurm_workers_submitted_total"),
                        3);
    ck_assert_str_ne(active_jobs(), "");
    api_close(&f.a);
    rc = daemon_signal(&f.d, SIGTERM, 60);
    if (rc != 0)
        dump_all(&f.d, &f.t);
    ck_assert_int_eq(rc, 0);
    left = active_jobs();
    ck_assert_msg(!*left, "Slurm jobs left behind: %s", left);
    /* nothing lost: every job is queued again, no attempt counted */
    daemon_start(
        &f.d, &f.t,
        (const char *const[]){"--workers", "0", "--no-request-log", NULL});
    api_open(&f.a, &f.d, NULL);
    for (k = 0; k < 3; k++) {
        get_job(&f.a, ids[k], &r);
        ck_assert_str_eq(jstr(r.json, "state"), "queued");
        ck_assert_double_eq(jnum(r.json, "attempt"), 0);
        reply_free(&r);
    }
    free(slow);
    down(&f);
}
END_TEST

START_TEST(idle_daemon_holds_no_slurm_job)
{
    struct fixture f;
    char *gap = example_case(0, 0, 0), id[64];
    double until, submitted;
    const char *left = "";

    if (!cluster_ready())
        return;
    up(&f, "2", "2");
    submit(&f.a, gap, id, sizeof(id));
    ck_assert_str_eq(wait_state(&f.a, id, "succeeded,failed", 60), "succeeded");
    /* the worker ends 2 s after its last job; squeue is asked every
     * 0.25 s */
    for (until = now_s() + 15; now_s() < until; usleep(200000)) {
        left = active_jobs();
        if (!*left)
            break;
    }
    ck_assert_msg(!*left, "Slurm jobs still held when idle: %s", left);
    for (until = now_s() + 5; now_s() < until; usleep(100000))
        if (metric(&f.a, "swashgap_slurm_workers{state=\"running\"}") == 0)
            break;
    ck_assert_double_eq(metric(&f.a, "swashgap_slurm_workers{state="
                                     "\"running\"}"),
                        0);
    ck_assert_double_eq(metric(&f.a, "swashgap_slurm_workers{state="
                                     "\"pending\"}"),
                        0);
    ck_assert_double_ge(metric(&f.a, "swashgap_slurm_workers_ended_total{"
                                     "cause=\"completed\"}"),
                        1);
    /* and it submits nothing while nothing is queued */
    submitted = metric(&f.a, "swashgap_slurm_workers_submitted_total");
    sleep(2);
    ck_assert_double_eq(metric(&f.a, "swashgap_slurm_workers_submitted_total"),
                        submitted);
    ck_assert_str_eq(active_jobs(), "");
    free(gap);
    down(&f);
}
END_TEST

/* Writes len bytes of data to the file name in t; its path into path. */
static void write_scratch(const struct tmpdir *t, const char *name,
                          const void *data, size_t len, char *path, size_t size)
{
    FILE *fp;

    tmpdir_path(t, name, path, size);
    fp = fopen(path, "wb");
    ck_assert_ptr_nonnull(fp);
    ck_assert_uint_eq(fwrite(data, 1, len, fp), len);
    ck_assert_int_eq(fclose(fp), 0);
}

/* `swashgap solve CASE --no-fields [--block-matrix FILE] [--slipper-matrix
 * FILE]` of case_json here, outside the daemon, each file given unless
 * its path is NULL: its result (caller frees). */
static cJSON *solve_here(const struct tmpdir *t, const char *case_json,
                         const char *block_path, const char *slipper_path)
{
    char case_path[600], *out = NULL, *err = NULL;
    const char *argv[8] = {"solve", case_path, "--no-fields"};
    size_t n = 3;
    cJSON *doc, *result;
    int rc;

    write_scratch(t, "case.json", case_json, strlen(case_json), case_path,
                  sizeof(case_path));
    if (block_path) {
        argv[n++] = "--block-matrix";
        argv[n++] = block_path;
    }
    if (slipper_path) {
        argv[n++] = "--slipper-matrix";
        argv[n++] = slipper_path;
    }
    argv[n] = NULL;
    rc = swashgap_run_err(argv, &out, &err);
    ck_assert_msg(rc == 0, "swashgap solve: exit %d: %s", rc, err);
    doc = cJSON_Parse(out);
    ck_assert_ptr_nonnull(doc);
    result = cJSON_DetachItemFromObject(doc, "result");
    ck_assert_ptr_nonnull(result);
    cJSON_Delete(doc);
    free(out);
    free(err);
    return result;
}

/* The result (a result summary's "result", caller frees) of job id,
 * which must succeed on a Slurm worker (the daemon's and the workers'
 * logs printed if it does not). */
static cJSON *slurm_result(struct fixture *f, const char *id)
{
    struct reply r;
    cJSON *result;

    if (strcmp(wait_state(&f->a, id, "succeeded,failed", 120), "succeeded"))
        dump_all(&f->d, &f->t);
    result = block_matrix_job_result(&f->a, id);
    get_job(&f->a, id, &r);
    assert_slurm_name(jstr(r.json, "worker"));
    reply_free(&r);
    return result;
}

/* A block gap whose faces are an uploaded influence matrix (the
 * half-space at half the modulus, block_matrix.h, 6 MB) runs on a Slurm
 * worker, which fetches the matrix over TCP with its token, and gives
 * what `swashgap solve --block-matrix` gives with the same file; the
 * matrix matters (the built-in half-space leaks otherwise). A matrix
 * whose stored bytes went bad fails its job there with matrix_unavailable. */
START_TEST(block_matrix_job_runs_on_a_slurm_worker)
{
    struct fixture f;
    struct reply r;
    char hex[DIGEST_SHA256_HEX], id[64], file[600];
    char *plain, *named;
    unsigned char *K;
    size_t len;
    cJSON *here, *halfspace, *there;

    if (!cluster_ready())
        return;
    up(&f, "1", "5");
    plain = block_matrix_case(BLOCK_NI, BLOCK_NJ, NULL);
    K = block_matrix_halfspace(plain, 2.0, &len);
    digest_sha256_hex(K, len, hex);
    ck_assert_int_eq(block_matrix_put(&f.a, K, len, NULL, &r), 201);
    reply_free(&r);
    named = block_matrix_case(BLOCK_NI, BLOCK_NJ, hex);
    submit(&f.a, named, id, sizeof(id));
    /* while Slurm starts a worker: the same case here, the same file */
    write_scratch(&f.t, "block.sgdefl", K, len, file, sizeof(file));
    here = solve_here(&f.t, named, file, NULL);
    halfspace = solve_here(&f.t, plain, NULL, NULL);
    there = slurm_result(&f, id);
    block_matrix_assert_same(here, there, 1e-9, "swashgap solve",
                             "the Slurm worker");
    ck_assert_msg(block_matrix_rel(jnum(halfspace, "Q_case_m3_s"),
                                   jnum(there, "Q_case_m3_s")) > 1e-2,
                  "leakage %.6g m3/s with the matrix, %.6g without",
                  jnum(there, "Q_case_m3_s"), jnum(halfspace, "Q_case_m3_s"));
    /* another matrix, corrupted on disk after its upload: the Slurm
     * worker's fetch (over TCP, with its token) finds the bytes are not
     * the name's and fails the job with the reason */
    block_matrix_corrupted_job(&f.a, f.d.db, BLOCK_NI, BLOCK_NJ, id,
                               sizeof(id));
    get_job(&f.a, id, &r);
    assert_slurm_name(jstr(r.json, "worker"));
    reply_free(&r);
    cJSON_Delete(here);
    cJSON_Delete(halfspace);
    cJSON_Delete(there);
    free(K);
    free(named);
    free(plain);
    down(&f);
}
END_TEST

/* A cycle that names both parts' matrices (slipper_matrix.h: each its
 * half-space at twice the modulus; 2 revolutions, about 5 s) runs on a
 * Slurm worker, which fetches both over TCP with its token, and gives
 * what `swashgap solve --block-matrix --slipper-matrix` gives here with
 * the same two files: the six figures within 1e-9 relative (measured:
 * the same to the last bit, the same binary running the same steps on
 * the same machine). The slipper's file matters: the same cycle here
 * without it (the slipper's built-in half-space at the case's moduli)
 * differs in Q_SG by more than 1 % (measured 12.5 %: 5.70 against 4.98
 * l/min). */
START_TEST(both_matrices_job_runs_on_a_slurm_worker)
{
    static const double same[SLIPPER_MATRIX_FIGURES] = {1e-9, 1e-9, 1e-9,
                                                        1e-9, 1e-9, 1e-9};
    struct fixture f;
    struct slipper_matrix_files fs;
    char id[64], block[600], slipper[600];
    char *plain, *both, *block_only;
    cJSON *here, *without, *there;

    if (!cluster_ready())
        return;
    up(&f, "1", "5");
    plain = slipper_matrix_cycle_case(NULL, NULL);
    slipper_matrix_cycle_files(&f.a, plain, &fs);
    both = slipper_matrix_cycle_case(fs.block_hex, fs.slipper_hex);
    block_only = slipper_matrix_cycle_case(fs.block_hex, NULL);
    submit(&f.a, both, id, sizeof(id));
    /* while Slurm starts a worker: the same cycle here with the same
     * files, and without the slipper's */
    write_scratch(&f.t, "block.sgdefl", fs.block, fs.block_len, block,
                  sizeof(block));
    write_scratch(&f.t, "slipper.sgdefl", fs.slipper, fs.slipper_len, slipper,
                  sizeof(slipper));
    here = solve_here(&f.t, both, block, slipper);
    without = solve_here(&f.t, block_only, block, NULL);
    there = slurm_result(&f, id);
    slipper_matrix_assert_cycle(here, there, same, "swashgap solve",
                                "the Slurm worker");
    ck_assert_msg(block_matrix_rel(jnum(without, "Q_SG_l_min"),
                                   jnum(there, "Q_SG_l_min")) > 1e-2,
                  "Q_SG %.6g l/min with the slipper's file, %.6g without",
                  jnum(there, "Q_SG_l_min"), jnum(without, "Q_SG_l_min"));
    cJSON_Delete(here);
    cJSON_Delete(without);
    cJSON_Delete(there);
    free(block_only);
    free(both);
    free(plain);
    slipper_matrix_files_free(&fs);
    down(&f);
}
END_TEST

/* ---- without Slurm ------------------------------------------------------- */

START_TEST(worker_ends_itself_when_idle)
{
    struct tmpdir t;
    struct daemon d = {0};
    struct api a;
    struct reply r;
    char token[128], bin[4096];
    const char *argv[] = {
        bin, "worker",   "--server", d.url, "--name", "idle-1", "--idle-exit-s",
        "1", "--wait-s", "20",       NULL};
    char *env[] = {NULL, NULL};
    char tenv[160];
    struct subproc_options so = {0};
    struct subproc *p;
    double t0;

    tmpdir_make(&t);
    tmpdir_path(&t, "svc.db", d.db, sizeof(d.db));
    token_create(&d, "worker", token, sizeof(token));
    daemon_start(&d, &t, (const char *const[]){"--workers", "0", NULL});
    ck_assert_int_eq(test_build_dir(bin, sizeof(bin)), 0);
    strncat(bin, "/swashgap", sizeof(bin) - strlen(bin) - 1);
    snprintf(tenv, sizeof(tenv), "SWASHGAP_TOKEN=%s", token);
    env[0] = tenv;
    so.argv = argv;
    so.envp = env;
    so.timeout_s = 30;
    so.out_cap = 65536;
    t0 = now_s();
    ck_assert_int_eq(subproc_start(&so, &p), 0);
    /* a claim waits no longer than the idle time left: about 1 s, not 20 */
    ck_assert_int_eq(subproc_wait(p), 0);
    ck_assert_double_lt(now_s() - t0, 10);
    ck_assert_double_ge(now_s() - t0, 1);
    ck_assert_ptr_nonnull(strstr(subproc_stderr(p), "worker_idle_exit"));
    subproc_destroy(p);
    /* the daemon's Slurm workers' names are not for other workers */
    api_open(&a, &d, token);
    api_call(&a, "POST", "/v1/worker/claim",
             "{\"worker\": \"slurm-12_3\", \"wait_s\": 0}", NULL, &r);
    ck_assert_int_eq(r.status, 422);
    ck_assert_ptr_nonnull(strstr(r.raw.body.data, "slurm-*"));
    reply_free(&r);
    api_close(&a);
    ck_assert_int_eq(daemon_signal(&d, SIGTERM, 20), 0);
    tmpdir_remove(&t);
}
END_TEST

START_TEST(serve_reads_options_from_a_config_file)
{
    struct tmpdir t;
    struct daemon d = {0};
    struct api a;
    char conf[600], bad[600], arg[700];
    pid_t kids[8];
    FILE *fp;
    const char *bad_args[] = {"serve", arg, NULL};
    const char *bad_url[] = {"serve", "--public-url",      "ftp://x",
                             "--db",  "/nonexistent/x.db", NULL};
    const char *open_url[] = {
        "serve", "--public-url", "http://10.1.2.3:8080", "--auth",
        "off",   "--db",         "/nonexistent/x.db",    NULL};

    tmpdir_make(&t);
    tmpdir_path(&t, "serve.conf", conf, sizeof(conf));
    fp = fopen(conf, "w");
    ck_assert_ptr_nonnull(fp);
    fputs("# no local workers, auth on\n\nworkers = 3\n  auth = on\n"
          "no-request-log\n",
          fp);
    fclose(fp);
    /* the command line wins over the file */
    daemon_start(
        &d, &t,
        (const char *const[]){"--config", conf, "--workers", "0", NULL});
    ck_assert_int_eq(daemon_children(&d, kids, 8), 0);
    api_open(&a, &d, NULL);
    {
        struct reply r;

        api_call(&a, "GET", "/v1/jobs", NULL, NULL, &r);
        ck_assert_int_eq(r.status, 401); /* auth = on */
        reply_free(&r);
    }
    api_close(&a);
    ck_assert_int_eq(daemon_signal(&d, SIGTERM, 20), 0);
    ck_assert_int_eq(log_count(&d, "event=http "), 0); /* no-request-log */

    tmpdir_path(&t, "bad.conf", bad, sizeof(bad));
    fp = fopen(bad, "w");
    ck_assert_ptr_nonnull(fp);
    fputs("workers = 1\nnot an option\n", fp);
    fclose(fp);
    snprintf(arg, sizeof(arg), "--config=%s", bad);
    ck_assert_int_eq(swashgap_run(bad_args, NULL), 2);
    ck_assert_int_eq(swashgap_run(bad_url, NULL), 2);
    /* workers told to come from the network: auth may not be off, and
     * is on by default */
    ck_assert_int_eq(swashgap_run(open_url, NULL), 2);
    daemon_start(&d, &t,
                 (const char *const[]){"--public-url", "http://192.0.2.7:8080",
                                       "--workers", "0", NULL});
    api_open(&a, &d, NULL);
    {
        struct reply r;

        api_call(&a, "GET", "/v1/jobs", NULL, NULL, &r);
        ck_assert_int_eq(r.status, 401);
        reply_free(&r);
    }
    api_close(&a);
    ck_assert_int_eq(daemon_signal(&d, SIGTERM, 20), 0);
    tmpdir_remove(&t);
}
END_TEST

Suite *slurm_suite(void)
{
    Suite *s = suite_create("slurm");
    TCase *tc = tcase_create("cluster");
    TCase *opt = tcase_create("options");

    tcase_add_unchecked_fixture(tc, cluster_up, cluster_down);
    tcase_set_timeout(tc, 180);
    tcase_add_test(tc, jobs_run_on_slurm_workers);
    tcase_add_test(tc, scancelled_worker_job_runs_again_and_succeeds_once);
    tcase_add_test(tc, stopped_daemon_leaves_no_slurm_job);
    tcase_add_test(tc, idle_daemon_holds_no_slurm_job);
    tcase_add_test(tc, block_matrix_job_runs_on_a_slurm_worker);
    tcase_add_test(tc, both_matrices_job_runs_on_a_slurm_worker);
    suite_add_tcase(s, tc);
    tcase_set_timeout(opt, 60);
    tcase_add_test(opt, worker_ends_itself_when_idle);
    tcase_add_test(opt, serve_reads_options_from_a_config_file);
    suite_add_tcase(s, opt);
    return s;
}
