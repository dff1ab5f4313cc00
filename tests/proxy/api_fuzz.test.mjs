// api_fuzz.test.mjs: a property-based fuzz of the live HTTP API, every
// operation of the daemon's own OpenAPI document, through the validating
// proxy.
//
// The daemon (build/swashgap serve --auth on --workers 0 on a fresh
// database: nothing it accepts is solved, so the fuzz costs no solver
// time) sits behind Stoplight Prism (prism.mjs). fast-check draws
// requests from api_requests.mjs (schema-valid bodies, mutated valid
// bodies, hostile values, raw bytes, bad ids, bad query values, wrong
// Content-Type and Accept, every kind of bad token) and sends each, most
// through Prism, some (15 %, and always what Prism cannot forward as it
// is: raw bodies, bodies over 64 KiB or the route's limit, HEAD, event
// streams, malformed percent escapes, a Content-Type that is not a media
// type: prism.mjs) to the daemon directly. Every answer must hold:
// - no 5xx but the documented 503 (busy, queue full) and 507 (disk
//   full); never 500;
// - through Prism: no violation of the response (its status, headers
//   and body against the document); an answer Prism made itself is a
//   failure too, since it hides the daemon's;
// - a body Prism finds invalid for the document is never accepted (2xx);
// - every error is problem+json of the daemon (urn:swashgap:problem:,
//   its status the answer's), a 422 or a 400 for a parameter lists
//   errors[] each naming its field (a JSON pointer into the body, or the
//   parameter), a malformed-json 400 its line, column and offset, a 401
//   its WWW-Authenticate, a 405 its Allow, a 429 or 503 its Retry-After;
//   and a 422 for a valid body changed at one place, which Prism found
//   invalid, names a field at, above or below that place or one Prism
//   named.
// After the run the daemon still runs, /v1/health is 200, and every job
// and study the fuzz got a 202 for is listed, every design it made and
// did not delete can be read: nothing accepted was lost.
//
// Seeds: FUZZ_API_SEED (default 1, printed), FUZZ_API_SECONDS (20),
// FUZZ_API_RUNS (a count instead of a time, to replay a failure with the
// seed and the run count fast-check printed); FUZZ_API_KEEP_GOING=1 goes
// on past a failure and reports one of each kind at the end;
// FUZZ_API_TRACE=TEXT prints each request to an operation whose name
// holds TEXT with its status. The daemon's ids are random, so a replay
// names other ids; the requests are the same.
// Run: make check-api-fuzz (in make test), make fuzz-api
// FUZZ_API_SECONDS=600 for a long run with a new seed.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFile } from 'node:child_process';
import { createHash } from 'node:crypto';
import { readFileSync, readdirSync } from 'node:fs';
import { request } from 'node:http';
import { join } from 'node:path';
import { promisify } from 'node:util';
import fc from '../../tools/openapi-proxy/node_modules/fast-check/lib/fast-check.js';
import { ROOT, BIN, startDaemon, makeToken, readCase }
    from '../browser/daemon.mjs';
import { startPrism, violationsOf } from './prism.mjs';
import { asciiMatrix } from './ascii_matrix.mjs';
import { operationsOf, requestArb } from './api_requests.mjs';

const SEED = Number(process.env.FUZZ_API_SEED ?? 1);
const SECONDS = Number(process.env.FUZZ_API_SECONDS ?? 20);
const RUNS = process.env.FUZZ_API_RUNS ? Number(process.env.FUZZ_API_RUNS)
    : undefined;
const KEEP_GOING = process.env.FUZZ_API_KEEP_GOING === '1';
const TRACE = process.env.FUZZ_API_TRACE;
const ANSWER_MS = 10000;
const KIB = 1024;
const MIB = 1024 * KIB;
// The daemon refuses some requests from their headers alone (a body
// over the limit, a wrong Content-Type, a bad token) and closes; Prism,
// still sending a large body, gets a reset and answers its own 500. So a
// body past this goes to the daemon directly, as sendWithContinue() sends.
const BIG = 64 * KIB;

