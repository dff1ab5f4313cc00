/*
 * study_json.h: studies, the sweeps and operating maps of the service,
 * and their JSON forms.
 *
 * A study is a base case and axes. An axis is a JSON pointer into the case
 * (RFC 6901: "/operating/speed_rpm") with a list of values, or a range
 * {"from", "to", "count", "scale": "linear" | "geometric"} that becomes
 * one. Its points are the cases the axes make of the base: in "grid" mode
 * every combination, the first axis varying slowest (point p of a 3 x 4
 * grid has indices p / 4 and p % 4); in "list" mode point k takes the
 * k-th value of every axis, which must then have as many. Every point is
 * a canonical case (case_validate()), run as an ordinary job that names
 * its study; a point's job reproduces its result alone.
 *
 * The records are filled by the store and encoded here; nothing here
 * touches the database or HTTP. Thread-safe: no state outside the
 * arguments.
 */
#ifndef SWASHGAP_STUDY_JSON_H
#define SWASHGAP_STUDY_JSON_H

#include <stddef.h>
#include <stdint.h>

#include "case.h"
#include "job_json.h"

#define STUDY_MAX_AXES     8
#define STUDY_NAME_SIZE    520 /* 128 characters of UTF-8 */
#define STUDY_OWNER_SIZE   32
#define STUDY_POINTER_SIZE 160

enum study_mode { STUDY_GRID, STUDY_LIST };

/* What POST /v1/studies asked for, checked and made canonical. */
struct study_input {
    char name[STUDY_NAME_SIZE];
    enum study_mode mode;
    char *base_json; /* the "base" object as sent (a case, or a case with
                        "design" instead of "machine"), malloc'd */
    char *axes_json; /* canonical axes: [{"pointer", "values": [...],
                        "range"?}], malloc'd */
    int n_axes;
    int counts[STUDY_MAX_AXES]; /* values per axis */
    long long n_points;         /* grid: the product; list: the count */
};

/* Reads a study submission {"name", "base", "axes", "mode"?}. Checks the
 * envelope and the axes (pointers well formed and not overlapping, values
 * or a valid range, list axes of one length, at most max_points points);
 * the base and the points are checked by study_json_points(). Returns
 * API_OK, API_EINVALID (err: syntax, or errors with pointers into the
 * submission) or API_ENOMEM. Free in with study_json_input_free() in
 * every case. */
int study_json_parse(const char *body, size_t len, long long max_points,
                     struct study_input *in, struct api_errors *err);

void study_json_input_free(struct study_input *in);

/* Makes every point of in from base (a canonical case) and validates it
 * (case_validate_limited() with lim, which may be NULL).
 * On API_OK *cases is a malloc'd array of in->n_points malloc'd canonical
 * cases (free with study_json_cases_free()). API_EINVALID with err: an
 * error of a point's case names the axis (/axes/K/values/I, or
 * /axes/K/range for a range) whose field it is, else the base
 * (/base/...), and its detail names the point and its axis values; an
 * axis whose pointer cannot be set in the base is an error at
 * /axes/K/pointer. API_ENOMEM. */
int study_json_points(const struct study_input *in, const char *base,
                      const struct case_limits *lim, char ***cases,
                      struct api_errors *err);

void study_json_cases_free(char **cases, long long n);

/* Prefixes every error pointer of err with prefix ("/base"). */
void study_json_prefix_errors(struct api_errors *err, const char *prefix);

/* A study as the store keeps it. */
struct study_record {
    char id[JOB_ID_SIZE];
    int64_t seq;
    char name[STUDY_NAME_SIZE];
    char owner[STUDY_OWNER_SIZE];
    enum study_mode mode;
    int n_points;
    char design_id[JOB_ID_SIZE]; /* "": an inline machine */
    int design_revision;
    char *axes_json;             /* malloc'd canonical axes */
    int64_t version;             /* the study's own plus its points': grows
                                    with every change of any point */
    int64_t counts[JOB_NSTATES]; /* points by state */
    double running_fraction;     /* the progress fractions of running points,
                                    summed */
    int64_t created_ms, finished_ms, cancelled_ms; /* 0: not (yet) */
};

/* The study's state from its counts: queued (no point started),
 * running, cancelling (cancelled, points still stopping), succeeded
 * (every point), failed (all finished, some not succeeded), cancelled. */
enum job_state study_json_state(const struct study_record *s);

/* Frees the axes of n records; accepts NULL. */
void study_json_records_free(struct study_record *s, size_t n);

/* The study as the API shows it, with base_json (may be NULL) as "base".
 * Returns malloc'd JSON or NULL if out of memory. */
char *study_json_encode(const struct study_record *s, const char *base_json);

/* {"studies": [...], "next_page_token": ...}. */
char *study_json_encode_list(const struct study_record *s, size_t n,
                             const char *next_page_token);

/* One point of a study, for its results. */
struct study_point_row {
    int point;
    const char *job_id;
    enum job_state state;
    const char *error_code, *error_message; /* "" for none */
    const char *summary_json;               /* NULL: no result */
};

/* The results of study s: one row per point in point order, each with
 * its axis values and its figures (every number of the summary outside
 * its cost, grid and arrays, named by its pointer with "/result/" or "/"
 * taken off: "eta_t", "mass_balance/imbalance_m3_s"), and a failed
 * point's error. As JSON, or as CSV (RFC 4180: a header line of point,
 * job, state, the axis pointers, every figure any point has in the order
 * they first appear, error_code, error_message). Returns malloc'd text or
 * NULL if out of memory. */
char *study_json_results(const struct study_record *s,
                         const struct study_point_row *rows, size_t n);
char *study_json_results_csv(const struct study_record *s,
                             const struct study_point_row *rows, size_t n);

#endif
