// designs_view.js: the team's design database (GET /v1/designs) and one
// design: its revisions, what changed between two of them (GET
// /v1/designs/{id}/diff, by JSON pointer), the jobs and studies that ran
// on it, and "run this design", which opens the submit form on the
// reference pump's case with this design's revision in place of its
// machine.

import { getJson } from './api.js';
import { markReady } from './inspect.js';
import { openInForm } from './submit_view.js';
import { axesText, countsText } from './studies_view.js';
import { esc, fmt, fmtTime } from './units.js';

const REFERENCE = '/ui/examples/reference-75cc.json';
const MAX_REVISIONS = 50; // the revisions listed (newest first)

export function designPath(id, what = '') {
    return `/v1/designs/${encodeURIComponent(id)}${what}`;
}

export async function designsView(root, _params, ctx) {
    root.innerHTML = `
<div class="view-head"><h1>Designs</h1></div>
<p class="hint">Machines the team keeps, each with its revisions
  (<code>POST /v1/designs</code>, <code>PUT /v1/designs/{id}</code>).</p>
<div class="table-wrap"><table class="jobs" id="designs">
  <caption class="sr-only">Designs, newest first</caption>
  <thead><tr><th scope="col">Name</th><th scope="col">Revision</th>
  <th scope="col">Owner</th><th scope="col">Updated</th></tr></thead>
  <tbody></tbody></table></div>
<p id="designs-empty" class="hint" hidden>No designs yet.</p>
<button type="button" id="more" hidden>Show older designs</button>`;
    let next = null;
    async function load() {
        const q = new URLSearchParams({ page_size: 50 });
        if (next)
            q.set('page_token', next);
        const page = await getJson(`/v1/designs?${q}`, { signal: ctx.signal });
        root.querySelector('tbody').insertAdjacentHTML('beforeend',
            page.designs.map((d) => `<tr data-id="${esc(d.id)}">
<td data-label="Name"><a class="name" href="#/designs/${esc(d.id)}">${
    esc(d.name)}</a><div class="id">${esc(d.id)}</div></td>
<td data-label="Revision">${d.latest_revision}</td>
<td data-label="Owner">${esc(d.owner || '–')}</td>
<td data-label="Updated">${esc(fmtTime(d.updated_at))}</td></tr>`).join(''));
        next = page.next_page_token;
        root.querySelector('#more').hidden = !next;
        root.querySelector('#designs-empty').hidden =
            root.querySelector('tbody').children.length > 0;
    }
    root.querySelector('#more').addEventListener('click', () =>
        load().catch((e) => ctx.banner(`designs: ${e.message}`)));
    await load();
    markReady('designs');
}

function value(v) {
    if (v === null || v === undefined)
        return '<span class="hint">absent</span>';
    return typeof v === 'number' ? `${fmt(v, 6)}` : `<code>${
        esc(JSON.stringify(v))}</code>`;
}

// The diff of two revisions as a table, by pointer.
export function diffTable(diff) {
    if (!diff.changes.length)
        return `<p class="hint" id="diff-none">Revisions ${diff.from} and ${
            diff.to} are the same.</p>`;
    return `<table class="compare" id="design-diff"><caption>From revision ${
        diff.from} to ${diff.to}</caption><thead><tr><th scope="col">Field
  (JSON pointer)</th><th scope="col">Revision ${diff.from}</th>
  <th scope="col">Revision ${diff.to}</th></tr></thead><tbody>${
    diff.changes.map((c) => `<tr data-pointer="${esc(c.pointer)}"><th
  scope="row"><code>${esc(c.pointer)}</code></th><td>${value(c.from)}</td>
  <td>${value(c.to)}</td></tr>`).join('')}</tbody></table>`;
}

