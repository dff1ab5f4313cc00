// openapi_proxy.test.mjs: real traffic through a third-party validating
// proxy. The daemon (build/swashgap serve, --auth on, one local worker, a
// fresh SQLite file on a loopback port) sits behind Stoplight Prism's
// `prism proxy api/openapi.json` (pinned in tools/openapi-proxy/), and
// every request of the test goes through Prism, which checks the request
// and the daemon's answer against the document (prism.mjs says how it
// reports). The test fails on any violation of a response, and of a
// request unless the request is wrong on purpose (a 422 case, a PUT
// without If-Match: the daemon's answer to it is still checked), and
// prints each with the request it came from.
//
// It covers: health, metrics, the document; auth (401 without a token and
// with an unknown one, 403 for a role that lacks the right); a gap job
// submitted and read back (304, ?include=case, events, result, series,
// fields as JSON and as float32, partial, keep, cancel of a finished
// job, the lists); the piston and the block gap; cycles (progress, cancel
// while queued and while running, a result, a failed one's partial); 400,
// 404, 406, 409, 414, 415 and 422; designs (create,
// read, 428/412/200 revisions, diff, list, a job on a design, delete); a
// two-point study (state, events, results as JSON and CSV, cancel, list);
// an influence matrix (201, 200 again, GET and 304, 400 for a wrong
// name, 422 for a file that is not a matrix, 404); the worker protocol
// with a worker token on a second daemon without local workers (claim
// 204 and 200, heartbeat, lease-lost, release, a failed upload, 404s),
// and the worker routes' 401 and 403 for user tokens; the page's files.
//
// Run: make check-openapi-proxy (or node --test tests/proxy/*.test.mjs
// with build/swashgap built and tools/openapi-proxy installed).

import { test, before, after, beforeEach } from 'node:test';
import assert from 'node:assert/strict';
import { createHash } from 'node:crypto';
import { join } from 'node:path';
import { startDaemon, makeToken, readCase } from '../browser/daemon.mjs';
import { smallCycle } from '../browser/cases.mjs';
import { startPrism, violationsOf } from './prism.mjs';
import { asciiMatrix } from './ascii_matrix.mjs';

let daemon, prism, submitter, reader;
const found = [];   // the violations Prism reported in this test

before(async () => {
    daemon = await startDaemon(['--auth', 'on', '--workers', '1',
                                '--heartbeat-ms', '50'], (db) => {
        submitter = makeToken(db, 'submit');
        reader = makeToken(db, 'read');
    });
    prism = await startPrism(daemon.url, join(daemon.dir, 'prism.log'));
});

beforeEach(() => {
    found.length = 0;
});

after(async () => {
    await prism?.stop();
    await daemon?.stop();
});

// One request through Prism. opts: token (default the submit token; null
// for none), body (an object is sent as JSON), headers, bad (the request
// breaks the document on purpose: its own violations are expected), via
// (another proxy than the first).
// Returns {status, headers, text, json, violations}; a problem+json
// answer must be the daemon's (its type a urn:swashgap:problem), not one
// Prism made up.
async function call(method, path, opts = {}) {
    const token = opts.token === undefined ? submitter : opts.token;
    const headers = { ...(opts.headers || {}) };
    if (token)
        headers.Authorization = `Bearer ${token}`;
    let body = opts.body;
    if (body !== undefined && !Buffer.isBuffer(body)
        && typeof body !== 'string') {
        body = JSON.stringify(body);
        headers['Content-Type'] ??= 'application/json';
    }
    const res = await fetch((opts.via || prism).url + path,
                            { method, headers, body });
    const text = await res.text();
    const violations = violationsOf(res).filter((v) =>
        !(opts.bad && v.location?.[0] === 'request'));
    for (const v of violations) {
        const where = (v.location || []).join('.');
        const line = `${method} ${path} -> ${res.status}: ${v.severity} `
            + `${where}: ${v.message}`;
        found.push(line);
        console.error(`violation: ${line}`);
    }
    const type = res.headers.get('content-type') || '';
    let json = null;
    if (/json/.test(type) && text)
        json = JSON.parse(text);
    if (type.startsWith('application/problem+json') && json)
        assert.match(json.type, /^urn:swashgap:problem:/,
                     `${method} ${path}: not the daemon's problem: ${text}`);
    return { status: res.status, headers: res.headers, text, json,
             violations };
}

