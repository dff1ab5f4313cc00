/*
 * auth.c: bearer token checks (see auth.h).
 *
 * Invariants: a secret is hashed before it is compared and compared only
 * in constant time; a token's id may be looked up in the clear because it
 * is not a secret. The ids of the daemon's in-memory worker tokens (local
 * and Slurm workers) contain '0', which the base32 alphabet of real ids
 * lacks, so they can never name a stored token.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "auth.h"
#include "clock.h"
#include "digest.h"
#include "store.h"

#define TOKEN_PREFIX "swg_"
#define ID_CHARS     16
#define SECRET_CHARS 52
#define LOCAL_ID     "local00000000000"
#define SLURM_ID     "slurm00000000000"

struct auth {
    struct store *store;
    int required;
    char local_token[AUTH_TOKEN_SIZE];
    unsigned char local_hash[DIGEST_SIZE];
    char slurm_token[AUTH_TOKEN_SIZE];
    unsigned char slurm_hash[DIGEST_SIZE];
};

static const struct {
    const char *name;
    unsigned grants;
} roles[] = {
    {"read", AUTH_READ},
    {"submit", AUTH_READ | AUTH_SUBMIT},
    {"admin", AUTH_READ | AUTH_SUBMIT | AUTH_ADMIN | AUTH_WORKER},
    {"worker", AUTH_WORKER},
};

unsigned auth_role_grants(const char *role)
{
    size_t k;

    for (k = 0; k < sizeof(roles) / sizeof(roles[0]); k++)
        if (!strcmp(role, roles[k].name))
            return roles[k].grants;
    return 0;
}

/* Writes a fresh token with id into token and the hash of its secret
 * into hash. */
static void make_token(const char *id, char *token, unsigned char *hash)
{
    char secret[SECRET_CHARS + 1];

    digest_random_id(secret, sizeof(secret), NULL, SECRET_CHARS);
    memcpy(token, TOKEN_PREFIX, sizeof(TOKEN_PREFIX) - 1);
    memcpy(token + sizeof(TOKEN_PREFIX) - 1, id, ID_CHARS);
    token[sizeof(TOKEN_PREFIX) - 1 + ID_CHARS] = '_';
    memcpy(token + sizeof(TOKEN_PREFIX) + ID_CHARS, secret, SECRET_CHARS + 1);
    digest_hash(secret, SECRET_CHARS, hash);
}

int auth_create(struct store *s, int required, struct auth **out)
{
    struct auth *a = calloc(1, sizeof(*a));

    *out = NULL;
    if (!a)
        return -1;
    a->store = s;
    a->required = required;
    make_token(LOCAL_ID, a->local_token, a->local_hash);
    make_token(SLURM_ID, a->slurm_token, a->slurm_hash);
    *out = a;
    return 0;
}

void auth_destroy(struct auth *a)
{
    if (!a)
        return;
    memset(a, 0, sizeof(*a));
    free(a);
}

const char *auth_local_token(const struct auth *a)
{
    return a->local_token;
}

const char *auth_slurm_token(const struct auth *a)
{
    return a->slurm_token;
}

int auth_required(const struct auth *a)
{
    return a->required;
}

/* Splits "swg_<id>_<secret>" into id (ID_CHARS + 1 bytes) and a pointer
 * to the secret; -1 if the text has another form. */
static int split_token(const char *t, char *id, const char **secret)
{
    size_t pl = sizeof(TOKEN_PREFIX) - 1;

    if (strncmp(t, TOKEN_PREFIX, pl) ||
        strlen(t) != pl + ID_CHARS + 1 + SECRET_CHARS ||
        t[pl + ID_CHARS] != '_')
        return -1;
    memcpy(id, t + pl, ID_CHARS);
    id[ID_CHARS] = '\0';
    *secret = t + pl + ID_CHARS + 1;
    return 0;
}

/* The grants of a presented token, 0 with *rc set if it is not valid. */
static unsigned token_grants(struct auth *a, const char *token,
                             struct auth_principal *who, int *rc)
{
    char id[ID_CHARS + 1];
    const char *secret;
    unsigned char h[DIGEST_SIZE];
    struct store_token t;
    int src;

    *rc = AUTH_EINVALID;
    if (split_token(token, id, &secret) != 0)
        return 0;
    digest_hash(secret, SECRET_CHARS, h);
    if (!strcmp(id, LOCAL_ID)) {
        if (!digest_equal(h, a->local_hash, DIGEST_SIZE))
            return 0;
        snprintf(who->id, sizeof(who->id), "local");
        *rc = AUTH_OK;
        return AUTH_WORKER;
    }
    if (!strcmp(id, SLURM_ID)) {
        if (!digest_equal(h, a->slurm_hash, DIGEST_SIZE))
            return 0;
        snprintf(who->id, sizeof(who->id), "slurm");
        *rc = AUTH_OK;
        return AUTH_WORKER;
    }
    src = store_token_get(a->store, id, &t);
    if (src != STORE_OK) {
        *rc = src == STORE_ENOTFOUND ? AUTH_EINVALID : AUTH_EIO;
        return 0;
    }
    if (t.revoked_ms || !digest_equal(h, t.hash, DIGEST_SIZE) ||
        (t.expires_ms && clock_now_ms() >= t.expires_ms))
        return 0;
    snprintf(who->id, sizeof(who->id), "%s", t.id);
    *rc = AUTH_OK;
    return auth_role_grants(t.role);
}

int auth_check(struct auth *a, const char *authorization, unsigned need,
               struct auth_principal *who)
{
    const char *p = authorization;
    int rc;
    unsigned grants;

    snprintf(who->id, sizeof(who->id), "anonymous");
    who->grants = AUTH_READ | AUTH_SUBMIT | AUTH_ADMIN;
    if (!p || !*p) {
        if (need == 0 || (!a->required && !(need & AUTH_WORKER)))
            return AUTH_OK;
        who->grants = 0;
        return AUTH_EMISSING;
    }
    if (strncasecmp(p, "Bearer ", 7)) {
        who->grants = 0;
        return need == 0 ? AUTH_OK : AUTH_EINVALID;
    }
    p += 7;
    while (*p == ' ')
        p++;
    grants = token_grants(a, p, who, &rc);
    if (rc != AUTH_OK) {
        snprintf(who->id, sizeof(who->id), "anonymous");
        who->grants = 0;
        return need == 0 ? AUTH_OK : rc;
    }
    /* without required auth a token only names its holder, except for
     * the worker routes */
    if (!a->required && !(need & AUTH_WORKER))
        grants |= AUTH_READ | AUTH_SUBMIT | AUTH_ADMIN;
    who->grants = grants;
    return (grants & need) == need ? AUTH_OK : AUTH_EFORBIDDEN;
}

int auth_token_create(struct store *s, const char *role, const char *name,
                      char *token, char *id)
{
    return auth_token_create_expiring(s, role, name, 0, token, id);
}

int auth_token_create_expiring(struct store *s, const char *role,
                               const char *name, int64_t expires_ms,
                               char *token, char *id)
{
    struct store_token t;

    if (!auth_role_grants(role))
        return STORE_ECONSTRAINT;
    memset(&t, 0, sizeof(t));
    digest_random_id(t.id, sizeof(t.id), NULL, ID_CHARS);
    snprintf(t.role, sizeof(t.role), "%s", role);
    snprintf(t.name, sizeof(t.name), "%s", name ? name : "");
    t.created_ms = clock_now_ms();
    t.expires_ms = expires_ms;
    make_token(t.id, token, t.hash);
    snprintf(id, AUTH_ID_SIZE, "%s", t.id);
    return store_token_insert(s, &t);
}