// The body limits of server/http.c's route table: a larger body gets its
// 413 from the headers, and Prism, still sending it, may then answer
// its own 500 (docs/service.md), so those go to the daemon directly.
const LIMITS = {
    'POST /v1/jobs': MIB, 'POST /v1/studies': MIB,
    'POST /v1/designs': 256 * KIB, 'PUT /v1/designs/{id}': 256 * KIB,
    'POST /v1/jobs/{id}:cancel': KIB, 'POST /v1/studies/{id}:cancel': KIB,
    'POST /v1/worker/claim': 4 * KIB,
    'POST /v1/worker/jobs/{id}/heartbeat': 16 * KIB,
    'PUT /v1/worker/jobs/{id}/result': 256 * MIB,
    'PUT /v1/influence-matrices/{sha256}': 134250536,
};

let daemon, prism, doc, ops;
const tokens = {};
// What the daemon's answers named, newest last, each capped; drawn as
// {known: pool, n} (api_requests.mjs).
const pools = { jobs: [], designs: [], studies: [], matrices: [],
                leases: [], pageTokens: [], etags: [], owners: [] };
const POOL_CAP = 256;
const etagOf = new Map();   // a resource's path -> the ETag it showed last
const findings = new Map();   // FUZZ_API_KEEP_GOING: kind -> first report
const accepted = { jobs: new Set(), studies: new Set(), designs: new Map() };
const stats = { sent: 0, direct: 0, byOp: new Map(), statuses: new Map(),
                requestViolations: 0 };

function remember(pool, v) {
    const p = pools[pool];
    if (v === undefined || v === null || p.includes(v))
        return;
    p.push(v);
    if (p.length > POOL_CAP)
        p.shift();
}

// What before() made (a job that succeeded, one of each kind), named
// by a third of the draws however many the fuzz adds.
const pinned = { jobs: [], designs: [], studies: [], matrices: [] };

// The n-th newest of a pool (fast-check's small numbers are the most
// frequent, so the newest are named most), or one of the pinned.
function known(pool, n, spare = false) {
    const p = pools[pool].filter((x) => !spare || !pinned[pool]?.includes(x));
    const q = spare ? [] : pinned[pool];
    if (q?.length && (n % 3 === 0 || !p.length))
        return q[Math.floor(n / 3) % q.length];
    return p.length ? p[p.length - 1 - (n % p.length)] : undefined;
}

before(async () => {
    daemon = await startDaemon(['--auth', 'on', '--workers', '0',
                                '--max-study-points', '64'], (db) => {
        for (const role of ['read', 'submit', 'admin', 'worker'])
            tokens[role] = makeToken(db, role);
    });
    for (const t of Object.values(tokens))
        remember('owners', /^swg_([^_]+)_/.exec(t)[1]);
    prism = await startPrism(daemon.url, join(daemon.dir, 'prism.log'));

    // the document the daemon serves is the one Prism checks against
    const served = await fetch(`${daemon.url}/v1/openapi.json`);
    doc = await served.json();
    assert.deepEqual(doc, JSON.parse(readFileSync(
        join(ROOT, 'api/openapi.json'), 'utf8')));
    ops = operationsOf(doc);

    // one of everything to name: jobs, a design, a study, a matrix, a lease
    const direct = async (method, path, body, role, type) => {
        const res = await fetch(daemon.url + path, {
            method, body,
            headers: { Authorization: `Bearer ${tokens[role]}`,
                       ...(type ? { 'Content-Type': type } : {}) } });
        const json = await res.json();
        assert.ok(res.ok, `${method} ${path}: ${JSON.stringify(json)}`);
        return json;
    };
    // one job solved by a real worker, so that its result, series,
    // fields and events answer 200 (the gap solves in some 30 ms)
    const solved = await direct('POST', '/v1/jobs', JSON.stringify(
        readCase('api/examples/gap-slipper.json')), 'submit',
                                'application/json');
    await promisify(execFile)(BIN, ['worker', '--server', daemon.url,
                                    '--token', tokens.worker, '--name',
                                    'fuzz-solver', '--max-jobs', '1',
                                    '--wait-s', '5']);
    const sj = await fetch(`${daemon.url}/v1/jobs/${solved.id}`, {
        headers: { Authorization: `Bearer ${tokens.read}` } });
    assert.equal((await sj.json()).state, 'succeeded');
    accepted.jobs.add(solved.id);
    pinned.jobs.push(solved.id);
    for (const g of ['slipper', 'piston', 'block']) {
        const j = await direct('POST', '/v1/jobs', JSON.stringify(
            readCase(`api/examples/gap-${g}.json`)), 'submit',
                               'application/json');
        accepted.jobs.add(j.id);
        remember('jobs', j.id);
    }
    for (const g of ['slipper', 'piston', 'block']) {
        const d = await direct('POST', '/v1/designs', JSON.stringify(
            designOf(readCase(`api/examples/gap-${g}.json`))), 'submit',
                               'application/json');
        accepted.designs.set(d.id, true);
        pinned.designs.push(d.id);
    }
    const s = await direct('POST', '/v1/studies',
                           JSON.stringify(studyBases()[0]), 'submit',
                           'application/json');
    accepted.studies.add(s.id);
    pinned.studies.push(s.id);
    const m = asciiMatrix();
    const sha = createHash('sha256').update(m).digest('hex');
    await direct('PUT', `/v1/influence-matrices/${sha}`, m, 'submit',
                 'application/octet-stream');
    pinned.matrices.push(sha);
    const a = await direct('POST', '/v1/worker/claim', JSON.stringify(
        { worker: 'fuzz-worker', wait_s: 0 }), 'worker', 'application/json');
    remember('leases', { job: a.job_id, lease: a.lease });
});

