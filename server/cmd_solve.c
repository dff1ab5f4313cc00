/*
 * cmd_solve.c: `swashgap solve CASE.json [--out FILE] [--no-fields]
 * [--block-matrix FILE] [--slipper-matrix FILE]`: validate one case, run
 * it, print the result as JSON. A case that names a block gap's or a
 * slipper gap's influence matrix by its SHA-256
 * (machine/deformation/block_matrix_sha256, slipper_matrix_sha256) runs
 * with the file given by --block-matrix or --slipper-matrix, whose
 * SHA-256 must be that name.
 *
 * Streams: the result goes to stdout or to FILE (written to FILE.tmp and
 * renamed, so that a failed run never leaves half a file); everything else
 * goes to stderr, one line per problem, prefixed with the case's file name
 * so that editors can jump to it. Exit codes (commands.h): 0 ok, 1 a
 * failure of the program (memory, files, a stop), 2 bad input or usage,
 * 3 a solve that failed. SIGINT asks the run to stop at its next progress
 * report.
 */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/case.h"
#include "api/case_matrix.h"
#include "api/run.h"
#include "cli_file.h"
#include "commands.h"
#include "digest.h"

struct solve_args {
    const char *path, *out_path;
    int fields;
    double max_s;
    const char *matrix_path;         /* --block-matrix, or NULL */
    const char *slipper_matrix_path; /* --slipper-matrix, or NULL */
};

/* The matrix file of --block-matrix or --slipper-matrix and its name, for
 * the validation's resolver and the run. */
struct solve_matrix {
    const char *path;
    char *data;
    size_t len;
    char sha256[DIGEST_SHA256_HEX];
};

static volatile sig_atomic_t stop_requested;

