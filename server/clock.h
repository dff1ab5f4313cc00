/*
 * clock.h: the two clocks of the service.
 *
 * Wall time (milliseconds since the Unix epoch) is what the store records
 * and the API prints; it may jump. The monotonic clock never jumps and is
 * what durations, deadlines and timeouts are measured on. Both are
 * thread-safe and cannot fail on Linux.
 */
#ifndef SWASHGAP_CLOCK_H
#define SWASHGAP_CLOCK_H

#include <stdint.h>

/* Milliseconds since 1970-01-01T00:00:00Z (CLOCK_REALTIME). */
int64_t clock_now_ms(void);

/* Seconds on CLOCK_MONOTONIC, with sub-microsecond resolution. */
double clock_mono_s(void);

#endif
