/*
 * case.c: case_validate(), the public entry of the case format (case.h):
 * parse and check into struct case_model (case_model.c, case_check.c),
 * bound its cost (case_cost.c), then write it back canonical. The cost is
 * an admission rule, not a property of the case: case_model_parse(),
 * which the worker runs, never applies it, so a case accepted under one
 * bound still runs after the bound changed. The influence matrix a case
 * names is looked up through the limits' resolver (case_matrix.h).
 */
#include <string.h>

#include "case.h"
#include "case_cost.h"
#include "case_matrix.h"
#include "case_model.h"

int case_validate_limited(const char *json, size_t len,
                          const struct case_limits *lim, char **canonical,
                          struct api_errors *err)
{
    static const struct case_limits def = {.max_seconds =
                                               CASE_DEFAULT_MAX_SECONDS};
    struct api_errors scratch;
    struct case_model m;
    int rc;

    if (canonical)
        *canonical = NULL;
    if (!err)
        err = &scratch;
    if (!lim)
        lim = &def;
    rc = case_model_parse(json, len, &m, err);
    if (rc == API_OK && case_cost_check(&m, lim->max_seconds, err))
        rc = API_EINVALID;
    if (rc == API_OK)
        rc = case_matrix_resolve(&m, lim, err);
    if (rc == API_OK && canonical)
        rc = case_model_write(&m, canonical);
    return rc;
}

int case_validate(const char *json, size_t len, char **canonical,
                  struct api_errors *err)
{
    return case_validate_limited(json, len, NULL, canonical, err);
}
