/*
 * openapi_check.h: checks a response of the real daemon against
 * api/openapi.json: the operation (method and path template) must be
 * documented, with the status, the media type, and a body that validates
 * against the documented schema. The schema check covers what the
 * document uses: $ref, type (with "integer" and "null"), enum, required,
 * properties, additionalProperties false, items, prefixItems, minItems,
 * maxItems, minimum, maximum, exclusiveMinimum, exclusiveMaximum,
 * minLength, maxLength, oneOf, anyOf.
 */
#ifndef SWASHGAP_OPENAPI_CHECK_H
#define SWASHGAP_OPENAPI_CHECK_H

#include <stddef.h>

struct openapi;

/* Reads api/openapi.json of the source tree; NULL if it cannot. */
struct openapi *openapi_load(void);
void openapi_free(struct openapi *o);

/* 0 if the response is documented and valid, else -1 with the reason in
 * msg. path is without the query; content_type may be NULL. */
int openapi_check(struct openapi *o, const char *method, const char *path,
                  long status, const char *content_type, const char *body,
                  size_t len, char *msg, size_t msz);

/* 0 if the body validates against components/schemas/name. */
int openapi_check_schema(struct openapi *o, const char *name, const char *body,
                         char *msg, size_t msz);

/* The documented path template that path matches, or NULL. */
const char *openapi_template(struct openapi *o, const char *path);

/* Whether the document has operation (method, template). */
int openapi_has(struct openapi *o, const char *method, const char *tmpl);

/* Calls fn for every documented operation. */
void openapi_each(struct openapi *o,
                  void (*fn)(void *ctx, const char *method, const char *tmpl),
                  void *ctx);

#endif