async function expect(status, method, path, opts) {
    const r = await call(method, path, opts);
    assert.equal(r.status, status, `${method} ${path}: ${r.text}`);
    return r;
}

// Polls path until its state is one of states (opts as for call).
async function settle(path, states, opts) {
    const t0 = Date.now();
    for (;;) {
        const r = await expect(200, 'GET', path, opts);
        if (states.includes(r.json.state))
            return r.json;
        assert.ok(Date.now() - t0 < 30000, `${path} still ${r.json.state}`);
        await new Promise((res) => setTimeout(res, 50));
    }
}

function slipperGap() {
    return readCase('api/examples/gap-slipper.json');
}

test('health, metrics and the document; auth answers 401 and 403',
     async () => {
    const h = await expect(200, 'GET', '/v1/health', { token: null });
    assert.equal(h.json.status, 'ok');
    const m = await expect(200, 'GET', '/v1/metrics', { token: reader });
    assert.match(m.text, /swashgap_queue_depth/);
    // HEAD of a JSON resource is the GET's headers without a body (RFC
    // 9110 9.3.2), which Prism 5.14 parses as JSON and answers 500; of a
    // text one it passes
    await expect(200, 'HEAD', '/v1/metrics', { token: reader });
    await expect(200, 'GET', '/v1/openapi.json', { token: null });

    const none = await expect(401, 'GET', '/v1/jobs', { token: null });
    assert.match(none.headers.get('www-authenticate'), /^Bearer/);
    await expect(401, 'GET', '/v1/designs',
                 { token: 'swg_aaaaaaaaaaaaaaaa_notasecret' });
    await expect(403, 'POST', '/v1/jobs',
                 { token: reader, body: slipperGap() });
    await expect(403, 'POST', '/v1/worker/claim',
                 { body: { worker: 'x', wait_s: 0 } });
    assert.deepEqual(found, []);
});

test('a gap job through the proxy: submitted, run, read back', async () => {
    const sub = await expect(202, 'POST', '/v1/jobs',
                             { body: slipperGap(),
                               headers: { 'Idempotency-Key': 'proxy-1' } });
    const id = sub.json.id;
    assert.equal(sub.headers.get('location'), `/v1/jobs/${id}`);
    const again = await expect(202, 'POST', '/v1/jobs',
                               { body: slipperGap(),
                                 headers: { 'Idempotency-Key': 'proxy-1' } });
    assert.equal(again.json.id, id);

    const job = await settle(`/v1/jobs/${id}`, ['succeeded', 'failed']);
    assert.equal(job.state, 'succeeded', JSON.stringify(job.error));
    const etag = (await expect(200, 'GET', `/v1/jobs/${id}`))
        .headers.get('etag');
    await expect(304, 'GET', `/v1/jobs/${id}`,
                 { headers: { 'If-None-Match': etag } });
    const withCase = await expect(200, 'GET', `/v1/jobs/${id}?include=case`);
    assert.equal(withCase.json.case.interface, 'slipper');
    const ev = await expect(200, 'GET', `/v1/jobs/${id}/events`);
    assert.match(ev.text, /event: done/);

    const res = await expect(200, 'GET', `/v1/jobs/${id}/result`);
    assert.ok(res.json.summary, res.text);
    const series = await expect(200, 'GET', `/v1/jobs/${id}/series`);
    const names = Object.keys(series.json.series || {});
    if (names.length)
        await expect(200, 'GET', `/v1/jobs/${id}/series?names=${names[0]}`);
    const fields = await expect(200, 'GET', `/v1/jobs/${id}/fields`);
    assert.ok(fields.json.fields.length > 0, fields.text);
    const f = fields.json.fields[0];
    const field = await expect(200, 'GET', f.href);
    assert.deepEqual(field.json.shape, f.shape);
    // float32 bytes are not UTF-8: Prism changes them (prism.mjs), so only
    // the answer's status and headers are checked here
    const raw = await expect(200, 'GET', f.href,
                             { headers: { Accept: 'application/octet-stream' } });
    assert.equal(raw.headers.get('x-shape'), f.shape.join(','));
    await expect(404, 'GET', `/v1/jobs/${id}/fields/${f.gap}/no_such`);
    await expect(409, 'GET', `/v1/jobs/${id}/partial`);

    const kept = await expect(200, 'POST', `/v1/jobs/${id}:keep`);
    assert.equal(kept.json.kept, true);
    await expect(409, 'POST', `/v1/jobs/${id}:cancel`);
    const cancelled = await expect(200, 'POST',
                                   '/v1/jobs:cancel?state=queued');
    assert.equal(cancelled.json.cancelled, 0);

    const list = await expect(200, 'GET', '/v1/jobs?state=succeeded');
    assert.ok(list.json.jobs.some((j) => j.id === id), list.text);
    // page_size=0 is the default page (AIP-158), not an error
    await expect(200, 'GET', '/v1/jobs?page_size=0');
    const page1 = await expect(200, 'GET', '/v1/jobs?owner=me&page_size=1');
    if (page1.json.next_page_token)
        await expect(200, 'GET', '/v1/jobs?owner=me&page_size=1&page_token='
                     + encodeURIComponent(page1.json.next_page_token));
    assert.deepEqual(found, []);
});

