/*
 * json_pointer.h: JSON pointers (RFC 6901) into a cJSON tree: the member
 * a study's axis sets in its base case.
 */
#ifndef SWASHGAP_JSON_POINTER_H
#define SWASHGAP_JSON_POINTER_H

#include <cjson/cJSON.h>
#include <stddef.h>

/* the longest reference token kept (longer ones are cut) */
#define JSON_POINTER_TOKEN_SIZE 160

/* Whether p is a JSON pointer naming a member ("/a/b", escapes ~0 ~1). */
int json_pointer_valid(const char *p);

/* Sets the member pointer of root to v (taken, deleted on failure),
 * making missing objects on the way. 0, or -1 with the reason in why. */
int json_pointer_set(cJSON *root, const char *pointer, cJSON *v, char *why,
                     size_t wsz);

/* Whether pointers a and b overlap: equal, or one inside the other. */
int json_pointers_overlap(const char *a, const char *b);

#endif
