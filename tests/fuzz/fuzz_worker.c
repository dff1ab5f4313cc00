/*
 * fuzz_worker.c: libFuzzer target for the messages between the daemon
 * and its workers (api/worker_json.h): every parser gets the same bytes,
 * the daemon's (claim, heartbeat, result upload) and the worker's (the
 * assignment, the heartbeat's reply). A message a parser accepts must
 * encode back to a message it accepts again with the same content.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "api/worker_json.h"
#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void claim(const char *t, size_t n)
{
    struct worker_claim c, c2;
    struct api_errors e;
    char *back;
    int rc = worker_json_claim_parse(t, n, &c, &e);

    if (rc == API_EINVALID) {
        fuzz_check_errors(&e, t, n);
        return;
    }
    if (rc != API_OK)
        fuzz_fail("worker_json_claim_parse returned %d", rc);
    back = worker_json_claim_encode(&c);
    if (!back || worker_json_claim_parse(back, strlen(back), &c2, &e) ||
        strcmp(c.worker, c2.worker) || c.wait_s != c2.wait_s)
        fuzz_fail("a claim does not round-trip: %s", back ? back : "(null)");
    free(back);
}

static void assignment(const char *t, size_t n)
{
    struct worker_assignment a;

    if (worker_json_assignment_parse(t, n, &a) == API_OK &&
        (!a.job_id[0] || !a.lease[0] || !a.case_json))
        fuzz_fail("an assignment without a job, a lease or a case");
    free(a.case_json);
}

/* cJSON prints a number with 15 digits when that reads back within one
 * unit in the last place (its compare_double), so a round trip is exact
 * to that, not to the bit. */
static int same_number(double a, double b)
{
    return fabs(a - b) <= fmax(fabs(a), fabs(b)) * 2 * DBL_EPSILON;
}

static void beat(const char *t, size_t n)
{
    struct job_progress p, p2;
    struct api_errors e;
    char lease[WORKER_LEASE_SIZE], lease2[WORKER_LEASE_SIZE], *back;
    int rc = worker_json_beat_parse(t, n, lease, &p, &e), cancel = 0;

    (void)worker_json_beat_reply_parse(t, n, &cancel);
    if (rc == API_EINVALID) {
        fuzz_check_errors(&e, t, n);
        return;
    }
    if (rc != API_OK)
        fuzz_fail("worker_json_beat_parse returned %d", rc);
    back = worker_json_beat_encode(lease, &p);
    if (!back || worker_json_beat_parse(back, strlen(back), lease2, &p2, &e) ||
        strcmp(lease, lease2) || !same_number(p.fraction, p2.fraction) ||
        strcmp(p.stage, p2.stage) || p.revolution != p2.revolution)
        fuzz_fail("a heartbeat does not round-trip: %s",
                  back ? back : "(null)");
    free(back);
}

static void result(const char *t, size_t n)
{
    struct worker_result r;
    struct api_errors e;
    size_t k;
    int rc = worker_json_result_parse(t, n, &r, &e);

    if (rc == API_EINVALID)
        fuzz_check_errors(&e, t, n);
    else if (rc != API_OK)
        fuzz_fail("worker_json_result_parse returned %d", rc);
    for (k = 0; rc == API_OK && k < r.n_fields; k++)
        if (r.fields[k].n !=
            (size_t)r.fields[k].shape[0] * (size_t)r.fields[k].shape[1])
            fuzz_fail("field %zu: %zu values for its shape", k, r.fields[k].n);
    worker_json_result_free(&r);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *t = (const char *)data;
    int revolution = 0;
    double angle = NAN;
    char stage[96];

    claim(t, size);
    assignment(t, size);
    beat(t, size);
    result(t, size);
    /* the stage text of a heartbeat, as the worker's progress hook reads */
    if (size < sizeof(stage)) {
        memcpy(stage, t, size);
        stage[size] = '\0';
        (void)worker_json_stage_parse(stage, &revolution, &angle);
    }
    return 0;
}
