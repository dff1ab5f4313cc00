/*
 * fuzz_submission.c: libFuzzer target for the submission envelope, as
 * POST /v1/jobs reads it (server/routes_jobs.c): job_json_submit_parse();
 * a submission that names a design gets a stored machine in place of
 * "design" (job_json_submit_with_machine()); the case is then validated
 * with the checks of fuzz.c.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "api/job_json.h"
#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* A stored design's machine: the block of the reference pump. */
static const char machine[] =
    "{\"pistons\": 9, \"block\": {\"sealing_land_m\": [0.0315, 0.035, "
    "0.044, 0.0475]}, \"valve_plate\": {\"kidney_angle_deg\": 26, "
    "\"hp_port_deg\": [15, 165], \"lp_port_deg\": [195, 345]}}";

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *body = (const char *)data;
    struct job_submit s;
    struct api_errors e;
    char *text = NULL;
    int rc = job_json_submit_parse(body, size, &s, &e);

    if (rc == API_EINVALID) {
        fuzz_check_errors(&e, body, size);
        return 0;
    }
    if (rc != API_OK)
        fuzz_fail("job_json_submit_parse returned %d", rc);
    if (!s.has_design) {
        fuzz_case(body, size);
        return 0;
    }
    if (!s.design_id[0])
        fuzz_fail("a design without an id was accepted");
    rc = job_json_submit_with_machine(body, size, machine, &text);
    if (rc != API_OK)
        fuzz_fail("job_json_submit_with_machine returned %d", rc);
    fuzz_case(text, strlen(text));
    free(text);
    return 0;
}
