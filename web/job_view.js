// job_view.js: one job: its state and live progress while it runs; once
// it has succeeded its summary, the warnings on how far to trust it
// (trust.js), the plots over shaft angle (cycle), the fields as heat maps,
// and the downloads. A failed job shows its reason, what a failed cycle
// computed up to its failure (partial_view.js), and "resubmit with
// changes", which opens the form on its case.
//
// Opening a job is timed: the mark "swashgap:job-ready" is set when
// everything is drawn (docs/web.md has the figure), and its startTime is
// the time since the page began to load when the job was the first view.

import { cancelJob, getJson, jobPath } from './api.js';
import { downloadResult, downloadSeries } from './downloads.js';
import { followJob } from './events.js';
import { drawFields } from './fields_view.js';
import { markReady } from './inspect.js';
import { drawPartial } from './partial_view.js';
import { openInForm } from './submit_view.js';
import { trustWarnings } from './trust.js';
import { fractionOf, isActive, stageOf } from './jobs_view.js';
import { drawSeriesPlots } from './series_plots.js';
import { renderSummary } from './summary.js';
import { esc, fmtSeconds, fmtTime } from './units.js';

function frames() {
    return new Promise((res) =>
        requestAnimationFrame(() => requestAnimationFrame(res)));
}

function runTime(job) {
    if (!job.started_at)
        return '–';
    const end = job.finished_at ? Date.parse(job.finished_at) : Date.now();
    return fmtSeconds((end - Date.parse(job.started_at)) / 1000);
}

