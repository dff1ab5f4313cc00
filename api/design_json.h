/*
 * design_json.h: designs, the team's shared machine database, and their
 * JSON forms.
 *
 * A design is a named machine ("machine" of a case) with immutable
 * revisions: an update adds revision n+1 and never changes revision n, so
 * a job that ran on revision n can always be traced to it. Jobs name a
 * design instead of an inline machine ({"design": {"id", "revision"}}).
 * Records are filled by the store and encoded here. Thread-safe.
 */
#ifndef SWASHGAP_DESIGN_JSON_H
#define SWASHGAP_DESIGN_JSON_H

#include <stddef.h>
#include <stdint.h>

#include "case.h"
#include "job_json.h"

#define DESIGN_NAME_SIZE        128
#define DESIGN_DESCRIPTION_SIZE 1024
#define DESIGN_OWNER_SIZE       32

struct design_record {
    char id[JOB_ID_SIZE];
    int64_t seq;  /* creation order, for paging */
    int revision; /* the revision this record shows */
    int latest_revision;
    char name[DESIGN_NAME_SIZE];
    char description[DESIGN_DESCRIPTION_SIZE];
    int64_t created_ms;            /* of the design */
    int64_t updated_ms;            /* of this revision */
    char owner[DESIGN_OWNER_SIZE]; /* who created it; "" before owners */
};

/* A create or update request: {"name", "description"?, "machine"}. */
struct design_input {
    char name[DESIGN_NAME_SIZE];
    char description[DESIGN_DESCRIPTION_SIZE];
    char *machine_json;            /* malloc'd, compact JSON object */
    char owner[DESIGN_OWNER_SIZE]; /* who creates it: set by the server,
                                      never read from the body */
};

/* Reads a create/update body. Checks the envelope only (name, optional
 * description, machine an object, no other keys); the machine itself is
 * checked with design_json_probe_case() and case_validate(). Returns
 * API_OK, API_EINVALID (err filled) or API_ENOMEM. in->machine_json must
 * be freed with design_json_input_free() in every case. */
int design_json_parse(const char *body, size_t len, struct design_input *in,
                      struct api_errors *err);

/* Frees in->machine_json; accepts a zeroed or freed input. */
void design_json_input_free(struct design_input *in);

/* A case holding only machine_json ({"machine": ...}), for checking a
 * machine with case_validate(): errors it reports outside "/machine" are
 * about the missing rest of a case and are dropped by
 * design_json_machine_errors(). Returns API_OK with *case_json malloc'd,
 * or API_ENOMEM. */
int design_json_probe_case(const char *machine_json, char **case_json);

/* Keeps in err only the errors whose pointer lies under "/machine" (in
 * the same order) and clears a syntax flag; returns how many are left. */
int design_json_machine_errors(struct api_errors *err);

/* The design as the API shows it, with machine_json (may be NULL) as
 * "machine". Returns malloc'd JSON or NULL if out of memory. */
char *design_json_encode(const struct design_record *d,
                         const char *machine_json);

/* {"designs": [...], "next_page_token": ...}, without machines. */
char *design_json_encode_list(const struct design_record *d, size_t n,
                              const char *next_page_token);

/* What changed from revision a (machine_a) to revision b (machine_b) of
 * a design: {"design", "from", "to", "changes": [{"pointer", "from",
 * "to"}]}, a change per field by its JSON pointer ("/name",
 * "/machine/piston/clearance_m"; an added field's "from" and a removed
 * one's "to" are null; arrays of one length element by element, else
 * whole), in the order of a's fields, then b's new ones. Returns
 * malloc'd JSON or NULL if out of memory. */
char *design_json_diff(const struct design_record *a, const char *machine_a,
                       const struct design_record *b, const char *machine_b);

#endif
