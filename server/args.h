/*
 * args.h: the options of a subcommand, as one table: "--name value",
 * "--name=value" or "--flag", each written into its variable, with the
 * usage text made from the same table. Integers are read with strtol and
 * checked against their range; anything else is a usage error.
 */
#ifndef SWASHGAP_ARGS_H
#define SWASHGAP_ARGS_H

#include <stdio.h>

enum args_type { ARGS_STR, ARGS_INT, ARGS_FLAG };

struct args_opt {
    const char *name; /* without "--" */
    enum args_type type;
    void *ptr;   /* const char **, int * or int * (flag) */
    long lo, hi; /* ARGS_INT range */
    const char *help;
};

/* Parses argv[1..argc) (argv[0] is the subcommand) against opts (ended
 * by a NULL name). Positional arguments are collected into pos (room for
 * max_pos; *n_pos gets the count). Returns 0, 1 if --help was asked (the
 * usage was printed on stdout), or 2 after printing a usage error. */
int args_parse(int argc, char **argv, const struct args_opt *opts,
               const char *synopsis, char **pos, int max_pos, int *n_pos);

/* Prints "usage: swashgap SYNOPSIS" and the options. */
void args_usage(FILE *f, const char *synopsis, const struct args_opt *opts);

#endif
