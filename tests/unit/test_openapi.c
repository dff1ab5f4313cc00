/*
 * test_openapi.c: the three statements of the case format kept in step
 * (issue 9): the spec tables of api/case_model.c, which the parser and
 * the canonical writer follow; api/openapi.json, whose case and summary
 * schemas are generated from those tables (api/openapi_gen.c, make
 * openapi); and docs/case-format.md, written by hand, whose tables must
 * give every key of every table with its range, default and unit. Also:
 * the example cases validate against the document's Case schema, and the
 * summaries the solver writes against GapSummary and CycleSummary.
 */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "api/case_model.h"
#include "api/openapi_gen.h"
#include "api/run.h"
#include "api/spec.h"
#include "suites.h"
#include "testcase.h"
#include "testrepo.h"
#include "tests/integration/openapi_check.h"

static char *repo_file(const char *rel, size_t *len)
{
    char path[4096], *text;

    ck_assert_int_eq(test_repo_path(path, sizeof(path), rel), 0);
    text = test_read_file(path, len);
    ck_assert_msg(text != NULL, "cannot read %s", path);
    return text;
}

/* ---- the document is what the tables make of it ------------------------ */

START_TEST(openapi_json_is_generated_from_the_tables)
{
    size_t len, line = 1, k;
    char *text = repo_file("api/openapi.json", &len), *made = NULL;

    ck_assert_int_eq(openapi_gen_update(text, len, &made), API_OK);
    for (k = 0; text[k] && text[k] == made[k]; k++)
        if (text[k] == '\n')
            line++;
    ck_assert_msg(text[k] == made[k],
                  "api/openapi.json differs from what the tables make of it "
                  "from line %zu on: run `make openapi` (and commit it)",
                  line);
    /* the generator is idempotent */
    free(text);
    text = made;
    ck_assert_int_eq(openapi_gen_update(text, strlen(text), &made), API_OK);
    ck_assert_str_eq(made, text);
    free(made);
    free(text);
}
END_TEST

/* ---- cases and summaries against the document --------------------------- */

static void valid(struct openapi *o, const char *schema, const char *json,
                  const char *what)
{
    char msg[512];

    ck_assert_msg(openapi_check_schema(o, schema, json, msg, sizeof(msg)) == 0,
                  "%s against %s: %s", what, schema, msg);
}

static void invalid(struct openapi *o, const char *schema, const char *json,
                    const char *what)
{
    char msg[512];

    ck_assert_msg(openapi_check_schema(o, schema, json, msg, sizeof(msg)) != 0,
                  "%s passes %s", what, schema);
}

START_TEST(cases_validate_against_the_case_schema)
{
    static const char *const examples[] = {
        "api/examples/gap-piston.json", "api/examples/gap-slipper.json",
        "api/examples/gap-block.json", "api/examples/reference-75cc.json"};
    struct openapi *o = openapi_load();
    char *text, *canonical, *t;
    size_t k;

    ck_assert_ptr_nonnull(o);
    for (k = 0; k < sizeof(examples) / sizeof(examples[0]); k++) {
        text = repo_file(examples[k], NULL);
        valid(o, "Case", text, examples[k]);
        canonical = test_expect_valid(text);
        valid(o, "Case", canonical, "its canonical form");
        free(canonical);
        free(text);
    }
    /* the schema says what the tables say: a range, a type, a key */
    t = test_case_edit(test_case_piston, "/machine/piston/clearance_m", "0",
                       NULL);
    invalid(o, "Case", t, "a clearance of 0 (the bound is open)");
    free(t);
    t = test_case_edit(test_case_piston, "/numerics",
                       "{\"grid\": {\"piston\": [4, 16]}}", NULL);
    invalid(o, "Case", t, "4 cells around");
    free(t);
    t = test_case_edit(test_case_piston, "/numerics",
                       "{\"cavitation\": \"gümbel\"}", NULL);
    invalid(o, "Case", t, "an unknown cavitation model");
    free(t);
    t = test_case_edit(test_case_piston, "/machine/piston/clerance_m", "1e-5",
                       NULL);
    invalid(o, "Case", t, "a misspelt key");
    free(t);
    openapi_free(o);
}
END_TEST

/* Runs json; checks its summary against schema. */
static void summary_of(struct openapi *o, const char *json, const char *schema)
{
    struct run_output out;
    struct run_error err;
    int rc = run_case(json, strlen(json), NULL, &out, &err);

    ck_assert_msg(rc == API_OK, "run_case: %s", err.message);
    valid(o, schema, out.summary_json, "the summary");
    run_output_free(&out);
}

