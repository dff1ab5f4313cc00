/*
 * sse.c: GET /v1/jobs/{id}/events and GET /v1/studies/{id}/events, the
 * progress of a job or a study as server-sent events (text/event-stream).
 *
 * Each event is the job (study) as GET /v1/jobs/{id} (/v1/studies/{id})
 * shows it; its id is the version, so a client that reconnects with
 * Last-Event-ID gets what it missed, coalesced into the current state
 * (progress is a state, not a log). While it runs the events are named
 * "progress"; the one that shows it finished is named "done" and ends
 * the stream. A study's stream is woken by every change of its points
 * (queue.c wakes the study's id with the point's). An idle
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
#include "api/study_json.h"
#include "buf.h"
#include "clock.h"
#include "log.h"
#include "routes.h"
#include "service.h"
#include "store.h"
#include "waitlist.h"

#define SSE_BUF_CAP  (256 * 1024)
#define SSE_RETRY_MS 2000

/* What a stream shows: the current version, whether it has finished,
 * and (json not NULL) its encoding, malloc'd. */
struct sse_item {
    long long version;
    int terminal;
};

/* Reads the item id: STORE_OK or a STORE_E* code; *json (if json is not
 * NULL) gets its encoding (NULL if out of memory). */
typedef int (*sse_load_fn)(struct service *svc, const char *id,
                           struct sse_item *it, char **json);

struct sse_stream {
    struct service *svc;
    sse_load_fn load;
    char id[JOB_ID_SIZE];
    long long last_version; /* id of the last event sent */
    struct waitlist_entry wait;
    struct buf out; /* bytes not yet handed to the connection */
    size_t off;
    double last_write_s;
    int started, ended;
};

static int load_job(struct service *svc, const char *id, struct sse_item *it,
                    char **json)
{
    struct job_record j;
    int rc = store_job_get(svc->store, id, &j, NULL);

    if (rc != STORE_OK)
        return rc;
    it->version = j.version;
    it->terminal = job_json_state_terminal(j.state);
    if (json)
        *json = job_json_encode(&j, NULL);
    return STORE_OK;
}

static int load_study(struct service *svc, const char *id, struct sse_item *it,
                      char **json)
{
    struct study_record st;
    int rc = store_study_get(svc->store, id, &st, NULL);

    if (rc != STORE_OK)
        return rc;
    it->version = st.version;
    it->terminal = job_json_state_terminal(study_json_state(&st));
    if (json)
        *json = study_json_encode(&st, NULL);
    study_json_records_free(&st, 1);
    return STORE_OK;
}

/* Queues the event of item it with its encoding data (taken); -1 if out
 * of room. */
static int add_event(struct sse_stream *s, const struct sse_item *it,
                     char *data)
{
    int rc;

    if (!data)
        return -1;
    rc = buf_printf(&s->out, "id: %lld\nevent: %s\ndata: %s\n\n", it->version,
                    it->terminal ? "done" : "progress", data);
    free(data);
    return rc == BUF_OK ? 0 : -1;
}

/* Finds something to send into s->out; 1 if there is, 0 if the stream
 * may end, -1 on error, 2 if the connection was parked. */
static int refill(struct sse_stream *s)
{
    struct service *svc = s->svc;
    struct sse_item it;
    char *json = NULL;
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
        rc = s->load(svc, s->id, &it, &json);
        if (rc != STORE_OK) {
            free(json);
            return -1;
        }
        if (it.version > s->last_version) {
            s->last_version = it.version;
            s->ended = it.terminal;
            return add_event(s, &it, json) == 0 ? 1 : -1;
        }
        free(json);
        json = NULL;
        if (it.terminal || atomic_load(&svc->draining))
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

/* The stream of item {id} of kind what ("job", "study"). */
static void serve(struct http_req *r, sse_load_fn load, const char *what)
{
    struct service *svc = http_service(r);
    const char *last = http_header(r, "Last-Event-ID");
    struct sse_stream *s;
    struct sse_item j;
    int rc = load(svc, http_param(r, 0), &j, NULL);
    char *end;

    if (rc == STORE_ENOTFOUND) {
        http_send_problem(r, PROBLEM_NOT_FOUND, "no %s %s", what,
                          http_param(r, 0));
        return;
    }
    if (rc != STORE_OK) {
        http_send_store_error(r, rc, what);
        return;
    }
    /* a reconnect (EventSource after the "done" event ended the stream)
     * to a finished job it has seen the last of: 204 tells it to stop
     * retrying (WHATWG HTML, server-sent events) */
    if (last && j.terminal) {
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
    s->load = load;
    snprintf(s->id, sizeof(s->id), "%s", http_param(r, 0));
    snprintf(s->wait.key, sizeof(s->wait.key), "%s", http_param(r, 0));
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

void sse_events(struct http_req *r)
{
    serve(r, load_job, "job");
}

void sse_study_events(struct http_req *r)
{
    serve(r, load_study, "study");
}
