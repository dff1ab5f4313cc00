/*
 * log.h: structured log lines.
 *
 * One event is one line on stderr in logfmt:
 *   ts=2024-05-01T12:00:00.123Z level=info event=http method=GET ...
 * Keys are fixed words; values with spaces, quotes or '=' are quoted with
 * \" and \\ escaped, so that a line can be split by a machine. A line is
 * written with one write(2), so lines of concurrent threads never mix.
 * The level threshold is process-wide and set once at start-up, before
 * threads exist; everything else is thread-safe.
 */
#ifndef SWASHGAP_LOG_H
#define SWASHGAP_LOG_H

enum log_level { LOG_DEBUG, LOG_INFO, LOG_WARN, LOG_ERROR };

/* Sets the lowest level that is written (default LOG_INFO) and the
 * component name every line carries (e.g. "serve", "worker"; borrowed:
 * it must outlive all logging). Not thread-safe: call it first. */
void log_setup(enum log_level min, const char *component);

/* Whether a line at level would be written. */
int log_enabled(enum log_level level);

/* Writes one line: event name, then pairs of (key, value) strings ended
 * by a NULL key. A NULL value is written as an empty string. Lines longer
 * than 4 KiB are cut, never split. */
void log_kv(enum log_level level, const char *event, ...);

/* log_kv() with one formatted value under the key "msg". */
void log_msg(enum log_level level, const char *event, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#endif
