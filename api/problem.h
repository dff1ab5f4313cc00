/*
 * problem.h: every error the HTTP API can answer with, as RFC 9457
 * problem details (application/problem+json).
 *
 * This is the one place where an error kind becomes an HTTP status: route
 * handlers name the kind (PROBLEM_NOT_FOUND), never a number. One X-macro
 * list makes the enum, the statuses, the type names and the titles, so a
 * kind cannot exist without all four. A body is
 *   {"type": "urn:swashgap:problem:not-found", "title": "Not found",
 *    "status": 404, "detail": "...", "instance": "/v1/jobs/j_x",
 *    "errors": [{"pointer": "/machine/pistons", "detail": "..."}]}
 * with "errors" for field errors (JSON pointers, RFC 6901, into the request
 * body; "parameter" instead of "pointer" for a query parameter or header),
 * and "line", "column", "offset" for malformed JSON. Thread-safe.
 */
#ifndef SWASHGAP_PROBLEM_H
#define SWASHGAP_PROBLEM_H

#include "case.h"

#define PROBLEM_TYPES(X)                                                       \
    X(PROBLEM_MALFORMED_JSON, 400, "malformed-json", "Malformed JSON")         \
    X(PROBLEM_FRAMING, 400, "bad-framing", "The request's framing is invalid") \
    X(PROBLEM_BAD_PARAMETER, 400, "bad-parameter", "Invalid parameter")        \
    X(PROBLEM_UNAUTHORIZED, 401, "unauthorized", "Authentication required")    \
    X(PROBLEM_FORBIDDEN, 403, "forbidden", "Not allowed for this token")       \
    X(PROBLEM_NOT_FOUND, 404, "not-found", "Not found")                        \
    X(PROBLEM_METHOD, 405, "method-not-allowed", "Method not allowed")         \
    X(PROBLEM_NOT_ACCEPTABLE, 406, "not-acceptable", "Not acceptable")         \
    X(PROBLEM_CONFLICT, 409, "conflict", "Conflict with the current state")    \
    X(PROBLEM_LEASE_LOST, 409, "lease-lost", "The job's lease is not yours")   \
    X(PROBLEM_NOT_FINISHED, 409, "not-finished", "The job has no result")      \
    X(PROBLEM_PRECONDITION, 412, "precondition-failed",                        \
      "The resource has changed")                                              \
    X(PROBLEM_TOO_LARGE, 413, "too-large", "Request body too large")           \
    X(PROBLEM_URI_TOO_LONG, 414, "uri-too-long", "Request path too long")      \
    X(PROBLEM_MEDIA_TYPE, 415, "unsupported-media-type",                       \
      "Unsupported media type")                                                \
    X(PROBLEM_INVALID, 422, "invalid", "Invalid input")                        \
    X(PROBLEM_IDEMPOTENCY, 422, "idempotency-key-reused",                      \
      "Idempotency-Key reused with another body")                              \
    X(PROBLEM_PRECONDITION_REQUIRED, 428, "precondition-required",             \
      "If-Match is required")                                                  \
    X(PROBLEM_TOO_MANY, 429, "too-many-requests", "Too many requests")         \
    X(PROBLEM_INTERNAL, 500, "internal", "Internal error")                     \
    X(PROBLEM_NOT_IMPLEMENTED, 501, "not-implemented",                         \
      "Transfer coding not implemented")                                       \
    X(PROBLEM_UNAVAILABLE, 503, "unavailable", "Service unavailable")          \
    X(PROBLEM_QUEUE_FULL, 503, "queue-full", "The job queue is full")          \
    X(PROBLEM_STORAGE, 507, "insufficient-storage", "Insufficient storage")

enum problem_type {
#define PROBLEM_ENUM(name, status, type, title) name,
    PROBLEM_TYPES(PROBLEM_ENUM)
#undef PROBLEM_ENUM
        PROBLEM_NTYPES
};

#define PROBLEM_MEDIA_TYPE_NAME "application/problem+json"

/* The HTTP status of a kind (500 for an unknown one). */
int problem_status(enum problem_type t);

/* The kind's short type name ("not-found"); never NULL. */
const char *problem_name(enum problem_type t);

/* The problem+json body of one error: detail (may be NULL) says what is
 * wrong with this request, instance (may be NULL) is the request's path,
 * fields (may be NULL) adds the field errors or the syntax position, and
 * param_errors (nonzero) says that fields' pointers name query parameters
 * or headers rather than places in the body. Returns the malloc'd,
 * NUL-terminated body (the caller frees it) or NULL if out of memory. */
char *problem_json(enum problem_type t, const char *detail,
                   const char *instance, const struct api_errors *fields,
                   int param_errors);

#endif
