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

#endif
