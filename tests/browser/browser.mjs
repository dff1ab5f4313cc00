// browser.mjs: Debian's Chromium driven by playwright-core, headless,
// with the flags this machine needs (no background networking: its
// connections would be refused by the closed network, many at a time),
// and screenshots under build/browser/.

import { createRequire } from 'node:module';
import { mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { BUILD, ROOT } from './daemon.mjs';

const require = createRequire(join(ROOT, 'package.json'));
const { chromium } = require('playwright-core');

export const OUT = join(BUILD, 'browser');
mkdirSync(OUT, { recursive: true });

export const DESKTOP = { width: 1280, height: 800 };
export const PHONE = { width: 390, height: 844 };

export async function launch() {
    return chromium.launch({
        executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
        args: ['--no-sandbox', '--disable-gpu', '--disable-quic',
               '--no-first-run', '--disable-background-networking',
               '--disable-component-update', '--disable-sync'],
    });
}

// A fresh context (no cache, no storage) and page; page errors and
// console errors are collected in page.problems, which a test asserts
// empty.
export async function open(browser, url, viewport = DESKTOP) {
    const context = await browser.newContext({ viewport, acceptDownloads: true });
    const page = await context.newPage();
    page.problems = [];
    page.on('pageerror', (e) => page.problems.push(`pageerror: ${e.message}`));
    page.on('console', (m) => {
        if (m.type() === 'error')
            page.problems.push(`console: ${m.text()}`);
    });
    page.base = url;
    return page;
}

// Waits until the view says it has drawn what (see web/inspect.js).
export async function ready(page, what, timeout = 30000) {
    await page.waitForFunction((w) => document.body.dataset.ready === w, what,
                               { timeout });
}

export async function shot(page, name) {
    await page.screenshot({ path: join(OUT, `${name}.png`), fullPage: true });
}

// Opens job id's page runs times, each in a new context (an empty cache,
// as a first visit), and returns the page's own timings (web/job_view.js:
// since_load_ms from the start of navigation to the mark
// swashgap:job-ready, view_ms from the view's start), each with its
// median. onFirst(page) runs on the first open, before it is closed.
export async function measureOpen(browser, url, id, runs = 3, onFirst) {
    const times = [];
    for (let k = 0; k < runs; k++) {
        const page = await open(browser, url);
        await page.goto(`${url}/#/jobs/${id}`);
        await ready(page, id);
        times.push(await page.evaluate(() => window.swashgap.open));
        if (k === 0 && onFirst)
            await onFirst(page);
        await page.context().close();
    }
    const median = (xs) => [...xs].sort((x, y) => x - y)[xs.length >> 1];
    return {
        since_load_ms: Math.round(median(times.map((t) => t.since_load_ms))),
        view_ms: Math.round(median(times.map((t) => t.view_ms))),
        all_ms: times.map((t) => Math.round(t.since_load_ms)),
    };
}
