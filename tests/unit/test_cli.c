/*
 * test_cli.c: the real `swashgap solve` binary (the one next to this test
 * binary), run with fork/exec on the example cases and on broken ones:
 * exit codes 0, 2 and 3, the result on stdout or in --out, and a stderr
 * that names the file and the field.
 */
#include <check.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "suites.h"
#include "testcase.h"
#include "testrepo.h"

struct cli {
    int status; /* exit code, or -signal */
    char *out;  /* stdout, malloc'd */
    char *err;  /* stderr, malloc'd */
};

static int temp_file(char *path, size_t n)
{
    snprintf(path, n, "/tmp/swashgap-test-XXXXXX");
    return mkstemp(path);
}

/* Runs build/swashgap with args (NULL-terminated, without argv[0]). */
static void run_cli(struct cli *c, const char *const *args)
{
    char bin[4096], out_path[64], err_path[64];
    const char *argv[16];
    int fo = temp_file(out_path, sizeof(out_path));
    int fe = temp_file(err_path, sizeof(err_path));
    int k, status;
    pid_t pid;

    ck_assert_int_eq(test_build_dir(bin, sizeof(bin)), 0);
    strncat(bin, "/swashgap", sizeof(bin) - strlen(bin) - 1);
    ck_assert_msg(access(bin, X_OK) == 0, "%s is not built", bin);
    ck_assert(fo >= 0 && fe >= 0);
    argv[0] = bin;
    for (k = 0; args[k] && k < 14; k++)
        argv[k + 1] = args[k];
    argv[k + 1] = NULL;
    pid = fork();
    ck_assert_int_ge(pid, 0);
    if (pid == 0) {
        if (dup2(fo, 1) < 0 || dup2(fe, 2) < 0)
            _exit(127);
        execv(bin, (char *const *)argv);
        _exit(127);
    }
    ck_assert_int_eq(waitpid(pid, &status, 0), pid);
    c->status = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
    close(fo);
    close(fe);
    c->out = test_read_file(out_path, NULL);
    c->err = test_read_file(err_path, NULL);
    unlink(out_path);
    unlink(err_path);
    ck_assert(c->out && c->err);
}

static void cli_free(struct cli *c)
{
    free(c->out);
    free(c->err);
}

static void expect_status(const struct cli *c, int status)
{
    ck_assert_msg(c->status == status, "exit %d, want %d; stderr:\n%s",
                  c->status, status, c->err);
}

static void expect_stderr(const struct cli *c, const char *text)
{
    ck_assert_msg(strstr(c->err, text), "stderr lacks \"%s\":\n%s", text,
                  c->err);
}

static void example(char *path, size_t n, const char *name)
{
    char rel[64];

    snprintf(rel, sizeof(rel), "api/examples/%s.json", name);
    ck_assert_int_eq(test_repo_path(path, n, rel), 0);
}

/* Writes text to a new temporary case file. */
static void write_case(char *path, size_t n, const char *text)
{
    int fd = temp_file(path, n);
    size_t len = strlen(text);

    ck_assert_int_ge(fd, 0);
    ck_assert_int_eq(write(fd, text, len), (ssize_t)len);
    close(fd);
}

START_TEST(examples_solve)
{
    static const char *names[] = {"gap-piston", "gap-slipper", "gap-block"};
    size_t k;

    for (k = 0; k < 3; k++) {
        char path[4096];
        const char *args[] = {"solve", path, NULL};
        struct cli c;
        cJSON *doc;

        example(path, sizeof(path), names[k]);
        run_cli(&c, args);
        expect_status(&c, 0);
        doc = cJSON_Parse(c.out);
        ck_assert_msg(doc != NULL, "%s: stdout is not JSON", names[k]);
        ck_assert_int_eq(
            cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(doc, "fields")),
            5);
        ck_assert_ptr_nonnull(cJSON_GetObjectItemCaseSensitive(doc, "result"));
        cJSON_Delete(doc);
        cli_free(&c);
    }
}
END_TEST

START_TEST(out_file_and_no_fields)
{
    char path[4096], out[64];
    const char *args[] = {"solve", path, "--no-fields", "--out", out, NULL};
    struct cli c;
    char *text;
    int fd;

    example(path, sizeof(path), "gap-slipper");
    fd = temp_file(out, sizeof(out));
    ck_assert_int_ge(fd, 0);
    close(fd);
    run_cli(&c, args);
    expect_status(&c, 0);
    ck_assert_str_eq(c.out, "");
    text = test_read_file(out, NULL);
    ck_assert_ptr_nonnull(text);
    ck_assert_ptr_nonnull(strstr(text, "\"leakage_l_min\""));
    ck_assert_ptr_null(strstr(text, "\"fields\""));
    free(text);
    unlink(out);
    cli_free(&c);
}
END_TEST

