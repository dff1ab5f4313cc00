/*
 * openapi_gen.c: the generated parts of the OpenAPI document and its
 * printer (see openapi_gen.h).
 *
 * The case schemas follow the spec tables one to one: a table is an
 * object schema named after its path (machine/valve_plate becomes
 * CaseMachineValvePlate) with additionalProperties false, every field a
 * property, the required ones listed; the state, whose table depends on
 * the interface, is one of the three state tables. Only what the tables
 * say is said; rules across fields stay in docs/case-format.md.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case_model.h"
#include "json_util.h"
#include "openapi_gen.h"
#include "run_summary.h"
#include "spec.h"

/* ---- printing, as Python's json.dumps(indent=1) ----------------------- */

struct out {
    char *s;
    size_t n, cap;
    int oom;
};

static void put(struct out *o, const char *s, size_t n)
{
    char *grown;

    if (o->oom)
        return;
    if (o->n + n + 1 > o->cap) {
        size_t cap = o->cap ? o->cap : 4096;

        while (cap < o->n + n + 1)
            cap *= 2;
        grown = realloc(o->s, cap);
        if (!grown) {
            o->oom = 1;
            return;
        }
        o->s = grown;
        o->cap = cap;
    }
    memcpy(o->s + o->n, s, n);
    o->n += n;
    o->s[o->n] = '\0';
}

static void puts_(struct out *o, const char *s)
{
    put(o, s, strlen(s));
}

static void indent(struct out *o, int level)
{
    put(o, "\n", 1);
    while (level-- > 0)
        put(o, " ", 1);
}

/* Decodes one UTF-8 sequence at s (valid: cJSON printed or parsed it). */
static unsigned utf8_next(const unsigned char **s)
{
    const unsigned char *p = *s;
    unsigned cp;
    int n, k;

    if (p[0] < 0x80) {
        *s = p + 1;
        return p[0];
    }
    n = p[0] >= 0xF0 ? 3 : p[0] >= 0xE0 ? 2 : 1;
    cp = p[0] & (0x3F >> n);
    for (k = 1; k <= n && p[k]; k++)
        cp = cp << 6 | (p[k] & 0x3F);
    *s = p + k;
    return cp;
}

static void put_string(struct out *o, const char *str)
{
    const unsigned char *s = (const unsigned char *)str;
    char buf[16];

    put(o, "\"", 1);
    while (*s) {
        unsigned cp = utf8_next(&s);

        if (cp == '"' || cp == '\\') {
            buf[0] = '\\';
            buf[1] = (char)cp;
            put(o, buf, 2);
        } else if (cp == '\n' || cp == '\r' || cp == '\t' || cp == '\b' ||
                   cp == '\f') {
            buf[0] = '\\';
            buf[1] = cp == '\n'   ? 'n'
                     : cp == '\r' ? 'r'
                     : cp == '\t' ? 't'
                     : cp == '\b' ? 'b'
                                  : 'f';
            put(o, buf, 2);
        } else if (cp < 0x20 || (cp >= 0x7F && cp < 0x10000)) {
            snprintf(buf, sizeof(buf), "\\u%04x", cp);
            put(o, buf, 6);
        } else if (cp >= 0x10000) {
            cp -= 0x10000;
            snprintf(buf, sizeof(buf), "\\u%04x\\u%04x", 0xD800 + (cp >> 10),
                     0xDC00 + (cp & 0x3FF));
            put(o, buf, 12);
        } else {
            buf[0] = (char)cp;
            put(o, buf, 1);
        }
    }
    put(o, "\"", 1);
}

/* Integral values as integers, others in the fewest digits that read
 * back to the same double. */
static void put_number(struct out *o, double v)
{
    char buf[40];
    int p;

    if (v == floor(v) && fabs(v) < 1e15) {
        snprintf(buf, sizeof(buf), "%.0f", v);
    } else {
        for (p = 1; p < 17; p++) {
            snprintf(buf, sizeof(buf), "%.*g", p, v);
            if (strtod(buf, NULL) == v)
                break;
        }
        if (p == 17)
            snprintf(buf, sizeof(buf), "%.17g", v);
    }
    puts_(o, buf);
}

