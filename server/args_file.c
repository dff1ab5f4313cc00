/*
 * args_file.c: options from a file (see args_file.h).
 *
 * Invariant: every string of f->argv points into the command line, into
 * f->text (values) or into f->keys ("--name"), which live as long as f.
 */
#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "args_file.h"

#define FILE_CAP (1024 * 1024)

static char *trim(char *s)
{
    char *end;

    while (isspace((unsigned char)*s))
        s++;
    end = s + strlen(s);
    while (end > s && isspace((unsigned char)end[-1]))
        *--end = '\0';
    return s;
}

static char *read_all(const char *path)
{
    FILE *fp = fopen(path, "r");
    char *text;
    size_t n;

    if (!fp)
        return NULL;
    text = malloc(FILE_CAP + 1);
    if (!text) {
        fclose(fp);
        errno = ENOMEM;
        return NULL;
    }
    n = fread(text, 1, FILE_CAP + 1, fp);
    if (ferror(fp) || n > FILE_CAP) {
        int e = ferror(fp) ? EIO : EFBIG;

        fclose(fp);
        free(text);
        errno = e;
        return NULL;
    }
    fclose(fp);
    text[n] = '\0';
    return text;
}

/* Where --name's value stands in argv, or NULL. */
static const char *find_path(int argc, char **argv, const char *name)
{
    size_t n = strlen(name);
    int k;

    for (k = 1; k < argc; k++) {
        const char *a = argv[k];

        if (strncmp(a, "--", 2) || strncmp(a + 2, name, n))
            continue;
        if (a[2 + n] == '=')
            return a + 3 + n;
        if (a[2 + n] == '\0' && k + 1 < argc)
            return argv[k + 1];
    }
    return NULL;
}

/* Cuts f->text into "--name" and value strings at f->argv[f->argc...]. */
static int parse_lines(struct args_file *f, const char *path, const char *name)
{
    char *line = f->text, *next, *k = f->keys;
    int no = 0;

    for (; line && *line; line = next) {
        char *eq, *key, *value = NULL;

        no++;
        next = strchr(line, '\n');
        if (next)
            *next++ = '\0';
        key = trim(line);
        if (!*key || *key == '#')
            continue;
        eq = strchr(key, '=');
        if (eq) {
            *eq = '\0';
            value = trim(eq + 1);
            key = trim(key);
        }
        if (!*key || strspn(key, "abcdefghijklmnopqrstuvwxyz0123456789-") !=
                         strlen(key)) {
            fprintf(stderr,
                    "swashgap: %s:%d: not an option: \"name = value\" or "
                    "\"name\"\n",
                    path, no);
            return -1;
        }
        if (!strcmp(key, name)) {
            fprintf(stderr, "swashgap: %s:%d: --%s in its own file\n", path, no,
                    name);
            return -1;
        }
        /* keys holds 3 bytes more than each line of the file */
        f->argv[f->argc++] = k;
        k += snprintf(k, strlen(key) + 3, "--%s", key) + 1;
        if (value)
            f->argv[f->argc++] = value;
    }
    return 0;
}

int args_file_load(int argc, char **argv, const char *name, struct args_file *f)
{
    const char *path = find_path(argc, argv, name);
    size_t lines = 0;
    char *p;
    int k;

    memset(f, 0, sizeof(*f));
    if (path) {
        f->text = read_all(path);
        if (!f->text) {
            fprintf(stderr, "swashgap: --%s %s: %s\n", name, path,
                    strerror(errno));
            return -1;
        }
        for (p = f->text; *p; p++)
            lines += *p == '\n';
    }
    /* each line gives two strings at most */
    f->argv = calloc((size_t)argc + 2 * (lines + 1) + 1, sizeof(*f->argv));
    f->keys = malloc((path ? strlen(f->text) : 0) + 3 * (lines + 1) + 1);
    if (!f->argv || !f->keys) {
        args_file_free(f);
        return -1;
    }
    f->argv[f->argc++] = argv[0];
    if (path && parse_lines(f, path, name) != 0) {
        args_file_free(f);
        return -1;
    }
    for (k = 1; k < argc; k++)
        f->argv[f->argc++] = argv[k];
    return 0;
}

void args_file_free(struct args_file *f)
{
    free(f->argv);
    free(f->keys);
    free(f->text);
    memset(f, 0, sizeof(*f));
}