START_TEST(summaries_validate_against_their_schemas)
{
    static const char *const gaps[] = {"api/examples/gap-piston.json",
                                       "api/examples/gap-slipper.json",
                                       "api/examples/gap-block.json"};
    struct openapi *o = openapi_load();
    char *text, *canonical, *t;
    size_t k;

    ck_assert_ptr_nonnull(o);
    for (k = 0; k < 3; k++) {
        text = repo_file(gaps[k], NULL);
        canonical = test_expect_valid(text);
        summary_of(o, canonical, "GapSummary");
        free(canonical);
        /* thermal: with the energy balance */
        t = test_case_edit(text, "/numerics/thermal", "true", "/numerics/walls",
                           "\"isothermal\"", NULL);
        canonical = test_expect_valid(t);
        summary_of(o, canonical, "GapSummary");
        free(canonical);
        free(t);
        free(text);
    }
    /* a short cycle: coarse grids and steps, any periodicity settles */
    text = repo_file("api/examples/reference-75cc.json", NULL);
    t = test_case_edit(text, "/numerics/grid",
                       "{\"piston\": [16, 8], \"slipper\": [16, 6], "
                       "\"block\": [48, 12]}",
                       "/numerics/step_deg", "10", "/numerics/thermal", "false",
                       "/numerics/revolutions", "2",
                       "/numerics/max_revolutions", "4",
                       "/numerics/periodic_tolerance", "1",
                       "/numerics/fields_every_deg", "0", NULL);
    canonical = test_expect_valid(t);
    summary_of(o, canonical, "CycleSummary");
    free(canonical);
    free(t);
    free(text);
    openapi_free(o);
}
END_TEST

/* ---- docs/case-format.md agrees with the tables ------------------------ */

#define MAX_COLS 8

struct doc_table {
    char cols[MAX_COLS][24];
    int n;
};

/* Copies s with U+2212 as '-', degree and superscripts as ASCII: the
 * document is for people, the tables for the program. */
static void normalise(char *out, size_t size, const char *s)
{
    static const char *const from[] = {"\xe2\x88\x92",
                                       "\xc2\xb0"
                                       "C",
                                       "\xc2\xb3", "\xc2\xb2"};
    static const char *const to[] = {"-", "degC", "3", "2"};
    size_t n = 0, k;

    while (*s && n + 5 < size) {
        for (k = 0; k < 4; k++)
            if (!strncmp(s, from[k], strlen(from[k])))
                break;
        if (k < 4) {
            memcpy(out + n, to[k], strlen(to[k]));
            n += strlen(to[k]);
            s += strlen(from[k]);
        } else {
            out[n++] = *s++;
        }
    }
    out[n] = '\0';
}

/* The cells of a table row "| a | b |" into cells (at most MAX_COLS). */
static int split_row(char *line, char cells[MAX_COLS][600])
{
    char *p = line + 1, *bar;
    int n = 0;

    while (n < MAX_COLS && (bar = strchr(p, '|')) != NULL) {
        size_t len = (size_t)(bar - p);

        while (len && p[0] == ' ') {
            p++;
            len--;
        }
        while (len && p[len - 1] == ' ')
            len--;
        snprintf(cells[n++], 600, "%.*s", (int)len, p);
        p = bar + 1;
    }
    return n;
}

static int column(const struct doc_table *t, const char *name)
{
    int k;

    for (k = 0; k < t->n; k++)
        if (!strcmp(t->cols[k], name))
            return k;
    return -1;
}

static int same(double a, double b)
{
    return a == b || fabs(a - b) <= 1e-12 * fabs(b);
}

/* The first interval "(a, b]" or "a..b" from *s on; advances *s. */
static int interval(const char **s, double *lo, double *hi, int *open_lo,
                    int *open_hi)
{
    const char *p;
    char *end;

    for (p = *s; *p; p++) {
        if (*p == '(' || *p == '[') {
            *lo = strtod(p + 1, &end);
            if (end == p + 1 || strncmp(end, ", ", 2))
                continue;
            *hi = strtod(end + 2, &end);
            if (*end != ')' && *end != ']')
                continue;
            *open_lo = *p == '(';
            *open_hi = *end == ')';
            *s = end + 1;
            return 1;
        }
        if ((*p == '-' || (*p >= '0' && *p <= '9')) &&
            (p == *s || p[-1] == ' ')) {
            /* integers: strtod would read "3." of "3..15" */
            *lo = (double)strtol(p, &end, 10);
            if (end == p || strncmp(end, "..", 2))
                continue;
            *hi = (double)strtol(end + 2, &end, 10);
            *open_lo = *open_hi = 0;
            *s = end;
            return 1;
        }
    }
    return 0;
}