static void put_value(struct out *o, const cJSON *v, int level)
{
    const cJSON *e;
    int first = 1;

    if (cJSON_IsObject(v) || cJSON_IsArray(v)) {
        int obj = cJSON_IsObject(v);

        if (!v->child) {
            puts_(o, obj ? "{}" : "[]");
            return;
        }
        put(o, obj ? "{" : "[", 1);
        for (e = v->child; e; e = e->next) {
            if (!first)
                put(o, ",", 1);
            first = 0;
            indent(o, level + 1);
            if (obj) {
                put_string(o, e->string ? e->string : "");
                put(o, ": ", 2);
            }
            put_value(o, e, level + 1);
        }
        indent(o, level);
        put(o, obj ? "}" : "]", 1);
    } else if (cJSON_IsString(v)) {
        put_string(o, v->valuestring);
    } else if (cJSON_IsNumber(v)) {
        put_number(o, v->valuedouble);
    } else if (cJSON_IsTrue(v)) {
        puts_(o, "true");
    } else if (cJSON_IsFalse(v)) {
        puts_(o, "false");
    } else {
        puts_(o, "null");
    }
}

/* ---- the case, from its spec tables ------------------------------------ */

struct gen {
    cJSON *schemas;
    int oom;
};

static cJSON *ok(struct gen *g, cJSON *item)
{
    if (!item)
        g->oom = 1;
    return item;
}

/* name + CamelCase(key): "Case" + "valve_plate" = "CaseValvePlate". */
static void camel(char *buf, size_t size, const char *name, const char *key)
{
    size_t n = (size_t)snprintf(buf, size, "%s", name);
    int up = 1;

    for (; *key && n + 1 < size; key++) {
        if (*key == '_') {
            up = 1;
            continue;
        }
        buf[n++] = up && *key >= 'a' && *key <= 'z' ? (char)(*key - 32) : *key;
        up = 0;
    }
    buf[n] = '\0';
}

static cJSON *ref(struct gen *g, const char *name)
{
    char buf[128];
    cJSON *r = ok(g, cJSON_CreateObject());

    snprintf(buf, sizeof(buf), "#/components/schemas/%s", name);
    json_util_add_str(r, "$ref", buf, &g->oom);
    return r;
}

static void add(struct gen *g, cJSON *o, const char *key, cJSON *v)
{
    if (!v || !o || !cJSON_AddItemToObject(o, key, v)) {
        cJSON_Delete(v);
        g->oom = 1;
    }
}

/* The description of a field: its unit (the table's), if it has one. */
static void unit(struct gen *g, cJSON *s, const struct spec_field *f)
{
    char buf[64];

    if (!f->unit || !f->unit[0] || !strcmp(f->unit, "1"))
        return;
    snprintf(buf, sizeof(buf), "unit: %s", f->unit);
    json_util_add_str(s, "description", buf, &g->oom);
}

/* The bounds of a number or integer field (element k of per-element
 * bounds, -1: the field's own). */
static void bounds(struct gen *g, cJSON *s, const struct spec_field *f, int k)
{
    double lo = f->min, hi = f->max;
    int open_lo = (f->flags & SPEC_MIN_OPEN) != 0;
    int open_hi = (f->flags & SPEC_MAX_OPEN) != 0;

    if (k >= 0 && f->bounds) {
        lo = f->bounds[k][0];
        hi = f->bounds[k][1];
        open_lo = open_hi = 0;
    }
    json_util_add_num(s, open_lo ? "exclusiveMinimum" : "minimum", lo, &g->oom);
    json_util_add_num(s, open_hi ? "exclusiveMaximum" : "maximum", hi, &g->oom);
}

/* A field has a fixed default unless it is required, optional, nullable
 * or chosen from others. */
static int has_default(const struct spec_field *f)
{
    return !(f->flags & (SPEC_REQUIRED | SPEC_OPTIONAL | SPEC_NULLABLE)) &&
           !f->choose && f->type != SPEC_OBJECT && f->len != SPEC_VARLEN;
}