static void on_sigint(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static int stop_hook(void *ctx, double fraction, const char *stage)
{
    (void)ctx;
    (void)fraction;
    (void)stage;
    return stop_requested != 0;
}

static void usage(FILE *out)
{
    fprintf(out,
            "usage: swashgap solve CASE.json [--out FILE] [--no-fields]\n"
            "                      [--max-case-seconds N] [--block-matrix "
            "FILE]\n"
            "                      [--slipper-matrix FILE]\n\n"
            "Validates the case (docs/case-format.md), runs it and prints "
            "the result\nas one JSON document: the summary and, unless "
            "--no-fields, every field.\nCASE.json may be '-' for standard "
            "input (at most 8 MiB).\n\n"
            "  --out FILE    write the result to FILE instead of stdout\n"
            "  --no-fields   leave the series and fields out\n"
            "  --max-case-seconds N\n"
            "                refuse a case estimated to solve longer than N "
            "s\n                (14400; 0: no bound; docs/case-format.md, "
            "Cost)\n"
            "  --block-matrix FILE\n"
            "                the block gap's influence matrix that the case "
            "names by\n                its SHA-256 "
            "(machine/deformation/block_matrix_sha256)\n"
            "  --slipper-matrix FILE\n"
            "                the slipper gap's influence matrix that the "
            "case names by\n                its SHA-256 "
            "(machine/deformation/slipper_matrix_sha256)\n"
            "  -h, --help    this text\n\n"
            "exit status: 0 ok, 1 failure, 2 bad case or usage, 3 the solve "
            "failed\n");
}

static int parse_args(int argc, char **argv, struct solve_args *o)
{
    char *end;
    int a;

    memset(o, 0, sizeof(*o));
    o->max_s = CASE_DEFAULT_MAX_SECONDS;
    o->fields = 1;
    for (a = 1; a < argc; a++) {
        if (!strcmp(argv[a], "-h") || !strcmp(argv[a], "--help")) {
            usage(stdout);
            return -1;
        } else if (!strcmp(argv[a], "--no-fields")) {
            o->fields = 0;
        } else if (!strcmp(argv[a], "--out") && a + 1 < argc) {
            o->out_path = argv[++a];
        } else if (!strcmp(argv[a], "--block-matrix") && a + 1 < argc) {
            o->matrix_path = argv[++a];
        } else if (!strcmp(argv[a], "--slipper-matrix") && a + 1 < argc) {
            o->slipper_matrix_path = argv[++a];
        } else if (!strcmp(argv[a], "--max-case-seconds") && a + 1 < argc) {
            o->max_s = strtod(argv[++a], &end);
            if (end == argv[a] || *end || !(o->max_s >= 0 && o->max_s <= 1e9)) {
                fprintf(stderr, "swashgap solve: --max-case-seconds wants a "
                                "number of seconds in [0, 1e9]\n");
                return EXIT_USAGE;
            }
        } else if (argv[a][0] == '-' && argv[a][1] != '\0') {
            fprintf(stderr, "swashgap solve: unknown option '%s'\n", argv[a]);
            return EXIT_USAGE;
        } else if (o->path) {
            fprintf(stderr, "swashgap solve: one case at a time\n");
            return EXIT_USAGE;
        } else {
            o->path = argv[a];
        }
    }
    if (!o->path) {
        usage(stderr);
        return EXIT_USAGE;
    }
    return 0;
}

/* The validation's resolver (case_matrix_fn): the --block-matrix or
 * --slipper-matrix file whose SHA-256 is the name (ctx: the two, the
 * block's first). */
static int lookup(void *ctx, const char *sha256_hex, const void **data,
                  size_t *len, char *why, size_t cap)
{
    const struct solve_matrix *m = ctx, *given = NULL;
    int k, n = 0;

    for (k = 0; k < CASE_MATRIX_PARTS; k++) {
        if (m[k].path && !strcmp(m[k].sha256, sha256_hex)) {
            *data = m[k].data;
            *len = m[k].len;
            return CASE_MATRIX_FOUND;
        }
        if (m[k].path && n++ == 0)
            given = &m[k];
    }
    if (n == 0)
        snprintf(why, cap,
                 "names influence matrix %.64s: give its file with "
                 "--block-matrix FILE or --slipper-matrix FILE",
                 sha256_hex);
    else if (n == 1)
        snprintf(why, cap,
                 "names influence matrix %.64s, but the SHA-256 of %.60s "
                 "is %s",
                 sha256_hex, given->path, given->sha256);
    else /* the full names would not fit the message */
        snprintf(why, cap,
                 "names influence matrix %.64s, but the SHA-256 of the "
                 "--block-matrix file begins %.16s and that of the "
                 "--slipper-matrix file %.16s",
                 sha256_hex, m[0].sha256, m[1].sha256);
    return CASE_MATRIX_UNKNOWN;
}

/* Whether each matrix the canonical case names came with its own option
 * (the resolver found it among both files): 0, or EXIT_USAGE with the
 * reason printed. */
static int matrices_match(const char *path, const char *canonical,
                          const struct solve_matrix *m)
{
    static const char *const option[CASE_MATRIX_PARTS] = {"--block-matrix",
                                                          "--slipper-matrix"};
    char hex[DIGEST_SHA256_HEX];
    int k;

    for (k = 0; k < CASE_MATRIX_PARTS; k++) {
        if (!case_matrix_named(canonical, strlen(canonical),
                               case_matrix_part(k), hex, sizeof(hex)) ||
            (m[k].path && !strcmp(m[k].sha256, hex)))
            continue;
        fprintf(stderr,
                "%s: %s: names influence matrix %s: give its file with %s "
                "FILE\n",
                path, case_matrix_pointer(case_matrix_part(k)), hex, option[k]);
        return EXIT_USAGE;
    }
    return 0;
}

/* Runs the canonical case with the matrices m (the block's, the
 * slipper's) and writes its result; returns the exit code. */
static int solve(const char *path, const char *canonical, const char *out_path,
                 int fields, const struct solve_matrix *m)
{
    struct run_hooks hooks = {.progress = stop_hook,
                              .block_matrix = m[0].data,
                              .block_matrix_bytes = m[0].len,
                              .slipper_matrix = m[1].data,
                              .slipper_matrix_bytes = m[1].len};
    struct run_output out;
    struct run_error err;
    char *text = NULL;
    int rc;

    rc = run_case(canonical, strlen(canonical), &hooks, &out, &err);
    switch (rc) {
    case API_OK:
        break;
    case API_ESOLVE:
        fprintf(stderr, "%s: solve failed: %s\n", path, err.message);
        return EXIT_SOLVE;
    case API_EINVALID:
        fprintf(stderr, "%s: %s\n", path, err.message);
        return EXIT_USAGE;
    default:
        fprintf(stderr, "%s: %s\n", path, err.message);
        return 1;
    }
    text = run_output_json(&out, fields);
    run_output_free(&out);
    if (!text) {
        fprintf(stderr, "swashgap solve: out of memory\n");
        return 1;
    }
    if (out_path) {
        rc = cli_write_file(out_path, text, strlen(text), 1);
    } else {
        rc = puts(text) == EOF || fflush(stdout) ? 1 : 0;
        if (rc)
            fprintf(stderr, "swashgap solve: cannot write the result\n");
    }
    free(text);
    return rc;
}

int cmd_solve(int argc, char **argv)
{
    struct solve_args o;
    struct solve_matrix m[CASE_MATRIX_PARTS]; /* the block's, the slipper's */
    const char *paths[CASE_MATRIX_PARTS];
    struct case_limits limits = {0};
    struct api_errors errs;
    struct sigaction sa;
    char *buf = NULL, *canonical = NULL;
    size_t len = 0;
    int rc, k;

    memset(m, 0, sizeof(m));
    rc = parse_args(argc, argv, &o);
    if (rc)
        return rc < 0 ? 0 : rc;
    paths[0] = o.matrix_path;
    paths[1] = o.slipper_matrix_path;
    rc = cli_read_file(o.path, CLI_CASE_MAX_BYTES, "a case", &buf, &len);
    for (k = 0; k < CASE_MATRIX_PARTS && rc == 0; k++) {
        if (!paths[k])
            continue;
        m[k].path = paths[k];
        rc = cli_read_file(m[k].path, CASE_MATRIX_MAX_BYTES,
                           "an influence matrix", &m[k].data, &m[k].len);
        if (rc == 0)
            digest_sha256_hex(m[k].data, m[k].len, m[k].sha256);
    }
    if (rc)
        goto out;
    limits.max_seconds = o.max_s;
    limits.matrix = lookup;
    limits.matrix_ctx = m;
    rc = case_validate_limited(buf, len, &limits, &canonical, &errs);
    if (rc == API_EINVALID) {
        cli_print_errors(o.path, &errs);
        rc = EXIT_USAGE;
        goto out;
    }
    if (rc) {
        fprintf(stderr, "swashgap solve: out of memory\n");
        rc = 1;
        goto out;
    }
    rc = matrices_match(o.path, canonical, m);
    if (rc)
        goto out;
    memset(&sa, 0, sizeof(sa));
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    /* If this fails, Ctrl-C ends the process at once, as by default. */
    (void)sigaction(SIGINT, &sa, NULL);
    rc = solve(o.path, canonical, o.out_path, o.fields, m);
out:
    free(canonical);
    free(buf);
    for (k = 0; k < CASE_MATRIX_PARTS; k++)
        free(m[k].data);
    return rc;
}
