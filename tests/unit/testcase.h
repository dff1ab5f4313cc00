/*
 * testcase.h: design cases for the tests of api/: a minimal valid case of
 * each gap, a way to change one field of a case by its JSON pointer, and
 * assertions on field errors that print every error found, and failing
 * allocations.
 */
#ifndef SWASHGAP_TESTCASE_H
#define SWASHGAP_TESTCASE_H

#include <stddef.h>

#include "api/case.h"

/* Minimal valid gap cases: only what has no default. */
extern const char test_case_piston[];
extern const char test_case_slipper[];
extern const char test_case_block[];

/* Marks a key to remove in test_case_edit(). */
extern const char TEST_DELETE[];

/* json with each (pointer, value) pair applied: the value (JSON text)
 * replaces or adds the member or array element at pointer (no ~ escapes),
 * or TEST_DELETE removes it. The list ends with NULL. Returns malloc'd
 * compact JSON (free() it); aborts the test if a pointer does not fit. */
char *test_case_edit(const char *json, ...);

/* text with its first from replaced by to (malloc'd; free() it); aborts
 * the test if text does not hold from. Unlike test_case_edit() it keeps
 * the text as it is, escapes included: cJSON would cut a value that
 * holds \u0000 short. */
char *test_text_replace(const char *text, const char *from, const char *to);

/* Validates json, expects API_EINVALID, no canonical text, and an error at
 * pointer whose detail contains text. */
void test_expect_error(const char *json, const char *pointer, const char *text);

/* Asserts that e holds an error at pointer whose detail contains text. */
void test_assert_error(const struct api_errors *e, const char *pointer,
                       const char *text);

/* Validates json and expects API_OK; returns the canonical text (free()
 * it). */
char *test_expect_valid(const char *json);

/* Fault injection through cJSON's hooks: test_oom_install(n) makes the nth
 * allocation from now fail (0: none) and counts the blocks alive;
 * test_oom_reset() restores malloc and free. A test that installs the
 * hooks resets them in a checked teardown, so that a failure in a run
 * without fork (make asan) does not leave them behind. */
void test_oom_install(long fail_at);
long test_oom_allocations(void); /* made since the install */
long test_oom_live(void);        /* allocated and not freed */
void test_oom_reset(void);

#endif
