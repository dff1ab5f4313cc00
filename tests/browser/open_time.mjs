// open_time.mjs: how long a job's page takes to open, on a daemon that is
// already running: node tests/browser/open_time.mjs URL JOB_ID [RUNS].
// Prints the median of RUNS (3) cold opens; docs/web.md has the figures.

import { launch, measureOpen } from './browser.mjs';

const [url, id, runs = '3'] = process.argv.slice(2);
if (!url || !id) {
    console.error('usage: node tests/browser/open_time.mjs URL JOB_ID [RUNS]');
    process.exit(2);
}
const browser = await launch();
try {
    const t = await measureOpen(browser, url, id, Number(runs));
    console.log(`${id}: ${t.since_load_ms} ms from navigation to drawn `
                + `(view ${t.view_ms} ms; median of ${runs}: ${
                    t.all_ms.join(', ')} ms)`);
} finally {
    await browser.close();
}
