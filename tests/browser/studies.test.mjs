// studies.test.mjs: studies, designs, comparisons and trust signals in
// Chromium against the real daemon (two local workers, a fresh
// database): the map of a 2-D study holds the API's values (cells
// checked against the results) and its points read out and open their
// jobs; the line plots of a 1-D study hold the API's figures; the designs
// view lists revisions and shows their diff by pointer, and "run this
// design" opens the form on it; the compare view shows the inputs that
// differ by pointer above the results, efficiencies in percentage points
// and each gap's leakage on its own axis; a job page warns of a mass
// balance that misses by more than 1 %; a failed cycle shows what it
// computed before it failed, and "resubmit with changes" opens the form
// on its case.
//
// Run: make browser (or node --test tests/browser/studies.test.mjs).

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startDaemon, client, readCase } from './daemon.mjs';
import { smallCycle, pistonGap } from './cases.mjs';
import { launch, open, ready, shot } from './browser.mjs';

let daemon, api, browser;

before(async () => {
    daemon = await startDaemon(['--workers', '2']);
    api = client(daemon.url);
    browser = await launch();
});

after(async () => {
    await browser?.close();
    await daemon?.stop();
});

async function post(path, body, headers = {}) {
    const r = await fetch(daemon.url + path, {
        method: 'POST', body: JSON.stringify(body),
        headers: { 'Content-Type': 'application/json', ...headers } });
    const text = await r.text();
    assert.ok(r.status < 300, `POST ${path}: ${r.status} ${text}`);
    return JSON.parse(text);
}

async function studyDone(id, timeoutMs = 90000) {
    const t0 = Date.now();
    for (;;) {
        const s = await api.get(`/v1/studies/${id}`);
        if (['succeeded', 'failed', 'cancelled'].includes(s.state))
            return s;
        assert.ok(Date.now() - t0 < timeoutMs, `study ${id} still ${s.state}`);
        await new Promise((r) => setTimeout(r, 200));
    }
}

const close = (a, b) => Math.abs(a - b) <= 1e-9 * Math.max(1, Math.abs(b));

test('the map of a 2-D study holds the API values; a point reads out and '
     + 'opens its job', async () => {
    const s = await post('/v1/studies', {
        name: 'map: clearance x speed', base: pistonGap(16, 8),
        axes: [{ pointer: '/machine/piston/clearance_m',
                 values: [8e-6, 10e-6, 12e-6] },
               { pointer: '/state/spin_rpm',
                 range: { from: 1000, to: 4000, count: 4 } }] });
    assert.equal((await studyDone(s.id)).state, 'succeeded');
    const res = await api.get(`/v1/studies/${s.id}/results`);
    const page = await open(browser, daemon.url);
    await page.goto(`${daemon.url}/#/studies/${s.id}`);
    await ready(page, `${s.id}:12`);
    await page.selectOption('#map-figure', 'leakage_m3_s');
    await page.waitForFunction(() =>
        window.swashgap.plot('study-map')?.figure === 'leakage_m3_s');
    const map = await page.evaluate(() => window.swashgap.plot('study-map'));
    assert.deepEqual(map.y.values, [8e-6, 10e-6, 12e-6]);
    assert.deepEqual(map.x.values, [1000, 2000, 3000, 4000]);
    assert.equal(map.z.length, 12);
    // a few cells, corner to corner: point p is row p / 4, column p % 4
    for (const p of [0, 3, 5, 8, 11]) {
        const api_v = res.points[p].figures.leakage_m3_s * map.factor;
        assert.ok(close(map.z[p], api_v), `cell ${p}: ${map.z[p]} vs ${api_v}`);
        assert.equal(map.jobs[p], res.points[p].job);
    }
    assert.ok(map.thresholds.length > 2, 'filled contours drawn');
    const paths = await page.locator('.study-map .contours path').count();
    assert.ok(paths > 2, `${paths} contour bands`);
    assert.equal(await page.locator('.study-map .map-point').count(), 12);
    await page.hover('.study-map .map-point[data-point="5"]');
    const text = await page.textContent('#map-readout');
    assert.match(text, /clearance_m 10, spin_rpm 2000: leakage_m3_s/);
    await shot(page, 'study-map');
    await page.click('.study-map .map-point[data-point="5"]');
    await page.waitForFunction((j) => location.hash === `#/jobs/${j}`,
                               res.points[5].job);
    assert.deepEqual(page.problems, []);
    await page.context().close();
});

