// events.js: the server-sent events of a job (GET /v1/jobs/{id}/events)
// or a study (GET /v1/studies/{id}/events), read with fetch() rather than
// EventSource.
//
// Why: the daemon authenticates /events like every other route, by the
// Authorization header alone, and EventSource cannot send headers. A
// streamed fetch can, and it can also send Last-Event-ID when it
// reconnects, as EventSource would: the daemon then sends the job's state
// if it changed meanwhile (progress is a state, not a log).
//
// Each event's data is the job (study) as GET shows it; "done" is the
// last one and ends the stream.

import { authHeaders, ApiError } from './api.js';

// Splits the text/event-stream into events; calls onEvent({id, event,
// data}) for each complete one; keeps the retry delay the server asks
// for in state.retry. state starts as {buf: '', data: [], event: '',
// id: '', retry}; text may end anywhere, even inside a line.
export function parseChunk(state, text, onEvent) {
    state.buf += text;
    let nl;
    while ((nl = state.buf.search(/\r\n|\r|\n/)) >= 0) {
        // a CR that ends the text may be half of a CRLF: wait for more
        if (nl === state.buf.length - 1 && state.buf[nl] === '\r')
            break;
        const line = state.buf.slice(0, nl);
        const len = state.buf.startsWith('\r\n', nl) ? 2 : 1;
        state.buf = state.buf.slice(nl + len);
        if (line === '') {
            if (state.data.length)
                onEvent({ id: state.id, event: state.event || 'message',
                          data: state.data.join('\n') });
            state.data = [];
            state.event = '';
            continue;
        }
        if (line.startsWith(':'))
            continue; // a keep-alive comment
        const colon = line.indexOf(':');
        const field = colon < 0 ? line : line.slice(0, colon);
        let value = colon < 0 ? '' : line.slice(colon + 1);
        if (value.startsWith(' '))
            value = value.slice(1);
        if (field === 'data')
            state.data.push(value);
        else if (field === 'event')
            state.event = value;
        else if (field === 'id')
            state.id = value;
        else if (field === 'retry' && /^\d+$/.test(value))
            state.retry = Number(value);
    }
}

// Follows job id until it finishes or signal aborts: onJob(job, done) for
// every event. Reconnects after the server's retry delay when the stream
// breaks; an HTTP error (404, 401, ...) ends it through onError.
export function followJob(id, onJob, opts = {}) {
    return followStream(`/v1/jobs/${encodeURIComponent(id)}/events`, onJob,
                        opts);
}

// The same for the event stream at path (a job's or a study's).
export async function followStream(path, onJob, { signal, onError } = {}) {
    const state = { buf: '', data: [], event: '', id: '', retry: 2000 };
    let lastId = '';
    while (!signal?.aborted) {
        try {
            const headers = authHeaders({ Accept: 'text/event-stream' });
            if (lastId)
                headers['Last-Event-ID'] = lastId;
            const resp = await fetch(path,
                                     { headers, signal, cache: 'no-store' });
            if (!resp.ok) {
                let problem = { status: resp.status, detail: resp.statusText };
                try {
                    problem = await resp.json();
                } catch (e) {
                    // keep the stand-in
                }
                throw new ApiError(resp.status, problem);
            }
            // a half event of a broken connection is never completed
            state.buf = '';
            state.data = [];
            state.event = '';
            const reader = resp.body.getReader();
            const dec = new TextDecoder();
            let finished = false;
            for (;;) {
                const { value, done } = await reader.read();
                if (done)
                    break;
                parseChunk(state, dec.decode(value, { stream: true }), (ev) => {
                    if (ev.id)
                        lastId = ev.id;
                    let job;
                    try {
                        job = JSON.parse(ev.data);
                    } catch (e) {
                        return; // not an event of this API: skip it
                    }
                    const isDone = ev.event === 'done';
                    finished = finished || isDone;
                    onJob(job, isDone);
                });
            }
            if (finished)
                return;
        } catch (e) {
            if (signal?.aborted)
                return;
            if (e instanceof ApiError) {
                onError?.(e);
                return;
            }
            // a broken connection: try again below
        }
        await new Promise((res) => setTimeout(res, state.retry));
    }
}