export async function designView(root, [id], ctx) {
    const opt = { signal: ctx.signal };
    const d = await getJson(designPath(id), opt);
    root.innerHTML = `
<div class="view-head"><h1 id="design-name"></h1>
  <span class="hint">revision ${d.revision}</span></div>
<p class="meta"><code>${esc(d.id)}</code> · owner ${esc(d.owner || '–')} ·
  created ${esc(fmtTime(d.created_at))}</p>
<p id="design-description"></p>
<div class="actions">
  <button type="button" id="design-run">Run this design</button>
  <a href="#/designs" class="button secondary">All designs</a>
</div>
<section><h2>Revisions</h2>
  <div class="table-wrap"><table class="jobs" id="design-revisions">
  <thead><tr><th scope="col">Revision</th><th scope="col">Name</th>
  <th scope="col">Stored</th></tr></thead><tbody></tbody></table></div>
</section>
<section><h2>What changed</h2>
  <form class="filters" id="diff-form">
    <label>From revision <select id="diff-from"></select></label>
    <label>to revision <select id="diff-to"></select></label>
  </form>
  <div id="diff"></div>
</section>
<section><h2>Studies on it</h2><div id="design-studies"></div></section>
<section><h2>Jobs on it</h2><div id="design-jobs"></div></section>
<details class="case"><summary>The machine of revision ${d.revision}
  </summary><pre id="design-machine"></pre></details>`;
    const $ = (s) => root.querySelector(s);
    $('#design-name').textContent = d.name;
    $('#design-description').textContent = d.description;
    $('#design-machine').textContent = JSON.stringify(d.machine, null, 2);
    const last = d.latest_revision;
    const first = Math.max(1, last - MAX_REVISIONS + 1);
    const revs = await Promise.all(Array.from({ length: last - first + 1 },
        (_, k) => getJson(designPath(id, `?revision=${last - k}`), opt)));
    $('#design-revisions tbody').innerHTML = revs.map((r) => `<tr>
<td>${r.revision}</td><td>${esc(r.name)}</td>
<td>${esc(fmtTime(r.updated_at))}</td></tr>`).join('');
    const options = revs.map((r) => `<option value="${r.revision}">${
        r.revision}: ${esc(r.name)}</option>`).join('');
    $('#diff-from').innerHTML = options;
    $('#diff-to').innerHTML = options;
    $('#diff-from').value = String(Math.max(first, last - 1));
    $('#diff-to').value = String(last);
    async function showDiff() {
        const q = `?from=${$('#diff-from').value}&to=${$('#diff-to').value}`;
        $('#diff').innerHTML = diffTable(await getJson(designPath(id,
            `/diff${q}`), opt));
        markReady(`design:${id}:${q}`);
    }
    $('#diff-from').addEventListener('change', () =>
        showDiff().catch((e) => ctx.banner(`diff: ${e.message}`)));
    $('#diff-to').addEventListener('change', () =>
        showDiff().catch((e) => ctx.banner(`diff: ${e.message}`)));
    $('#design-run').addEventListener('click', async () => {
        const c = await getJson(REFERENCE, opt);
        delete c.machine;
        c.name = `${d.name} (revision ${d.revision})`;
        c.design = { id: d.id, revision: d.revision };
        openInForm(c);
    });
    const [studies, jobs] = await Promise.all([
        getJson(designPath(id, '/studies'), opt),
        getJson(designPath(id, '/jobs?page_size=50'), opt)]);
    $('#design-studies').innerHTML = studies.studies.length
        ? `<ul>${studies.studies.map((s) => `<li><a href="#/studies/${
            esc(s.id)}">${esc(s.name)}</a> · ${esc(axesText(s))} · <span
  class="state state-${esc(s.state)}">${esc(s.state)}</span> ${
            esc(countsText(s))}</li>`).join('')}</ul>`
        : '<p class="hint">None.</p>';
    $('#design-jobs').innerHTML = jobs.jobs.length
        ? `<ul>${jobs.jobs.map((j) => `<li><a href="#/jobs/${esc(j.id)}">${
            esc(j.name)}</a> · revision ${j.design.revision} · <span
  class="state state-${esc(j.state)}">${esc(j.state)}</span>${j.study
            ? ` · point ${j.study.point} of <a href="#/studies/${
                esc(j.study.id)}">${esc(j.study.id)}</a>` : ''}</li>`)
            .join('')}</ul>`
        : '<p class="hint">None.</p>';
    if (last > 1)
        await showDiff();
    else
        markReady(`design:${id}`);
}