test('the piston and the block gap: result and fields', async () => {
    for (const gap of ['piston', 'block']) {
        const sub = await expect(202, 'POST', '/v1/jobs', {
            body: readCase(`api/examples/gap-${gap}.json`) });
        const id = sub.json.id;
        const job = await settle(`/v1/jobs/${id}`, ['succeeded', 'failed']);
        assert.equal(job.state, 'succeeded', JSON.stringify(job.error));
        await expect(200, 'GET', `/v1/jobs/${id}/result`);
        await expect(200, 'GET', `/v1/jobs/${id}/series`);
        const fields = await expect(200, 'GET', `/v1/jobs/${id}/fields`);
        await expect(200, 'GET', fields.json.fields[0].href);
    }
    assert.deepEqual(found, []);
});

test('cycles: progress, cancel queued and running, a result, a partial',
     async () => {
    // one worker: the cycle that cannot settle runs (about 0.3 s) while the
    // gap job waits behind it, which is cancelled while queued
    const failing = smallCycle((c) => {
        c.name = 'cannot settle';
        Object.assign(c.numerics, { revolutions: 2, max_revolutions: 3,
                                    periodic_tolerance: 1e-9,
                                    protocol: 'settled' });
    });
    const f = (await expect(202, 'POST', '/v1/jobs', { body: failing })).json;
    const q = (await expect(202, 'POST', '/v1/jobs',
                            { body: slipperGap() })).json;
    const qc = await call('POST', `/v1/jobs/${q.id}:cancel`);
    assert.ok([200, 202].includes(qc.status), qc.text);
    await settle(`/v1/jobs/${q.id}`, ['cancelled']);
    await expect(409, 'GET', `/v1/jobs/${q.id}/result`);
    await expect(409, 'GET', `/v1/jobs/${q.id}/partial`);
    const fj = await settle(`/v1/jobs/${f.id}`, ['failed', 'succeeded']);
    assert.equal(fj.state, 'failed');
    const partial = await expect(200, 'GET', `/v1/jobs/${f.id}/partial`);
    assert.equal(partial.json.summary.partial, true);
    await expect(409, 'GET', `/v1/jobs/${f.id}/result`);

    // a cycle followed while it runs (its progress), then cancelled
    const r = (await expect(202, 'POST', '/v1/jobs', {
        body: smallCycle((c) => { c.numerics.step_deg = 0.5; }) })).json;
    const running = await settle(`/v1/jobs/${r.id}`, ['running']);
    await settle(`/v1/jobs/${r.id}`, ['running', 'succeeded']);
    if (running.state === 'running') {
        const rc = await call('POST', `/v1/jobs/${r.id}:cancel`);
        assert.ok([202, 409].includes(rc.status), rc.text);
    }
    await settle(`/v1/jobs/${r.id}`, ['cancelled', 'succeeded']);
    const ev = await expect(200, 'GET', `/v1/jobs/${r.id}/events`);
    assert.match(ev.text, /event: done/);

    // a cycle that succeeds: its summary, series and fields
    const ok = (await expect(202, 'POST', '/v1/jobs',
                             { body: smallCycle() })).json;
    const done = await settle(`/v1/jobs/${ok.id}`, ['succeeded', 'failed']);
    assert.equal(done.state, 'succeeded', JSON.stringify(done.error));
    await expect(200, 'GET', `/v1/jobs/${ok.id}/result`);
    await expect(200, 'GET', `/v1/jobs/${ok.id}/series`);
    const fields = await expect(200, 'GET', `/v1/jobs/${ok.id}/fields`);
    await expect(200, 'GET', fields.json.fields.at(-1).href);
    assert.deepEqual(found, []);
});