after(async () => {
    await prism?.stop();
    await daemon?.stop();
});

function designOf(c) {
    return { name: `fuzz ${c.interface}`, description: 'from the API fuzz',
             machine: c.machine };
}

function studyBases() {
    const slipper = readCase('api/examples/gap-slipper.json');
    return [
        { name: 'fuzz spin', base: slipper,
          axes: [{ pointer: '/state/spin_rpm', values: [2000, 3000] }] },
        { name: 'fuzz map', base: slipper, mode: 'list',
          axes: [{ pointer: '/state/p_chamber_Pa',
                   range: { from: 1e7, to: 2e7, count: 3,
                            scale: 'geometric' } },
                 { pointer: '/state/spin_rpm', values: [1000, 2000, 3000] }] },
    ];
}

// The valid bodies the mutations start from, by operation.
function bases() {
    const ex = (g) => readCase(`api/examples/${g}.json`);
    const onDesign = ex('gap-slipper');
    delete onDesign.machine;
    onDesign.design = { $fuzz_known: 'designs', n: 0 };
    const designs = ['gap-slipper', 'gap-piston', 'gap-block']
        .map((g) => designOf(ex(g)));
    const lease = { $fuzz_known: 'leases', n: 0 };
    return {
        'POST /v1/jobs': [ex('gap-slipper'), ex('gap-piston'), ex('gap-block'),
                          ex('reference-75cc'), onDesign],
        'POST /v1/studies': studyBases(),
        'POST /v1/designs': designs,
        'PUT /v1/designs/{id}': designs,
        'POST /v1/worker/claim': [{ worker: 'fuzz-worker', wait_s: 0 }],
        'POST /v1/worker/jobs/{id}/heartbeat': [{ lease, progress: {
            fraction: 0.5, stage: 'revolution 1, 10 deg', revolution: 1,
            shaft_angle_deg: 10 } }],
        'PUT /v1/worker/jobs/{id}/result': [
            { lease, outcome: 'released' },
            { lease, outcome: 'failed',
              error: { code: 'solve_failed', message: 'from the API fuzz' } },
            { lease, outcome: 'cancelled' }],
    };
}

function webFiles() {
    const names = (dir) => readdirSync(join(ROOT, dir)).filter((f) =>
        !f.startsWith('.'));
    return [...names('web'), ...names('api/examples'), 'no_such.js',
            '..', 'index.html', 'uPlot.esm.js', 'd3-color.min.js'];
}

// ---- a request on the wire ----------------------------------------------

// encodeURIComponent throws on a lone surrogate: it goes as U+FFFD (the
// raw %ED%A0%80 is among the hostile segments instead)
function wellFormed(s) {
    return s.replace(/\p{Surrogate}/gu, '\ufffd');
}

function encodeSegment(s) {
    return encodeURIComponent(wellFormed(s));
}

// Header values as fetch takes them: Latin-1 without control characters.
function headerValue(s) {
    return String(s).replace(/[\u0000-\u0008\u000a-\u001f\u007f]|[^\u0000-\u00ff]/g,
                             '?');
}

