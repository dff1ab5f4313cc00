/*
 * fuzz.c: the checks shared by the fuzz targets (see fuzz.h).
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/case_model.h"
#include "fuzz.h"

void fuzz_fail(const char *fmt, ...)
{
    va_list ap;

    va_start(ap, fmt);
    fputs("fuzz: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    abort();
}

/* Whether word stands in s on its own (not inside a longer word). */
static int has_word(const char *s, const char *word)
{
    size_t n = strlen(word);
    const char *p;

    for (p = strstr(s, word); p; p = strstr(p + 1, word)) {
        int before = p > s && ((p[-1] >= 'a' && p[-1] <= 'z') ||
                               (p[-1] >= 'A' && p[-1] <= 'Z') || p[-1] == '_');
        int after = (p[n] >= 'a' && p[n] <= 'z') ||
                    (p[n] >= 'A' && p[n] <= 'Z') || p[n] == '_';

        if (!before && !after)
            return 1;
    }
    return 0;
}

/* detail without its quoted parts (the user's own text, a key or a
 * value, may hold any word). */
static void unquoted(char *out, size_t size, const char *detail)
{
    size_t n = 0;
    int quoted = 0;

    for (; *detail && n + 1 < size; detail++) {
        if (*detail == '"')
            quoted = !quoted;
        else if (!quoted)
            out[n++] = *detail;
    }
    out[n] = '\0';
}

void fuzz_check_errors(const struct api_errors *e)
{
    char d[sizeof(e->e[0].detail)];
    int k;

    if (e->syntax) {
        if (!e->detail[0] || e->line < 1 || e->column < 1)
            fuzz_fail("a syntax error without a reason or a position");
        return;
    }
    for (k = 0; k < e->n; k++) {
        const char *p = e->e[k].pointer;

        if (p[0] && p[0] != '/')
            fuzz_fail("error %d: pointer \"%s\" is not a JSON pointer", k, p);
        if (!e->e[k].detail[0])
            fuzz_fail("error %d at \"%s\" says nothing", k, p);
        unquoted(d, sizeof(d), e->e[k].detail);
        if (has_word(d, "nan") || has_word(d, "inf") || strstr(d, "2147483648"))
            fuzz_fail("error %d at \"%s\" shows a broken number: %s", k, p,
                      e->e[k].detail);
    }
}

/* The solver's view of a parsed case: what run_case() builds from it. */
static void solver_view(const struct case_model *m)
{
    struct cycle_machine mc;
    struct cycle_operating op;
    struct cycle_numerics nu;
    struct piston_geometry pg;
    struct piston_state ps;
    struct slipper_geometry sg;
    struct slipper_state ss;
    struct block_geometry bg;
    struct block_state bs;
    struct fluid f;
    struct film_options fo;
    int ni, nj, k;

    case_model_fluid(m, &f);
    case_model_film_options(m, &fo);
    for (k = CASE_PISTON; k <= CASE_BLOCK; k++)
        case_model_grid(m, k, &ni, &nj);
    if (m->analysis == CASE_CYCLE) {
        case_model_cycle(m, &mc, &op, &nu);
        return;
    }
    switch (m->interface) {
    case CASE_PISTON:
        case_model_piston(m, &pg, &ps);
        break;
    case CASE_SLIPPER:
        case_model_slipper(m, &sg, &ss);
        break;
    default:
        case_model_block(m, &bg, &bs);
        break;
    }
}

int fuzz_case(const char *text, size_t len)
{
    struct api_errors e, e2;
    struct case_model m;
    char *canonical = NULL, *again = NULL;
    int rc = case_validate(text, len, &canonical, &e), rc2;

    if (rc == API_EINVALID) {
        fuzz_check_errors(&e);
        return rc;
    }
    if (rc != API_OK)
        fuzz_fail("case_validate returned %d", rc);
    rc2 = case_validate(canonical, strlen(canonical), &again, &e2);
    if (rc2 != API_OK)
        fuzz_fail("the canonical case is refused (%d): %s: %s\n%s", rc2,
                  e2.n ? e2.e[0].pointer : "", e2.n ? e2.e[0].detail : "",
                  canonical);
    if (strcmp(canonical, again))
        fuzz_fail("canonical form is not stable:\n%s\n%s", canonical, again);
    if (case_model_parse(canonical, strlen(canonical), &m, &e2) != API_OK)
        fuzz_fail("case_model_parse refuses the canonical case");
    solver_view(&m);
    free(canonical);
    free(again);
    return rc;
}
