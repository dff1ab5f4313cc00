/*
 * json_pointer.c: JSON pointers (RFC 6901) into a cJSON tree, as a study's
 * axes use them (see json_pointer.h).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "json_pointer.h"

int json_pointer_valid(const char *p)
{
    size_t k;

    if (p[0] != '/' || !p[1])
        return 0;
    for (k = 0; p[k]; k++)
        if (p[k] == '~' && p[k + 1] != '0' && p[k + 1] != '1')
            return 0;
    return 1;
}

/* The next reference token of *p (after its '/') unescaped into tok;
 * advances *p. 0 at the end. */
static int next_token(const char **p, char *tok, size_t size)
{
    const char *s = *p;
    size_t n = 0;

    if (*s != '/')
        return 0;
    for (s++; *s && *s != '/'; s++) {
        char c = *s;

        if (c == '~') {
            c = s[1] == '1' ? '/' : '~';
            s++;
        }
        if (n + 1 < size)
            tok[n++] = c;
    }
    tok[n] = '\0';
    *p = s;
    return 1;
}

/* The index an array token names, or -1. */
static long array_index(const char *tok, int size)
{
    char *end;
    long i;

    if (!tok[0] || (tok[0] == '0' && tok[1]) || tok[0] < '0' || tok[0] > '9')
        return -1;
    i = strtol(tok, &end, 10);
    return *end || i >= size ? -1 : i;
}

int json_pointer_set(cJSON *root, const char *pointer, cJSON *v, char *why,
                     size_t wsz)
{
    const char *p = pointer;
    char tok[JSON_POINTER_TOKEN_SIZE];
    cJSON *cur = root, *next;

    while (next_token(&p, tok, sizeof(tok))) {
        int last = *p == '\0';
        long i = -1;

        if (cJSON_IsArray(cur)) {
            i = array_index(tok, cJSON_GetArraySize(cur));
            if (i < 0) {
                snprintf(why, wsz, "'%.64s' is not an index of the array there",
                         tok);
                break;
            }
            next = cJSON_GetArrayItem(cur, (int)i);
        } else if (cJSON_IsObject(cur)) {
            next = cJSON_GetObjectItemCaseSensitive(cur, tok);
        } else {
            snprintf(why, wsz,
                     "'%.64s' goes into a value that is neither an "
                     "object nor an array in the base case",
                     tok);
            break;
        }
        if (last) {
            int ok = i >= 0 ? cJSON_ReplaceItemInArray(cur, (int)i, v)
                     : next
                         ? cJSON_ReplaceItemInObjectCaseSensitive(cur, tok, v)
                         : cJSON_AddItemToObject(cur, tok, v);

            if (!ok) {
                snprintf(why, wsz, "out of memory");
                break;
            }
            return 0;
        }
        if (!next) {
            next = cJSON_AddObjectToObject(cur, tok);
            if (!next) {
                snprintf(why, wsz, "out of memory");
                break;
            }
        }
        cur = next;
    }
    cJSON_Delete(v);
    return -1;
}

int json_pointers_overlap(const char *a, const char *b)
{
    size_t na = strlen(a), nb = strlen(b), n = na < nb ? na : nb;

    return !strncmp(a, b, n) && (na == nb || (na < nb ? b[n] : a[n]) == '/');
}
