// deformation.test.mjs: the submit form's elastic faces (the fieldset of
// machine.deformation) in Chromium against the real daemon (no workers:
// what is checked is the case the form sends and the daemon stores, not
// a run). The reference form left alone sends the reference case exactly
// as the file has it, without a machine.deformation object, and the
// daemon stores the same canonical case as for the file itself; elastic
// faces on, gaps "block" and a slipper modulus typed in GPa are sent and
// stored in Pa exactly, and nothing of the fieldset left alone is sent; a
// modulus of 0 GPa comes back as the API's 422 next to its input; a
// block matrix file named in the form ticks the elastic faces' checkbox,
// and unticked the API's refusal shows next to the matrix's name.
//
// Run: make browser (or node --test tests/browser/deformation.test.mjs).

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { startDaemon, client, readCase } from './daemon.mjs';
import { blockGap, writeMatrix } from './cases.mjs';
import { launch, open, ready, shot } from './browser.mjs';

const REFERENCE = readCase('api/examples/reference-75cc.json');
const ENABLED = '#f-machine-deformation-enabled';
const GAPS = '#f-machine-deformation-gaps';
const E_SLIPPER = '#f-machine-deformation-slipper_young_modulus_Pa';
const E_PLATE = '#f-machine-deformation-swash_plate_young_modulus_Pa';

let daemon, api, browser;

before(async () => {
    daemon = await startDaemon(['--workers', '0']);
    api = client(daemon.url);
    browser = await launch();
});

after(async () => {
    await browser?.close();
    await daemon?.stop();
});

async function openForm() {
    const page = await open(browser, daemon.url);
    await page.goto(`${daemon.url}/#/new`);
    await ready(page, 'new');
    return page;
}

// Submits the form and waits for its job: the case the page POSTed
// (parsed) and the job with its stored case.
async function submitted(page) {
    const [request] = await Promise.all([
        page.waitForRequest((r) => r.method() === 'POST'
                            && new URL(r.url()).pathname === '/v1/jobs'),
        page.click('#submit'),
    ]);
    await page.waitForURL(/#\/jobs\/j_/);
    const id = /#\/jobs\/(j_[a-z0-9]+)/.exec(page.url())[1];
    return { sent: JSON.parse(request.postData()),
             job: await api.get(`/v1/jobs/${id}?include=case`) };
}

test('the reference left alone is sent as the file has it, without '
     + 'machine.deformation', async () => {
    const page = await openForm();
    // the fieldset shows the documented defaults
    assert.match(await page.textContent('#ref-fields'),
                 /Elastic faces \(machine\.deformation\)/);
    assert.equal(await page.isChecked(ENABLED), false);
    assert.equal(await page.inputValue(GAPS), 'both');
    assert.equal(await page.inputValue(E_SLIPPER), '110');
    assert.equal(await page.inputValue(E_PLATE), '210');
    assert.match(await page.textContent(`label[for="${E_SLIPPER.slice(1)}"]`),
                 /\(GPa\)/);
    const { sent, job } = await submitted(page);
    assert.equal('deformation' in sent.machine, false);
    assert.deepEqual(sent, REFERENCE);
    // the stored case is canonical (every default written out, so also
    // deformation off): the same as the file's own submission
    const direct = await api.get(`/v1/jobs/${
        await api.submit(REFERENCE)}?include=case`);
    assert.deepEqual(job.case, direct.case);
    assert.equal(job.case.machine.deformation.enabled, false);
    assert.deepEqual(page.problems, []);
    await page.context().close();
});

test('elastic faces on, gaps "block", a slipper modulus typed in GPa: '
     + 'stored in Pa exactly', async () => {
    const page = await openForm();
    await page.check(ENABLED);
    await page.selectOption(GAPS, 'block');
    await page.fill(E_SLIPPER, '550');
    const { sent, job } = await submitted(page);
    // only what was changed is sent
    assert.deepEqual(sent.machine.deformation, {
        enabled: true, gaps: 'block', slipper_young_modulus_Pa: 5.5e11 });
    const d = job.case.machine.deformation;
    assert.equal(d.enabled, true);
    assert.equal(d.gaps, 'block');
    assert.equal(d.slipper_young_modulus_Pa, 5.5e11);
    assert.equal(d.swash_plate_young_modulus_Pa, 2.1e11, 'the default');
    assert.deepEqual(page.problems, []);
    await page.context().close();
});

test('a modulus of 0 GPa: the API\'s 422 next to its input', async () => {
    const page = await openForm();
    await page.check(ENABLED);
    await page.fill(E_PLATE, '0');
    await page.click('#submit');
    const err = `${E_PLATE}-error`;
    await page.waitForSelector(err, { state: 'visible' });
    assert.match(await page.textContent(err), /> 0/);
    assert.equal(await page.evaluate(([i, e]) => {
        const input = document.querySelector(i);
        const msg = document.querySelector(e);
        return input.parentElement === msg.parentElement
            && input.getAttribute('aria-invalid') === 'true'
            && input.getAttribute('aria-describedby') === msg.id;
    }, [E_PLATE, err]), true);
    assert.equal(await page.evaluate(() => document.activeElement.id),
                 E_PLATE.slice(1));
    assert.equal(await page.isVisible(`${E_SLIPPER}-error`), false);
    await shot(page, 'form-deformation-error-1280');
    assert.deepEqual(page.problems.filter((p) => !/status of 4\d\d/.test(p)),
                     []);
    await page.context().close();
});

test('a matrix file named in the form ticks elastic faces; unticked, the '
     + 'API refuses the matrix at its name', async () => {
    const file = join(daemon.dir, 'block-18x9.sgdefl');
    writeMatrix(blockGap(18, 9), 'block', file);
    const page = await openForm();
    await page.setInputFiles('#matrix-file', file);
    await page.waitForFunction(() => /^(Uploaded|Not stored)/.test(
        document.querySelector('#matrix-status').textContent));
    assert.match(await page.textContent('#matrix-status'), /^Uploaded/);
    assert.equal(await page.isChecked(ENABLED), true);
    await page.uncheck(ENABLED);
    await page.click('#submit');
    const name = '#f-machine-deformation-block_matrix_sha256';
    await page.waitForSelector(`${name}-error`, { state: 'visible' });
    assert.match(await page.textContent(`${name}-error`),
                 /needs \/machine\/deformation\/enabled true/);
    // a name typed (a matrix stored before) ticks it too
    const other = await openForm();
    await other.fill(name, await page.inputValue(name));
    assert.equal(await other.isChecked(ENABLED), true);
    assert.deepEqual(page.problems.filter((p) => !/status of 4\d\d/.test(p)),
                     []);
    await other.context().close();
    await page.context().close();
});
