/*
 * args.c: table-driven subcommand options (see args.h).
 */
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"

void args_usage(FILE *f, const char *synopsis, const struct args_opt *opts)
{
    const struct args_opt *o;
    char left[48];

    fprintf(f, "usage: swashgap %s\n\noptions:\n", synopsis);
    for (o = opts; o->name; o++) {
        snprintf(left, sizeof(left), "--%s%s", o->name,
                 o->type == ARGS_FLAG  ? ""
                 : o->type == ARGS_INT ? " N"
                                       : " TEXT");
        fprintf(f, "  %-24s %s\n", left, o->help);
    }
}

static int set_value(const struct args_opt *o, const char *v)
{
    char *end;
    long x;

    if (o->type == ARGS_STR) {
        *(const char **)o->ptr = v;
        return 0;
    }
    errno = 0;
    x = strtol(v, &end, 10);
    if (errno || end == v || *end || x < o->lo || x > o->hi) {
        fprintf(stderr, "swashgap: --%s wants an integer in [%ld, %ld]\n",
                o->name, o->lo, o->hi);
        return -1;
    }
    *(int *)o->ptr = (int)x;
    return 0;
}

int args_parse(int argc, char **argv, const struct args_opt *opts,
               const char *synopsis, char **pos, int max_pos, int *n_pos)
{
    int k;

    *n_pos = 0;
    for (k = 1; k < argc; k++) {
        const char *a = argv[k], *eq, *v;
        const struct args_opt *o;
        size_t n;

        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            args_usage(stdout, synopsis, opts);
            return 1;
        }
        if (strncmp(a, "--", 2)) {
            if (*n_pos >= max_pos) {
                fprintf(stderr, "swashgap: unexpected argument '%s'\n", a);
                return 2;
            }
            pos[(*n_pos)++] = argv[k];
            continue;
        }
        eq = strchr(a, '=');
        n = eq ? (size_t)(eq - a - 2) : strlen(a + 2);
        for (o = opts; o->name; o++)
            if (strlen(o->name) == n && !strncmp(o->name, a + 2, n))
                break;
        if (!o->name) {
            fprintf(stderr, "swashgap: unknown option '%s'\n\n", a);
            args_usage(stderr, synopsis, opts);
            return 2;
        }
        if (o->type == ARGS_FLAG) {
            if (eq) {
                fprintf(stderr, "swashgap: --%s takes no value\n", o->name);
                return 2;
            }
            *(int *)o->ptr = 1;
            continue;
        }
        v = eq ? eq + 1 : (k + 1 < argc ? argv[++k] : NULL);
        if (!v) {
            fprintf(stderr, "swashgap: --%s needs a value\n", o->name);
            return 2;
        }
        if (set_value(o, v) != 0)
            return 2;
    }
    return 0;
}