// Prism 5.14 decodes the path with decodeURIComponent and exits on a
// malformed escape (URIError in uri-template-lite): such a request would
// end the proxy, not test the daemon.
function decodable(s) {
    try {
        decodeURIComponent(s);
        return true;
    } catch {
        return false;
    }
}

// Prism 5.14 answers its own 500 to a Content-Type it cannot parse as a
// media type (seen with 300 x's): only those it can go through it.
const MEDIA_TYPE = /^[A-Za-z0-9!#$&^_.+-]+\/[A-Za-z0-9!#$&^_.+-]+ *(;.*)?$/;

// Prism parses a body sent as JSON and answers its own 400 if it does
// not parse (prism.mjs).
function parses(body) {
    try {
        JSON.parse(body.toString('utf8'));
        return true;
    } catch {
        return false;
    }
}

// Looks up the {$fuzz_known} places of a body.
function fill(v, leaseN) {
    if (Array.isArray(v))
        return v.map((x) => fill(x, leaseN));
    if (v && typeof v === 'object') {
        if (v.$fuzz_known === 'leases')
            return known('leases', leaseN ?? v.n)?.lease ?? 'no-lease';
        if (v.$fuzz_known)
            return known(v.$fuzz_known, v.n) ?? 'd_none';
        const out = {};
        for (const [k, x] of Object.entries(v))
            Object.defineProperty(out, k, { value: fill(x, leaseN),
                                            enumerable: true, writable: true,
                                            configurable: true });
        return out;
    }
    return v;
}

function authHeader(req, op) {
    const right = op.path.startsWith('/v1/worker/') ? 'worker'
        : (op.method === 'GET' || op.method === 'HEAD') ? 'read' : 'submit';
    switch (req.auth) {
    case 'right': return `Bearer ${tokens[right]}`;
    case 'none': return null;
    case 'unknown': return 'Bearer swg_aaaaaaaaaaaaaaaa_notasecret';
    case 'malformed': return 'Bearer';
    case 'basic': return 'Basic dXNlcjpwYXNz';
    case 'lowercase': return `bearer ${tokens[right]}`;
    default: return `Bearer ${tokens[req.auth]}`;
    }
}

// The drawn request made concrete against the pools: {method, path,
// headers, body (a Buffer or undefined), direct, stream}.
function materialize(req) {
    const op = ops.find((o) => o.name === req.op);
    let body;
    let leaseN;
    if (op.path.startsWith('/v1/worker/jobs/') && req.path.id?.known)
        leaseN = req.path.id.n;   // the lease of the job the path names
    const b = req.body;
    if (b?.kind === 'raw')
        body = Buffer.from(b.raw, 'latin1');
    else if (b?.kind === 'matrix') {
        body = asciiMatrix();
        if (b.at !== undefined)
            body[b.at % body.length] = b.byte;
        if (b.cut !== undefined)
            body = body.subarray(0, b.cut);
    } else if (b)
        body = Buffer.from(JSON.stringify(fill(b.json, leaseN)), 'utf8');

    const path = op.path.replace(/\{(\w+)\}/g, (_, name) => {
        const d = req.path[name];
        if (typeof d === 'string')
            return encodeSegment(d);
        if (d.wire !== undefined)
            return d.wire;
        if (d.ofBody)
            return createHash('sha256').update(body || '').digest('hex');
        if (op.path.startsWith('/v1/worker/jobs/'))
            return encodeSegment(known('leases', d.n)?.job ?? 'j_none');
        // the pinned designs stay, for the routes that read one
        const spare = op.method === 'DELETE';
        return encodeSegment(String(known(d.known, d.n, spare)
            ?? 'none_known'));
    });
    const query = req.query.map(([name, v]) => {
        let value;
        if (typeof v === 'string')
            value = encodeURIComponent(wellFormed(v));
        else if (v.wire !== undefined)
            value = v.wire;
        else
            value = encodeURIComponent(String(known(v.known, v.n) ?? ''));
        return `${encodeURIComponent(name)}=${value}`;
    }).join('&');

    // an entity tag: mostly the one the path's resource showed last
    const tagOf = (v) => (v.k % 2 === 0 && etagOf.get(path))
        || known(v.known, v.k) || '"0"';
    const headers = {};
    for (const [name, v] of Object.entries(req.headers))
        headers[name] = headerValue(typeof v === 'object' ? tagOf(v) : v);
    const auth = authHeader(req, op);
    if (auth)
        headers.Authorization = auth;
    if (req.contentType && body !== undefined)
        headers['Content-Type'] = headerValue(req.contentType);
    const stream = /\/events$/.test(op.path);
    const ascii = !body || body.every((x) => x < 0x80);
    const ct = headers['Content-Type'];
    const withContinue = body !== undefined
        && (body.length > (LIMITS[op.name] ?? 0) || body.length > BIG);
    const direct = req.direct || b?.kind === 'raw' || op.method === 'HEAD'
        || stream || withContinue || !ascii || !decodable(path)
        || !decodable(query) || (ct !== undefined && !MEDIA_TYPE.test(ct))
        || (ct !== undefined && /json/i.test(ct) && !parses(body));
    return { op, method: op.method, path: path + (query ? `?${query}` : ''),
             headers, body, direct, stream, withContinue,
             mutations: b?.mutations };
}

// A body over the route's limit is refused from the headers and the
// connection closed (docs/service.md, "Threads and limits"), so a client
// that sends it all first gets a reset, not the 413. Sent as a careful
// client does: Expect: 100-continue, the body only after the 100.
function sendWithContinue(m) {
    return new Promise((resolve, reject) => {
        const url = new URL(daemon.url + m.path);
        const req = request({
            host: url.hostname, port: url.port, method: m.method,
            path: url.pathname + url.search,
            headers: { ...m.headers, 'Content-Length': m.body.length,
                       Expect: '100-continue' } });
        const timer = setTimeout(() => req.destroy(
            new Error(`no answer within ${ANSWER_MS} ms`)), ANSWER_MS);
        req.on('continue', () => req.end(m.body));
        req.on('response', (res) => {
            const chunks = [];
            res.on('data', (c) => chunks.push(c));
            res.on('end', () => {
                clearTimeout(timer);
                req.destroy();
                const bytes = Buffer.concat(chunks);
                const headers = new Headers();
                for (const [k, v] of Object.entries(res.headers))
                    headers.set(k, Array.isArray(v) ? v.join(', ') : v);
                resolve({ status: res.statusCode, headers, bytes,
                          text: bytes.toString('utf8'), violations: [],
                          rawViolations: '' });
            });
        });
        req.on('error', (e) => {
            clearTimeout(timer);
            reject(e);
        });
        req.flushHeaders();
    });
}

async function send(m) {
    if (m.withContinue)
        return sendWithContinue(m);
    const ctl = new AbortController();
    const timer = setTimeout(() => ctl.abort(), ANSWER_MS);
    const base = m.direct ? daemon.url : prism.url;
    try {
        const res = await fetch(base + m.path, {
            method: m.method, headers: m.headers, body: m.body,
            signal: ctl.signal, redirect: 'manual' });
        let bytes = Buffer.alloc(0);
        if (m.stream && res.status === 200)
            ctl.abort();   // an event stream does not end by itself
        else
            bytes = Buffer.from(await res.arrayBuffer());
        return { status: res.status, headers: res.headers, bytes,
                 text: bytes.toString('utf8'),
                 violations: m.direct ? [] : violationsOf(res),
                 rawViolations: res.headers.get('sl-violations') || '' };
    } catch (e) {
        if (ctl.signal.aborted)
            throw new Error(`no answer within ${ANSWER_MS} ms`);
        if (daemon.proc.exitCode !== null)
            throw new Error(`the daemon exited (${daemon.proc.exitCode}): ${
                readFileSync(daemon.log, 'utf8').slice(-2000)}`);
        throw e;
    } finally {
        clearTimeout(timer);
    }
}

// ---- the properties -----------------------------------------------------

const PROBLEM_TYPE = /^urn:swashgap:problem:[a-z-]+$/;
const DOCUMENTED_5XX = new Set([503, 507]);

function relates(a, b) {
    return a === b || a.startsWith(`${b}/`) || b.startsWith(`${a}/`)
        || a === '' || b === '';
}

function jsonOf(r) {
    try {
        return JSON.parse(r.text);
    } catch {
        return undefined;
    }
}

// What is wrong with answer r to request m: a list of sentences.
function problemsOf(m, r) {
    const bad = [];
    const type = r.headers.get('content-type') || '';
    if (r.status === 500 || (r.status >= 500 && !DOCUMENTED_5XX.has(r.status)))
        bad.push(`status ${r.status}`);
    const responseViolations = r.violations.filter((v) =>
        v.location?.[0] === 'response' || v.code === 'cut'
            && r.rawViolations.includes('"location":["response"'));
    for (const v of responseViolations)
        bad.push(`Prism: ${(v.location || []).join('.')}: ${v.message}`);
    const bodyViolations = r.violations.filter((v) =>
        v.location?.[0] === 'request' && v.location?.[1] === 'body'
        && v.severity === 'Error');
    if (r.violations.some((v) => v.location?.[0] === 'request'))
        stats.requestViolations++;
    if (bodyViolations.length && r.status >= 200 && r.status < 300)
        bad.push(`accepted a body the document refuses: ${
            bodyViolations.map((v) => `${v.location.join('.')}: ${v.message}`)
                .join('; ')}`);
    if (r.status < 400)
        return bad;
    if (!type.startsWith('application/problem+json'))
        bad.push(`an error as ${type || 'no Content-Type'}`);
    if (m.method === 'HEAD')
        return bad;
    const p = jsonOf(r);
    if (!p || typeof p !== 'object') {
        bad.push('an error body that is not JSON');
        return bad;
    }
    if (!PROBLEM_TYPE.test(p.type))
        bad.push(`not the daemon's problem (type ${p.type}): Prism's own?`);
    if (p.status !== r.status)
        bad.push(`problem status ${p.status} on a ${r.status}`);
    if (typeof p.title !== 'string' || !p.title)
        bad.push('a problem without a title');
    const name = String(p.type).split(':').pop();
    if (name === 'invalid' || name === 'bad-parameter') {
        const errs = Array.isArray(p.errors) ? p.errors : [];
        if (name === 'invalid' && !errs.length
            && !/influence matrix/.test(p.detail))
            bad.push('a 422 invalid without errors[]');
        if (name === 'bad-parameter' && !errs.length)
            bad.push('a 400 bad-parameter without errors[]');
        for (const e of errs) {
            const where = e.pointer ?? e.parameter;
            if (typeof where !== 'string')
                bad.push(`an error naming no field: ${JSON.stringify(e)}`);
            else if (e.pointer !== undefined && where !== ''
                     && !where.startsWith('/'))
                bad.push(`an error pointer that is no JSON pointer: ${where}`);
            if (typeof e.detail !== 'string' || !e.detail)
                bad.push(`an error without detail: ${JSON.stringify(e)}`);
        }
        // The validators check in stages (an interface before the state
        // it selects, an outcome before what it requires, a design
        // before its machine), so the field of a 422 is compared only
        // for a valid body changed at one place: the daemon must name a
        // field at, above or below that place or one Prism named.
        const one = m.mutations?.length === 1 ? m.mutations[0] : null;
        if (name === 'invalid' && one && bodyViolations.length
            && errs.length && !p.errors_truncated) {
            const prismAt = bodyViolations.map((v) =>
                v.location.slice(2).map((k) => `/${String(k)
                    .replace(/~/g, '~0').replace(/\//g, '~1')}`).join(''));
            prismAt.push(one.at);
            const ours = errs.map((e) => e.pointer).filter((x) =>
                typeof x === 'string');
            // a design that does not exist is reported alone: the case
            // is checked once its machine is known
            const staged = ours.every((x) => /\/design$/.test(x));
            if (ours.length && !staged && !ours.some((a) => prismAt.some(
                (b) => relates(a, b))))
                bad.push(`422 names ${ours.join(', ')}, Prism ${
                    prismAt.join(', ')}`);
        }
    }
    if (name === 'malformed-json')
        for (const k of ['line', 'column', 'offset'])
            if (!Number.isInteger(p[k]) || p[k] < 0)
                bad.push(`malformed-json without ${k}`);
    if (r.status === 401
        && !/^Bearer/.test(r.headers.get('www-authenticate') || ''))
        bad.push('a 401 without WWW-Authenticate: Bearer');
    if (r.status === 405 && !r.headers.get('allow'))
        bad.push('a 405 without Allow');
    if ((r.status === 429 || r.status === 503)
        && !r.headers.get('retry-after'))
        bad.push(`a ${r.status} without Retry-After`);
    return bad;
}

// What an answer names goes into the pools; what was accepted is noted.
function learn(m, r) {
    const j = r.status < 300 ? jsonOf(r) : undefined;
    for (const [, id] of r.text.matchAll(/"(j_[A-Za-z0-9]{8,40})"/g))
        remember('jobs', id);
    for (const [, id] of r.text.matchAll(/"(d_[A-Za-z0-9]{8,40})"/g))
        remember('designs', id);
    for (const [, id] of r.text.matchAll(/"(s_[A-Za-z0-9]{8,40})"/g))
        remember('studies', id);
    const etag = r.headers.get('etag');
    remember('etags', etag);
    if (etag)
        etagOf.set(r.headers.get('location') || m.path.split('?')[0], etag);
    if (j?.next_page_token)
        remember('pageTokens', j.next_page_token);
    const name = m.op.name;
    if (name === 'POST /v1/jobs' && r.status === 202)
        accepted.jobs.add(j.id);
    if (name === 'POST /v1/studies' && r.status === 202)
        accepted.studies.add(j.id);
    if (name === 'POST /v1/designs' && r.status === 201)
        accepted.designs.set(j.id, true);
    if (name === 'DELETE /v1/designs/{id}' && r.status === 204)
        accepted.designs.set(decodeURIComponent(
            m.path.split('/')[3].split('?')[0]), false);
    if (name === 'PUT /v1/influence-matrices/{sha256}' && r.status < 300)
        remember('matrices', j.sha256);
    if (name === 'POST /v1/worker/claim' && r.status === 200)
        remember('leases', { job: j.job_id, lease: j.lease });
}

function count(m, r) {
    stats.sent++;
    if (m.direct)
        stats.direct++;
    const s = stats.byOp.get(m.op.name) || { sent: 0, ok: 0 };
    s.sent++;
    if (r.status >= 200 && r.status < 300)
        s.ok++;
    stats.byOp.set(m.op.name, s);
    stats.statuses.set(r.status, (stats.statuses.get(r.status) || 0) + 1);
}

function describe(m, r) {
    const body = m.body ? m.body.toString('latin1') : '';
    return [`${m.method} ${m.path} (${m.direct ? 'direct' : 'through Prism'})`,
            `  headers ${JSON.stringify(m.headers)}`,
            `  body (${body.length} bytes) ${JSON.stringify(body.slice(0, 600))}`,
            r ? `  -> ${r.status} ${r.headers.get('content-type')} ${
                r.text.slice(0, 1500)}` : '',
            r?.rawViolations ? `  sl-violations ${r.rawViolations.slice(0, 1500)}`
                : ''].join('\n');
}

async function exercise(req) {
    const m = materialize(req);
    // a claim that finds no job waits wait_s: at most 1 s here
    if (m.op.name === 'POST /v1/worker/claim' && m.body) {
        const text = m.body.toString('utf8');
        const cut = text.replace(/("wait_s":)([2-9]|[1-5]\d|60)([,}])/, '$11$3');
        if (cut !== text)
            m.body = Buffer.from(cut, 'utf8');
    }
    let r;
    try {
        r = await send(m);
    } catch (e) {
        if (!KEEP_GOING)
            throw e;
        note([`no answer: ${e.message}`], m);
        return;
    }
    count(m, r);
    learn(m, r);
    if (TRACE && m.op.name.includes(TRACE))
        console.log(`trace: ${m.method} ${m.path} -> ${r.status} ${
            r.text.slice(0, 200)}`);
    const bad = problemsOf(m, r);
    if (!bad.length)
        return;
    if (!KEEP_GOING)
        throw new Error(`${bad.join('\n')}\n${describe(m, r)}`);
    note(bad, m, r);
}

