/*
 * json_util.h: what the service's JSON encoders and decoders share:
 * parsing with the position and reason of a syntax error, times as RFC
 * 3339 text, pages of lists, and members added without a check per call.
 * Internal to api/ (it includes cJSON.h, which nothing outside api/ may
 * see). Thread-safe: no state outside the arguments.
 */
#ifndef SWASHGAP_JSON_UTIL_H
#define SWASHGAP_JSON_UTIL_H

#include <stddef.h>
#include <stdint.h>

#include <cjson/cJSON.h>

#include "case.h"

#define JSON_UTIL_MAX_KEYS 32

/* Parses text[0..len) as one JSON value with nothing after it into
 * *root (the caller deletes it), checked first by json_syntax_check() for
 * the reason of an error. Refused too: a string or a member name that
 * holds U+0000, which a C string would cut short (an error at its
 * pointer, or at its object's for a name). Returns API_OK; API_EINVALID
 * with err->syntax, offset, line, column and detail set (not JSON) or
 * with field errors; or API_ENOMEM. *root is NULL unless API_OK. err may
 * be NULL. Field errors are added with spec_error() (spec.h). */
int json_util_parse(const char *text, size_t len, cJSON **root,
                    struct api_errors *err);

/* Writes ms (milliseconds since the epoch) as "2024-05-01T12:00:00.123Z"
 * into buf (at least 32 bytes). */
void json_util_time(char *buf, size_t size, int64_t ms);

/* Member adders for encoders: each does nothing once *oom is set and sets
 * it when an allocation fails, so that an encoder checks once at the end.
 * A NULL or empty string (str_or_null) or a zero time (time_or_null) adds
 * JSON null. Each returns the added item or NULL. */
cJSON *json_util_add_str(cJSON *o, const char *k, const char *v, int *oom);
cJSON *json_util_add_str_or_null(cJSON *o, const char *k, const char *v,
                                 int *oom);
cJSON *json_util_add_num(cJSON *o, const char *k, double v, int *oom);
cJSON *json_util_add_bool(cJSON *o, const char *k, int v, int *oom);
cJSON *json_util_add_time_or_null(cJSON *o, const char *k, int64_t ms,
                                  int *oom);
cJSON *json_util_add_obj(cJSON *o, const char *k, int *oom);
cJSON *json_util_add_arr(cJSON *o, const char *k, int *oom);
/* Adds text (already valid JSON) as a member without re-encoding it. */
cJSON *json_util_add_raw(cJSON *o, const char *k, const char *json, int *oom);

/* Prints item unformatted and deletes it. Returns the malloc'd text, or
 * NULL (item is deleted all the same) if oom is set or printing fails. */
char *json_util_finish(cJSON *item, int oom);

/* Encodes a page of a list: {key: [one object per item], "next_page_token":
 * next or null}. item k is items + k * stride and is written into its
 * object by enc. Returns malloc'd JSON or NULL if out of memory. */
char *json_util_encode_list(const char *key, const void *items, size_t n,
                            size_t stride,
                            void (*enc)(cJSON *o, const void *item, int *oom),
                            const char *next);

/* Copies a string member of o into buf (size bytes). Returns 1 if the
 * member exists and is a string that fits, 0 if absent, -1 if it has
 * another type or is too long; in both error cases an error naming
 * pointer is appended to err. */
int json_util_get_str(const cJSON *o, const char *k, char *buf, size_t size,
                      const char *pointer, struct api_errors *err);

/* json_util_get_str() for a member that must be there and not empty (a
 * name, an id, a lease): returns 1 if it is, else 0 with an error naming
 * pointer ("is required", "must not be empty", or json_util_get_str()'s). */
int json_util_get_required_str(const cJSON *o, const char *k, char *buf,
                               size_t size, const char *pointer,
                               struct api_errors *err);

/* Checks that every member name of o is one of the NULL-ended names (at
 * most JSON_UTIL_MAX_KEYS of them; later ones are never matched) and
 * appears once; appends "unknown key" and "appears more than once"
 * errors under prefix (e.g. "" or "/design"). */
void json_util_check_keys(const cJSON *o, const char *const *names,
                          const char *prefix, struct api_errors *err);

#endif
