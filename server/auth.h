/*
 * auth.h: bearer tokens and roles.
 *
 * A token is "swg_<id>_<secret>": the id (16 base32 characters) finds its
 * row; the secret (52 base32 characters, 260 random bits) is never
 * stored, only its BLAKE2b-256 hash, which is compared in constant time.
 * Roles grant rights: read (GET), submit (read + write jobs and designs),
 * admin (everything), worker (the /v1/worker routes only). The daemon
 * also makes two tokens of role worker at start-up, held in memory only,
 * one for its local workers (principal "local") and one for its Slurm
 * workers (principal "slurm"); they die with the daemon.
 *
 * With auth not required (loopback default), requests without a token
 * are allowed everything but the worker routes, which always need a
 * worker token. Thread-safe after auth_create().
 */
#ifndef SWASHGAP_AUTH_H
#define SWASHGAP_AUTH_H

#include <stddef.h>
#include <stdint.h>

struct store;

#define AUTH_READ   1u
#define AUTH_SUBMIT 2u
#define AUTH_ADMIN  4u
#define AUTH_WORKER 8u

#define AUTH_OK         0
#define AUTH_EMISSING   (-1) /* no bearer token: 401 */
#define AUTH_EINVALID   (-2) /* unknown, revoked, expired or malformed: 401 */
#define AUTH_EFORBIDDEN (-3) /* valid, but its role lacks the right: 403 */
#define AUTH_EIO        (-4) /* the store failed */

#define AUTH_TOKEN_SIZE 80
#define AUTH_ID_SIZE    32

struct auth;

struct auth_principal {
    char id[AUTH_ID_SIZE]; /* token id, "local" or "anonymous" */
    unsigned grants;       /* AUTH_* bits */
};

/* Creates the checker; required says whether every route but health and
 * the OpenAPI document needs a token. Makes the in-memory local worker
 * token. Returns 0, or -1 if out of memory. */
int auth_create(struct store *s, int required, struct auth **out);
void auth_destroy(struct auth *a);

/* The local worker token (borrowed, lives as long as a). */
const char *auth_local_token(const struct auth *a);

/* The Slurm workers' token (borrowed, lives as long as a). */
const char *auth_slurm_token(const struct auth *a);

/* Whether tokens are required. */
int auth_required(const struct auth *a);

/* Checks the Authorization header value (may be NULL) for a route that
 * needs the rights need (0: none). Returns AUTH_OK with who filled, or
 * an AUTH_E* code. */
int auth_check(struct auth *a, const char *authorization, unsigned need,
               struct auth_principal *who);

/* The grants of a role name, 0 for an unknown name. */
unsigned auth_role_grants(const char *role);

/* Creates a token with role (read, submit, admin, worker) and a label in
 * store s: writes the token (shown once, never stored) into token
 * (AUTH_TOKEN_SIZE bytes) and its id into id (AUTH_ID_SIZE). Returns 0,
 * STORE_ECONSTRAINT for an unknown role, or another STORE_E* code. */
int auth_token_create(struct store *s, const char *role, const char *name,
                      char *token, char *id);

/* The same, for a token that is refused (401) from expires_ms (ms since
 * the epoch; 0: never) on. */
int auth_token_create_expiring(struct store *s, const char *role,
                               const char *name, int64_t expires_ms,
                               char *token, char *id);

#endif
