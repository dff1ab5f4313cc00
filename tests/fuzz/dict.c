/*
 * dict.c: prints a libFuzzer dictionary of the case format from the spec
 * tables (api/case_model.c): every key, quoted and followed by a colon,
 * and every enum name, quoted; then the keys of the envelopes and worker
 * messages. Built and run by `make fuzz`, so the dictionary follows the
 * tables without a copy to keep in step.
 */
#include <stdio.h>
#include <string.h>

#include "api/case_model.h"
#include "api/spec.h"

static void word(const char *w, const char *after)
{
    const char *s;

    putchar('"');
    putchar('\\');
    putchar('"');
    for (s = w; *s; s++) {
        if (*s == '"' || *s == '\\')
            putchar('\\');
        putchar(*s);
    }
    printf("\\\"%s\"\n", after);
}

static void walk(const struct spec_object *o)
{
    int k, j;

    for (k = 0; k < o->n; k++) {
        const struct spec_field *f = &o->fields[k];

        word(f->key, ":");
        for (j = 0; f->names && f->names[j]; j++)
            word(f->names[j], "");
        if (f->object)
            walk(f->object);
    }
}

int main(void)
{
    static const char *const envelope[] = {
        "design",   "id",           "revision",  "description", "worker",
        "wait_s",   "lease",        "progress",  "fraction",    "stage",
        "outcome",  "summary",      "series",    "fields",      "error",
        "code",     "message",      "shape",     "data",        "gap",
        "quantity", "unit",         "angle_deg", "job_id",      "attempt",
        "lease_s",  "heartbeat_ms", "case",      "cancel",      "succeeded",
        "failed",   "cancelled",    "released",  NULL};
    const struct spec_object *spec = case_model_spec();
    struct case_model m;
    int k, j;

    walk(spec);
    /* the state's table depends on the interface */
    memset(&m, 0, sizeof(m));
    m.analysis = CASE_GAP;
    m.has_interface = 1;
    for (m.interface = CASE_PISTON; m.interface <= CASE_BLOCK; m.interface++)
        for (j = 0; j < spec->n; j++) {
            const char *why = NULL;
            const struct spec_field *s = spec->fields[j].choose
                                             ? spec->fields[j].choose(&m, &why)
                                             : NULL;

            if (s)
                walk(s->object);
        }
    for (k = 0; envelope[k]; k++)
        word(envelope[k], ":");
    printf("\"\\\\u0000\"\n\"1e308\"\n\"-0\"\n\"5e-324\"\n\"null\"\n");
    return 0;
}