// One example of each kind of failure: the operation and the first
// sentence without its numbers.
function note(bad, m, r) {
    const kind = `${m.op.name}: ${bad[0].replace(/\d+/g, 'N').slice(0, 160)}`;
    if (!findings.has(kind)) {
        findings.set(kind, true);
        console.error(`finding: ${bad.join('\n')}\n${describe(m, r)}\n`);
    }
}

// ---- the run ------------------------------------------------------------

test(`every operation with generated requests (seed ${SEED})`, async () => {
    const ctx = { doc, bases: bases(), webFiles: webFiles(), limits: LIMITS };
    // a HEAD is its GET without the body, and 26 of the 65 operations:
    // a third of the weight of the others
    const arb = fc.oneof(...ops.map((op) => ({
        weight: op.method === 'HEAD' ? 1 : 3,
        arbitrary: requestArb(op, ctx) })));
    console.log(`api fuzz: seed ${SEED}, ${RUNS ? `${RUNS} runs`
        : `${SECONDS} s`}, ${ops.length} operations; replay with `
        + `FUZZ_API_SEED=${SEED} FUZZ_API_RUNS=<runs>`);
    const t0 = Date.now();
    await fc.assert(fc.asyncProperty(arb, exercise), {
        seed: SEED, numRuns: RUNS ?? 1e9, endOnFailure: true,
        includeErrorInReport: true,
        ...(RUNS ? {} : { interruptAfterTimeLimit: SECONDS * 1000,
                          markInterruptAsFailure: false }),
    });
    const s = (Date.now() - t0) / 1000;
    const rows = ops.map((o) => [o.name, stats.byOp.get(o.name) || {
        sent: 0, ok: 0 }]);
    const reached = rows.filter(([, c]) => c.sent > 0).length;
    const ok = rows.filter(([, c]) => c.ok > 0).length;
    console.log(`api fuzz: ${stats.sent} requests in ${s.toFixed(1)} s (${
        (stats.sent / s).toFixed(0)}/s), ${stats.direct} direct, ${
        stats.requestViolations} with the request's own violations; `
        + `${reached} of ${ops.length} operations requested, ${ok} with a 2xx`);
    console.log(`api fuzz: statuses ${JSON.stringify(Object.fromEntries(
        [...stats.statuses].sort((a, b) => a[0] - b[0])))}`);
    for (const [name, c] of rows)
        console.log(`  ${String(c.sent).padStart(6)} ${
            String(c.ok).padStart(5)} 2xx  ${name}`);
    console.log(`api fuzz: accepted ${accepted.jobs.size} jobs, ${
        accepted.studies.size} studies, ${accepted.designs.size} designs`);
    assert.equal(findings.size, 0, `${findings.size} kinds of failure:\n${
        [...findings.keys()].join('\n')}`);
    if (stats.sent >= 20 * ops.length)
        assert.equal(reached, ops.length,
                     `not requested: ${rows.filter(([, c]) => !c.sent)
                         .map(([n]) => n).join(', ')}`);
});

