// api.js: the page's only way to the daemon: fetch() on the public API
// of docs/service.md, with the user's bearer token, and every error as the
// RFC 9457 problem the API answered with. Nothing here knows about views.

const TOKEN_KEY = 'swashgap.token';

// The token lives in sessionStorage: it stays with this tab, survives a
// reload, and is gone when the tab closes, so a shared screen does not
// keep it.
export function token() {
    return sessionStorage.getItem(TOKEN_KEY) || '';
}

export function setToken(t) {
    if (t)
        sessionStorage.setItem(TOKEN_KEY, t);
    else
        sessionStorage.removeItem(TOKEN_KEY);
}

export function authHeaders(extra = {}) {
    const h = { ...extra };
    const t = token();
    if (t)
        h.Authorization = `Bearer ${t}`;
    return h;
}

// An answer that was not 2xx. problem is the problem+json body (or a
// stand-in with the status when the body was something else).
export class ApiError extends Error {
    constructor(status, problem) {
        super(problem.detail || problem.title || `HTTP ${status}`);
        this.status = status;
        this.problem = problem;
    }
}

async function problemOf(resp) {
    const text = await resp.text();
    try {
        const p = JSON.parse(text);
        if (p && typeof p === 'object')
            return p;
    } catch (e) {
        // not JSON: fall through to the stand-in
    }
    return { status: resp.status, title: resp.statusText, detail: text };
}

// One request. Resolves to the Response for 2xx and 304; throws ApiError
// otherwise, after telling the page of a 401 so it can ask for a token.
export async function request(method, path, opts = {}) {
    const headers = authHeaders(opts.headers || {});
    let body = opts.body;
    if (body !== undefined && typeof body !== 'string'
        && !(body instanceof ArrayBuffer)) {
        body = JSON.stringify(body);
    }
    if (body !== undefined && !headers['Content-Type'])
        headers['Content-Type'] = 'application/json';
    const resp = await fetch(path, {
        method, headers, body, signal: opts.signal,
    });
    if (resp.ok || resp.status === 304)
        return resp;
    const problem = await problemOf(resp);
    if (resp.status === 401)
        window.dispatchEvent(new CustomEvent('swashgap:unauthorized',
                                             { detail: problem }));
    throw new ApiError(resp.status, problem);
}

export async function getJson(path, opts = {}) {
    const resp = await request('GET', path, opts);
    return resp.json();
}

// A field as float32 values: the octet-stream form is a quarter of the
// JSON's size and needs no parsing, which is what lets a 128x64 field
// open fast.
export async function getField(path, opts = {}) {
    const resp = await request('GET', path, {
        ...opts, headers: { Accept: 'application/octet-stream' },
    });
    const buf = await resp.arrayBuffer();
    const shape = (resp.headers.get('X-Shape') || '').split(',').map(Number);
    return {
        values: new Float32Array(buf),
        shape,
        unit: resp.headers.get('X-Unit') || '',
        angle_deg: Number(resp.headers.get('X-Angle-Deg')),
    };
}

// Bytes as lowercase hex digits (what sha256sum prints).
export function hex(bytes) {
    return Array.from(new Uint8Array(bytes),
                      (x) => x.toString(16).padStart(2, '0')).join('');
}

// A random Idempotency-Key: a retried or double-clicked submission then
// makes one job. crypto.randomUUID() needs a secure context, which a
// daemon reached by address over plain HTTP is not; getRandomValues works
// everywhere.
export function idempotencyKey() {
    const b = new Uint8Array(16);
    crypto.getRandomValues(b);
    return 'web-' + hex(b);
}

export async function submitCase(text, key) {
    const resp = await request('POST', '/v1/jobs', {
        body: text, headers: { 'Idempotency-Key': key },
    });
    return resp.json();
}

// Stores a gap's influence matrix file (an ArrayBuffer: the block's or
// the slipper's) under its SHA-256 sha (docs/service.md, "Influence
// matrices"): resolves to {created: true for 201, false for 200 (stored
// already), info: the answer, with its bytes, grid and extra_loads}.
export async function putMatrix(sha, bytes) {
    const resp = await request('PUT', `/v1/influence-matrices/${sha}`, {
        body: bytes, headers: { 'Content-Type': 'application/octet-stream' },
    });
    return { created: resp.status === 201, info: await resp.json() };
}

export async function cancelJob(id) {
    const resp = await request('POST', `/v1/jobs/${id}:cancel`);
    return resp.json();
}

export function jobPath(id, what = '') {
    return `/v1/jobs/${encodeURIComponent(id)}${what}`;
}
