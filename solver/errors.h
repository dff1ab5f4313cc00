/*
 * errors.h: the error codes every solver/ call returns.
 *
 * One X-macro list makes both the enum and the short strings, so a code can
 * never be added without its text. A call returns 0 on success or one of
 * the negative codes below; the detail (which gap, which cell, which value)
 * is a message on the handle that failed, e.g. piston_gap_errmsg().
 */
#ifndef SWASHGAP_ERRORS_H
#define SWASHGAP_ERRORS_H

#define SOLVER_ERRORS(X)                                                       \
    X(SOLVER_OK, 0, "ok")                                                      \
    X(SOLVER_ENOMEM, -1, "out of memory")                                      \
    X(SOLVER_EINVAL, -2, "invalid argument")                                   \
    X(SOLVER_ESINGULAR, -3, "singular or ill-conditioned matrix")              \
    X(SOLVER_ENOCONV, -4, "iteration did not converge")                        \
    X(SOLVER_ECOLLAPSE, -5, "film collapsed")                                  \
    X(SOLVER_ENUMERIC, -6, "non-finite number")                                \
    X(SOLVER_ESTOPPED, -7, "stopped on request")                               \
    X(SOLVER_EILLPOSED, -8, "problem has no unique solution")                  \
    X(SOLVER_ELIFTOFF, -9, "a part lifted off its film")

enum solver_err {
#define SOLVER_ERR_ENUM(name, code, text) name = code,
    SOLVER_ERRORS(SOLVER_ERR_ENUM)
#undef SOLVER_ERR_ENUM
};

/* The short text of a code ("film collapsed"); "unknown error" for codes
 * not in the list. Never NULL; thread-safe. */
const char *solver_strerror(int code);

/* The code's name as a stable identifier ("SOLVER_ECOLLAPSE"), for logs and
 * the API's error bodies. */
const char *solver_errname(int code);

#endif
