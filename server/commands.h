/*
 * commands.h: the subcommands of the `swashgap` program. Each lives in its
 * own file server/cmd_NAME.c and is one row of main.c's table; each takes
 * its own argv (argv[0] is the subcommand) and returns the process exit
 * code: 0 ok, 1 failure, 2 bad input or usage, 3 a solve that failed.
 */
#ifndef SWASHGAP_COMMANDS_H
#define SWASHGAP_COMMANDS_H

#define EXIT_USAGE 2
#define EXIT_SOLVE 3

int cmd_solve(int argc, char **argv);
int cmd_matrix(int argc, char **argv);
int cmd_serve(int argc, char **argv);
int cmd_worker(int argc, char **argv);
int cmd_token(int argc, char **argv);

#endif