static cJSON *number_schema(struct gen *g, const struct spec_field *f)
{
    const char *type = f->type == SPEC_INTEGER ? "integer" : "number";
    cJSON *s = ok(g, cJSON_CreateObject()), *items, *pre;
    int k, n = f->len == SPEC_VARLEN ? f->max_len : f->len;

    if (f->len == 0) {
        json_util_add_str(s, "type", type, &g->oom);
        unit(g, s, f);
        bounds(g, s, f, -1);
        if (has_default(f))
            json_util_add_num(s, "default", f->def, &g->oom);
        return s;
    }
    if (f->flags & SPEC_NULLABLE) {
        cJSON *t = json_util_add_arr(s, "type", &g->oom);

        if (t && (!cJSON_AddItemToArray(t, cJSON_CreateString("array")) ||
                  !cJSON_AddItemToArray(t, cJSON_CreateString("null"))))
            g->oom = 1;
    } else {
        json_util_add_str(s, "type", "array", &g->oom);
    }
    unit(g, s, f);
    if (f->bounds) {
        pre = json_util_add_arr(s, "prefixItems", &g->oom);
        for (k = 0; k < n && pre; k++) {
            items = ok(g, cJSON_CreateObject());
            json_util_add_str(items, "type", type, &g->oom);
            bounds(g, items, f, k);
            if (!items || !cJSON_AddItemToArray(pre, items)) {
                cJSON_Delete(items);
                g->oom = 1;
            }
        }
    }
    items = json_util_add_obj(s, "items", &g->oom);
    json_util_add_str(items, "type", type, &g->oom);
    if (!f->bounds)
        bounds(g, items, f, -1);
    json_util_add_num(s, "minItems", f->len == SPEC_VARLEN ? 1 : n, &g->oom);
    json_util_add_num(s, "maxItems", n, &g->oom);
    if (has_default(f)) {
        cJSON *d = json_util_add_arr(s, "default", &g->oom);

        for (k = 0; k < n && d; k++)
            if (!cJSON_AddItemToArray(
                    d, cJSON_CreateNumber(f->def_array ? f->def_array[k] : 0)))
                g->oom = 1;
    }
    return s;
}

static void object_schema(struct gen *g, const struct spec_object *o,
                          const char *name, const char *description);

/* The state: one of the tables the interface chooses. */
static cJSON *chosen_schema(struct gen *g, const struct spec_field *f,
                            const char *name)
{
    static const char *const ifaces[3] = {"piston", "slipper", "block"};
    struct case_model m;
    cJSON *s = ok(g, cJSON_CreateObject());
    cJSON *one = json_util_add_arr(s, "oneOf", &g->oom);
    char sub[96], desc[200];

    memset(&m, 0, sizeof(m));
    m.analysis = CASE_GAP;
    m.has_interface = 1;
    for (m.interface = CASE_PISTON; m.interface <= CASE_BLOCK; m.interface++) {
        const char *why = NULL;
        const struct spec_field *use = f->choose(&m, &why);

        if (!use)
            continue;
        camel(sub, sizeof(sub), name, ifaces[m.interface]);
        snprintf(desc, sizeof(desc),
                 "the state of a gap analysis whose interface is \"%s\"",
                 ifaces[m.interface]);
        object_schema(g, use->object, sub, desc);
        if (one && !cJSON_AddItemToArray(one, ref(g, sub)))
            g->oom = 1;
    }
    json_util_add_str(s, "description",
                      "the state of the interface a gap analysis names "
                      "(docs/case-format.md, state)",
                      &g->oom);
    return s;
}

static cJSON *field_schema(struct gen *g, const struct spec_field *f,
                           const char *parent)
{
    char name[96];
    cJSON *s, *e;
    int k;

    switch (f->type) {
    case SPEC_NUMBER:
    case SPEC_INTEGER:
        return number_schema(g, f);
    case SPEC_BOOL:
        s = ok(g, cJSON_CreateObject());
        json_util_add_str(s, "type", "boolean", &g->oom);
        if (has_default(f))
            json_util_add_bool(s, "default", f->def != 0, &g->oom);
        return s;
    case SPEC_ENUM:
        s = ok(g, cJSON_CreateObject());
        json_util_add_str(s, "type", "string", &g->oom);
        e = json_util_add_arr(s, "enum", &g->oom);
        for (k = 0; f->names[k] && e; k++)
            if (!cJSON_AddItemToArray(e, cJSON_CreateString(f->names[k])))
                g->oom = 1;
        if (has_default(f))
            json_util_add_str(s, "default", f->names[(int)f->def], &g->oom);
        return s;
    case SPEC_STRING:
        s = ok(g, cJSON_CreateObject());
        json_util_add_str(s, "type", "string", &g->oom);
        json_util_add_num(s, "minLength", f->min, &g->oom);
        json_util_add_num(s, "maxLength", f->max, &g->oom);
        if (has_default(f) && f->def_str)
            json_util_add_str(s, "default", f->def_str, &g->oom);
        return s;
    case SPEC_OBJECT:
        camel(name, sizeof(name), parent, f->key);
        if (f->choose)
            return chosen_schema(g, f, name);
        object_schema(g, f->object, name, NULL);
        return ref(g, name);
    }
    return NULL;
}

