/*
 * test_auth.c: bearer tokens against a real store: a created token works
 * with exactly its role's rights, a changed secret, an unknown id, a
 * revoked token and a malformed header do not; without required auth
 * anyone may use the API but only workers the worker routes.
 */
#include <stdio.h>
#include <string.h>

#include "server/auth.h"
#include "server/digest.h"
#include "server/embed.h"
#include "server/store.h"
#include "suites.h"
#include "tests/unit/tmpdir.h"

static struct store *fresh(struct tmpdir *t)
{
    struct store_migration m[8];
    struct store_options o = {0};
    struct store *s;
    char path[600], msg[200];

    tmpdir_make(t);
    tmpdir_path(t, "auth.db", path, sizeof(path));
    o.migrations = m;
    o.n_migrations = (size_t)embed_migrations(m, 8);
    ck_assert_int_eq(store_open(path, &o, &s, msg, sizeof(msg)), STORE_OK);
    return s;
}

static int check(struct auth *a, const char *token, unsigned need,
                 struct auth_principal *who)
{
    char h[160];

    if (!token)
        return auth_check(a, NULL, need, who);
    snprintf(h, sizeof(h), "Bearer %s", token);
    return auth_check(a, h, need, who);
}

START_TEST(roles_grant_their_rights_only)
{
    struct tmpdir t;
    struct store *s;
    struct auth *a;
    struct auth_principal who;
    char reader[AUTH_TOKEN_SIZE], admin[AUTH_TOKEN_SIZE], id[AUTH_ID_SIZE];
    char forged[AUTH_TOKEN_SIZE], rid[AUTH_ID_SIZE];

    ck_assert_int_eq(digest_init(), 0);
    s = fresh(&t);
    ck_assert_int_eq(auth_create(s, 1, &a), 0);
    ck_assert_int_eq(auth_token_create(s, "read", "ci", reader, rid), STORE_OK);
    ck_assert_int_eq(auth_token_create(s, "admin", "me", admin, id), STORE_OK);
    ck_assert_int_eq(auth_token_create(s, "root", "x", forged, id),
                     STORE_ECONSTRAINT);
    ck_assert_int_eq(strncmp(reader, "swg_", 4), 0);

    ck_assert_int_eq(check(a, reader, AUTH_READ, &who), AUTH_OK);
    ck_assert_str_eq(who.id, rid);
    ck_assert_int_eq(check(a, reader, AUTH_SUBMIT, &who), AUTH_EFORBIDDEN);
    ck_assert_int_eq(check(a, admin, AUTH_WORKER, &who), AUTH_OK);
    ck_assert_int_eq(check(a, NULL, AUTH_READ, &who), AUTH_EMISSING);
    ck_assert_int_eq(check(a, NULL, 0, &who), AUTH_OK); /* open routes */
    snprintf(forged, sizeof(forged), "%s", reader);
    forged[strlen(forged) - 1] ^= 1; /* one bit of the secret */
    ck_assert_int_eq(check(a, forged, AUTH_READ, &who), AUTH_EINVALID);
    snprintf(forged, sizeof(forged), "%s", reader);
    forged[5] = forged[5] == 'a' ? 'b' : 'a'; /* another id */
    ck_assert_int_eq(check(a, forged, AUTH_READ, &who), AUTH_EINVALID);
    ck_assert_int_eq(check(a, "swg_short", AUTH_READ, &who), AUTH_EINVALID);
    ck_assert_int_eq(auth_check(a, "Basic dXNlcjpwdw==", AUTH_READ, &who),
                     AUTH_EINVALID);
    ck_assert_int_eq(check(a, auth_local_token(a), AUTH_WORKER, &who), AUTH_OK);
    ck_assert_str_eq(who.id, "local");
    ck_assert_int_eq(check(a, auth_local_token(a), AUTH_READ, &who),
                     AUTH_EFORBIDDEN);
    ck_assert_int_eq(store_token_revoke(s, rid, 1), STORE_OK);
    ck_assert_int_eq(check(a, reader, AUTH_READ, &who), AUTH_EINVALID);
    auth_destroy(a);
    store_close(s);
    tmpdir_remove(&t);
}
END_TEST

START_TEST(without_required_auth_only_workers_need_tokens)
{
    struct tmpdir t;
    struct store *s;
    struct auth *a;
    struct auth_principal who;
    char reader[AUTH_TOKEN_SIZE], id[AUTH_ID_SIZE];

    ck_assert_int_eq(digest_init(), 0);
    s = fresh(&t);
    ck_assert_int_eq(auth_create(s, 0, &a), 0);
    ck_assert_int_eq(auth_token_create(s, "read", "", reader, id), STORE_OK);
    ck_assert_int_eq(check(a, NULL, AUTH_SUBMIT, &who), AUTH_OK);
    ck_assert_str_eq(who.id, "anonymous");
    /* a token still names its holder (idempotency keys are per holder) */
    ck_assert_int_eq(check(a, reader, AUTH_SUBMIT, &who), AUTH_OK);
    ck_assert_str_eq(who.id, id);
    ck_assert_int_eq(check(a, NULL, AUTH_WORKER, &who), AUTH_EMISSING);
    ck_assert_int_eq(check(a, reader, AUTH_WORKER, &who), AUTH_EFORBIDDEN);
    auth_destroy(a);
    store_close(s);
    tmpdir_remove(&t);
}
END_TEST

Suite *auth_suite(void)
{
    Suite *s = suite_create("auth");
    TCase *tc = tcase_create("tokens");

    tcase_add_test(tc, roles_grant_their_rights_only);
    tcase_add_test(tc, without_required_auth_only_workers_need_tokens);
    suite_add_tcase(s, tc);
    return s;
}