static void check_range(const struct spec_field *f, const char *cell,
                        const char *where)
{
    double lo, hi;
    int open_lo, open_hi, k, n = f->bounds ? f->len : 1;
    const char *s = cell;

    if (f->type != SPEC_NUMBER && f->type != SPEC_INTEGER)
        return;
    for (k = 0; k < n; k++) {
        double want_lo = f->bounds ? f->bounds[k][0] : f->min;
        double want_hi = f->bounds ? f->bounds[k][1] : f->max;
        int want_open_lo = !f->bounds && (f->flags & SPEC_MIN_OPEN);
        int want_open_hi = !f->bounds && (f->flags & SPEC_MAX_OPEN);

        ck_assert_msg(interval(&s, &lo, &hi, &open_lo, &open_hi),
                      "%s: no range in \"%s\"", where, cell);
        ck_assert_msg(same(lo, want_lo) && same(hi, want_hi) &&
                          open_lo == want_open_lo && open_hi == want_open_hi,
                      "%s: the document says \"%s\", the table %s%g, %g%s",
                      where, cell, want_open_lo ? "(" : "[", want_lo, want_hi,
                      want_open_hi ? ")" : "]");
    }
}

static void check_default(const struct spec_field *f, const char *cell,
                          const char *where)
{
    char want[160];
    int k, n = f->len > 0 ? f->len : 1;
    size_t used;

    if (f->flags & SPEC_REQUIRED) {
        ck_assert_msg(!strncmp(cell, "required", 8),
                      "%s: required in the table, \"%s\" in the document",
                      where, cell);
        return;
    }
    if ((f->flags & (SPEC_OPTIONAL | SPEC_NULLABLE)) || f->choose ||
        f->type == SPEC_OBJECT || f->len == SPEC_VARLEN)
        return;
    switch (f->type) {
    case SPEC_NUMBER:
    case SPEC_INTEGER:
        if (f->len == 0) {
            ck_assert_msg(same(strtod(cell, NULL), f->def),
                          "%s: default %g in the table, \"%s\" in the "
                          "document",
                          where, f->def, cell);
            return;
        }
        used = (size_t)snprintf(want, sizeof(want), "[");
        for (k = 0; k < n; k++)
            used += (size_t)snprintf(want + used, sizeof(want) - used, "%s%g",
                                     k ? ", " : "",
                                     f->def_array ? f->def_array[k] : 0.0);
        snprintf(want + used, sizeof(want) - used, "]");
        break;
    case SPEC_BOOL:
        snprintf(want, sizeof(want), "`%s`", f->def ? "true" : "false");
        break;
    case SPEC_ENUM:
        snprintf(want, sizeof(want), "`\"%s\"`", f->names[(int)f->def]);
        break;
    case SPEC_STRING:
        snprintf(want, sizeof(want), "`\"%s\"`", f->def_str);
        break;
    default:
        return;
    }
    ck_assert_msg(!strncmp(cell, want, strlen(want)),
                  "%s: default %s in the table, \"%s\" in the document", where,
                  want, cell);
}

static void check_unit(const struct spec_field *f, const char *cell,
                       const char *where)
{
    const char *p;
    size_t n;

    if (!f->unit || !f->unit[0] || !strcmp(f->unit, "1") ||
        !strcmp(f->unit, "cells"))
        return;
    n = strlen(f->unit);
    for (p = strstr(cell, f->unit); p; p = strstr(p + 1, f->unit))
        if ((p == cell || strchr(" ,(", p[-1])) && strchr(" ,)", p[n]))
            return;
    ck_assert_msg(0, "%s: unit %s in the table, \"%s\" in the document", where,
                  f->unit, cell);
}

/* The spec object a heading of the document describes, or NULL. */
static const struct spec_object *section(const char *h2, const char *h3,
                                         struct case_model *m)
{
    const struct spec_object *o = case_model_spec();
    char path[96], *tok, *save = NULL;
    const char *name = h3[0] ? h3 : h2;
    int k;