test('the line plots of a 1-D study hold the API figures', async () => {
    const s = await post('/v1/studies', {
        name: 'sweep: speed', base: pistonGap(16, 8),
        axes: [{ pointer: '/state/spin_rpm', values: [500, 1500, 3000, 4500] }] });
    assert.equal((await studyDone(s.id)).state, 'succeeded');
    const res = await api.get(`/v1/studies/${s.id}/results`);
    const page = await open(browser, daemon.url);
    await page.goto(`${daemon.url}/#/studies/${s.id}`);
    await ready(page, `${s.id}:4`);
    for (const id of ['study-power', 'study-leakage', 'study-films']) {
        const snap = await page.evaluate((x) => window.swashgap.plot(x), id);
        assert.ok(snap, `${id} is drawn`);
        assert.deepEqual(snap.data[0], [500, 1500, 3000, 4500]);
        for (let k = 1; k < snap.data.length; k++) {
            const src = snap.sources[k];
            snap.data[k].forEach((v, i) => {
                const want = res.points[i].figures[src.figure] * src.factor;
                assert.ok(close(v, want), `${id} ${src.figure}[${i}]`);
            });
        }
    }
    await shot(page, 'study-lines');
    assert.deepEqual(page.problems, []);
    await page.context().close();
});

test('the designs view lists revisions, shows their diff by pointer, and '
     + 'runs a design', async () => {
    const m = readCase('api/examples/gap-piston.json').machine;
    const d = await post('/v1/designs', { name: '75cc', machine: m });
    m.piston.clearance_m = 12e-6;
    m.piston.bushing_length_m = 0.042;
    const r = await fetch(`${daemon.url}/v1/designs/${d.id}`, {
        method: 'PUT', body: JSON.stringify({ name: '75cc, 12 um',
                                              machine: m }),
        headers: { 'Content-Type': 'application/json', 'If-Match': '"1"' } });
    assert.equal(r.status, 200);
    const page = await open(browser, daemon.url);
    await page.goto(`${daemon.url}/#/designs`);
    await ready(page, 'designs');
    await page.click(`a[href="#/designs/${d.id}"]`);
    await ready(page, `design:${d.id}:?from=1&to=2`);
    assert.equal(await page.locator('#design-revisions tbody tr').count(), 2);
    const rows = await page.$$eval('#design-diff tbody tr',
                                   (trs) => trs.map((t) => t.dataset.pointer));
    assert.deepEqual(rows.sort(), ['/machine/piston/bushing_length_m',
                                   '/machine/piston/clearance_m', '/name']);
    const cells = await page.$$eval(
        '#design-diff tr[data-pointer="/machine/piston/clearance_m"] td',
        (tds) => tds.map((t) => t.textContent.trim()));
    assert.deepEqual(cells, ['1×10⁻⁵', '1.2×10⁻⁵']);
    await shot(page, 'design');
    await page.click('#design-run');
    await ready(page, 'new');
    const draft = JSON.parse(await page.inputValue('#case-json'));
    assert.deepEqual(draft.design, { id: d.id, revision: 2 });
    assert.equal(draft.machine, undefined);
    assert.deepEqual(page.problems, []);
    await page.context().close();
});

