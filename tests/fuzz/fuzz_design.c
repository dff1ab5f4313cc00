/*
 * fuzz_design.c: libFuzzer target for the design envelope, as POST and
 * PUT /v1/designs read it (server/routes_designs.c): design_json_parse(),
 * then the machine checked through a probe case (design_json_probe_case(),
 * case_validate(), design_json_machine_errors()).
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "api/design_json.h"
#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct design_input in;
    struct api_errors e;
    char *probe = NULL, *canonical = NULL;
    int rc = design_json_parse((const char *)data, size, &in, &e);

    if (rc == API_EINVALID) {
        fuzz_check_errors(&e, (const char *)data, size);
        design_json_input_free(&in);
        return 0;
    }
    if (rc != API_OK)
        fuzz_fail("design_json_parse returned %d", rc);
    if (!in.name[0] || !in.machine_json)
        fuzz_fail("a design without a name or a machine was accepted");
    if (design_json_probe_case(in.machine_json, &probe) != API_OK)
        fuzz_fail("design_json_probe_case failed");
    memset(&e, 0, sizeof(e));
    rc = case_validate(probe, strlen(probe), &canonical, &e);
    if (rc == API_EINVALID) {
        design_json_machine_errors(&e);
        fuzz_check_errors(&e, (const char *)data, size);
    } else if (rc != API_OK) {
        fuzz_fail("case_validate returned %d", rc);
    }
    free(canonical);
    free(probe);
    design_json_input_free(&in);
    return 0;
}
