/*
 * args_file.h: a subcommand's options read from a file, as args_parse()
 * reads them from the command line.
 *
 * One option a line: "name = value" (the option's name without "--";
 * the value is the rest of the line, blanks around it trimmed, no
 * quoting) or "name" alone for a flag; blank lines and lines that start
 * with '#' are skipped. The file's options come first and the command
 * line's after them, so that the command line wins.
 */
#ifndef SWASHGAP_ARGS_FILE_H
#define SWASHGAP_ARGS_FILE_H

struct args_file {
    int argc;
    char **argv; /* argv[0], the file's options, the command line's */
    char *text;  /* the file, cut into the values argv points to */
    char *keys;  /* the "--name" strings argv points to */
};

/* Finds "--NAME FILE" or "--NAME=FILE" in argv[1..argc) and, if it is
 * there, reads FILE's options into f->argv ahead of the command line's
 * (the --NAME option itself stays, for args_parse() to accept); without
 * it f->argv is the command line. Returns 0, or -1 after printing what
 * is wrong (file unreadable, a line that is not an option, --NAME inside
 * the file). Free with args_file_free(). */
int args_file_load(int argc, char **argv, const char *name,
                   struct args_file *f);
void args_file_free(struct args_file *f);

#endif