export async function jobView(root, [id], ctx) {
    const t0 = performance.now();
    ['ready', 'data', 'plots'].forEach((m) =>
        performance.clearMarks(`swashgap:job-${m}`));
    let job = await getJson(jobPath(id, '?include=case'), { signal: ctx.signal });
    const cleanups = [];
    root.innerHTML = `
<div class="view-head">
  <h1 id="job-name"></h1>
  <span class="state" id="job-state"></span>
</div>
<p class="meta" id="job-meta"></p>
<div class="actions" id="job-actions">
  <button type="button" id="job-cancel" hidden>Cancel</button>
  <button type="button" id="job-resubmit" hidden>Resubmit with
    changes</button>
  <button type="button" id="download-result" hidden>Download result (JSON)</button>
  <button type="button" id="download-series" hidden>Download series (CSV)</button>
  <a href="#/" class="button secondary">All jobs</a>
</div>
<section id="job-progress-box" hidden aria-labelledby="job-progress-label">
  <label id="job-progress-label" for="job-progress">Progress</label>
  <progress id="job-progress" max="1" value="0"></progress>
  <span id="job-stage" role="status"></span>
</section>
<section id="job-error" class="problem" hidden></section>
<section id="job-partial" hidden><h2>Up to the failure</h2>
  <div id="partial"></div></section>
<section id="job-trust" class="trust" hidden aria-label="How far to trust
  this result"><ul></ul></section>
<section id="job-result" hidden>
  <h2>Summary</h2>
  <div id="summary"></div>
  <div id="series-section" hidden>
    <h2>Over shaft angle, last revolution</h2>
    <div class="plots" id="plots"></div>
  </div>
  <h2>Fields</h2>
  <div id="fields"></div>
</section>
<details class="case" id="job-case"><summary>The case as stored
  (canonical, every default written out)</summary><pre></pre></details>`;

    const $ = (sel) => root.querySelector(sel);
    function head(j) {
        $('#job-name').textContent = j.name;
        const st = $('#job-state');
        st.textContent = j.state;
        st.className = `state state-${j.state}`;
        $('#job-meta').innerHTML = `<code>${esc(j.id)}</code> · ${
            esc(j.analysis)} · submitted ${esc(fmtTime(j.created_at))} · run
  time ${esc(runTime(j))} · attempt ${j.attempt} of ${j.max_attempts}`;
        $('#job-cancel').hidden = !isActive(j) || j.state === 'cancelling';
        $('#job-resubmit').hidden = !(j.state === 'failed'
            || j.state === 'cancelled') || !job.case;
        $('#job-progress-box').hidden = !isActive(j);
        const bar = $('#job-progress');
        bar.value = fractionOf(j);
        bar.setAttribute('aria-valuetext',
                         `${Math.round(100 * fractionOf(j))} percent`);
        $('#job-stage').textContent = `${Math.round(100 * fractionOf(j))} % · ${
            stageOf(j)}`;
        if (j.error) {
            $('#job-error').hidden = false;
            $('#job-error').innerHTML = `<h2>${esc(j.state)}: ${
                esc(j.error.code)}</h2><p>${esc(j.error.message)}</p>`;
        }
    }
    head(job);
    if (job.case)
        $('#job-case pre').textContent = JSON.stringify(job.case, null, 2);

    $('#job-cancel').addEventListener('click', async (e) => {
        e.target.disabled = true;
        try {
            head(job = { ...job, ...(await cancelJob(id)) });
        } catch (err) {
            ctx.banner(`cancel: ${err.message}`);
        }
        e.target.disabled = false;
    });
    $('#job-resubmit').addEventListener('click', () => {
        const c = structuredClone(job.case);
        // a point of a study or a design's job is resubmitted as the case
        // it ran, with its machine written out
        openInForm(c);
    });
    $('#download-result').addEventListener('click', () =>
        downloadResult(id).catch((e) => ctx.banner(`download: ${e.message}`)));
    $('#download-series').addEventListener('click', () =>
        downloadSeries(id).catch((e) => ctx.banner(`download: ${e.message}`)));

    async function showResult() {
        const cycle = job.analysis === 'cycle';
        const [result, series] = await Promise.all([
            getJson(jobPath(id, '/result'), { signal: ctx.signal }),
            cycle ? getJson(jobPath(id, '/series'), { signal: ctx.signal })
                : null,
        ]);
        performance.mark('swashgap:job-data');
        $('#job-result').hidden = false;
        $('#download-result').hidden = false;
        $('#download-series').hidden = !cycle;
        renderSummary($('#summary'), result.summary);
        const warn = trustWarnings(job, result.summary, series
            ? new Map(series.series.map((s) => [s.name, s.values])) : null);
        $('#job-trust').hidden = !warn.length;
        $('#job-trust ul').innerHTML = warn.map((w) => `<li data-kind="${
            esc(w.kind)}">${esc(w.text)}</li>`).join('');
        if (series && series.series.length) {
            $('#series-section').hidden = false;
            cleanups.push(drawSeriesPlots($('#plots'), [{
                job, series: series.series,
                clearance_m: job.case?.machine?.piston?.clearance_m,
            }]));
        }
        performance.mark('swashgap:job-plots');
        cleanups.push(await drawFields($('#fields'), result,
                                       { signal: ctx.signal }));
        await frames();
        const mark = performance.mark('swashgap:job-ready');
        const at = (name) => performance.getEntriesByName(name).pop()
            ?.startTime - t0;
        window.swashgap.open = {
            job: id, view_ms: mark.startTime - t0,
            since_load_ms: mark.startTime, data_ms: at('swashgap:job-data'),
            plots_ms: at('swashgap:job-plots'),
        };
        markReady(id);
    }

    if (job.state === 'succeeded') {
        await showResult();
    } else if (isActive(job)) {
        markReady(`${id}:${job.state}`);
        followJob(id, (j, done) => {
            job = { ...job, ...j };
            head(job);
            if (done && j.state === 'succeeded')
                showResult().catch((e) => ctx.banner(`result: ${e.message}`));
            else if (done)
                markReady(`${id}:${j.state}`);
        }, { signal: ctx.signal,
             onError: (e) => ctx.banner(`events: ${e.message}`) });
    } else if (job.state === 'failed' && job.analysis === 'cycle') {
        const done = await drawPartial($('#partial'), id, ctx.signal);
        $('#job-partial').hidden = !done;
        if (done)
            cleanups.push(done);
        markReady(`${id}:${job.state}`);
    } else {
        markReady(`${id}:${job.state}`);
    }
    return () => cleanups.forEach((c) => c());
}
