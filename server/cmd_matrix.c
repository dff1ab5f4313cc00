/*
 * cmd_matrix.c: `swashgap matrix CASE.json --part block|slipper --out
 * FILE`: writes the built-in half-space of one gap's faces, on the
 * case's grid and with its moduli, as an influence matrix file
 * (solver/deflection.h; docs/case-format.md, "A finite-element matrix"):
 * the grid, the faces across and the format that an engineer's
 * finite-element matrix of the real part must have, and a baseline to
 * compare one with. The file is not a case's input as it is: a case
 * naming it runs the half-space's coefficients (for the block without the
 * kidneys' and ports' shares, case_matrix_halfspace()).
 *
 * Streams: the file goes to FILE (through FILE.tmp and a rename); one line
 * on stderr says what was written (bytes, grid, extra loads, SHA-256, the
 * name a case gives it). Exit codes (commands.h): 0 ok, 1 a failure of
 * the program (memory, files), 2 bad input or usage.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/case.h"
#include "api/case_matrix.h"
#include "api/case_model.h"
#include "cli_file.h"
#include "commands.h"
#include "digest.h"

struct matrix_args {
    const char *path, *out_path;
    int part; /* CASE_BLOCK, CASE_SLIPPER; -1: not given */
};

static void usage(FILE *out)
{
    fprintf(out, "usage: swashgap matrix CASE.json --part block|slipper --out "
                 "FILE\n\n"
                 "Writes the built-in elastic half-space of the block gap's or "
                 "the slipper\ngap's faces, on the case's grid "
                 "(numerics.grid) and with its moduli\n(machine.deformation, "
                 "which must be enabled), as an influence matrix\nfile "
                 "(docs/case-format.md): the grid and the format a "
                 "finite-element\nmatrix of the real part must have, and a "
                 "baseline to compare it with.\nCASE.json may be '-' for "
                 "standard input.\n\n"
                 "  --part PART   block or slipper (the slipper's file has its "
                 "pocket's column)\n"
                 "  --out FILE    where the file goes\n"
                 "  -h, --help    this text\n\n"
                 "exit status: 0 ok, 1 failure, 2 bad case or usage\n");
}

static int parse_args(int argc, char **argv, struct matrix_args *o)
{
    int a;

    memset(o, 0, sizeof(*o));
    o->part = -1;
    for (a = 1; a < argc; a++) {
        if (!strcmp(argv[a], "-h") || !strcmp(argv[a], "--help")) {
            usage(stdout);
            return -1;
        } else if (!strcmp(argv[a], "--out") && a + 1 < argc) {
            o->out_path = argv[++a];
        } else if (!strcmp(argv[a], "--part") && a + 1 < argc) {
            a++;
            if (!strcmp(argv[a], "block")) {
                o->part = CASE_BLOCK;
            } else if (!strcmp(argv[a], "slipper")) {
                o->part = CASE_SLIPPER;
            } else {
                fprintf(stderr,
                        "swashgap matrix: --part is block or slipper (the "
                        "gaps with elastic faces), not '%s'\n",
                        argv[a]);
                return EXIT_USAGE;
            }
        } else if (argv[a][0] == '-' && argv[a][1] != '\0') {
            fprintf(stderr, "swashgap matrix: unknown option '%s'\n", argv[a]);
            return EXIT_USAGE;
        } else if (o->path) {
            fprintf(stderr, "swashgap matrix: one case at a time\n");
            return EXIT_USAGE;
        } else {
            o->path = argv[a];
        }
    }
    if (!o->path || o->part < 0 || !o->out_path) {
        if (o->path)
            fprintf(stderr, "swashgap matrix: %s\n",
                    o->part < 0 ? "--part block|slipper is needed"
                                : "--out FILE is needed (the file is binary)");
        else
            usage(stderr);
        return EXIT_USAGE;
    }
    return 0;
}

/* The half-space file of part of the case text[0..len), written to
 * o->out_path; returns the exit code. */
static int write_halfspace(const struct matrix_args *o, const char *text,
                           size_t len)
{
    struct case_model *m = malloc(sizeof(*m));
    struct api_errors *errs = malloc(sizeof(*errs));
    struct case_matrix_info info;
    unsigned char *file = NULL;
    char hex[DIGEST_SHA256_HEX], msg[256];
    size_t bytes = 0;
    int rc = 1;

    if (!m || !errs) {
        fprintf(stderr, "swashgap matrix: out of memory\n");
        goto out;
    }
    rc = case_model_parse(text, len, m, errs);
    if (rc == API_OK)
        rc = case_matrix_halfspace(m, o->part, &file, &bytes, errs);
    if (rc == API_EINVALID) {
        cli_print_errors(o->path, errs);
        rc = EXIT_USAGE;
        goto out;
    }
    if (rc != API_OK) {
        fprintf(stderr, "swashgap matrix: out of memory\n");
        rc = 1;
        goto out;
    }
    rc = cli_write_file(o->out_path, file, bytes, 0);
    if (rc)
        goto out;
    /* the file as the service will describe it */
    if (case_matrix_describe(file, bytes, &info, msg, sizeof(msg)) == API_OK) {
        digest_sha256_hex(file, bytes, hex);
        fprintf(stderr,
                "%s: %zu bytes, the %s gap's half-space on a %s grid of "
                "%dx%d cells, %d extra load%s; its name (%s): %s\n",
                o->out_path, bytes, case_model_interface_name(o->part),
                info.kind ? "polar" : "unwrapped", info.ni, info.nj,
                info.n_extra, info.n_extra == 1 ? "" : "s",
                case_matrix_pointer(o->part) + 1, hex);
    }
out:
    free(file);
    free(m);
    free(errs);
    return rc;
}

int cmd_matrix(int argc, char **argv)
{
    struct matrix_args o;
    struct case_limits limits = {0};
    struct api_errors errs;
    char *buf = NULL, *canonical = NULL;
    size_t len = 0;
    int rc;

    rc = parse_args(argc, argv, &o);
    if (rc)
        return rc < 0 ? 0 : rc;
    rc = cli_read_file(o.path, CLI_CASE_MAX_BYTES, "a case", &buf, &len);
    if (rc)
        goto out;
    /* the case as the solver would take it (its cost not bounded, the
     * matrices it may name not looked up: the half-space is the file) */
    rc = case_validate_limited(buf, len, &limits, &canonical, &errs);
    if (rc == API_EINVALID) {
        cli_print_errors(o.path, &errs);
        rc = EXIT_USAGE;
    } else if (rc) {
        fprintf(stderr, "swashgap matrix: out of memory\n");
        rc = 1;
    } else {
        rc = write_halfspace(&o, canonical, strlen(canonical));
    }
out:
    free(canonical);
    free(buf);
    return rc;
}
