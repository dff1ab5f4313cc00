/*
 * case.c: case_validate(), the public entry of the case format (case.h):
 * parse and check into struct case_model (case_model.c, case_check.c),
 * then write it back canonical.
 */
#include <string.h>

#include "case.h"
#include "case_model.h"

int case_validate(const char *json, size_t len, char **canonical,
                  struct api_errors *err)
{
    struct api_errors scratch;
    struct case_model m;
    int rc;

    if (canonical)
        *canonical = NULL;
    if (!err)
        err = &scratch;
    rc = case_model_parse(json, len, &m, err);
    if (rc == API_OK && canonical)
        rc = case_model_write(&m, canonical);
    return rc;
}
