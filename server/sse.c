/*
 * sse.c: GET /v1/jobs/{id}/events, a job's progress as server-sent
 * events (text/event-stream).
 *
 * Each event is the job as GET /v1/jobs/{id} shows it; its id is the
 * job's version, so a client that reconnects with Last-Event-ID gets what
 * it missed, coalesced into the job's current state (progress is a state,
 * not a log). While the job runs the events are named "progress"; the one
 * that shows a finished job is named "done" and ends the stream. An idle
 * stream sends a comment line every keep-alive interval, which also lets
 * the daemon notice a client that went away.
 *
 * Invariant: the stream's connection is parked on the events waitlist
 * exactly while the content reader has nothing to send; it reads the job
 * again on every wake, so a wake is never lost (see waitlist.h).
 */
#include <microhttpd.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/job_json.h"
#include "buf.h"
#include "clock.h"
#include "log.h"
#include "routes.h"
#include "service.h"
#include "store.h"
#include "waitlist.h"

#define SSE_BUF_CAP  (256 * 1024)
#define SSE_RETRY_MS 2000

struct sse_stream {
    struct service *svc;
    char id[JOB_ID_SIZE];
    long long last_version; /* id of the last event sent */
    struct waitlist_entry wait;
    struct buf out; /* bytes not yet handed to the connection */
    size_t off;
    double last_write_s;
    int started, ended;
};

/* Queues the event for job j; -1 if out of room. */
static int add_event(struct sse_stream *s, const struct job_record *j)
{
    char *data = job_json_encode(j, NULL);
    int rc;

    if (!data)
        return -1;
    rc = buf_printf(
        &s->out, "id: %lld\nevent: %s\ndata: %s\n\n", (long long)j->version,
        job_json_state_terminal(j->state) ? "done" : "progress", data);
    free(data);
    return rc == BUF_OK ? 0 : -1;
}

/* Finds something to send into s->out; 1 if there is, 0 if the stream
 * may end, -1 on error, 2 if the connection was parked. */
static int refill(struct sse_stream *s)
{
    struct service *svc = s->svc;
    struct job_record j;
    double now, keep = 1e-3 * svc->sse_keepalive_ms;
    uint64_t seq;
    int rc;

    if (!s->started) {
        s->started = 1;
        return buf_printf(&s->out, "retry: %d\n\n", SSE_RETRY_MS) == BUF_OK
                   ? 1
                   : -1;
    }
    for (;;) {
        seq = waitlist_seq(svc->events);
        rc = store_job_get(svc->store, s->id, &j, NULL);
        if (rc != STORE_OK)
            return -1;
        if (j.version > s->last_version) {
            s->last_version = j.version;
            s->ended = job_json_state_terminal(j.state);
            return add_event(s, &j) == 0 ? 1 : -1;
        }
        if (job_json_state_terminal(j.state) || atomic_load(&svc->draining))
            return 0;
        now = clock_mono_s();
        if (now - s->last_write_s >= keep)
            return buf_printf(&s->out, ": keep-alive\n\n") == BUF_OK ? 1 : -1;
        s->wait.deadline_s = s->last_write_s + keep;
        if (waitlist_park(svc->events, &s->wait, seq))
            return 2;
    }
}

static ssize_t sse_read(void *cls, uint64_t pos, char *dst, size_t max)
{
    struct sse_stream *s = cls;
    size_t n;
    int rc;

    (void)pos;
    while (s->off >= s->out.len) {
        s->out.len = s->off = 0;
        if (s->ended)
            return MHD_CONTENT_READER_END_OF_STREAM;
        rc = refill(s);
        if (rc == 2)
            return 0; /* parked: called again once woken */
        if (rc == 0)
            return MHD_CONTENT_READER_END_OF_STREAM;
        if (rc < 0)
            return MHD_CONTENT_READER_END_WITH_ERROR;
    }
    n = s->out.len - s->off;
    if (n > max)
        n = max;
    memcpy(dst, s->out.data + s->off, n);
    s->off += n;
    s->last_write_s = clock_mono_s();
    return (ssize_t)n;
}

static void sse_free(void *cls)
{
    struct sse_stream *s = cls;

    buf_free(&s->out);
    free(s);
}

void sse_events(struct http_req *r)
{
    struct service *svc = http_service(r);
    const char *last = http_header(r, "Last-Event-ID");
    struct sse_stream *s;
    struct job_record j;
    int rc = store_job_get(svc->store, http_param(r, 0), &j, NULL);
    char *end;

    if (rc == STORE_ENOTFOUND) {
        http_send_problem(r, PROBLEM_NOT_FOUND, "no job %s", http_param(r, 0));
        return;
    }
    if (rc != STORE_OK) {
        http_send_store_error(r, rc, "job");
        return;
    }
    /* a reconnect (EventSource after the "done" event ended the stream)
     * to a finished job it has seen the last of: 204 tells it to stop
     * retrying (WHATWG HTML, server-sent events) */
    if (last && job_json_state_terminal(j.state)) {
        long long v = strtoll(last, &end, 10);

        if (end != last && !*end && v >= j.version) {
            http_send(r, 204, NULL, NULL, 0, NULL);
            return;
        }
    }
    /* HEAD: the headers of the stream; not the stream itself, whose
     * chunked end libmicrohttpd 0.9.75 would send as a body */
    if (http_is_head(r)) {
        struct http_headers h = {.cache_control = "no-cache"};

        http_send(r, 200, "text/event-stream", NULL, 0, &h);
        return;
    }
    s = calloc(1, sizeof(*s));
    if (!s) {
        http_send_problem(r, PROBLEM_INTERNAL, "out of memory");
        return;
    }
    s->svc = svc;
    snprintf(s->id, sizeof(s->id), "%s", j.id);
    snprintf(s->wait.key, sizeof(s->wait.key), "%s", j.id);
    s->wait.conn = http_connection(r);
    s->last_write_s = clock_mono_s();
    buf_init(&s->out, SSE_BUF_CAP);
    if (last) {
        long long v = strtoll(last, &end, 10);

        /* an id from another life of the job is ignored */
        if (end != last && !*end && v > 0 && v <= j.version)
            s->last_version = v;
    }
    http_send_stream(r, "text/event-stream", sse_read, s, sse_free);
}
