/*
 * test_full_disk.c: the real daemon on a really full file system, not the
 * `--max-db-mb` simulation of test_admission.c. The database, its WAL, its
 * -shm and the worker socket live on a tmpfs of a few MB; a filler file
 * takes what the jobs leave, so that SQLite meets ENOSPC on the WAL, on a
 * checkpoint into the main file and on every commit. What an operator
 * expects then: writes get 507 with a Problem body, reads go on, the
 * daemon does not exit, no accepted job is lost, and once the filler is
 * deleted the same daemon (no restart) accepts and finishes work again
 * with a database that passes `PRAGMA integrity_check`.
 *
 * The mount needs root. The test unshares a mount namespace of its own
 * first, so the tmpfs belongs to this test process and its children (the
 * daemon, its worker): whatever way the test ends, a failed assertion, a
 * crash, Check's SIGKILL at the timeout, the mount ends with the last
 * process that sees it and none is left on the host. Where unshare or
 * mount is refused, the test says SKIP and why, and passes.
 */
#define _GNU_SOURCE
#include <check.h>
#include <errno.h>
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include "harness.h"
#include "tests/unit/suites.h"

/* The tmpfs: small enough that a few dozen jobs fill it, large enough
 * for the schema, a WAL of some hundred pages and the -shm. */
#define FS_KB 4096
/* What the filler leaves free before the jobs fill the rest. */
#define FILLER_LEAVES_KB 384
#define MAX_JOBS         2000

static char mounted[600];

/* atexit: the explicit unmount of the mount namespace's only mount (the
 * namespace would drop it anyway when the test process ends; this lets
 * tmpdir_remove() remove the mount point when a test fails late). */
static void unmount_fs(void)
{
    if (mounted[0] && umount2(mounted, MNT_DETACH) == 0)
        mounted[0] = '\0';
}

/* Mounts a tmpfs of FS_KB on dir in a mount namespace of this process;
 * 1 if it did, else 0 with why written into why. */
static int mount_small_fs(const char *dir, char *why, size_t size)
{
    char opts[64];

    if (unshare(CLONE_NEWNS) != 0) {
        snprintf(why, size, "unshare(CLONE_NEWNS): %s", strerror(errno));
        return 0;
    }
    /* without this, a shared root would propagate the mount to the host */
    if (mount(NULL, "/", NULL, MS_REC | MS_PRIVATE, NULL) != 0) {
        snprintf(why, size, "making / private: %s", strerror(errno));
        return 0;
    }
    snprintf(opts, sizeof(opts), "size=%dk,mode=0700", FS_KB);
    if (mount("tmpfs", dir, "tmpfs", MS_NOSUID | MS_NODEV, opts) != 0) {
        snprintf(why, size, "mount -t tmpfs -o %s: %s", opts, strerror(errno));
        return 0;
    }
    snprintf(mounted, sizeof(mounted), "%s", dir);
    atexit(unmount_fs);
    return 1;
}

static long free_kb(const char *dir)
{
    struct statvfs v;

    return statvfs(dir, &v) == 0 ? (long)(v.f_bavail * v.f_frsize / 1024) : -1;
}

/* Writes a file of kb KiB of zeros (tmpfs has no holes to cheat with:
 * written pages are taken); returns the KiB written before ENOSPC. */
static long fill(const char *path, long kb)
{
    static char block[1024];
    long k = 0;
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0600);

    ck_assert_int_ge(fd, 0);
    for (; k < kb; k++)
        if (write(fd, block, sizeof(block)) != (ssize_t)sizeof(block))
            break;
    close(fd);
    return k;
}

static void integrity_ok(const char *db)
{
    sqlite3 *h = NULL;
    sqlite3_stmt *st = NULL;
    const char *v;

    ck_assert_int_eq(sqlite3_open_v2(db, &h, SQLITE_OPEN_READONLY, NULL),
                     SQLITE_OK);
    ck_assert_int_eq(
        sqlite3_prepare_v2(h, "PRAGMA integrity_check", -1, &st, NULL),
        SQLITE_OK);
    ck_assert_int_eq(sqlite3_step(st), SQLITE_ROW);
    v = (const char *)sqlite3_column_text(st, 0);
    ck_assert_msg(v && strcmp(v, "ok") == 0, "integrity_check: %s",
                  v ? v : "(null)");
    sqlite3_finalize(st);
    sqlite3_close(h);
}