START_TEST(bad_case_names_file_and_field)
{
    char *json =
        test_case_edit(test_case_piston, "/machine/piston/clearance_m", "-1e-5",
                       "/numerics", "{\"cavitaton\": \"jfo\"}", NULL);
    char path[64], want[160];
    const char *args[] = {"solve", path, NULL};
    struct cli c;

    write_case(path, sizeof(path), json);
    run_cli(&c, args);
    expect_status(&c, 2);
    snprintf(want, sizeof(want),
             "%s: /machine/piston/clearance_m: must be > 0 m (got -1e-05)\n",
             path);
    expect_stderr(&c, want);
    expect_stderr(&c, "/numerics/cavitaton: unknown key (did you mean "
                      "\"cavitation\"?)");
    ck_assert_str_eq(c.out, "");
    unlink(path);
    cli_free(&c);
    free(json);
}
END_TEST

START_TEST(malformed_case_gives_line_and_column)
{
    char path[64], want[128];
    const char *args[] = {"solve", path, NULL};
    struct cli c;

    write_case(path, sizeof(path), "{\n  \"analysis\": \"gap\",\n  x\n}\n");
    run_cli(&c, args);
    expect_status(&c, 2);
    snprintf(want, sizeof(want), "%s:3:3: not JSON: ", path);
    expect_stderr(&c, want);
    unlink(path);
    cli_free(&c);
}
END_TEST

START_TEST(failed_solve_exits_3_with_reason)
{
    char *json =
        test_case_edit(test_case_piston, "/numerics",
                       "{\"thermal\": true, \"walls\": \"isothermal\", "
                       "\"max_iterations\": 1, \"tolerance\": 1e-14}",
                       NULL);
    char path[64];
    const char *args[] = {"solve", path, NULL};
    struct cli c;

    write_case(path, sizeof(path), json);
    run_cli(&c, args);
    expect_status(&c, 3);
    expect_stderr(&c, "solve failed: piston gap: ");
    expect_stderr(&c, "did not converge");
    ck_assert_str_eq(c.out, "");
    unlink(path);
    cli_free(&c);
    free(json);
}
END_TEST

START_TEST(usage_help_and_limits)
{
    const char *help[] = {"solve", "--help", NULL};
    const char *none[] = {"solve", NULL};
    const char *unknown[] = {"solve", "--fast", "x.json", NULL};
    const char *missing[] = {"solve", "/nonexistent/case.json", NULL};
    char big[64];
    const char *large[] = {"solve", big, NULL};
    struct cli c;
    int fd;

    run_cli(&c, help);
    expect_status(&c, 0);
    ck_assert_ptr_nonnull(strstr(c.out, "usage: swashgap solve"));
    cli_free(&c);
    run_cli(&c, none);
    expect_status(&c, 2);
    expect_stderr(&c, "usage:");
    cli_free(&c);
    run_cli(&c, unknown);
    expect_status(&c, 2);
    expect_stderr(&c, "unknown option '--fast'");
    cli_free(&c);
    run_cli(&c, missing);
    expect_status(&c, 2);
    expect_stderr(&c, "/nonexistent/case.json: ");
    cli_free(&c);
    /* a file past the 8 MiB cap is refused before it is parsed */
    fd = temp_file(big, sizeof(big));
    ck_assert_int_ge(fd, 0);
    ck_assert_int_eq(ftruncate(fd, (8 << 20) + 1), 0);
    close(fd);
    run_cli(&c, large);
    expect_status(&c, 2);
    expect_stderr(&c, "larger than 8 MiB");
    unlink(big);
    cli_free(&c);
}
END_TEST

Suite *cli_suite(void)
{
    Suite *s = suite_create("cli");
    TCase *tc = tcase_create("solve");

    tcase_add_test(tc, examples_solve);
    tcase_add_test(tc, out_file_and_no_fields);
    tcase_add_test(tc, bad_case_names_file_and_field);
    tcase_add_test(tc, malformed_case_gives_line_and_column);
    tcase_add_test(tc, failed_solve_exits_3_with_reason);
    tcase_add_test(tc, usage_help_and_limits);
    tcase_set_timeout(tc, 120);
    suite_add_tcase(s, tc);
    return s;
}
