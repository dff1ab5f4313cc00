// jobs_view.js: the list of jobs (GET /v1/jobs), with live progress bars,
// filters, cancel, and the choice of jobs to compare.
//
// Live progress: each running or queued job in view gets its own event
// stream (events.js), up to MAX_STREAMS of them. The cap is there because
// a browser keeps at most six HTTP/1.1 connections to one host, and every
// stream holds one for as long as its job runs: with more, the page's own
// requests would queue behind them. Jobs beyond the cap, and jobs
// submitted elsewhere, are picked up by polling the first page every few
// seconds.

import { cancelJob, getJson } from './api.js';
import { followJob } from './events.js';
import { markReady } from './inspect.js';
import { esc, fmtSeconds, fmtTime } from './units.js';

const MAX_STREAMS = 4;
const PAGE_SIZE = 50;
const POLL_MS = 3000;
const STATES = ['queued', 'running', 'cancelling', 'succeeded', 'failed',
                'cancelled'];
const ACTIVE = new Set(['queued', 'running', 'cancelling']);

export function isActive(job) {
    return ACTIVE.has(job.state);
}

// The fraction to show: a queued job has none yet, a finished one is
// whole whatever its last report said.
export function fractionOf(job) {
    if (job.state === 'succeeded')
        return 1;
    return job.progress && typeof job.progress.fraction === 'number'
        ? job.progress.fraction : 0;
}

export function stageOf(job) {
    if (job.state === 'queued')
        return 'waiting for a worker';
    if (job.state === 'failed' && job.error)
        return job.error.message;
    return job.progress?.stage || job.state;
}

function duration(job) {
    if (!job.started_at)
        return '–';
    const end = job.finished_at ? Date.parse(job.finished_at) : Date.now();
    return fmtSeconds((end - Date.parse(job.started_at)) / 1000);
}