START_TEST(a_really_full_disk_is_507_and_the_daemon_recovers_in_place)
{
    struct harness_fixture f;
    struct reply r;
    static char ids[MAX_JOBS][32];
    char fs[512], filler[700], path[160], type[96] = "", detail[400] = "";
    char why[256], retry[16] = "", state[8];
    char *quick = read_example("api/examples/gap-slipper.json");
    char *big = example_case(0, 0, 0), *slow = example_case(256, 128, 0);
    char slow_id[64];
    int n = 0, k, refused = 0, done, retry_seen = 0;
    long s = 0, left_kb, filled, ppid;
    double t0, t_full, t_free, until;

    memset(&f, 0, sizeof(f));
    tmpdir_make(&f.t);
    tmpdir_path(&f.t, "fs", fs, sizeof(fs));
    ck_assert_int_eq(mkdir(fs, 0700), 0);
    if (!mount_small_fs(fs, why, sizeof(why))) {
        fprintf(stderr, "SKIP full-disk test: no small file system here: %s\n",
                why);
        rmdir(fs);
        tmpdir_remove(&f.t);
        free(quick);
        free(big);
        return;
    }
    snprintf(f.d.db, sizeof(f.d.db), "%s/svc.db", fs);
    snprintf(filler, sizeof(filler), "%s/filler", fs);
    daemon_start(&f.d, &f.t,
                 (const char *const[]){"--workers", "1", "--lease-s", "3",
                                       "--max-queued", "0", "--submit-rate",
                                       "0", NULL});
    api_open(&f.a, &f.d, NULL);
    /* one job runs while the disk fills: the piston on a 256 x 128 grid
     * (2 s), whose fields are far more than the disk has left, so its
     * result comes back to a disk that cannot take it */
    submit(&f.a, slow, slow_id, sizeof(slow_id));
    ck_assert_str_eq(wait_state(&f.a, slow_id, "running", 20), "running");
    snprintf(ids[n++], sizeof(ids[0]), "%.31s", slow_id);
    t0 = now_s();
    left_kb = free_kb(fs);
    filled = fill(filler, left_kb - FILLER_LEAVES_KB);
    /* jobs until the disk refuses: the slipper case and, every fourth,
     * the piston case (each 2.5 kB of result, about 15 ms of solve) */
    for (k = 0; k < MAX_JOBS; k++) {
        api_call(&f.a, "POST", "/v1/jobs", k % 4 == 3 ? big : quick, NULL, &r);
        s = r.status;
        if (s == 202) {
            snprintf(ids[n++], sizeof(ids[0]), "%s", jstr(r.json, "id"));
        } else if (s == 507) {
            snprintf(type, sizeof(type), "%s", jstr(r.json, "type"));
            snprintf(detail, sizeof(detail), "%s", jstr(r.json, "detail"));
            retry_seen =
                reply_header(&r, "Retry-After", retry, sizeof(retry)) != NULL;
            refused++;
        }
        reply_free(&r);
        if (s != 202)
            break;
    }
    t_full = now_s();
    ck_assert_msg(s == 507, "submission %d on a full disk: %ld (not 507)", k,
                  s);
    ck_assert_ptr_nonnull(strstr(type, "insufficient-storage"));
    ck_assert_msg(strstr(detail, "cannot be written"), "detail: %s", detail);
    ck_assert(retry_seen);
    ck_assert_int_gt(n, 0);
    /* a few more writes of every kind while full: still 507, not 500 */
    for (k = 0; k < 5; k++) {
        api_call(&f.a, "POST", "/v1/jobs", quick, NULL, &r);
        ck_assert_msg(r.status == 507, "a write on a full disk: %ld %s",
                      r.status, r.raw.body.data);
        reply_free(&r);
        refused++;
    }
    /* the running job's result comes back to the full disk: refused, and
     * two lease times later the job is still its attempt 1 (the worker
     * could not heartbeat either: a heartbeat is a write) */
    ck_assert_msg(wait_metric(&f.a,
                              "route=\"PUT /v1/worker/jobs/{id}/result\","
                              "status=\"507\"}",
                              60),
                  "the result was never refused");
    sleep(6);
    snprintf(path, sizeof(path), "/v1/jobs/%s", slow_id);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_str_eq(jstr(r.json, "state"), "running");
    ck_assert_double_eq(jnum(r.json, "attempt"), 1);
    reply_free(&r);
    ck_assert_msg(proc_stat(f.d.pid, state, &ppid) == 0 && state[0] != 'Z',
                  "the daemon is gone on a full disk");
    /* reads go on: health, one job, the list, every accepted job */
    api_call(&f.a, "GET", "/v1/health", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    ck_assert_str_eq(jstr(r.json, "status"), "ok");
    reply_free(&r);
    for (k = 0; k < n; k++) {
        snprintf(path, sizeof(path), "/v1/jobs/%.31s", ids[k]);
        ck_assert_msg(api_status(&f.d, NULL, "GET", path, NULL) == 200,
                      "%s lost", ids[k]);
    }
    snprintf(path, sizeof(path), "/v1/jobs?page_size=%d", n + 10);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    ck_assert_int_eq(cJSON_GetArraySize(cJSON_GetObjectItem(r.json, "jobs")),
                     n);
    reply_free(&r);
    api_call(&f.a, "GET", "/v1/metrics", NULL, NULL, &r);
    ck_assert_int_eq(r.status, 200);
    ck_assert_msg(strstr(r.raw.body.data, "swashgap_store_free_bytes 0\n") ||
                      free_kb(fs) < 64,
                  "free: %ld kB", free_kb(fs));
    reply_free(&r);
    /* room again: the same daemon, no restart */
    ck_assert_int_eq(unlink(filler), 0);
    t_free = now_s();
    for (done = 0, until = now_s() + 60; done < n && now_s() < until;) {
        for (done = 0, k = 0; k < n; k++) {
            snprintf(path, sizeof(path), "/v1/jobs/%.31s", ids[k]);
            api_call(&f.a, "GET", path, NULL, NULL, &r);
            ck_assert_int_eq(r.status, 200);
            if (strcmp(jstr(r.json, "state"), "succeeded") == 0)
                done++;
            else
                ck_assert_msg(strcmp(jstr(r.json, "state"), "failed") != 0,
                              "%s failed: %s", ids[k],
                              jstr(r.json, "error/message"));
            reply_free(&r);
        }
        if (done < n)
            usleep(200000);
    }
    ck_assert_msg(done == n, "%d of %d accepted jobs succeeded after", done, n);
    for (k = 0; k < n; k++) {
        snprintf(path, sizeof(path), "/v1/jobs/%.31s/result", ids[k]);
        ck_assert_msg(api_status(&f.d, NULL, "GET", path, NULL) == 200,
                      "no result of %s", ids[k]);
    }
    /* its finished result was kept, not thrown away with its lease */
    snprintf(path, sizeof(path), "/v1/jobs/%s", slow_id);
    api_call(&f.a, "GET", path, NULL, NULL, &r);
    ck_assert_double_eq(jnum(r.json, "attempt"), 1);
    reply_free(&r);
    submit(&f.a, quick, path, sizeof(path));
    ck_assert_str_eq(wait_state(&f.a, path, "succeeded,failed", 20),
                     "succeeded");
    fprintf(stderr,
            "full disk: %d kB tmpfs, filler %ld kB; %d accepted (202), %d "
            "refused (507) in %.1f s; all done %.1f s after the filler "
            "went; free %ld kB\n",
            FS_KB, filled, n, refused, t_full - t0, now_s() - t_free,
            free_kb(fs));
    api_close(&f.a);
    ck_assert_int_eq(daemon_signal(&f.d, SIGTERM, 20), 0);
    integrity_ok(f.d.db);
    unmount_fs();
    ck_assert_msg(mounted[0] == '\0', "cannot unmount %s", fs);
    ck_assert_int_eq(rmdir(fs), 0); /* tmpdir_remove() takes files only */
    tmpdir_remove(&f.t);
    free(quick);
    free(big);
    free(slow);
}
END_TEST

Suite *full_disk_suite(void)
{
    Suite *s = suite_create("full_disk");
    TCase *tc = tcase_create("daemon");

    tcase_set_timeout(tc, 120);
    tcase_add_test(tc,
                   a_really_full_disk_is_507_and_the_daemon_recovers_in_place);
    suite_add_tcase(s, tc);
    return s;
}