    if (!strcmp(h2, "The document") && !h3[0])
        return o;
    if (!strcmp(h2, "state") && h3[0]) {
        memset(m, 0, sizeof(*m));
        m->analysis = CASE_GAP;
        m->has_interface = 1;
        for (m->interface = 0; m->interface < 3; m->interface++) {
            if (strcmp(case_model_interface_name(m->interface), h3))
                continue;
            for (k = 0; k < o->n; k++) {
                const char *why = NULL;

                if (o->fields[k].choose)
                    return o->fields[k].choose(m, &why)->object;
            }
        }
        return NULL;
    }
    snprintf(path, sizeof(path), "%s", name);
    for (tok = strtok_r(path, ".", &save); tok && o;
         tok = strtok_r(NULL, ".", &save)) {
        for (k = 0; k < o->n; k++)
            if (!strcmp(o->fields[k].key, tok))
                break;
        o = k < o->n ? o->fields[k].object : NULL;
    }
    return o;
}

/* "## `machine.piston` (cycle)" as "machine.piston". */
static void heading(char *out, size_t size, const char *line)
{
    const char *s = line + strspn(line, "# ");
    size_t n = strcspn(s, "(\n");

    while (n && s[n - 1] == ' ')
        n--;
    snprintf(out, size, "%.*s", (int)n, s);
    for (n = 0; out[n]; n++)
        if (out[n] == '`')
            memmove(out + n, out + n + 1, strlen(out + n));
}

START_TEST(case_format_md_gives_every_table_row)
{
    char *doc = repo_file("docs/case-format.md", NULL), *line, *save = NULL;
    char h2[96] = "", h3[96] = "", cells[MAX_COLS][600], norm[600];
    const struct spec_object *o = NULL;
    unsigned char seen[SPEC_MAX_FIELDS];
    struct doc_table t = {0};
    struct case_model m;
    int sections = 0, rows = 0, k;

    for (line = strtok_r(doc, "\n", &save); line;
         line = strtok_r(NULL, "\n", &save)) {
        if (!strncmp(line, "#", 1)) {
            /* the object before must have had a row for every key */
            for (k = 0; o && k < o->n; k++)
                ck_assert_msg(seen[k], "%s %s: `%s` has no row", h2, h3,
                              o->fields[k].key);
            if (!strncmp(line, "## ", 3)) {
                heading(h2, sizeof(h2), line);
                h3[0] = '\0';
            } else {
                heading(h3, sizeof(h3), line);
            }
            o = section(h2, h3, &m);
            memset(seen, 0, sizeof(seen));
            t.n = 0;
            sections += o != NULL;
            continue;
        }
        if (!o || line[0] != '|')
            continue;
        k = split_row(line, cells);
        if (!strcmp(cells[0], "key")) {
            for (t.n = 0; t.n < k; t.n++)
                snprintf(t.cols[t.n], sizeof(t.cols[0]), "%s", cells[t.n]);
            continue;
        }
        if (cells[0][0] != '`' || t.n == 0)
            continue;
        {
            char key[64], where[320];
            const struct spec_field *f = NULL;
            int c;

            snprintf(key, sizeof(key), "%.*s", (int)strcspn(cells[0] + 1, "`"),
                     cells[0] + 1);
            for (c = 0; c < o->n; c++)
                if (!strcmp(o->fields[c].key, key))
                    f = &o->fields[c];
            snprintf(where, sizeof(where), "docs/case-format.md, %s%s%s: %s",
                     h2, h3[0] ? " / " : "", h3, key);
            ck_assert_msg(f != NULL, "%s is not in the table", where);
            seen[f - o->fields] = 1;
            rows++;
            c = column(&t, "range");
            if (c >= 0) {
                normalise(norm, sizeof(norm), cells[c]);
                check_range(f, norm, where);
            }
            c = column(&t, "default");
            if (c >= 0) {
                normalise(norm, sizeof(norm), cells[c]);
                check_default(f, norm, where);
            }
            c = column(&t, "unit") >= 0 ? column(&t, "unit")
                                        : column(&t, "type, unit");
            if (c >= 0) {
                normalise(norm, sizeof(norm), cells[c]);
                check_unit(f, norm, where);
            }
        }
    }
    for (k = 0; o && k < o->n; k++)
        ck_assert_msg(seen[k], "%s %s: `%s` has no row", h2, h3,
                      o->fields[k].key);
    /* the document, machine and its six parts, operating, fluid, three
     * states, numerics and its grid */
    ck_assert_int_eq(sections, 15);
    ck_assert_int_gt(rows, 90);
    free(doc);
}
END_TEST

Suite *openapi_suite(void)
{
    Suite *s = suite_create("openapi");
    TCase *tc = tcase_create("openapi");

    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, openapi_json_is_generated_from_the_tables);
    tcase_add_test(tc, cases_validate_against_the_case_schema);
    tcase_add_test(tc, summaries_validate_against_their_schemas);
    tcase_add_test(tc, case_format_md_gives_every_table_row);
    suite_add_tcase(s, tc);
    return s;
}
