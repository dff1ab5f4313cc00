/*
 * test_subproc.c: server/subproc.c, the commands the Slurm executor runs
 * beside the daemon's loop: input fed and output read without blocking,
 * stderr apart from stdout, the output cap, the timeout, exit codes and
 * signals, a command that is not there, and the environment it gets.
 */
#include <check.h>
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "server/clock.h"
#include "server/subproc.h"
#include "suites.h"

static struct subproc *start(const char *const *argv, const char *input,
                             double timeout_s, size_t cap)
{
    struct subproc_options o = {0};
    struct subproc *p = NULL;

    o.argv = argv;
    o.input = input;
    o.input_len = input ? strlen(input) : 0;
    o.timeout_s = timeout_s;
    o.out_cap = cap;
    ck_assert_int_eq(subproc_start(&o, &p), 0);
    return p;
}

START_TEST(input_in_output_and_errors_out)
{
    const char *argv[] = {"sh", "-c", "tr a-z A-Z; echo oops >&2; exit 3",
                          NULL};
    struct subproc *p = start(argv, "hello\n", 10, 1024);

    ck_assert_int_eq(subproc_status(p), SUBPROC_RUNNING);
    ck_assert_int_eq(subproc_wait(p), 3);
    ck_assert_str_eq(subproc_stdout(p), "HELLO\n");
    ck_assert_str_eq(subproc_stderr(p), "oops\n");
    ck_assert_int_eq(subproc_poll(p), 1); /* stays ended */
    subproc_destroy(p);
}
END_TEST

START_TEST(poll_never_blocks)
{
    const char *argv[] = {"sh", "-c", "sleep 0.3; echo late", NULL};
    struct subproc *p = start(argv, NULL, 10, 1024);
    double t0 = clock_mono_s();
    int polls = 0;

    while (!subproc_poll(p)) {
        struct timespec ms = {0, 1000000L};

        polls++;
        nanosleep(&ms, NULL);
    }
    ck_assert_int_gt(polls, 20); /* it came back while the command slept */
    ck_assert_double_ge(clock_mono_s() - t0, 0.25);
    ck_assert_str_eq(subproc_stdout(p), "late\n");
    ck_assert_int_eq(subproc_status(p), 0);
    subproc_destroy(p);
}
END_TEST

START_TEST(output_past_the_cap_is_dropped_not_blocking)
{
    /* 1 MiB, far more than a pipe holds, into a cap of 1000 bytes */
    const char *argv[] = {"head", "-c", "1048576", "/dev/zero", NULL};
    struct subproc *p = start(argv, NULL, 10, 1000);

    ck_assert_int_eq(subproc_wait(p), 0);
    subproc_destroy(p);
}
END_TEST

START_TEST(a_command_past_its_timeout_is_killed)
{
    const char *argv[] = {"sh", "-c", "sleep 30 & sleep 30", NULL};
    struct subproc *p = start(argv, NULL, 0.2, 1024);
    double t0 = clock_mono_s();

    ck_assert_int_eq(subproc_wait(p), SUBPROC_TIMEDOUT);
    ck_assert_double_lt(clock_mono_s() - t0, 5);
    subproc_destroy(p);
}
END_TEST

START_TEST(signals_and_missing_commands)
{
    const char *killed[] = {"sh", "-c", "kill -TERM $$", NULL};
    const char *missing[] = {"no-such-command-swashgap", NULL};
    struct subproc_options o = {0};
    struct subproc *p = start(killed, NULL, 10, 64);

    ck_assert_int_eq(subproc_wait(p), -SIGTERM);
    subproc_destroy(p);
    o.argv = missing;
    o.timeout_s = 1;
    errno = 0;
    ck_assert_int_eq(subproc_start(&o, &p), -1);
    ck_assert_int_eq(errno, ENOENT);
    ck_assert_ptr_null(p);
    subproc_destroy(NULL);
}
END_TEST

START_TEST(environment_replaced_and_added)
{
    char *base[] = {"A=1", "SWASHGAP_TOKEN=old", "B=2", NULL};
    const char *set[] = {"SWASHGAP_TOKEN=new", "C=3", NULL};
    const char *argv[] = {"sh", "-c", "echo $A$B$C:$SWASHGAP_TOKEN", NULL};
    char **env = subproc_env(base, set);
    struct subproc_options o = {0};
    struct subproc *p;
    int k, n = 0;

    ck_assert_ptr_nonnull(env);
    for (k = 0; env[k]; k++)
        n += !strncmp(env[k], "SWASHGAP_TOKEN=", 15);
    ck_assert_int_eq(n, 1);
    ck_assert_int_eq(k, 4);
    o.argv = argv;
    o.envp = env;
    o.timeout_s = 10;
    o.out_cap = 64;
    ck_assert_int_eq(subproc_start(&o, &p), 0);
    ck_assert_int_eq(subproc_wait(p), 0);
    ck_assert_str_eq(subproc_stdout(p), "123:new\n");
    subproc_destroy(p);
    free(env);
}
END_TEST

Suite *subproc_suite(void)
{
    Suite *s = suite_create("subproc");
    TCase *tc = tcase_create("subproc");

    tcase_add_test(tc, input_in_output_and_errors_out);
    tcase_add_test(tc, poll_never_blocks);
    tcase_add_test(tc, output_past_the_cap_is_dropped_not_blocking);
    tcase_add_test(tc, a_command_past_its_timeout_is_killed);
    tcase_add_test(tc, signals_and_missing_commands);
    tcase_add_test(tc, environment_replaced_and_added);
    suite_add_tcase(s, tc);
    return s;
}
