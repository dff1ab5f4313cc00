// partial_view.js: what a failed cycle computed up to its failure (GET
// /v1/jobs/{id}/partial): the revolutions it ran and its reason, and its
// series over every step of every revolution (x: revolutions run, from
// 0), so that an engineer sees where the motion went before it failed:
// the smallest film of each gap, the piston's eccentricities, the
// leakage of one piston and one slipper. Each plot is registered in inspect.js.

import { getJson, jobPath } from './api.js';
import { register } from './inspect.js';
import { COLOURS } from './series_plots.js';
import uPlot from './vendor/uPlot.esm.js';
import { display, esc } from './units.js';

const PLOTS = [
    { id: 'partial-films', title: 'Smallest film of each gap', si: 'm',
      series: [['h_min_piston_m', 'piston'], ['h_min_slipper_m', 'slipper'],
               ['h_min_block_m', 'block']] },
    { id: 'partial-eccentricity', title: 'Piston eccentricities', si: 'm',
      series: [['e1_m', 'e1'], ['e2_m', 'e2'], ['e3_m', 'e3'],
               ['e4_m', 'e4']] },
    // one piston's and one slipper's: the totals over all parts are made
    // from a whole revolution's history, so they are not there step by
    // step
    { id: 'partial-leakage', title: 'Leakage of one piston, one slipper',
      si: 'm3/s', series: [['Q_SK_piston_m3_s', 'one piston'],
                           ['Q_SG_slipper_m3_s', 'one slipper']] },
];

// Draws job id's partial result into el; resolves to a cleanup, or null
// when the job kept none (404).
export async function drawPartial(el, id, signal) {
    let p;
    try {
        p = await getJson(jobPath(id, '/partial'), { signal });
    } catch (e) {
        if (e.status === 404)
            return null;
        throw e;
    }
    const byName = new Map(p.series.map((s) => [s.name, s.values]));
    const x = byName.get('revolutions') || [];
    el.innerHTML = `<p class="hint" id="partial-meta">It ran ${
        p.summary.revolutions_run} revolution${
        p.summary.revolutions_run === 1 ? '' : 's'} (${p.summary.steps}
  steps) before it failed: ${esc(p.summary.error?.message || '')}</p>
<div class="plots" id="partial-plots"></div>`;
    const box = el.querySelector('#partial-plots');
    const plots = [];
    for (const spec of PLOTS) {
        const have = spec.series.filter(([n]) => byName.has(n));
        if (!have.length || !x.length)
            continue;
        const d = display(spec.si);
        const fig = document.createElement('figure');
        fig.className = 'plot';
        fig.id = `plot-${spec.id}`;
        fig.innerHTML = `<figcaption>${esc(spec.title)}</figcaption>
<div class="plot-body" role="img" aria-label="${esc(spec.title)}"></div>`;
        box.appendChild(fig);
        const body = fig.querySelector('.plot-body');
        const data = [Array.from(x)].concat(have.map(([n]) =>
            Array.from(byName.get(n), (v) => (v == null ? null
                : v * d.factor))));
        const u = new uPlot({
            width: Math.max(260, Math.floor(body.clientWidth || 560)),
            height: 240, scales: { x: { time: false } },
            axes: [{ label: 'revolutions run' }, { label: d.unit, size: 70 }],
            series: [{ label: 'revolutions' }].concat(have.map(([, l], k) =>
                ({ label: l, stroke: COLOURS[k % COLOURS.length],
                   width: 1.2 }))),
        }, data, body);
        register(spec.id, { kind: 'uplot', u, sources: [null].concat(
            have.map(([n]) => ({ job: id, name: n, factor: d.factor }))) });
        plots.push(u);
    }
    return () => plots.forEach((u) => u.destroy());
}