test('compare: the inputs that differ by pointer above the results, '
     + 'efficiencies in percentage points, leakage per gap', async () => {
    const a = await api.submit(smallCycle((c) => { c.name = 'at 2500 rpm';
        c.operating.speed_rpm = 2500; }));
    const b = await api.submit(smallCycle((c) => { c.name = 'at 3000 rpm'; }));
    await api.waitFor(a, ['succeeded']);
    await api.waitFor(b, ['succeeded']);
    const page = await open(browser, daemon.url);
    await page.goto(`${daemon.url}/#/compare/${a},${b}`);
    await ready(page, 'compare');
    const rows = await page.$$eval('#compare-inputs tbody tr',
                                   (trs) => trs.map((t) => t.dataset.pointer));
    assert.deepEqual(rows, ['/operating/speed_rpm']);
    // the inputs come first
    const order = await page.evaluate(() =>
        document.querySelector('#compare-inputs').compareDocumentPosition(
            document.querySelector('#compare-table')));
    assert.ok(order & 4, 'inputs above the results');
    const diff = await page.textContent(
        '#compare-table td.diff[data-path="result/eta_t"]');
    assert.match(diff, /pp$/);
    assert.doesNotMatch(diff, /%/);
    const ra = await api.get(`/v1/jobs/${a}/result`);
    const rb = await api.get(`/v1/jobs/${b}/result`);
    const pp = 100 * (rb.summary.result.eta_t - ra.summary.result.eta_t);
    const shown = Number(await page.getAttribute(
        '#compare-table td.diff[data-path="result/eta_t"]', 'data-diff'));
    assert.ok(Math.abs(shown - pp) < 1e-9, `${shown} pp vs ${pp}`);
    const ids = await page.evaluate(() => window.swashgap.ids());
    for (const q of ['Q_SK_m3_s', 'Q_SG_m3_s', 'Q_SB_m3_s', 'Q_Se_m3_s'])
        assert.ok(ids.includes(`leakage-${q}`), `leakage of ${q} alone`);
    await shot(page, 'compare-inputs');
    assert.deepEqual(page.problems, []);
    await page.context().close();
});

test('a job page warns of a mass balance off by more than 1 %', async () => {
    const id = await api.submit(pistonGap(16, 8));
    await api.waitFor(id, ['succeeded']);
    const mb = (await api.get(`/v1/jobs/${id}/result`)).summary.mass_balance;
    const miss = Math.abs(mb.imbalance_m3_s)
        / Math.max(Math.abs(mb.in_m3_s), Math.abs(mb.out_m3_s));
    const page = await open(browser, daemon.url);
    await page.goto(`${daemon.url}/#/jobs/${id}`);
    await ready(page, id);
    const kinds = await page.$$eval('#job-trust li',
                                    (li) => li.map((x) => x.dataset.kind));
    assert.equal(kinds.includes('mass'), miss > 0.01,
                 `mass balance misses by ${100 * miss} %: ${kinds}`);
    assert.equal(await page.isVisible('#job-trust'), kinds.length > 0);
    assert.deepEqual(page.problems, []);
    await page.context().close();
});

test('a failed cycle shows what it computed, and resubmits with changes',
     async () => {
    // three revolutions of the settled protocol cannot settle to 1e-9: it
    // fails as not settled (the reference case runs the paper's protocol,
    // which stops after its revolutions)
    const id = await api.submit(smallCycle((c) => {
        c.name = 'cannot settle';
        Object.assign(c.numerics, { revolutions: 2, max_revolutions: 3,
                                    periodic_tolerance: 1e-9,
                                    protocol: 'settled' });
    }));
    const job = await api.waitFor(id, ['failed', 'succeeded']);
    assert.equal(job.state, 'failed');
    const partial = await api.get(`/v1/jobs/${id}/partial`);
    assert.equal(partial.summary.partial, true);
    assert.equal(partial.summary.revolutions_run, 3);
    const page = await open(browser, daemon.url);
    await page.goto(`${daemon.url}/#/jobs/${id}`);
    await ready(page, `${id}:failed`);
    assert.ok(await page.isVisible('#job-partial'));
    assert.match(await page.textContent('#partial-meta'), /3 revolutions/);
    const snap = await page.evaluate(() =>
        window.swashgap.plot('partial-films'));
    const rev = partial.series.find((s) => s.name === 'revolutions').values;
    assert.deepEqual(snap.data[0], rev);
    const hk = partial.series.find((s) => s.name === 'h_min_piston_m').values;
    snap.data[1].forEach((v, i) => assert.ok(close(v, hk[i] * 1e6)));
    await shot(page, 'failed-cycle');
    await page.click('#job-resubmit');
    await ready(page, 'new');
    const draft = JSON.parse(await page.inputValue('#case-json'));
    assert.equal(draft.name, 'cannot settle');
    assert.equal(draft.numerics.max_revolutions, 3);
    assert.deepEqual(page.problems, []);
    await page.context().close();
});
