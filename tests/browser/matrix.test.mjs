// matrix.test.mjs: the submit form's block influence matrix in Chromium
// against the real daemon (one local worker, a fresh database): a matrix
// file chosen in the form is hashed by the browser, stored under its
// SHA-256 (the stored bytes are the file's) and named in the submitted
// case, whose job runs with it; the same file again is "already stored";
// a matrix on another grid than the case's is refused at submission with
// the 422 next to its name; a file that is not a matrix shows the
// daemon's reason. The slipper's fieldset the same way: a file on the
// slipper grid with its pocket's column (1 extra load) is named at
// /machine/deformation/slipper_matrix_sha256 and its job runs with it
// (as `swashgap solve --slipper-matrix` does, unlike the built-in
// half-space) and shows its result; a file without the column (0 extra
// loads) given for the slipper, or the slipper's for the block, is
// warned of when it is stored, before the submission that the daemon
// refuses.
//
// Run: make browser (or node --test tests/browser/matrix.test.mjs).

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createHash } from 'node:crypto';
import { join } from 'node:path';
import { execFileSync } from 'node:child_process';
import { BIN, startDaemon, client } from './daemon.mjs';
import { blockGap, elasticSlipperGap, writeMatrix } from './cases.mjs';
import { launch, open, ready, shot } from './browser.mjs';

let daemon, api, browser;

before(async () => {
    daemon = await startDaemon(['--workers', '1']);
    api = client(daemon.url);
    browser = await launch();
});

after(async () => {
    await browser?.close();
    await daemon?.stop();
});

// The status line of the matrix fieldset whose ids start with prefix
// (block: matrix, slipper: slipper-matrix), once it matches re.
async function statusMatches(page, re, prefix = 'matrix') {
    const status = `#${prefix}-status`;
    await page.waitForFunction(([sel, src]) => new RegExp(src).test(
        document.querySelector(sel).textContent), [status, re.source]);
    return page.textContent(status);
}

async function statusIsBad(page, prefix) {
    return page.$eval(`#${prefix}-status`,
                      (el) => el.classList.contains('bad'));
}

