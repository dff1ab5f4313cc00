/*
 * fuzz.c: the checks shared by the fuzz targets (see fuzz.h).
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/case_cost.h"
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

/* Whether word occurs in text[0..len) (the user may have written it). */
static int in_input(const char *text, size_t len, const char *word)
{
    size_t n = strlen(word), k;

    for (k = 0; k + n <= len; k++)
        if (!memcmp(text + k, word, n))
            return 1;
    return 0;
}

/* A word of broken arithmetic in the detail that the input does not
 * hold, or NULL. */
static const char *broken(const char *d, const char *text, size_t len)
{
    static const char *const words[] = {"nan", "inf"};
    size_t k;

    for (k = 0; k < 2; k++)
        if (has_word(d, words[k]) && !in_input(text, len, words[k]))
            return words[k];
    if (strstr(d, "2147483648") && !in_input(text, len, "2147483648"))
        return "2147483648";
    return NULL;
}

void fuzz_check_errors(const struct api_errors *e, const char *text, size_t len)
{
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
        if (broken(e->e[k].detail, text, len))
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
        if (!isfinite(mc.contact_stiffness_Pa_m) ||
            !isfinite(nu.film.contact_stiffness_Pa_m))
            fuzz_fail("a valid cycle has a contact stiffness of %g",
                      mc.contact_stiffness_Pa_m);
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
    struct case_cost c;
    double cost;
    char *canonical = NULL, *again = NULL;
    int rc = case_validate(text, len, &canonical, &e), rc2;

    if (rc == API_EINVALID) {
        fuzz_check_errors(&e, text, len);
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
    cost = case_cost_estimate(&m, &c);
    if (!(cost >= 0 && cost <= CASE_DEFAULT_MAX_SECONDS))
        fuzz_fail("a case estimated at %g s was accepted", cost);
    free(canonical);
    free(again);
    return rc;
}
