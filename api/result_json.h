/*
 * result_json.h: what a finished job's readers get back.
 *
 *   GET /v1/jobs/{id}/result  {"job_id", "summary": {...},
 *                              "series": ["name", ...],
 *                              "fields": [{field description}, ...]}
 *   GET /v1/jobs/{id}/series  {"job_id", "series": [{"name", "unit", "n",
 *                              "values": [...]}]}
 *   GET /v1/jobs/{id}/fields  {"job_id", "fields": [{"gap", "quantity",
 *                              "unit", "angle_deg", "shape", "href"}]}
 *   GET /v1/jobs/{id}/partial {"job_id", "summary": {"partial": true,
 *                              ...}, "series": [as /series]}: what a failed
 *                              cycle computed up to its failure
 *   GET .../fields/{gap}/{quantity}
 *                             {"job_id", "gap", "quantity", "unit",
 *                              "angle_deg", "shape": [nj, ni], "values"}
 *
 * Values are printed with 9 significant digits, which round-trips a
 * float32; a non-finite value is null. Arrays are struct run_array
 * (run.h) as the store returns them; in descriptions (data NULL) only the
 * metadata is read. Every function returns malloc'd JSON or NULL if out of
 * memory. Thread-safe.
 */
#ifndef SWASHGAP_RESULT_JSON_H
#define SWASHGAP_RESULT_JSON_H

#include <stddef.h>

#include "run.h"

char *result_json_summary(const char *job_id, const char *summary_json,
                          const struct run_array *series, size_t n_series,
                          const struct run_array *fields, size_t n_fields);

char *result_json_series(const char *job_id, const struct run_array *a,
                         size_t n);

/* A failed job's partial result: its summary and series with values. */
char *result_json_partial(const char *job_id, const char *summary_json,
                          const struct run_array *a, size_t n);

char *result_json_field_list(const char *job_id, const struct run_array *a,
                             size_t n);

char *result_json_field(const char *job_id, const struct run_array *a);

#endif
