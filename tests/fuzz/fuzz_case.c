/*
 * fuzz_case.c: libFuzzer target for the case validator: case_validate()
 * on arbitrary bytes, with the checks of fuzz.c.
 */
#include <stdint.h>

#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_case((const char *)data, size);
    return 0;
}