test('after the fuzz: alive, healthy, nothing accepted lost', async () => {
    assert.equal(daemon.proc.exitCode, null, 'the daemon exited');
    const admin = { Authorization: `Bearer ${tokens.admin}` };
    for (const base of [daemon.url, prism.url]) {
        const h = await fetch(`${base}/v1/health`);
        assert.equal(h.status, 200);
        assert.equal((await h.json()).status, 'ok');
    }
    const listed = async (path, key) => {
        const ids = new Set();
        let token = '';
        for (;;) {
            const res = await fetch(`${daemon.url}${path}${token
                ? `&page_token=${encodeURIComponent(token)}` : ''}`,
                                    { headers: admin });
            assert.equal(res.status, 200, path);
            const page = await res.json();
            for (const x of page[key])
                ids.add(x.id);
            if (!page.next_page_token)
                return ids;
            token = page.next_page_token;
        }
    };
    const jobs = await listed('/v1/jobs?page_size=200', 'jobs');
    const lostJobs = [...accepted.jobs].filter((id) => !jobs.has(id));
    assert.deepEqual(lostJobs, [], 'jobs accepted (202) but not listed');
    const studies = await listed('/v1/studies?page_size=100', 'studies');
    const lostStudies = [...accepted.studies].filter((id) => !studies.has(id));
    assert.deepEqual(lostStudies, [], 'studies accepted (202) but not listed');
    for (const [id, alive] of accepted.designs) {
        const res = await fetch(`${daemon.url}/v1/designs/${id}`,
                                { headers: admin });
        assert.equal(res.status, alive ? 200 : 404, `design ${id}`);
    }
    // nothing waits on after the test (no worker would run it anyway)
    const c = await fetch(`${daemon.url}/v1/jobs:cancel?state=queued,running`,
                          { method: 'POST', headers: admin });
    assert.equal(c.status, 200, await c.text());
    const q = await fetch(`${daemon.url}/v1/jobs?state=queued`,
                          { headers: admin });
    assert.deepEqual((await q.json()).jobs, []);
});