test('errors through the proxy: 422, 400, 404', async () => {
    const c = slipperGap();
    c.machine.slipper.outer_radius_m = -1;
    const bad = await expect(422, 'POST', '/v1/jobs', { body: c, bad: true });
    assert.ok(bad.json.errors.some((e) =>
        e.pointer === '/machine/slipper/outer_radius_m'), bad.text);
    const unknown = slipperGap();
    unknown.no_such_key = 1;
    await expect(422, 'POST', '/v1/jobs', { body: unknown, bad: true });

    const page = await expect(400, 'GET', '/v1/jobs?page_token=garbage');
    assert.equal(page.json.errors[0].parameter, 'page_token');
    await expect(404, 'GET', '/v1/jobs/j_aaaaaaaaaaaaaaaaaaaa');
    await expect(404, 'GET', '/v1/jobs/j_aaaaaaaaaaaaaaaaaaaa/result');
    await expect(404, 'GET', '/v1/designs/d_aaaaaaaaaaaaaaaaaaaa');
    await expect(404, 'GET', '/v1/studies/s_aaaaaaaaaaaaaaaaaaaa');

    // another body under a used key; not JSON; a path too long; a format
    // a field does not come in. (A body over the limit is not sent: the
    // daemon answers its 413 from the headers and closes, and Prism,
    // still sending the body, may get a reset and answer its own 500.)
    const first = await expect(202, 'POST', '/v1/jobs', {
        body: slipperGap(), headers: { 'Idempotency-Key': 'proxy-2' } });
    const other = slipperGap();
    other.name = 'another body';
    await expect(422, 'POST', '/v1/jobs', {
        body: other, headers: { 'Idempotency-Key': 'proxy-2' } });
    await expect(415, 'POST', '/v1/jobs', {
        body: 'name=x', headers: { 'Content-Type': 'text/plain' },
        bad: true });
    await expect(414, 'GET', `/v1/jobs/j_${'a'.repeat(300)}`, { bad: true });
    await settle(`/v1/jobs/${first.json.id}`, ['succeeded']);
    const fields = await expect(200, 'GET',
                                `/v1/jobs/${first.json.id}/fields`);
    await expect(406, 'GET', fields.json.fields[0].href,
                 { headers: { Accept: 'text/csv' } });

    // the worker routes take only a worker token
    await expect(401, 'POST', '/v1/worker/claim',
                 { token: null, body: { worker: 'x', wait_s: 0 } });
    await expect(403, 'GET',
                 `/v1/worker/influence-matrices/${'0'.repeat(64)}`);
    assert.deepEqual(found, []);
});