export async function jobsView(root, _params, ctx) {
    root.innerHTML = `
<div class="view-head">
  <h1>Jobs</h1>
  <a class="button" href="#/new" id="jobs-new">Submit a case</a>
</div>
<form class="filters" id="filters" role="search" aria-label="Filter jobs">
  <fieldset>
    <legend>State</legend>
    ${STATES.map((s) => `<label><input type="checkbox" name="state"
      value="${s}" id="filter-${s}"> ${s}</label>`).join('')}
  </fieldset>
  <label>Analysis
    <select id="filter-analysis" name="analysis">
      <option value="">any</option><option>cycle</option><option>gap</option>
    </select></label>
  <label>Name contains
    <input id="filter-name" name="name" type="search" autocomplete="off">
  </label>
</form>
<div class="compare-bar">
  <button type="button" id="compare" disabled>Compare selected</button>
  <span id="compare-hint" class="hint">Tick two or more succeeded jobs.</span>
</div>
<div class="table-wrap">
<table class="jobs" id="jobs">
  <caption class="sr-only">Jobs, newest first</caption>
  <thead><tr><th scope="col"><span class="sr-only">Compare</span></th>
    <th scope="col">Name</th><th scope="col">Analysis</th>
    <th scope="col">State</th><th scope="col">Progress</th>
    <th scope="col">Created</th><th scope="col">Run time</th>
    <th scope="col"><span class="sr-only">Actions</span></th></tr></thead>
  <tbody></tbody>
</table>
</div>
<p id="jobs-empty" class="hint" hidden>No jobs yet: <a href="#/new">submit
  a case</a>.</p>
<button type="button" id="more" hidden>Show older jobs</button>`;

    const tbody = root.querySelector('tbody');
    const jobs = new Map(); // id -> job
    const rows = new Map(); // id -> <tr>
    const streams = new Map(); // id -> AbortController
    const selected = new Set();
    let nextToken = null;

    const stateFilter = () => Array.from(
        root.querySelectorAll('input[name=state]:checked'), (i) => i.value);

    function matches(job) {
        const a = root.querySelector('#filter-analysis').value;
        const n = root.querySelector('#filter-name').value.trim().toLowerCase();
        return (!a || job.analysis === a)
            && (!n || job.name.toLowerCase().includes(n)
                || job.id.includes(n));
    }

    function makeRow(job) {
        const tr = document.createElement('tr');
        tr.dataset.id = job.id;
        tr.innerHTML = `
<td data-label="Compare"><input type="checkbox" class="pick"></td>
<td data-label="Name"><a class="name" href="#/jobs/${esc(job.id)}"></a>
  <div class="id"></div></td>
<td data-label="Analysis" class="analysis"></td>
<td data-label="State"><span class="state"></span></td>
<td data-label="Progress"><progress max="1" value="0"></progress>
  <span class="stage"></span></td>
<td data-label="Created" class="created"></td>
<td data-label="Run time" class="runtime"></td>
<td data-label="Actions"><button type="button" class="cancel">Cancel</button></td>`;
        tr.querySelector('.pick').addEventListener('change', (e) => {
            if (e.target.checked)
                selected.add(job.id);
            else
                selected.delete(job.id);
            updateCompare();
        });
        tr.querySelector('.cancel').addEventListener('click', async (e) => {
            e.target.disabled = true;
            try {
                update(await cancelJob(tr.dataset.id));
            } catch (err) {
                ctx.banner(`cancel: ${err.message}`);
                e.target.disabled = false;
            }
        });
        return tr;
    }

    function fill(tr, job) {
        const a = tr.querySelector('a.name');
        a.textContent = job.name;
        tr.querySelector('.id').textContent = job.id;
        tr.querySelector('.analysis').textContent = job.analysis;
        const st = tr.querySelector('.state');
        st.textContent = job.state;
        st.className = `state state-${job.state}`;
        const bar = tr.querySelector('progress');
        bar.value = fractionOf(job);
        bar.setAttribute('aria-label', `progress of ${job.name}`);
        bar.title = `${Math.round(100 * fractionOf(job))} %`;
        tr.querySelector('.stage').textContent = stageOf(job);
        tr.querySelector('.created').textContent = fmtTime(job.created_at);
        tr.querySelector('.runtime').textContent = duration(job);
        const pick = tr.querySelector('.pick');
        pick.disabled = job.state !== 'succeeded';
        pick.setAttribute('aria-label', `compare ${job.name}`);
        const cancel = tr.querySelector('.cancel');
        cancel.hidden = !isActive(job) || job.state === 'cancelling';
        cancel.setAttribute('aria-label', `cancel ${job.name}`);
        tr.hidden = !matches(job);
        tr.dataset.state = job.state;
    }

    function update(job) {
        const old = jobs.get(job.id);
        // events and polls race: never go back to an older version
        if (old && old.version > job.version)
            return;
        jobs.set(job.id, job);
        let tr = rows.get(job.id);
        if (!tr) {
            tr = makeRow(job);
            rows.set(job.id, tr);
        }
        fill(tr, job);
        // only a succeeded job has series to compare
        if (job.state !== 'succeeded' && selected.delete(job.id))
            updateCompare();
    }

    function order() {
        const ids = Array.from(jobs.keys()).sort((x, y) => {
            const a = jobs.get(x).created_at, b = jobs.get(y).created_at;
            return a < b ? 1 : a > b ? -1 : (x < y ? 1 : -1);
        });
        ids.forEach((id, i) => {
            const tr = rows.get(id);
            if (tbody.children[i] !== tr)
                tbody.insertBefore(tr, tbody.children[i] || null);
        });
        root.querySelector('#jobs-empty').hidden = jobs.size > 0;
    }

    function updateCompare() {
        const n = selected.size;
        const b = root.querySelector('#compare');
        b.disabled = n < 2;
        b.textContent = n ? `Compare selected (${n})` : 'Compare selected';
    }

    function follow() {
        for (const [id, job] of jobs) {
            if (!isActive(job) || streams.has(id)
                || streams.size >= MAX_STREAMS)
                continue;
            const ac = new AbortController();
            ctx.signal.addEventListener('abort', () => ac.abort());
            streams.set(id, ac);
            followJob(id, (j) => update(j), { signal: ac.signal })
                .finally(() => {
                    streams.delete(id);
                    if (!ctx.signal.aborted)
                        follow();
                });
        }
    }

    async function load(append) {
        const q = new URLSearchParams({ page_size: PAGE_SIZE });
        const st = stateFilter();
        if (st.length)
            q.set('state', st.join(','));
        if (append && nextToken)
            q.set('page_token', nextToken);
        const page = await getJson(`/v1/jobs?${q}`, { signal: ctx.signal });
        if (!append) {
            // a state filter may have dropped jobs: keep only this page's
            // and those of later pages already shown that still match
            const keep = new Set(page.jobs.map((j) => j.id));
            for (const [id, j] of jobs)
                if (!keep.has(id) && st.length && !st.includes(j.state)) {
                    jobs.delete(id);
                    rows.get(id)?.remove();
                    rows.delete(id);
                }
        }
        page.jobs.forEach(update);
        if (append || nextToken === null)
            nextToken = page.next_page_token;
        root.querySelector('#more').hidden = !nextToken;
        order();
        follow();
    }

    root.querySelectorAll('input[name=state]').forEach((i) =>
        i.addEventListener('change', () => load(false).catch(report)));
    root.querySelector('#filter-analysis').addEventListener('change', () =>
        jobs.forEach((j, id) => { rows.get(id).hidden = !matches(j); }));
    root.querySelector('#filter-name').addEventListener('input', () =>
        jobs.forEach((j, id) => { rows.get(id).hidden = !matches(j); }));
    root.querySelector('#filters').addEventListener('submit',
                                                    (e) => e.preventDefault());
    root.querySelector('#more').addEventListener('click', () =>
        load(true).catch(report));
    root.querySelector('#compare').addEventListener('click', () => {
        const ids = Array.from(jobs.keys()).filter((id) => selected.has(id));
        location.hash = `#/compare/${ids.reverse().join(',')}`;
    });

    function report(e) {
        if (!ctx.signal.aborted)
            ctx.banner(`jobs: ${e.message}`);
    }

    await load(false);
    markReady('jobs');
    const timer = setInterval(() => {
        if (document.visibilityState === 'visible')
            load(false).catch(report);
        // run times of running jobs tick on between events
        for (const [id, j] of jobs)
            if (j.state === 'running')
                rows.get(id).querySelector('.runtime').textContent =
                    duration(j);
    }, POLL_MS);
    return () => clearInterval(timer);
}
