// auth.test.mjs: the page on a daemon with auth on. The page itself loads
// without a token; its first API call answers 401, and the page asks for a
// token; once one is pasted (and kept in sessionStorage, for this tab
// only) the list, a submission, the job's live events (read with fetch,
// since EventSource cannot send the header) and its result all work.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startDaemon, makeToken, client } from './daemon.mjs';
import { smallCycle } from './cases.mjs';
import { launch, open, ready, shot } from './browser.mjs';

let daemon, browser, token, reader;

before(async () => {
    daemon = await startDaemon(['--auth', 'on', '--workers', '1',
                                '--heartbeat-ms', '50'], (db) => {
        token = makeToken(db, 'submit');
        reader = makeToken(db, 'read');
    });
    browser = await launch();
});

after(async () => {
    await browser?.close();
    await daemon?.stop();
});

// 401s and 403s are what this test provokes: Chromium logs each failed
// fetch as a console error, which is not a fault of the page
const provoked = (p) => !/status of 40[13]/.test(p);

test('with auth on, the page asks for a token and then works with it',
     async () => {
    const page = await open(browser, daemon.url);
    await page.goto(`${daemon.url}/#/`);
    await page.waitForSelector('#banner:not([hidden])');
    assert.match(await page.textContent('#banner'), /bearer token/);
    assert.equal(await page.evaluate(() =>
        document.getElementById('token-box').open), true);
    assert.equal(await page.evaluate(() => document.activeElement.id),
                 'token-input');
    await shot(page, 'auth-asks-1280');

    // a wrong token is refused like no token
    await page.fill('#token-input', 'swg_wrong_token');
    await page.press('#token-input', 'Enter');
    await page.waitForFunction(() =>
        /unknown, revoked or malformed/.test(
            document.getElementById('banner').textContent));

    await page.fill('#token-input', token);
    await page.press('#token-input', 'Enter');
    await ready(page, 'jobs');
    assert.equal(await page.isHidden('#banner'), true);
    assert.equal(await page.evaluate(() =>
        sessionStorage.getItem('swashgap.token')), token);

    // a submission, its live events and its result, all with the token
    await page.goto(`${daemon.url}/#/new`);
    await ready(page, 'new');
    await page.check('#src-json');
    const small = smallCycle((c) => { c.name = 'small cycle, with a token'; });
    await page.fill('#case-json', JSON.stringify(small));
    await page.click('#submit');
    await page.waitForURL(/#\/jobs\/j_/);
    const id = /#\/jobs\/(j_[a-z0-9]+)/.exec(page.url())[1];
    // the bar moves only if the event stream got through with the token
    const seen = await page.evaluate(async (jid) => {
        const values = new Set();
        while (document.body.dataset.ready !== jid) {
            const v = document.querySelector('#job-progress')?.value;
            if (v > 0 && v < 1)
                values.add(v);
            await new Promise((r) => setTimeout(r, 15));
        }
        return values.size;
    }, id);
    assert.ok(seen >= 2, `the bar moved through ${seen} values`);
    const job = await client(daemon.url, token).get(`/v1/jobs/${id}`);
    assert.equal(job.state, 'succeeded');
    assert.ok(await page.evaluate(() =>
        window.swashgap.plot('pressure')?.data.length), 'the plots');

    // the token survives a reload of the tab
    await page.reload();
    await ready(page, id);
    await shot(page, 'auth-job-1280');
    assert.deepEqual(page.problems.filter(provoked), []);
    await page.context().close();
});

test('a read token may look but not submit: the 403 is shown', async () => {
    const page = await open(browser, daemon.url);
    await page.goto(`${daemon.url}/#/`);
    await page.waitForSelector('#banner:not([hidden])');
    await page.fill('#token-input', reader);
    await page.press('#token-input', 'Enter');
    await ready(page, 'jobs');
    await page.goto(`${daemon.url}/#/new`);
    await ready(page, 'new');
    await page.click('#submit');
    await page.waitForSelector('#problem:not([hidden])');
    assert.match(await page.textContent('#problem'), /403/);
    assert.deepEqual(page.problems.filter(provoked), []);
    await page.context().close();
});
