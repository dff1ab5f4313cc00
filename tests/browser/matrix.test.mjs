// matrix.test.mjs: the submit form's block influence matrix in Chromium
// against the real daemon (one local worker, a fresh database): a matrix
// file chosen in the form is hashed by the browser, stored under its
// SHA-256 (the stored bytes are the file's) and named in the submitted
// case, whose job runs with it; the same file again is "already stored";
// a matrix on another grid than the case's is refused at submission with
// the 422 next to its name; a file that is not a matrix shows the
// daemon's reason.
//
// Run: make browser (or node --test tests/browser/matrix.test.mjs).

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createHash } from 'node:crypto';
import { join } from 'node:path';
import { startDaemon, client } from './daemon.mjs';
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

async function statusMatches(page, re) {
    await page.waitForFunction((src) => new RegExp(src).test(
        document.querySelector('#matrix-status').textContent), re.source);
    return page.textContent('#matrix-status');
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
    assert.ok(said.includes(`${bytes.length} bytes, a polar grid of 18x9`),
              said);
    assert.ok(said.includes(sha), `${said} names ${sha}`);
    // the daemon holds the file's bytes under the browser's hash
    const stored = await fetch(`${daemon.url}/v1/influence-matrices/${sha}`);
    assert.equal(stored.status, 200);
    assert.ok(Buffer.from(await stored.arrayBuffer()).equals(bytes),
              'the stored matrix is the file');
    // the pasted case now names it
    const edited = JSON.parse(await page.inputValue('#case-json'));
    assert.deepEqual(edited.machine.deformation,
                     { enabled: true, block_matrix_sha256: sha });

    await page.click('#submit');
    await page.waitForURL(/#\/jobs\/j_/);
    const id = /#\/jobs\/(j_[a-z0-9]+)/.exec(page.url())[1];
    const job = await api.get(`/v1/jobs/${id}?include=case`);
    assert.equal(job.case.machine.deformation.block_matrix_sha256, sha);
    assert.equal(job.case.machine.deformation.enabled, true);
    // and its worker fetched the matrix and ran the gap with it
    const done = await api.waitFor(id, ['succeeded', 'failed']);
    assert.equal(done.state, 'succeeded', JSON.stringify(done.error || {}));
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
