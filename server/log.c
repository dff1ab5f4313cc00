/*
 * log.c: logfmt lines on stderr (see log.h).
 *
 * Invariant: a line is assembled in a stack buffer and leaves with a
 * single write(2); a line that does not fit is cut at the buffer's end
 * and still ends with a newline.
 */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "log.h"

#define LOG_LINE_MAX 4096

static enum log_level log_min = LOG_INFO;
static const char *log_component = "swashgap";

static const char *const level_names[] = {"debug", "info", "warn", "error"};

void log_setup(enum log_level min, const char *component)
{
    log_min = min;
    if (component)
        log_component = component;
}

int log_enabled(enum log_level level)
{
    return level >= log_min;
}

struct line {
    char buf[LOG_LINE_MAX];
    size_t len;
};

static void put_raw(struct line *l, const char *s, size_t n)
{
    size_t room = sizeof(l->buf) - 1 - l->len; /* keep one for '\n' */

    if (n > room)
        n = room;
    memcpy(l->buf + l->len, s, n);
    l->len += n;
}

static void put_value(struct line *l, const char *v)
{
    int quote = (*v == '\0') || strpbrk(v, " \"=\\\t\n") != NULL;
    const char *p;

    if (!quote) {
        put_raw(l, v, strlen(v));
        return;
    }
    put_raw(l, "\"", 1);
    for (p = v; *p; p++) {
        if (*p == '"' || *p == '\\')
            put_raw(l, "\\", 1);
        if (*p == '\n')
            put_raw(l, "\\n", 2);
        else if (*p == '\t')
            put_raw(l, "\\t", 2);
        else
            put_raw(l, p, 1);
    }
    put_raw(l, "\"", 1);
}

static void put_pair(struct line *l, const char *k, const char *v)
{
    put_raw(l, " ", 1);
    put_raw(l, k, strlen(k));
    put_raw(l, "=", 1);
    put_value(l, v ? v : "");
}

static void line_start(struct line *l, enum log_level level, const char *event)
{
    struct timespec ts;
    struct tm tm;
    char stamp[40];
    size_t n;

    clock_gettime(CLOCK_REALTIME, &ts);
    gmtime_r(&ts.tv_sec, &tm);
    n = strftime(stamp, sizeof(stamp), "%Y-%m-%dT%H:%M:%S", &tm);
    snprintf(stamp + n, sizeof(stamp) - n, ".%03ldZ", ts.tv_nsec / 1000000);
    l->len = 0;
    put_raw(l, "ts=", 3);
    put_raw(l, stamp, strlen(stamp));
    put_pair(l, "level", level_names[level]);
    put_pair(l, "component", log_component);
    put_pair(l, "event", event);
}

static void line_end(struct line *l)
{
    ssize_t w;
    size_t off = 0;

    l->buf[l->len++] = '\n';
    while (off < l->len) {
        w = write(STDERR_FILENO, l->buf + off, l->len - off);
        if (w <= 0)
            return; /* nowhere to report a failing stderr */
        off += (size_t)w;
    }
}

void log_kv(enum log_level level, const char *event, ...)
{
    struct line l;
    va_list ap;
    const char *k;

    if (!log_enabled(level))
        return;
    line_start(&l, level, event);
    va_start(ap, event);
    for (k = va_arg(ap, const char *); k; k = va_arg(ap, const char *))
        put_pair(&l, k, va_arg(ap, const char *));
    va_end(ap);
    line_end(&l);
}

void log_msg(enum log_level level, const char *event, const char *fmt, ...)
{
    struct line l;
    char msg[2048];
    va_list ap;

    if (!log_enabled(level))
        return;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof(msg), fmt, ap);
    va_end(ap);
    line_start(&l, level, event);
    put_pair(&l, "msg", msg);
    line_end(&l);
}
