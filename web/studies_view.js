// studies_view.js: the list of studies (GET /v1/studies): name, axes,
// state, a progress bar of the points finished, counts by state, cancel.
//
// Live progress: each unfinished study in view follows its own event
// stream (GET /v1/studies/{id}/events), which the daemon wakes on every
// change of a point, up to MAX_STREAMS of them (a browser keeps six
// connections to a host, as jobs_view.js explains); the rest, and studies
// submitted elsewhere, come with a poll of the first page every few
// seconds.

import { getJson, request } from './api.js';
import { followStream } from './events.js';
import { markReady } from './inspect.js';
import { esc, fmtTime } from './units.js';

const MAX_STREAMS = 3;
const POLL_MS = 3000;
const ACTIVE = new Set(['queued', 'running', 'cancelling']);

export function studyPath(id, what = '') {
    return `/v1/studies/${encodeURIComponent(id)}${what}`;
}

// "clearance_m × spin_rpm (3 × 4)": the axes by their last token.
export function axesText(study) {
    const names = study.axes.map((a) => a.pointer.split('/').pop());
    const counts = study.axes.map((a) => a.values.length);
    return study.mode === 'list'
        ? `${names.join(', ')} (list of ${study.points})`
        : `${names.join(' × ')} (${counts.join(' × ')})`;
}

export function countsText(study) {
    return Object.entries(study.counts).filter(([, n]) => n > 0)
        .map(([s, n]) => `${n} ${s}`).join(', ');
}

export async function cancelStudy(id) {
    const resp = await request('POST', studyPath(id, ':cancel'));
    return resp.json();
}

export function followStudy(id, onStudy, opts) {
    return followStream(studyPath(id, '/events'), onStudy, opts);
}

export async function studiesView(root, _params, ctx) {
    root.innerHTML = `
<div class="view-head"><h1>Studies</h1></div>
<p class="hint">A study sweeps a case over axes (JSON pointers with values
  or ranges): a grid of every combination, or a list of points; each
  point is a job. Submit one with <code>POST /v1/studies</code>
  (docs/service.md).</p>
<div class="table-wrap">
<table class="jobs" id="studies">
  <caption class="sr-only">Studies, newest first</caption>
  <thead><tr><th scope="col">Name</th><th scope="col">Axes</th>
    <th scope="col">State</th><th scope="col">Points done</th>
    <th scope="col">Created</th>
    <th scope="col"><span class="sr-only">Actions</span></th></tr></thead>
  <tbody></tbody>
</table>
</div>
<p id="studies-empty" class="hint" hidden>No studies yet.</p>
<button type="button" id="more" hidden>Show older studies</button>`;
    const tbody = root.querySelector('tbody');
    const studies = new Map();
    const rows = new Map();
    const streams = new Map();
    let nextToken = null;

    function makeRow(s) {
        const tr = document.createElement('tr');
        tr.dataset.id = s.id;
        tr.innerHTML = `
<td data-label="Name"><a class="name" href="#/studies/${esc(s.id)}"></a>
  <div class="id"></div></td>
<td data-label="Axes" class="axes"></td>
<td data-label="State"><span class="state"></span></td>
<td data-label="Points done"><progress max="1" value="0"></progress>
  <span class="stage"></span></td>
<td data-label="Created" class="created"></td>
<td data-label="Actions"><button type="button" class="cancel">Cancel</button></td>`;
        tr.querySelector('.cancel').addEventListener('click', async (e) => {
            e.target.disabled = true;
            try {
                update(await cancelStudy(tr.dataset.id));
            } catch (err) {
                ctx.banner(`cancel: ${err.message}`);
                e.target.disabled = false;
            }
        });
        return tr;
    }

    function update(s) {
        const old = studies.get(s.id);
        if (old && old.version > s.version)
            return;
        studies.set(s.id, s);
        let tr = rows.get(s.id);
        if (!tr)
            rows.set(s.id, tr = makeRow(s));
        tr.querySelector('a.name').textContent = s.name;
        tr.querySelector('.id').textContent = s.id;
        tr.querySelector('.axes').textContent = axesText(s);
        const st = tr.querySelector('.state');
        st.textContent = s.state;
        st.className = `state state-${s.state}`;
        const bar = tr.querySelector('progress');
        bar.value = s.progress.fraction;
        bar.setAttribute('aria-label', `points done of ${s.name}`);
        tr.querySelector('.stage').textContent =
            `${s.progress.done} of ${s.progress.total} · ${countsText(s)}`;
        tr.querySelector('.created').textContent = fmtTime(s.created_at);
        const cancel = tr.querySelector('.cancel');
        cancel.hidden = !s.links.cancel || s.state === 'cancelling';
        cancel.setAttribute('aria-label', `cancel ${s.name}`);
        tr.dataset.state = s.state;
    }

    function order() {
        const ids = Array.from(studies.keys()).sort((x, y) => {
            const a = studies.get(x).created_at, b = studies.get(y).created_at;
            return a < b ? 1 : a > b ? -1 : (x < y ? 1 : -1);
        });
        ids.forEach((id, i) => {
            if (tbody.children[i] !== rows.get(id))
                tbody.insertBefore(rows.get(id), tbody.children[i] || null);
        });
        root.querySelector('#studies-empty').hidden = studies.size > 0;
    }

    function follow() {
        for (const [id, s] of studies) {
            if (!ACTIVE.has(s.state) || streams.has(id)
                || streams.size >= MAX_STREAMS)
                continue;
            const ac = new AbortController();
            ctx.signal.addEventListener('abort', () => ac.abort());
            streams.set(id, ac);
            followStudy(id, (x) => update(x), { signal: ac.signal })
                .finally(() => {
                    streams.delete(id);
                    if (!ctx.signal.aborted)
                        follow();
                });
        }
    }

    async function load(append) {
        const q = new URLSearchParams({ page_size: 20 });
        if (append && nextToken)
            q.set('page_token', nextToken);
        const page = await getJson(`/v1/studies?${q}`, { signal: ctx.signal });
        page.studies.forEach(update);
        if (append || nextToken === null)
            nextToken = page.next_page_token;
        root.querySelector('#more').hidden = !nextToken;
        order();
        follow();
    }
    const report = (e) => {
        if (!ctx.signal.aborted)
            ctx.banner(`studies: ${e.message}`);
    };
    root.querySelector('#more').addEventListener('click', () =>
        load(true).catch(report));
    await load(false);
    markReady('studies');
    const timer = setInterval(() => {
        if (document.visibilityState === 'visible')
            load(false).catch(report);
    }, POLL_MS);
    return () => clearInterval(timer);
}