static void object_schema(struct gen *g, const struct spec_object *o,
                          const char *name, const char *description)
{
    cJSON *s = ok(g, cJSON_CreateObject()), *props, *req = NULL;
    int k;

    json_util_add_str(s, "type", "object", &g->oom);
    if (description)
        json_util_add_str(s, "description", description, &g->oom);
    props = json_util_add_obj(s, "properties", &g->oom);
    for (k = 0; k < o->n; k++)
        add(g, props, o->fields[k].key, field_schema(g, &o->fields[k], name));
    for (k = 0; k < o->n; k++) {
        if (!(o->fields[k].flags & SPEC_REQUIRED))
            continue;
        if (!req)
            req = json_util_add_arr(s, "required", &g->oom);
        if (req &&
            !cJSON_AddItemToArray(req, cJSON_CreateString(o->fields[k].key)))
            g->oom = 1;
    }
    json_util_add_bool(s, "additionalProperties", 0, &g->oom);
    add(g, g->schemas, name, s);
}

/* The document's Case: the case table, where a submission may give
 * "design" (a stored machine) instead of "machine". */
static void case_schema(struct gen *g)
{
    cJSON *c, *props, *d, *one, *alt, *req, *it;

    object_schema(g, case_model_spec(), "Case",
                  "A design case (docs/case-format.md): every field with "
                  "its type, unit, range and default; unknown keys are "
                  "errors. A submission may name a stored design with "
                  "\"design\" instead of giving \"machine\"; rules across "
                  "fields (which parts an analysis needs, geometry that "
                  "must fit) are the validator's and the document's.");
    c = cJSON_GetObjectItemCaseSensitive(g->schemas, "Case");
    props = cJSON_GetObjectItemCaseSensitive(c, "properties");
    d = ok(g, cJSON_Parse("{\"oneOf\": [{\"type\": \"string\", "
                          "\"minLength\": 1}, "
                          "{\"type\": \"object\", \"properties\": {"
                          "\"id\": {\"type\": \"string\", "
                          "\"minLength\": 1}, \"revision\": "
                          "{\"type\": \"integer\", \"minimum\": 1}}, "
                          "\"required\": [\"id\"], "
                          "\"additionalProperties\": false}], "
                          "\"description\": \"a stored design: its id, or "
                          "its id and revision (default: the latest)\"}"));
    add(g, props, "design", d);
    /* "machine" or "design" */
    req = cJSON_GetObjectItemCaseSensitive(c, "required");
    for (it = req ? req->child : NULL; it; it = it->next) {
        if (cJSON_IsString(it) && !strcmp(it->valuestring, "machine")) {
            cJSON_Delete(cJSON_DetachItemViaPointer(req, it));
            break;
        }
    }
    one = ok(g, cJSON_Parse("[{\"required\": [\"machine\"]}, "
                            "{\"required\": [\"design\"]}]"));
    alt = c ? cJSON_DetachItemFromObjectCaseSensitive(c, "additionalProperties")
            : NULL;
    add(g, c, "oneOf", one);
    add(g, c, "additionalProperties", alt);
}

/* ---- the document ------------------------------------------------------- */

/* Replaces schemas[name] in place, or appends it. */
static void replace(struct gen *g, cJSON *schemas, const char *name,
                    cJSON *value)
{
    if (!value) {
        g->oom = 1;
        return;
    }
    if (cJSON_GetObjectItemCaseSensitive(schemas, name)) {
        if (!cJSON_ReplaceItemInObjectCaseSensitive(schemas, name, value)) {
            cJSON_Delete(value);
            g->oom = 1;
        }
    } else {
        add(g, schemas, name, value);
    }
}

