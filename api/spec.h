/*
 * spec.h: declarative specifications of JSON objects, after the GNU Taler
 * exchange's JSON specs: one table per object says, for every key, its
 * type, unit, range, default (or that it is required) and where its value
 * lives in a C struct. One engine parses a cJSON tree into the struct
 * against the table, and writes the struct back as canonical JSON.
 *
 * Parsing rules: unknown and duplicate keys are errors; numbers must be
 * finite and inside their bounds (each bound open or closed); integers
 * integral; enums one of their names; fixed arrays of their exact length.
 * Each error names its field by its JSON pointer (RFC 6901, ~0 and ~1
 * escaped); errors come in document order (missing keys after the members
 * of their object), at most API_MAX_FIELD_ERRORS of them. A value that
 * fails is stored as NaN (numbers) or SPEC_BAD_INT (integers, enums), and
 * so is every field of an object that is not an object, so that later
 * cross-field checks, written as "report if the condition holds", stay
 * silent about it.
 *
 * Writing rules: fields in table order; every field with a default is
 * written; an optional field only if present; a nullable one as null when
 * absent. Numbers print exactly (cJSON prints 17 digits when 15 do not
 * round-trip), so parse(write(x)) == x.
 *
 * The tables are const data: the engine keeps no state between calls and
 * is thread-safe. It allocates only through cJSON (spec_write()).
 */
#ifndef SWASHGAP_SPEC_H
#define SWASHGAP_SPEC_H

#include <limits.h>
#include <stddef.h>

#include <cjson/cJSON.h>

#include "case.h"

enum spec_type {
    SPEC_NUMBER,  /* double (len 0), double[len], or double[max_len] */
    SPEC_INTEGER, /* int, or int[len] */
    SPEC_BOOL,    /* int 0/1 */
    SPEC_ENUM,    /* int: index into names */
    SPEC_STRING,  /* char[cap], NUL-terminated, UTF-8 */
    SPEC_OBJECT   /* a nested struct described by object (or choose) */
};

#define SPEC_REQUIRED 0x01u /* absent: error "is required" */
#define SPEC_OPTIONAL                                                          \
    0x02u                   /* absent: *has = 0 and no value; the caller       \
                               may fill a default that depends on other        \
                               fields, and set *has */
#define SPEC_NULLABLE 0x04u /* null or absent: *has = 0; written as null */
#define SPEC_MIN_OPEN 0x08u /* value > min (else >= min) */
#define SPEC_MAX_OPEN 0x10u /* value < max (else <= max) */
#define SPEC_EARLY                                                             \
    0x20u              /* parsed before the other members of its               \
                          object, wherever it stands: the spec of a            \
                          sibling (choose) depends on it */
#define SPEC_HAS 0x40u /* has_offset names an int presence flag */

#define SPEC_VARLEN     (-1) /* len: between 1 and max_len numbers */
#define SPEC_BAD_INT    INT_MIN
#define SPEC_MAX_FIELDS 64 /* members of one object */

struct spec_field;

/* Picks the spec of a member whose layout depends on fields parsed before
 * it (SPEC_EARLY). Returns the field to use (its key is ignored) or NULL:
 * with *why set, the member is an error with that text; without, the
 * member is skipped (another error already explains why). */
typedef const struct spec_field *(*spec_choose_fn)(const void *base,
                                                   const char **why);

struct spec_object {
    const struct spec_field *fields;
    int n;
};

struct spec_field {
    const char *key;
    enum spec_type type;
    unsigned flags;
    size_t offset;             /* of the value in the parent struct */
    size_t has_offset;         /* SPEC_HAS: of an int, 1 if the key was given */
    int len;                   /* 0: scalar; n > 0: array of n; SPEC_VARLEN */
    int max_len;               /* SPEC_VARLEN: capacity of the double array */
    size_t count_offset;       /* SPEC_VARLEN: of the int element count */
    size_t cap;                /* SPEC_STRING: bytes at offset, NUL included */
    const char *unit;          /* for messages: "m", "Pa", "deg"; "" for none */
    double min, max;           /* numbers and integers; strings: characters */
    const double (*bounds)[2]; /* arrays: per-element [min, max], closed,
                                  instead of min and max (may be NULL) */
    double def;                /* scalar default; enum: index */
    const double *def_array;   /* array default (NULL: zeros) */
    const char *def_str;
    const char *const *names; /* SPEC_ENUM: NULL-terminated */
    const struct spec_object *object;
    spec_choose_fn choose; /* SPEC_OBJECT: instead of object */
};

/* Parses the JSON object json into base against o, adding errors to err
 * under the JSON pointer prefix (e.g. "" for the document). json NULL
 * means an absent object: every default is filled, required fields are
 * reported missing. Returns the number of errors added (also those beyond
 * the cap). Never allocates. */
int spec_parse(const struct spec_object *o, const cJSON *json,
               const char *prefix, void *base, struct api_errors *err);

/* Adds the members of base, described by o, to the cJSON object obj.
 * Returns 0 or API_ENOMEM (obj then holds part of them; the caller
 * deletes it). */
int spec_write(const struct spec_object *o, const void *base, cJSON *obj);

/* Adds one field error at pointer, printf-style. Past the cap it only
 * sets err->truncated. */
void spec_error(struct api_errors *err, const char *pointer, const char *fmt,
                ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Writes v the way messages show numbers: 6 significant digits
 * ("1e-05", "0.0315"). Returns buf. */
char *spec_format_number(char *buf, size_t n, double v);

#endif
