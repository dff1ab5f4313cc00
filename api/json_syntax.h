/*
 * json_syntax.h: a strict, non-allocating check of JSON text (RFC 8259)
 * that says where and why a text is not JSON.
 *
 * Why it exists: cJSON returns NULL both for a syntax error and for an
 * allocation that failed, and gives a position but no reason. Running this
 * check first gives the user a reason and a line and column, and lets a
 * NULL from cJSON on a text that passed mean exactly "out of memory".
 * Invariant: every text this check accepts, cJSON accepts too (it is
 * stricter: no leading zeros, no control characters or invalid UTF-8 in
 * strings, surrogates paired, at most JSON_SYNTAX_MAX_DEPTH nested
 * containers, which is cJSON's own CJSON_NESTING_LIMIT). A UTF-8 byte order
 * mark at the start is skipped, as cJSON does.
 */
#ifndef SWASHGAP_JSON_SYNTAX_H
#define SWASHGAP_JSON_SYNTAX_H

#include <stddef.h>

#define JSON_SYNTAX_MAX_DEPTH 1000

struct json_syntax_error {
    size_t offset;      /* byte offset of the first byte that is wrong */
    int line, column;   /* 1-based; column counts UTF-8 characters */
    const char *reason; /* static text: "expected ':' after the key" */
};

/* Checks text[0..len). Returns 0 if it is one JSON value surrounded by
 * optional white space, or -1 with e filled. Thread-safe. */
int json_syntax_check(const char *text, size_t len,
                      struct json_syntax_error *e);

/* Called for a string that holds U+0000. pointer is the JSON pointer
 * (RFC 6901) of the string value, or, when in_key is 1, of the object
 * whose member name it is; key is then that name with each U+0000 shown
 * as "\u0000" (else NULL). Both are borrowed for the call; a pointer
 * longer than JSON_SYNTAX_POINTER_MAX - 1 bytes is cut there. */
#define JSON_SYNTAX_POINTER_MAX 512
typedef void (*json_syntax_nul_fn)(void *ctx, const char *pointer, int in_key,
                                   const char *key);

/* Finds the strings of text[0..len), which must have passed
 * json_syntax_check(), that hold U+0000 (a \u0000 escape: C strings end
 * there, so cJSON would cut the string short). Reports each through
 * found, in document order, but none under a member whose name holds
 * U+0000 (its own report covers them). Returns how many it reported.
 * Costs one memchr-like scan when the text holds no "\u0000" at all.
 * Thread-safe; found may be NULL to count only. */
int json_syntax_find_nul(const char *text, size_t len, json_syntax_nul_fn found,
                         void *ctx);

#endif
