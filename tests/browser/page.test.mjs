// page.test.mjs: the results page in Chromium against the real daemon
// (two local workers, a fresh database): submit a small cycle from the
// form and watch its progress bar move; every plot and heat map of the job
// holds what the API returned; the downloads are the API's result and
// series; a bad case shows its field errors next to the fields; the form
// is reachable by keyboard and writes what was typed; the list follows a
// job live and filters; two jobs compare; the page fits a phone; and the
// time to open a job page is measured and printed (not asserted).
//
// Run: make browser (or node --test tests/browser/). Screenshots and the
// open times land in build/browser/.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { startDaemon, client, readCase } from './daemon.mjs';
import { smallCycle, pistonGap, elasticSlipperGap } from './cases.mjs';
import { launch, measureOpen, open, ready, shot, OUT, PHONE }
    from './browser.mjs';
import { checkSeriesPlot, checkHeatmap, checkLabels, close } from './checks.mjs';

const SMALL = JSON.stringify(smallCycle(), null, 1);
const PLOT_IDS = ['pressure', 'leakage', 'friction', 'eccentricity',
                  'shifting', 'slipper', 'block', 'outlet', 'moment', 'torque',
                  'power', 'hmin'];
const QUANTITIES = ['pressure', 'film', 'temperature'];

let daemon, api, browser;
const jobs = {}; // name -> id

before(async () => {
    // heartbeats every 50 ms, so a job of a second reports often enough
    // for its bar to be seen moving
    daemon = await startDaemon(['--workers', '2', '--heartbeat-ms', '50']);
    api = client(daemon.url);
    browser = await launch();
});

after(async () => {
    await browser?.close();
    await daemon?.stop();
});

// Every registered plot of the page against the API's answers.
async function checkJobPlots(page, id, cycle) {
    const result = await api.get(`/v1/jobs/${id}/result`);
    const ids = await page.evaluate(() => window.swashgap.ids());
    if (cycle) {
        const series = await api.get(`/v1/jobs/${id}/series`);
        const seriesOf = new Map([[id, series]]);
        for (const p of PLOT_IDS) {
            assert.ok(ids.includes(p), `plot ${p} is drawn`);
            const snap = await page.evaluate((x) => window.swashgap.plot(x), p);
            assert.ok(checkSeriesPlot(p, snap, seriesOf) > 0, `${p} has lines`);
            checkLabels(p, snap);
        }
    }
    const snaps = {};
    for (const q of QUANTITIES) {
        const snap = await page.evaluate((x) => window.swashgap.plot(x),
                                         `field-${q}`);
        assert.ok(snap, `heat map of ${q}`);
        const field = await api.get(`/v1/jobs/${id}/fields/${snap.gap}/${q}`
                                    + `?angle_deg=${snap.angle_deg}`);
        checkHeatmap(snap, field, result.summary.grid[snap.gap]);
        checkLabels(`field-${q}`, snap);
        snaps[q] = snap;
    }
    return { result, snaps };
}

