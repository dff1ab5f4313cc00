/*
 * case.h: parsing and validation of a design case (the JSON document of
 * ../docs/case-format.md) into its canonical form.
 *
 * Contract: every field is checked for type, range and physical sense
 * before anything reaches the solver; unknown keys are errors; each error
 * names the offending field by its JSON pointer (RFC 6901). A valid case
 * comes back canonical: every optional field filled with its documented
 * default, so that a stored case reproduces its result. Thread-safe: no
 * state outside the arguments.
 */
#ifndef SWASHGAP_CASE_H
#define SWASHGAP_CASE_H

#include <stddef.h>

#define API_OK       0
#define API_EINVALID (-1) /* the case is not valid: see struct api_errors */
#define API_ESOLVE   (-2) /* the solver failed: see struct run_error */
#define API_ESTOPPED (-3) /* stopped through the progress hook */
#define API_ENOMEM   (-4)
#define API_EUNAVAILABLE                                                       \
    (-5) /* something the case names could not be looked up (the store         \
            failed): not the case's fault */

#define API_MAX_FIELD_ERRORS 32

struct api_field_error {
    char pointer[160]; /* "/machine/piston/clearance_m" */
    char detail[240];  /* "must be > 0 m (got -1e-05)" */
};

struct api_errors {
    int syntax;       /* 1: the text is not JSON */
    size_t offset;    /* syntax: byte offset of the error */
    int line, column; /* syntax: 1-based position */
    char detail[240]; /* syntax: what is wrong there */
    int n;            /* field errors, in document order */
    int truncated;    /* more than API_MAX_FIELD_ERRORS were found */
    struct api_field_error e[API_MAX_FIELD_ERRORS];
};

/* Hexadecimal digits of a SHA-256, the name of an influence matrix. */
#define CASE_SHA256_HEX 64

/* What a case_matrix_fn found. */
#define CASE_MATRIX_FOUND   0
#define CASE_MATRIX_UNKNOWN 1

/* Looks up the influence matrix file a case names by its SHA-256
 * (sha256_hex: 64 lowercase hexadecimal digits): CASE_MATRIX_FOUND with
 * its len bytes at *data (borrowed: they stay the resolver's and must
 * live until the resolver is called again or the validation returns: a
 * case that names two, the block's and the slipper's, has each checked
 * before the next is looked up); CASE_MATRIX_UNKNOWN, with why
 * (cap bytes) saying so or left empty for the default text; or
 * API_ENOMEM or API_EUNAVAILABLE, with which the validation stops. */
typedef int (*case_matrix_fn)(void *ctx, const char *sha256_hex,
                              const void **data, size_t *len, char *why,
                              size_t cap);

/* What a case must satisfy beyond its own text to be accepted: a bound
 * on its estimated seconds of solving (api/case_cost.h;
 * docs/case-format.md, "Cost"), and where the influence matrices it may
 * name are found (api/case_matrix.h). The default bound accepts every
 * example and test case; the server and `swashgap solve` set it from
 * --max-case-seconds. Without a resolver a named matrix is checked only
 * for its spelling (a design, a case read back from the store). */
#define CASE_DEFAULT_MAX_SECONDS 14400
struct case_limits {
    double max_seconds;    /* 0 or less: no bound */
    case_matrix_fn matrix; /* NULL: a named matrix is not looked up */
    void *matrix_ctx;
};

/* Parses and validates the case in json[0..len), and refuses one whose
 * estimated cost exceeds lim (NULL: CASE_DEFAULT_MAX_SECONDS, no
 * resolver) with errors that name the fields to reduce, or whose
 * influence matrix the resolver does not find or that is not the case's
 * block grid or slipper grid. On success returns API_OK and *canonical
 * (malloc'd, NUL-terminated JSON; the caller frees it). On failure returns
 * API_EINVALID with err filled, or API_ENOMEM or API_EUNAVAILABLE (the
 * resolver's); *canonical is then NULL. */
int case_validate_limited(const char *json, size_t len,
                          const struct case_limits *lim, char **canonical,
                          struct api_errors *err);

/* case_validate_limited() with the default limits. */
int case_validate(const char *json, size_t len, char **canonical,
                  struct api_errors *err);

#endif
