/*
 * openapi_gen.h: the parts of api/openapi.json that are made from the
 * tables of the code rather than written by hand, so that the document
 * cannot drift from what the server parses and writes:
 *   - components/schemas/Case and its parts (CaseMachine, CaseNumerics,
 *     ...): from the spec tables of the case (case_model.c), each field
 *     with its type, unit (in the description), range (minimum / maximum,
 *     exclusive where the table's bound is open), array length and
 *     default;
 *   - components/schemas/GapSummary and CycleSummary: from the number
 *     tables of the summary writer (run_summary.c);
 *   - where they are used: Job/case, Assignment/case, Result/summary,
 *     DesignInput/machine and Design/machine;
 *   - the top-level security, [{"bearer": []}, {}], and the bearer
 *     scheme's description of the rule behind it.
 * Everything else of the document (paths, responses, the other schemas)
 * is hand-written and kept as it is.
 *
 * The document is printed as Python's json.dumps(obj, indent=1) prints
 * it (one space a level, ASCII with \u escapes, a final newline), so that
 * a hand edit in that form and a regeneration agree byte for byte; `make
 * openapi` rewrites api/openapi.json, and a unit test fails while the
 * checked-in file differs from what this makes of it. Thread-safe.
 */
#ifndef SWASHGAP_OPENAPI_GEN_H
#define SWASHGAP_OPENAPI_GEN_H

#include <stddef.h>

/* Regenerates the document text[0..len): returns API_OK with *out
 * (malloc'd, the whole new text), API_EINVALID if text is not a JSON
 * object with components/schemas, or API_ENOMEM. */
int openapi_gen_update(const char *text, size_t len, char **out);

#endif