test('designs: create, revise, diff, list, a job on one, delete',
     async () => {
    const machine = slipperGap().machine;
    const made = await expect(201, 'POST', '/v1/designs',
                              { body: { name: 'proxy slipper',
                                        description: 'through Prism',
                                        machine } });
    const id = made.json.id;
    const etag1 = made.headers.get('etag');
    const got = await expect(200, 'GET', `/v1/designs/${id}`);
    await expect(304, 'GET', `/v1/designs/${id}`,
                 { headers: { 'If-None-Match': got.headers.get('etag') } });

    const revised = structuredClone(machine);
    revised.slipper.outer_radius_m = 0.014;
    const next = { name: 'proxy slipper', machine: revised };
    await expect(428, 'PUT', `/v1/designs/${id}`, { body: next, bad: true });
    await expect(412, 'PUT', `/v1/designs/${id}`,
                 { body: next, headers: { 'If-Match': '"9"' } });
    const r2 = await expect(200, 'PUT', `/v1/designs/${id}`,
                            { body: next, headers: { 'If-Match': etag1 } });
    assert.equal(r2.json.revision, 2);
    await expect(200, 'GET', `/v1/designs/${id}?revision=1`);
    const diff = await expect(200, 'GET', `/v1/designs/${id}/diff?from=1&to=2`);
    assert.ok(diff.json.changes.some((ch) =>
        ch.pointer === '/slipper/outer_radius_m'
        || ch.pointer === '/machine/slipper/outer_radius_m'), diff.text);
    const list = await expect(200, 'GET', '/v1/designs?owner=me');
    assert.ok(list.json.designs.some((d) => d.id === id), list.text);

    const c = slipperGap();
    delete c.machine;
    c.design = id;
    const sub = await expect(202, 'POST', '/v1/jobs', { body: c });
    await settle(`/v1/jobs/${sub.json.id}`, ['succeeded', 'failed']);
    await expect(200, 'GET', `/v1/designs/${id}/jobs`);
    await expect(200, 'GET', `/v1/designs/${id}/studies`);
    await expect(200, 'GET', `/v1/jobs?design=${id}`);

    await expect(403, 'DELETE', `/v1/designs/${id}`, { token: reader });
    await expect(204, 'DELETE', `/v1/designs/${id}`,
                 { headers: { 'If-Match': r2.headers.get('etag') } });
    await expect(404, 'GET', `/v1/designs/${id}`);
    assert.deepEqual(found, []);
});

test('a two-point study: run, events, results as JSON and CSV',
     async () => {
    const sub = await expect(202, 'POST', '/v1/studies', {
        body: { name: 'proxy spin', base: slipperGap(),
                axes: [{ pointer: '/state/spin_rpm', values: [2000, 3000] }] },
    });
    const id = sub.json.id;
    const study = await settle(`/v1/studies/${id}`,
                               ['succeeded', 'failed', 'cancelled']);
    assert.equal(study.state, 'succeeded');
    await expect(200, 'GET', `/v1/studies/${id}?include=base`);
    const ev = await expect(200, 'GET', `/v1/studies/${id}/events`);
    assert.match(ev.text, /event: done/);
    const rows = await expect(200, 'GET', `/v1/studies/${id}/results`);
    assert.equal(rows.json.points.length, 2, rows.text);
    const csv = await expect(200, 'GET', `/v1/studies/${id}/results`,
                             { headers: { Accept: 'text/csv' } });
    assert.match(csv.text, /^point,job,state/);
    await expect(200, 'GET', `/v1/jobs?study=${id}`);
    await expect(409, 'POST', `/v1/studies/${id}:cancel`);
    await expect(200, 'GET', '/v1/studies?owner=me');
    assert.deepEqual(found, []);
});

