/*
 * fuzz.h: what the libFuzzer targets of tests/fuzz/ share: the checks
 * that go beyond the sanitizers (a valid case validates again to itself;
 * every error names its field and says something; no message carries a
 * number that only a broken computation makes), each a crash through
 * fuzz_fail() so that libFuzzer keeps the input.
 *
 * The targets run with ASan and UBSan (make fuzz); every finding becomes
 * a unit test in tests/unit/ and a file in tests/fuzz/corpus/.
 */
#ifndef SWASHGAP_FUZZ_H
#define SWASHGAP_FUZZ_H

#include <stddef.h>

#include "api/case.h"

/* Prints the reason and aborts. */
void fuzz_fail(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2), noreturn))
#endif
    ;

/* Checks the errors of the refused input text[0..len): each pointer
 * empty or starting with '/', each detail non-empty and free of the words
 * "nan" and "inf" and of "2147483648" unless the input holds them (the
 * user's own keys and values are quoted in messages). */
void fuzz_check_errors(const struct api_errors *e, const char *text,
                       size_t len);

/* Validates text[0..len) as a case. A valid one must validate again from
 * its canonical form to the same canonical form, its solver view must
 * build and its estimated cost lie within the default bound; a refused
 * one must have sane errors (fuzz_check_errors).
 * Returns the code of case_validate(). */
int fuzz_case(const char *text, size_t len);

#endif