// After a matrix file (bytes, its sha) was chosen in the JSON form: the
// daemon holds the file's bytes under the browser's hash, the pasted case
// names it at machine/deformation/key (and no other matrix), and the
// submitted job's stored case does too, and succeeds (its worker fetched
// the matrix and ran the gap with it). Returns {id, job}.
async function submitsNamed(page, bytes, sha, key) {
    const stored = await fetch(`${daemon.url}/v1/influence-matrices/${sha}`);
    assert.equal(stored.status, 200);
    assert.ok(Buffer.from(await stored.arrayBuffer()).equals(bytes),
              'the stored matrix is the file');
    const edited = JSON.parse(await page.inputValue('#case-json'));
    assert.deepEqual(edited.machine.deformation,
                     { enabled: true, [key]: sha });
    await page.click('#submit');
    await page.waitForURL(/#\/jobs\/j_/);
    const id = /#\/jobs\/(j_[a-z0-9]+)/.exec(page.url())[1];
    const job = await api.get(`/v1/jobs/${id}?include=case`);
    const d = job.case.machine.deformation;
    assert.equal(d[key], sha);
    assert.equal(d.enabled, true);
    for (const other of ['block_matrix_sha256', 'slipper_matrix_sha256'])
        assert.ok(other === key || !(other in d), `${other} not named`);
    const done = await api.waitFor(id, ['succeeded', 'failed']);
    assert.equal(done.state, 'succeeded', JSON.stringify(done.error || {}));
    return { id, job };
}

// `swashgap solve` of case c (with args: a matrix's file, which runs only
// if c names it), its result.
function solve(c, args = []) {
    return JSON.parse(execFileSync(BIN, ['solve', '-', '--no-fields', ...args],
                                   { input: JSON.stringify(c),
                                     encoding: 'utf8' })).result;
}

test('a block matrix chosen in the form is stored under its hash and named '
     + 'in the submitted case', async () => {
    const c = blockGap(18, 9);
    const file = join(daemon.dir, 'block-18x9.sgdefl');
    const bytes = writeMatrix(c, 'block', file);
    const sha = createHash('sha256').update(bytes).digest('hex');

    const page = await open(browser, daemon.url);
    await page.goto(`${daemon.url}/#/new`);
    await ready(page, 'new');
    await page.check('#src-json');
    await page.fill('#case-json', JSON.stringify(c, null, 1));
    await page.setInputFiles('#matrix-file', file);
    const said = await statusMatches(page, /^(Uploaded|Not stored)/);
    assert.match(said, /^Uploaded: block-18x9\.sgdefl/);
    assert.ok(said.includes(`${bytes.length} bytes, a polar grid of 18x9 `
                            + 'cells, 0 extra loads,'), said);
    assert.equal(await statusIsBad(page, 'matrix'), false);
    assert.ok(said.includes(sha), `${said} names ${sha}`);
    await submitsNamed(page, bytes, sha, 'block_matrix_sha256');
    assert.deepEqual(page.problems, []);
    await page.context().close();
});

test('the same file again is already stored; on another grid the '
     + 'submission\'s 422 is shown next to it; a file that is not a matrix '
     + 'shows the reason', async () => {
    const file = join(daemon.dir, 'block-18x9-again.sgdefl');
    const bytes = writeMatrix(blockGap(18, 9), 'block', file,
                              { k_m_Pa: 3e-15 });
    const sha = createHash('sha256').update(bytes).digest('hex');
    const page = await open(browser, daemon.url);
    await page.goto(`${daemon.url}/#/new`);
    await ready(page, 'new');
    await page.setInputFiles('#matrix-file', file);
    assert.match(await statusMatches(page, /^(Uploaded|Not stored)/),
                 /^Uploaded/);
    await page.setInputFiles('#matrix-file', []);
    await page.setInputFiles('#matrix-file', file);
    assert.match(await statusMatches(page, /^(Already stored|Not stored)/),
                 /^Already stored/);
    // the reference form's case, whose block grid is not 18x9
    const name = '#f-machine-deformation-block_matrix_sha256';
    assert.equal(await page.inputValue(name), sha);
    await page.click('#submit');
    await page.waitForSelector(`${name}-error`, { state: 'visible' });
    assert.match(await page.textContent(`${name}-error`),
                 /grid 18x9, the gap's grid is \d+x\d+/);
    assert.equal(await page.getAttribute(name, 'aria-invalid'), 'true');
    await shot(page, 'form-matrix-1280');

    await page.setInputFiles('#matrix-file', {
        name: 'notes.txt', mimeType: 'text/plain',
        buffer: Buffer.from('not an influence matrix'),
    });
    const said = await statusMatches(page, /^(Uploaded|Not stored)/);
    assert.match(said, /^Not stored \(HTTP 422\): influence matrix/);
    assert.deepEqual(page.problems.filter((p) => !/status of 4\d\d/.test(p)),
                     []);
    await page.context().close();
});

test('a slipper matrix with its pocket\'s column chosen in the form is '
     + 'named at the slipper\'s pointer and its job runs with it; a file '
     + 'without the column, or the slipper\'s for the block, is warned of',
     async () => {
    const c = elasticSlipperGap(); // the default slipper grid, 32 x 16
    const file = join(daemon.dir, 'slipper-32x16.sgdefl');
    const bytes = writeMatrix(c, 'slipper', file, { extra: 1 });
    const sha = createHash('sha256').update(bytes).digest('hex');

    const page = await open(browser, daemon.url);
    await page.goto(`${daemon.url}/#/new`);
    await ready(page, 'new');
    assert.match(await page.textContent('#slipper-matrix-fields legend'),
                 /^Slipper gap: finite-element influence matrix/);
    await page.check('#src-json');
    await page.fill('#case-json', JSON.stringify(c, null, 1));
    await page.setInputFiles('#slipper-matrix-file', file);
    const said = await statusMatches(page, /^(Uploaded|Not stored)/,
                                     'slipper-matrix');
    assert.match(said, /^Uploaded: slipper-32x16\.sgdefl/);
    assert.ok(said.includes(`${bytes.length} bytes, a polar grid of 32x16 `
                            + 'cells, 1 extra load (the pocket\'s column), '
                            + `SHA-256 ${sha}.`), said);
    assert.equal(await statusIsBad(page, 'slipper-matrix'), false);
    assert.equal(await page.textContent('#matrix-status'), '',
                 'the block\'s status says nothing');
    const { id, job } = await submitsNamed(page, bytes, sha,
                                           'slipper_matrix_sha256');
    // the job ran with the file (as `swashgap solve --slipper-matrix`),
    // not with the built-in half-space, and its page shows its result
    const r = (await api.get(`/v1/jobs/${id}/result`)).summary.result;
    const want = solve(job.case, ['--slipper-matrix', file]);
    const half = solve(c);
    const rel = (a, b) => Math.abs(a - b) / Math.abs(b);
    assert.ok(rel(r.F_z_N, want.F_z_N) <= 1e-9, `${r.F_z_N} ${want.F_z_N}`);
    assert.ok(rel(r.F_z_N, half.F_z_N) > 1e-6,
              `F_z ${r.F_z_N} is not the half-space's ${half.F_z_N}`);
    await ready(page, id);
    const q = Number((await page.textContent(
        '#summary td[data-path="result/leakage_m3_s"]')).replace('−', '-'));
    assert.ok(rel(q, r.leakage_m3_s * 6e4) <= 1e-3, `leakage shown ${q}`);
    assert.deepEqual(page.problems, []);
    await page.context().close();

    // the slipper's grid without the pocket's column: stored (a block's
    // kind of file), but the slipper's status warns, before submission
    const bare = join(daemon.dir, 'slipper-32x16-bare.sgdefl');
    const bareSha = createHash('sha256').update(
        writeMatrix(c, 'slipper', bare)).digest('hex');
    const form = await open(browser, daemon.url);
    await form.goto(`${daemon.url}/#/new`);
    await ready(form, 'new');
    await form.check('#src-json');
    await form.fill('#case-json', JSON.stringify(c, null, 1));
    await form.setInputFiles('#slipper-matrix-file', bare);
    const warned = await statusMatches(form, /^(Uploaded|Not stored)/,
                                       'slipper-matrix');
    assert.match(warned, new RegExp('^Uploaded: slipper-32x16-bare\\.sgdefl, '
        + '\\d+ bytes, a polar grid of 32x16 cells, 0 extra loads,'));
    assert.ok(warned.includes('Not a slipper\'s matrix: the slipper gap needs '
                              + '1 extra load (the pocket\'s column), so a '
                              + 'case naming it there will be refused at '
                              + '/machine/deformation/slipper_matrix_sha256.'),
              warned);
    assert.equal(await statusIsBad(form, 'slipper-matrix'), true);
    // and the daemon does refuse it, at that pointer
    await form.click('#submit');
    await form.waitForSelector('#case-json-error', { state: 'visible' });
    const refused = await form.textContent('#case-json-error');
    assert.ok(refused.includes('/machine/deformation/slipper_matrix_sha256'),
              refused);
    assert.equal(JSON.parse(await form.inputValue('#case-json'))
        .machine.deformation.slipper_matrix_sha256, bareSha);
    // the slipper's file given to the block's input: warned there
    await form.setInputFiles('#matrix-file', file);
    const block = await statusMatches(form, /^(Already stored|Not stored)/);
    assert.ok(block.includes('1 extra load, SHA-256'), block);
    assert.ok(block.includes('Not a block\'s matrix: the block gap needs 0 '
                             + 'extra loads'), block);
    assert.equal(await statusIsBad(form, 'matrix'), true);
    await shot(form, 'form-slipper-matrix-1280');
    assert.deepEqual(form.problems.filter((p) => !/status of 4\d\d/.test(p)),
                     []);
    await form.context().close();
});
