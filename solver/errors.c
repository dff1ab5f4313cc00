/*
 * errors.c: texts of the solver's error codes (see errors.h).
 */
#include "errors.h"

const char *solver_strerror(int code)
{
    switch (code) {
#define SOLVER_ERR_TEXT(name, value, text)                                     \
    case value:                                                                \
        return text;
        SOLVER_ERRORS(SOLVER_ERR_TEXT)
#undef SOLVER_ERR_TEXT
    }
    return "unknown error";
}

const char *solver_errname(int code)
{
    switch (code) {
#define SOLVER_ERR_NAME(name, value, text)                                     \
    case value:                                                                \
        return #name;
        SOLVER_ERRORS(SOLVER_ERR_NAME)
#undef SOLVER_ERR_NAME
    }
    return "SOLVER_EUNKNOWN";
}
