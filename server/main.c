/*
 * main.c: the `swashgap` program: one table of subcommands.
 *   swashgap --help | swashgap help COMMAND | swashgap COMMAND --help
 */
#include <stdio.h>
#include <string.h>

#include "commands.h"

static const struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} commands[] = {
    {"solve", cmd_solve, "solve one case and print its result as JSON"},
    {"matrix", cmd_matrix,
     "write a gap's built-in half-space as an influence matrix file"},
    {"serve", cmd_serve, "run the HTTP service with its local workers"},
    {"worker", cmd_worker, "run jobs for a service (local or on a cluster)"},
    {"token", cmd_token, "create, list or revoke bearer tokens"},
};

#define NCOMMANDS (sizeof(commands) / sizeof(commands[0]))

static void usage(FILE *out)
{
    size_t k;

    fprintf(out, "usage: swashgap COMMAND [ARGS]\n\n"
                 "Lubricating gaps of swash plate axial piston machines.\n\n"
                 "commands:\n");
    for (k = 0; k < NCOMMANDS; k++)
        fprintf(out, "  %-8s %s\n", commands[k].name, commands[k].summary);
    fprintf(out, "\n'swashgap COMMAND --help' describes one command.\n");
}

int main(int argc, char **argv)
{
    size_t k;
    char *help_argv[3];

    if (argc < 2) {
        usage(stderr);
        return EXIT_USAGE;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(argv[1], "help") && argc >= 3) {
        help_argv[0] = argv[2];
        help_argv[1] = "--help";
        help_argv[2] = NULL;
        argv = help_argv;
        argc = 2;
        for (k = 0; k < NCOMMANDS; k++)
            if (!strcmp(argv[0], commands[k].name))
                return commands[k].run(argc, argv);
    } else {
        for (k = 0; k < NCOMMANDS; k++)
            if (!strcmp(argv[1], commands[k].name))
                return commands[k].run(argc - 1, argv + 1);
    }
    fprintf(stderr, "swashgap: unknown command '%s'\n\n",
            argc >= 2 ? argv[argc == 2 && argv == help_argv ? 0 : 1] : "");
    usage(stderr);
    return EXIT_USAGE;
}
