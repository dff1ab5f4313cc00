/*
 * cmd_token.c: `swashgap token create|list|revoke --db FILE`: bearer
 * tokens, written straight into the database (an administrator's tool,
 * like sqlite3 itself; the daemon sees a new or revoked token with its
 * next request). A created token is printed once and never stored.
 */
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "args.h"
#include "auth.h"
#include "clock.h"
#include "commands.h"
#include "digest.h"
#include "embed.h"
#include "store.h"

#define MAX_LIST 1000

static int open_db(const char *path, struct store **s)
{
    struct store_migration migs[64];
    struct store_options o = {0};
    char msg[512];
    int n = embed_migrations(migs, 64);

    o.migrations = migs;
    o.n_migrations = n > 0 ? (size_t)n : 0;
    o.readers = 1;
    if (store_open(path, &o, s, msg, sizeof(msg)) != STORE_OK) {
        fprintf(stderr, "swashgap token: %s: %s\n", path, msg);
        return -1;
    }
    return 0;
}

static int list(struct store *s)
{
    static struct store_token t[MAX_LIST];
    char when[32];
    int n, k;

    if (store_token_list(s, t, MAX_LIST, &n) != STORE_OK)
        return 1;
    for (k = 0; k < n; k++) {
        time_t sec = (time_t)(t[k].created_ms / 1000);

        strftime(when, sizeof(when), "%Y-%m-%dT%H:%M:%SZ", gmtime(&sec));
        printf("%s  %-7s %s  %s%s", t[k].id, t[k].role, when, t[k].name,
               t[k].revoked_ms ? "  (revoked)" : "");
        if (t[k].expires_ms) {
            sec = (time_t)(t[k].expires_ms / 1000);
            strftime(when, sizeof(when), "%Y-%m-%dT%H:%M:%SZ", gmtime(&sec));
            printf("  (%s %s)",
                   t[k].expires_ms <= clock_now_ms() ? "expired" : "expires",
                   when);
        }
        printf("\n");
    }
    return 0;
}

int cmd_token(int argc, char **argv)
{
    const char *db = "./swashgap.db", *role = NULL, *name = "";
    char *pos[2], token[AUTH_TOKEN_SIZE], id[AUTH_ID_SIZE];
    struct store *s = NULL;
    int npos, rc, expires_s = 0;
    const struct args_opt opts[] = {
        {"db", ARGS_STR, &db, 0, 0, "database file (./swashgap.db)"},
        {"role", ARGS_STR, &role, 0, 0, "create: read, submit, admin, worker"},
        {"name", ARGS_STR, &name, 0, 0, "create: a label for the token"},
        {"expires-in-s", ARGS_INT, &expires_s, 1, 2000000000,
         "create: the token expires this many seconds from now (never)"},
        {NULL, ARGS_STR, NULL, 0, 0, NULL},
    };

    rc = args_parse(argc, argv, opts, "token create|list|revoke [ID] [OPTIONS]",
                    pos, 2, &npos);
    if (rc)
        return rc == 1 ? 0 : EXIT_USAGE;
    if (npos < 1 ||
        (strcmp(pos[0], "create") && strcmp(pos[0], "list") &&
         strcmp(pos[0], "revoke")) ||
        (!strcmp(pos[0], "create") && (!role || !auth_role_grants(role))) ||
        (!strcmp(pos[0], "revoke") && npos != 2)) {
        fprintf(stderr, "usage: swashgap token create --role "
                        "read|submit|admin|worker [--name N]\n"
                        "              [--expires-in-s S] [--db FILE]\n"
                        "       swashgap token list [--db FILE]\n"
                        "       swashgap token revoke ID [--db FILE]\n");
        return EXIT_USAGE;
    }
    if (digest_init() != 0 || open_db(db, &s) != 0)
        return 1;
    if (!strcmp(pos[0], "list")) {
        rc = list(s);
    } else if (!strcmp(pos[0], "revoke")) {
        rc = store_token_revoke(s, pos[1], clock_now_ms());
        if (rc != STORE_OK)
            fprintf(stderr, "swashgap token: %s: %s\n", pos[1],
                    store_strerror(rc));
        rc = rc == STORE_OK ? 0 : 1;
    } else {
        rc = auth_token_create_expiring(
            s, role, name, expires_s ? clock_now_ms() + 1000LL * expires_s : 0,
            token, id);
        if (rc == STORE_OK) {
            printf("%s\n", token);
            fprintf(stderr, "token %s (%s) created; it is shown only now\n", id,
                    role);
        } else {
            fprintf(stderr, "swashgap token: %s\n", store_strerror(rc));
        }
        rc = rc == STORE_OK ? 0 : 1;
    }
    store_close(s);
    return rc;
}
