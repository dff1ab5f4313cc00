// compare_view.js: two or more jobs side by side: first what differs in
// their inputs (the canonical cases, field by field, by JSON pointer),
// then their summaries in one table with each job's difference from the
// first (efficiencies in percentage points), and their series over shaft
// angle overlaid in the same plots (one colour per job, one dash per
// series), each gap's leakage on its own axis. Gap jobs have no series:
// they are compared by their summaries.

import { getJson, jobPath } from './api.js';
import { markReady } from './inspect.js';
import { COLOURS, drawSeriesPlots } from './series_plots.js';
import { renderCompareTable } from './summary.js';
import { caseDiff } from './case_diff.js';
import { esc, fmt } from './units.js';

function cell(v) {
    if (v === undefined)
        return '<span class="hint">absent</span>';
    return typeof v === 'number' ? fmt(v, 6) : `<code>${
        esc(JSON.stringify(v))}</code>`;
}

function inputTable(jobs, diff) {
    if (!diff.length)
        return '<p class="hint" id="inputs-same">The cases are the same but '
            + 'for their names.</p>';
    return `<div class="table-wrap"><table class="compare" id="compare-inputs">
<caption>Inputs that differ (canonical cases)</caption><thead><tr>
<th scope="col">Field (JSON pointer)</th>${jobs.map((j) => `<th scope="col">${
        esc(j.name)}<div class="id">${esc(j.id)}</div></th>`).join('')}</tr>
</thead><tbody>${diff.map((d) => `<tr data-pointer="${esc(d.pointer)}"><th
  scope="row"><code>${esc(d.pointer)}</code></th>${d.values.map((v, i) =>
        `<td data-job="${i}">${cell(v)}</td>`).join('')}</tr>`).join('')}
</tbody></table></div>`;
}

export async function compareView(root, [list], ctx) {
    const ids = Array.from(new Set(list.split(',').filter(Boolean)));
    root.innerHTML = `
<div class="view-head"><h1>Compare ${ids.length} jobs</h1>
  <a href="#/" class="button secondary">All jobs</a></div>
<ul class="compare-jobs" id="compare-jobs"></ul>
<section><h2>What differs in the inputs</h2><div id="compare-inputs-box">
  </div></section>
<section><h2>What differs in the results</h2><div id="compare-summary"></div>
  </section>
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
    root.querySelector('#compare-inputs-box').innerHTML = inputTable(
        loaded.map((l) => l.job), caseDiff(loaded.map((l) => l.job.case)));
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
        cleanup = drawSeriesPlots(root.querySelector('#plots'), runs,
                                  { splitLeakage: true });
    }
    markReady('compare');
    return cleanup;
}