/* Sets member key of schema name's properties to value (taken), keeping
 * the description it had. */
static void use(struct gen *g, cJSON *schemas, const char *name,
                const char *key, cJSON *value)
{
    cJSON *props = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(schemas, name), "properties");
    const cJSON *old = cJSON_GetObjectItemCaseSensitive(props, key);
    const cJSON *desc = cJSON_GetObjectItemCaseSensitive(old, "description");

    if (!props || !value) {
        cJSON_Delete(value);
        return;
    }
    if (cJSON_IsString(desc))
        json_util_add_str(value, "description", desc->valuestring, &g->oom);
    replace(g, props, key, value);
}

/* Whether name is one this file makes (and may drop when no table makes
 * it any more). */
static int generated_name(const char *name)
{
    return !strncmp(name, "Case", 4) || !strncmp(name, "Gap", 3) ||
           !strncmp(name, "Cycle", 5);
}

static void security(struct gen *g, cJSON *doc)
{
    cJSON *sec = ok(g, cJSON_Parse("[{\"bearer\": []}, {}]"));
    cJSON *scheme = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(
            cJSON_GetObjectItemCaseSensitive(doc, "components"),
            "securitySchemes"),
        "bearer");

    replace(g, doc, "security", sec);
    if (scheme)
        replace(g, scheme, "description",
                cJSON_CreateString(
                    "swg_<id>_<secret> from `swashgap token create`; roles "
                    "read, submit, admin, worker. Optional on loopback, "
                    "required off it: a daemon on a loopback address runs "
                    "with auth off unless started with --auth on, so the "
                    "document's security allows a request without a token "
                    "({}), which a daemon with auth on answers 401. The "
                    "worker routes always need a worker token."));
}

int openapi_gen_update(const char *text, size_t len, char **out)
{
    struct gen g = {0};
    struct out o = {0};
    cJSON *doc, *schemas, *item, *next;
    int rc = json_util_parse(text, len, &doc, NULL);

    *out = NULL;
    if (rc != API_OK)
        return rc;
    schemas = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(doc, "components"), "schemas");
    if (!cJSON_IsObject(schemas)) {
        cJSON_Delete(doc);
        return API_EINVALID;
    }
    g.schemas = ok(&g, cJSON_CreateObject());
    case_schema(&g);
    if (!g.oom && run_summary_schemas(g.schemas) != 0)
        g.oom = 1;
    /* what no table makes any more goes; each generated schema replaces
     * its namesake where it stands, or comes last */
    for (item = schemas->child; item; item = next) {
        next = item->next;
        if (generated_name(item->string) &&
            !cJSON_GetObjectItemCaseSensitive(g.schemas, item->string))
            cJSON_Delete(cJSON_DetachItemViaPointer(schemas, item));
    }
    for (item = g.schemas ? g.schemas->child : NULL; item && !g.oom;
         item = next) {
        char name[128]; /* cJSON frees the item's own name as it renames */

        next = item->next;
        snprintf(name, sizeof(name), "%s", item->string);
        cJSON_DetachItemViaPointer(g.schemas, item);
        replace(&g, schemas, name, item);
    }
    use(&g, schemas, "Job", "case", ref(&g, "Case"));
    use(&g, schemas, "Assignment", "case", ref(&g, "Case"));
    use(&g, schemas, "DesignInput", "machine", ref(&g, "CaseMachine"));
    use(&g, schemas, "Design", "machine", ref(&g, "CaseMachine"));
    use(&g, schemas, "Result", "summary",
        ok(&g, cJSON_Parse("{\"oneOf\": [{\"$ref\": "
                           "\"#/components/schemas/GapSummary\"}, "
                           "{\"$ref\": \"#/components/schemas/"
                           "CycleSummary\"}]}")));
    security(&g, doc);
    if (!g.oom) {
        put_value(&o, doc, 0);
        put(&o, "\n", 1);
    }
    cJSON_Delete(g.schemas);
    cJSON_Delete(doc);
    if (g.oom || o.oom) {
        free(o.s);
        return API_ENOMEM;
    }
    *out = o.s;
    return API_OK;
}