test('an influence matrix: PUT, PUT again, GET, and its errors',
     async () => {
    const bytes = asciiMatrix();
    const sha = createHash('sha256').update(bytes).digest('hex');
    const path = `/v1/influence-matrices/${sha}`;
    const octet = { 'Content-Type': 'application/octet-stream' };
    const put = await expect(201, 'PUT', path, { body: bytes, headers: octet });
    assert.deepEqual(put.json.grid, { kind: 'polar', ni: 3, nj: 1 });
    assert.equal(put.headers.get('location'), path);
    await expect(200, 'PUT', path, { body: bytes, headers: octet });
    const got = await expect(200, 'GET', path);
    assert.equal(got.text, bytes.toString('latin1'));
    await expect(304, 'GET', path,
                 { headers: { 'If-None-Match': got.headers.get('etag') } });
    await expect(200, 'HEAD', path);

    const other = '0'.repeat(64);
    await expect(400, 'PUT', `/v1/influence-matrices/${other}`,
                 { body: bytes, headers: octet });
    const junk = Buffer.from('not a matrix');
    const junkSha = createHash('sha256').update(junk).digest('hex');
    await expect(422, 'PUT', `/v1/influence-matrices/${junkSha}`,
                 { body: junk, headers: octet });
    await expect(404, 'GET', `/v1/influence-matrices/${other}`);
    // a name no path segment takes matches no route: 404 (found by
    // api_fuzz), the request's own violation (not a SHA-256) expected
    await expect(404, 'PUT', '/v1/influence-matrices/not%0Aa%20name',
                 { body: bytes, headers: octet, bad: true });
    assert.deepEqual(found, []);
});

test('the page and its files', async () => {
    const page = await expect(200, 'GET', '/', { token: null });
    assert.match(page.text, /<html/i);
    await expect(200, 'GET', '/ui/app.css', { token: null });
    await expect(200, 'GET', '/ui/main.js', { token: null });
    await expect(200, 'GET', '/ui/examples/gap-slipper.json', { token: null });
    // the page itself is one of /ui/'s files too (found by api_fuzz)
    await expect(200, 'GET', '/ui/index.html', { token: null });
    await expect(404, 'GET', '/ui/no_such.js', { token: null });
    assert.deepEqual(found, []);
});

test('the worker protocol: claim, heartbeat, release, upload', async () => {
    // a daemon of its own without local workers, so that the test's
    // worker gets the job
    let submit, work;
    const d2 = await startDaemon(['--auth', 'on', '--workers', '0'], (db) => {
        submit = makeToken(db, 'submit');
        work = makeToken(db, 'worker');
    });
    const p2 = await startPrism(d2.url, join(d2.dir, 'prism.log'));
    try {
        const as = { via: p2, token: work };
        const claim = { worker: 'proxy-worker', wait_s: 0 };
        await expect(204, 'POST', '/v1/worker/claim', { ...as, body: claim });
        const job = (await expect(202, 'POST', '/v1/jobs', {
            via: p2, token: submit, body: slipperGap() })).json;
        const a = (await expect(200, 'POST', '/v1/worker/claim',
                                { ...as, body: claim })).json;
        assert.equal(a.job_id, job.id);
        const hb = `/v1/worker/jobs/${job.id}/heartbeat`;
        const reply = await expect(200, 'POST', hb, { ...as, body: {
            lease: a.lease, progress: { fraction: 0.5, stage: 'proxy' } } });
        assert.equal(reply.json.cancel, false);
        await expect(409, 'POST', hb, { ...as, body: { lease: 'stale' } });
        const up = `/v1/worker/jobs/${job.id}/result`;
        await expect(200, 'PUT', up,
                     { ...as, body: { lease: a.lease, outcome: 'released' } });
        const again = (await expect(200, 'POST', '/v1/worker/claim',
                                    { ...as, body: claim })).json;
        assert.equal(again.job_id, job.id);
        await expect(200, 'PUT', up, { ...as, body: {
            lease: again.lease, outcome: 'failed',
            error: { code: 'solve_failed', message: 'failed on purpose' } } });
        const failed = await settle(`/v1/jobs/${job.id}`, ['failed'],
                                    { via: p2, token: submit });
        assert.equal(failed.error.message, 'failed on purpose');
        await expect(404, 'POST', '/v1/worker/jobs/j_aaaaaaaaaaaaaaaaaaaa'
                     + '/heartbeat', { ...as, body: { lease: 'x' } });
        await expect(404, 'GET',
                     `/v1/worker/influence-matrices/${'0'.repeat(64)}`, as);
        await expect(403, 'GET', '/v1/jobs', as);
    } finally {
        await p2.stop();
        await d2.stop();
    }
    assert.deepEqual(found, []);
});