test('a small cycle submitted from the form: the bar moves, every plot holds '
     + 'the API data, the downloads are the API answers', async () => {
    const page = await open(browser, daemon.url);
    await page.goto(`${daemon.url}/#/new`);
    await ready(page, 'new');
    await page.check('#src-json');
    await page.fill('#case-json', SMALL);
    await page.click('#submit');
    await page.waitForURL(/#\/jobs\/j_/);
    const id = /#\/jobs\/(j_[a-z0-9]+)/.exec(page.url())[1];
    jobs.small = id;
    // the bar as the page shows it, sampled until the job has drawn
    const seen = await page.evaluate(async (jid) => {
        const values = [];
        while (document.body.dataset.ready !== jid) {
            const bar = document.querySelector('#job-progress');
            if (bar && !document.querySelector('#job-progress-box').hidden)
                values.push(bar.value);
            await new Promise((r) => setTimeout(r, 15));
            if (values.length > 4000)
                break;
        }
        return values;
    }, id);
    const between = Array.from(new Set(seen.filter((v) => v > 0 && v < 1)));
    console.log(`progress bar values seen: ${between.map((v) => v.toFixed(3))
        .join(' ')}`);
    assert.ok(between.length >= 2,
              `the bar moved through ${between.length} values between 0 and 1`);
    const job = await api.get(`/v1/jobs/${id}`);
    assert.equal(job.state, 'succeeded');
    const { result, snaps } = await checkJobPlots(page, id, true);

    // the summary shows the API's numbers in the units it names
    const cell = async (key) => Number((await page.textContent(
        `#summary-pergap td[data-key="${key}"]`)).replace('−', '-'));
    const r = result.summary.result;
    assert.ok(Math.abs(await cell('Q_Se_m3_s') - r.Q_Se_m3_s * 6e4)
              <= 1e-3 * Math.abs(r.Q_Se_m3_s * 6e4), 'Q_Se in l/min');
    assert.ok(Math.abs(await cell('M_S_Nm') - r.M_S_Nm) <= 1e-3 * r.M_S_Nm,
              'M_S* in N m');
    for (const key of ['result/eta_t', 'result/M_Sx_mean_Nm', 'result/P_S_W',
                       'cost/wall_total_s', 'result/periodic_residual'])
        assert.ok(await page.isVisible(`#summary td[data-path="${key}"]`), key);

    // the slider, by keyboard, moves every heat map to the next angle
    const angles = Array.from(new Set(result.fields.filter((f) =>
        f.gap === 'piston').map((f) => f.angle_deg))).sort((a, b) => a - b);
    assert.equal(snaps.pressure.angle_deg, angles[0]);
    await page.focus('#field-angle');
    await page.keyboard.press('ArrowRight');
    await page.waitForFunction((a) =>
        window.swashgap.plot('field-film')?.angle_deg === a, angles[1]);
    const again = await checkJobPlots(page, id, false);
    assert.equal(again.snaps.temperature.angle_deg, angles[1]);
    // the slipper and the block are rings
    for (const gap of ['slipper', 'block']) {
        await page.selectOption('#field-gap', gap);
        await page.waitForFunction((g) =>
            window.swashgap.plot('field-pressure')?.gap === g, gap);
        const s = await checkJobPlots(page, id, false);
        assert.equal(s.snaps.pressure.layout, 'polar');
    }
    await page.selectOption('#field-gap', 'piston');
    await page.waitForFunction(() =>
        window.swashgap.plot('field-pressure')?.gap === 'piston');
    await shot(page, 'job-cycle-1280');

    // downloads: the result as the API gives it, the series as CSV
    const [dlResult] = await Promise.all([page.waitForEvent('download'),
                                          page.click('#download-result')]);
    const saved = JSON.parse(readFileSync(await dlResult.path(), 'utf8'));
    assert.deepEqual(saved, result);
    const [dlCsv] = await Promise.all([page.waitForEvent('download'),
                                       page.click('#download-series')]);
    assert.match(dlCsv.suggestedFilename(), /\.csv$/);
    const lines = readFileSync(await dlCsv.path(), 'utf8').trim().split('\n');
    const series = await api.get(`/v1/jobs/${id}/series`);
    assert.deepEqual(lines[0].split(','), series.series.map((s) => s.name));
    assert.equal(lines.length - 1, series.series[0].values.length);
    lines.slice(1).forEach((line, k) => line.split(',').forEach((v, c) =>
        close(Number(v), series.series[c].values[k],
              `csv ${series.series[c].name}[${k}]`)));
    assert.deepEqual(page.problems, []);
    await page.context().close();
});

test('a bad case: each error next to the field it names; the form is '
     + 'reachable by keyboard', async () => {
    const page = await open(browser, daemon.url);
    await page.goto(`${daemon.url}/#/new`);
    await ready(page, 'new');
    // tab order: from the first choice through every field in the order
    // the form shows them, each matrix's file and name, then the
    // submit button
    const want = await page.evaluate(() => [
        ...Array.from(document.querySelectorAll(
            '#ref-fields [data-pointer], .matrix-fields input'),
                      (el) => el.id), 'submit']);
    await page.focus('#src-reference');
    const got = [];
    for (let k = 0; k < want.length; k++) {
        await page.keyboard.press('Tab');
        got.push(await page.evaluate(() => document.activeElement.id));
    }
    assert.deepEqual(got, want);
    // every input has a visible label with its unit where it has one
    const unlabeled = await page.evaluate(() => Array.from(
        document.querySelectorAll('#ref-fields [data-pointer]')).filter((el) =>
        !document.querySelector(`label[for="${el.id}"]`)?.textContent.trim())
        .map((el) => el.id));
    assert.deepEqual(unlabeled, []);
    assert.match(await page.textContent('label[for="f-machine-piston-clearance_m"]'),
                 /\(µm\)/);

    // two bad values, typed; Enter submits
    await page.fill('#f-machine-piston-clearance_m', '-5');
    await page.fill('#f-operating-p_low_Pa', 'twenty');
    await page.focus('#f-operating-p_low_Pa');
    await page.keyboard.press('Enter');
    const err = '#f-machine-piston-clearance_m-error';
    await page.waitForSelector(err, { state: 'visible' });
    assert.match(await page.textContent(err), /must be > 0/);
    assert.match(await page.textContent('#f-operating-p_low_Pa-error'),
                 /number/);
    // next to its field, tied to it for a screen reader, and focused
    assert.equal(await page.evaluate(() => {
        const input = document.getElementById('f-machine-piston-clearance_m');
        const msg = document.getElementById('f-machine-piston-clearance_m-error');
        return input.parentElement === msg.parentElement
            && input.getAttribute('aria-invalid') === 'true'
            && input.getAttribute('aria-describedby') === msg.id;
    }), true);
    assert.equal(await page.evaluate(() => document.activeElement.id),
                 'f-machine-piston-clearance_m');
    assert.equal(await page.isVisible('#f-machine-piston-diameter_m-error'), false);
    await shot(page, 'form-errors-1280');

    // an uploaded file that is not JSON: the line and column
    await page.check('#src-json');
    await page.setInputFiles('#case-file', {
        name: 'case.json', mimeType: 'application/json',
        buffer: Buffer.from('{\n  "name": "x",\n  "analysis": gap\n}'),
    });
    await page.waitForFunction(() =>
        document.querySelector('#case-json').value.includes('"analysis": gap'));
    await page.click('#submit');
    await page.waitForSelector('#case-json-error', { state: 'visible' });
    assert.match(await page.textContent('#case-json-error'), /line 3, column/);
    // and a whole case with a bad field: its pointer is named
    const bad = smallCycle((c) => { c.machine.pistons = 99; });
    await page.fill('#case-json', JSON.stringify(bad, null, 1));
    await page.click('#submit');
    await page.waitForFunction(() => document.querySelector('#case-json-error')
        ?.textContent.includes('/machine/pistons'));
    await shot(page, 'form-json-error-1280');
    assert.deepEqual(page.problems.filter((p) => !/status of 4\d\d/.test(p)), []);
    await page.context().close();
});

test('the reference form writes what was typed, in SI units', async () => {
    const page = await open(browser, daemon.url);
    await page.goto(`${daemon.url}/#/new`);
    await ready(page, 'new');
    const typed = {
        '#f-name': 'from the form',
        '#f-machine-piston-clearance_m': '5',
        '#f-operating-speed_rpm': '2500',
        '#f-operating-p_high_Pa': '250',
        '#f-fluid-viscosity_Pa_s': '16.7',
        '#f-numerics-step_deg': '2',
        '#f-numerics-revolutions': '2',
        '#f-numerics-max_revolutions': '6',
        '#f-numerics-periodic_tolerance': '0.05',
        '#f-numerics-fields_every_deg': '90',
        '#f-numerics-grid-piston-0': '16', '#f-numerics-grid-piston-1': '8',
        '#f-numerics-grid-slipper-0': '16', '#f-numerics-grid-slipper-1': '8',
        '#f-numerics-grid-block-0': '24', '#f-numerics-grid-block-1': '9',
    };
    for (const [sel, v] of Object.entries(typed))
        await page.fill(sel, v);
    await page.uncheck('#f-numerics-thermal');
    await page.click('#submit');
    await page.waitForURL(/#\/jobs\/j_/);
    const id = /#\/jobs\/(j_[a-z0-9]+)/.exec(page.url())[1];
    const job = await api.get(`/v1/jobs/${id}?include=case`);
    const c = job.case;
    assert.equal(c.name, 'from the form');
    assert.equal(c.machine.piston.clearance_m, 5e-6);
    assert.equal(c.operating.speed_rpm, 2500);
    assert.equal(c.operating.p_high_Pa, 250e5);
    assert.equal(c.fluid.viscosity_Pa_s, 0.0167);
    assert.equal(c.numerics.thermal, false);
    assert.deepEqual(c.numerics.grid, { piston: [16, 8], slipper: [16, 8],
                                        block: [24, 9] });
    // what was not shown stays the reference's
    const ref = readCase('api/examples/reference-75cc.json');
    assert.deepEqual(c.machine.block.sealing_land_m,
                     ref.machine.block.sealing_land_m);
    // the job page follows it to its end, whatever the solver makes of it
    await page.waitForFunction((jid) => {
        const r = document.body.dataset.ready || '';
        return r === jid || /:(succeeded|failed|cancelled)$/.test(r);
    }, id, { timeout: 60000 });
    assert.deepEqual(page.problems, []);
    await page.context().close();
});

test('the jobs list follows a running job live, and filters', async () => {
    // 0.5 degree steps over six revolutions: long enough for the list,
    // opened once the job is in, to see it move on a fast machine too
    // (4.3 s here on 2026-12-17; 1 degree over two, 0.9 s since issue 10,
    // finished between two of the list's updates in a CI run); at these
    // steps the coarse block film settles to 10 %, not 5 %
    const id = await api.submit(smallCycle((c) => {
        c.name = 'small cycle at 2000 rpm';
        c.operating.speed_rpm = 2000;
        c.numerics.step_deg = 0.5;
        c.numerics.revolutions = 6;
        c.numerics.max_revolutions = 8;
        c.numerics.periodic_tolerance = 0.1;
    }));
    jobs.slow = id;
    const page = await open(browser, daemon.url);
    await page.goto(`${daemon.url}/#/`);
    await ready(page, 'jobs');
    const row = `tr[data-id="${id}"]`;
    await page.waitForSelector(row);
    const seen = await page.evaluate(async (sel) => {
        const values = [];
        const t0 = Date.now();
        while (document.querySelector(`${sel} .state`)?.textContent
               !== 'succeeded' && Date.now() - t0 < 60000) {
            values.push(document.querySelector(`${sel} progress`).value);
            await new Promise((r) => setTimeout(r, 15));
        }
        values.push(document.querySelector(`${sel} progress`).value);
        return values;
    }, row);
    const between = Array.from(new Set(seen.filter((v) => v > 0 && v < 1)));
    console.log(`list bar values seen: ${between.map((v) => v.toFixed(3))
        .join(' ')}`);
    assert.ok(between.length >= 1, 'the row\'s bar moved before the end');
    assert.equal(seen[seen.length - 1], 1);
    // filters: by state on the server, by name and analysis in the page
    await page.fill('#filter-name', '2000 rpm');
    const visible = () => page.$$eval('tbody tr',
                                      (rs) => rs.filter((r) => !r.hidden)
                                          .map((r) => r.dataset.id));
    assert.deepEqual(await visible(), [id]);
    await page.fill('#filter-name', '');
    await page.selectOption('#filter-analysis', 'gap');
    assert.deepEqual(await visible(), []);
    await page.selectOption('#filter-analysis', '');
    await page.check('#filter-failed');
    await page.waitForFunction(() => Array.from(document.querySelectorAll(
        'tbody tr')).every((r) => r.dataset.state === 'failed'));
    await page.uncheck('#filter-failed');
    await page.check('#filter-succeeded');
    await page.waitForFunction((jid) => document.querySelector(
        `tr[data-id="${jid}"]`), id);
    await shot(page, 'jobs-1280');
    assert.deepEqual(page.problems, []);
    await page.context().close();
});

test('two jobs compared: series overlaid, summaries side by side with '
     + 'differences', async () => {
    const a = jobs.small, b = jobs.slow;
    await api.waitFor(b, ['succeeded']);
    const page = await open(browser, daemon.url);
    await page.goto(`${daemon.url}/#/`);
    await ready(page, 'jobs');
    await page.check(`tr[data-id="${a}"] .pick`);
    await page.check(`tr[data-id="${b}"] .pick`);
    await page.click('#compare');
    await ready(page, 'compare');
    assert.match(page.url(), new RegExp(`#/compare/${a},${b}$`));
    const seriesOf = new Map([[a, await api.get(`/v1/jobs/${a}/series`)],
                              [b, await api.get(`/v1/jobs/${b}/series`)]]);
    // compared, each gap's leakage has its own plot
    const compared = PLOT_IDS.filter((p) => p !== 'leakage').concat(
        ['Q_SK_m3_s', 'Q_SG_m3_s', 'Q_SB_m3_s', 'Q_Se_m3_s']
            .map((q) => `leakage-${q}`));
    for (const p of compared) {
        const snap = await page.evaluate((x) => window.swashgap.plot(x), p);
        assert.ok(snap, `${p} is drawn`);
        const shown = new Set(snap.sources.filter((s) => s?.job)
            .map((s) => s.job));
        assert.deepEqual(shown, new Set([a, b]), `${p} overlays both jobs`);
        assert.ok(checkSeriesPlot(p, snap, seriesOf) >= 2, p);
    }
    const ra = (await api.get(`/v1/jobs/${a}/result`)).summary.result;
    const rb = (await api.get(`/v1/jobs/${b}/result`)).summary.result;
    const num = async (sel) => Number((await page.textContent(sel))
        .replace('−', '-').replace(/\s.*$/, ''));
    const path = 'result/M_S_Nm';
    close(Number((await num(`#compare-table td[data-path="${path}"][data-job="0"]`))
        .toPrecision(4)), Number(ra.M_S_Nm.toPrecision(4)), 'M_S* of a');
    close(Number((await num(`#compare-table td[data-path="${path}"][data-job="1"]`))
        .toPrecision(4)), Number(rb.M_S_Nm.toPrecision(4)), 'M_S* of b');
    const diff = await page.getAttribute(
        `#compare-table td.diff[data-path="${path}"]`, 'data-diff');
    close(Number(diff), rb.M_S_Nm - ra.M_S_Nm, 'difference of M_S*');
    await shot(page, 'compare-1280');
    assert.deepEqual(page.problems, []);
    await page.context().close();
});

test('a phone: one column, nothing wider than the screen', async () => {
    const id = jobs.small;
    const page = await open(browser, daemon.url, PHONE);
    const wide = () => page.evaluate(() =>
        document.documentElement.scrollWidth - window.innerWidth);
    await page.goto(`${daemon.url}/#/`);
    await ready(page, 'jobs');
    assert.ok(await wide() <= 1, 'jobs list fits');
    await shot(page, 'jobs-phone');
    await page.goto(`${daemon.url}/#/jobs/${id}`);
    await ready(page, id);
    assert.ok(await wide() <= 1, 'job page fits');
    for (const p of ['pressure', 'shifting'])
        assert.ok(await page.$eval(`#plot-${p} canvas`, (c) =>
            c.getBoundingClientRect().right <= window.innerWidth), p);
    await checkJobPlots(page, id, true);
    await shot(page, 'job-cycle-phone');
    await page.goto(`${daemon.url}/#/new`);
    await ready(page, 'new');
    assert.ok(await wide() <= 1, 'form fits');
    await shot(page, 'form-phone');
    assert.deepEqual(page.problems, []);
    await page.context().close();
});

test('elastic faces: the deflection is a heat map with the others, and '
     + 'holds the API field', async () => {
    const id = await api.submit(elasticSlipperGap());
    await api.waitFor(id, ['succeeded']);
    const page = await open(browser, daemon.url);
    await page.goto(`${daemon.url}/#/jobs/${id}`);
    await ready(page, id);
    const { result, snaps } = await checkJobPlots(page, id, false);
    assert.equal(snaps.pressure.layout, 'polar');
    const snap = await page.evaluate(() =>
        window.swashgap.plot('field-deflection'));
    assert.ok(snap, 'heat map of the deflection');
    const field = await api.get(`/v1/jobs/${id}/fields/slipper/deflection`
                                + `?angle_deg=${snap.angle_deg}`);
    checkHeatmap(snap, field, result.summary.grid.slipper);
    checkLabels('field-deflection', snap);
    assert.ok(await page.isVisible('#heatmap-deflection'));
    await shot(page, 'job-gap-elastic-slipper-1280');
    await page.context().close();
});

test('time to open a job page (measured, reported, not asserted)', async () => {
    const gid = await api.submit(pistonGap(128, 64));
    await api.waitFor(gid, ['succeeded']);
    const report = { machine: '2 cores (this machine)', runs: 3 };
    for (const [what, id] of [['cycle, all plots and 3 heat maps', jobs.small],
                              ['gap, 3 heat maps of 128x64 cells', gid]]) {
        const t = await measureOpen(browser, daemon.url, id, 3, async (page) => {
            if (id !== gid)
                return;
            const { snaps, result } = await checkJobPlots(page, id, false);
            assert.deepEqual(snaps.pressure.shape, [64, 128]);
            // a gap job's summary: its leakage in l/min
            const q = Number((await page.textContent(
                '#summary td[data-path="result/leakage_m3_s"]'))
                .replace('−', '-'));
            const want = result.summary.result.leakage_m3_s * 6e4;
            assert.ok(Math.abs(q - want) <= 1e-3 * Math.abs(want), 'leakage');
            await shot(page, 'job-gap-128x64-1280');
        });
        report[what] = t;
        console.log(`open time, ${what}: ${t.since_load_ms} ms from navigation`
                    + ` (view ${t.view_ms} ms; median of 3 cold opens: ${
                        t.all_ms.join(', ')})`);
    }
    writeFileSync(join(OUT, 'open-times.json'), JSON.stringify(report, null, 1));
});
