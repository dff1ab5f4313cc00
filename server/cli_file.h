/*
 * cli_file.h: the files of the one-shot commands (`swashgap solve`,
 * `swashgap matrix`): a whole input file read at once, bounded; the
 * output written whole or not at all; a case's errors printed one a line.
 *
 * Messages go to stderr, prefixed with the file's name so that editors
 * can jump to it. Thread safety: none needed (one command a process).
 */
#ifndef SWASHGAP_CLI_FILE_H
#define SWASHGAP_CLI_FILE_H

#include <stddef.h>

#include "api/case.h"

#define CLI_CASE_MAX_BYTES ((size_t)8 << 20) /* 8 MiB: a case file */

/* Reads the whole file (or stdin for "-") into *buf (malloc'd, with a
 * '\0' after its len bytes), at most max bytes (what names the file's
 * kind in the message). Returns 0, or an exit code (commands.h) with the
 * reason printed. */
int cli_read_file(const char *path, size_t max, const char *what, char **buf,
                  size_t *len);

/* Writes len bytes of data (and a newline if newline) to path through
 * path.tmp and a rename, so that a failure never leaves half a file.
 * Returns 0 or 1 with the reason printed. */
int cli_write_file(const char *path, const void *data, size_t len, int newline);

/* Prints the validation's errors of the case at path, one a line. */
void cli_print_errors(const char *path, const struct api_errors *e);

#endif
