// compare_view.js: two or more jobs side by side: their summaries in one
// table with each job's difference from the first, and their series over
// shaft angle overlaid in the same plots (one colour per job, one dash per
// series). Gap jobs have no series: they are compared by their summaries.

import { getJson, jobPath } from './api.js';
import { markReady } from './inspect.js';
import { COLOURS, drawSeriesPlots } from './series_plots.js';
import { renderCompareTable } from './summary.js';
import { esc } from './units.js';

export async function compareView(root, [list], ctx) {
    const ids = Array.from(new Set(list.split(',').filter(Boolean)));
    root.innerHTML = `
<div class="view-head"><h1>Compare ${ids.length} jobs</h1>
  <a href="#/" class="button secondary">All jobs</a></div>
<ul class="compare-jobs" id="compare-jobs"></ul>
<section><h2>Summaries</h2><div id="compare-summary"></div></section>
<section id="compare-series" hidden><h2>Over shaft angle, overlaid</h2>
  <div class="plots" id="plots"></div></section>`;
    if (ids.length < 2) {
        ctx.banner('Pick two or more jobs to compare.');
        return undefined;
    }
    const opt = { signal: ctx.signal };
    const loaded = await Promise.all(ids.map(async (id) => {
        const job = await getJson(jobPath(id, '?include=case'), opt);
        const result = await getJson(jobPath(id, '/result'), opt);
        const series = job.analysis === 'cycle'
            ? await getJson(jobPath(id, '/series'), opt) : null;
        return { job, result, series };
    }));
    // each job's letter and colour, as the plots' legends use them
    const tagged = loaded.filter((l) => l.series);
    root.querySelector('#compare-jobs').innerHTML = loaded.map(({ job }) => {
        const k = tagged.findIndex((l) => l.job.id === job.id);
        const tag = k >= 0 ? `<span class="swatch" style="background:${
            COLOURS[k % COLOURS.length]}"></span><b>${
            String.fromCharCode(65 + k)}</b> ` : '';
        return `<li>${tag}<a href="#/jobs/${esc(job.id)}">${esc(job.name)}</a>
  <code>${esc(job.id)}</code> ${esc(job.analysis)}</li>`;
    }).join('');
    renderCompareTable(root.querySelector('#compare-summary'),
                       loaded.map((l) => l.job),
                       loaded.map((l) => l.result.summary));
    const runs = loaded.filter((l) => l.series).map((l) => ({
        job: l.job, series: l.series.series,
        clearance_m: l.job.case?.machine?.piston?.clearance_m,
    }));
    let cleanup = () => {};
    if (runs.length >= 1) {
        root.querySelector('#compare-series').hidden = false;
        cleanup = drawSeriesPlots(root.querySelector('#plots'), runs);
    }
    markReady('compare');
    return cleanup;
}
