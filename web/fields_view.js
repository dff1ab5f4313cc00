// fields_view.js: a job's fields (pressure, film height, temperature and,
// for elastic faces, their deflection) as heat maps (heatmap.js), with a
// shaft-angle slider over the angles the job kept and a choice of gap: the
// piston gap unwrapped, the slipper and the block gaps as rings.
//
// Fields are fetched as float32 (octet-stream: a quarter of the JSON and
// no parsing) and kept, so going back on the slider costs nothing; a
// slower answer never paints over a newer angle.

import { getField } from './api.js';
import { heatmap } from './heatmap.js';
import { register } from './inspect.js';
import { display, esc, fmt } from './units.js';

// the colour maps: perceptually even, and readable in grey
const QUANTITIES = [
    ['pressure', 'pressure', 'Pa', 'interpolateViridis'],
    ['film', 'film height', 'm', 'interpolateCividis'],
    ['temperature', 'temperature', 'degC', 'interpolateInferno'],
    // only with machine.deformation on: the faces' deflection w (m), the
    // film h = h_rigid + w; a figure without its field stays hidden
    ['deflection', 'face deflection', 'm', 'interpolatePlasma'],
];
const GAP_NAMES = { piston: 'piston / cylinder',
                    slipper: 'slipper / swash plate',
                    block: 'cylinder block / valve plate' };

function axisLabels(kind) {
    return kind === 'unwrapped'
        ? ['around the bore φ (°)', 'along the bushing z (mm)']
        : ['x (mm)', 'y (mm)'];
}

// Draws the fields of result (its fields list and grids) into parent.
// Resolves once the first angle is drawn; returns a cleanup.
export async function drawFields(parent, result, { signal } = {}) {
    const list = result.fields || [];
    const gaps = Array.from(new Set(list.map((f) => f.gap)));
    if (!gaps.length) {
        parent.innerHTML = '<p class="hint">This job kept no fields.</p>';
        return () => {};
    }
    parent.innerHTML = `
<div class="field-controls">
  <label>Gap <select id="field-gap">${gaps.map((g) =>
      `<option value="${g}">${esc(GAP_NAMES[g] || g)}</option>`).join('')}
  </select></label>
  <label class="angle" id="field-angle-box">Shaft angle
    <input type="range" id="field-angle" min="0" max="0" step="1" value="0">
    <output id="field-angle-value" for="field-angle"></output></label>
</div>
<p class="hint" id="field-hint"></p>
<div class="heatmaps" id="heatmaps">${QUANTITIES.map(([q]) =>
      `<figure class="heatmap" id="heatmap-${q}"><figcaption></figcaption>
  <div class="hm"></div></figure>`).join('')}</div>`;
    const cache = new Map(); // href -> Promise of the field
    const maps = new Map(); // quantity -> {map, gap}
    const gapSel = parent.querySelector('#field-gap');
    const slider = parent.querySelector('#field-angle');
    const out = parent.querySelector('#field-angle-value');
    let angles = [];
    let ticket = 0;

    function anglesOf(gap) {
        return Array.from(new Set(list.filter((f) => f.gap === gap)
            .map((f) => f.angle_deg))).sort((a, b) => a - b);
    }

    async function draw() {
        const gap = gapSel.value;
        const angle = angles[Number(slider.value)];
        const grid = result.summary.grid[gap];
        parent.querySelector('#field-hint').textContent = grid.kind
            === 'unwrapped' ? 'The film unwrapped: φ around the bore from '
            + 'the piston\'s x axis, z along the bushing from its chamber '
            + 'end (0) to the case.' : 'The film seen from above: the angle '
            + 'runs counter-clockwise from x, the radius across the lands.';
        out.textContent = `${fmt(angle)}°`;
        slider.setAttribute('aria-valuetext', `${fmt(angle)} degrees`);
        const mine = ++ticket;
        const fields = await Promise.all(QUANTITIES.map(async ([q]) => {
            const meta = list.find((f) => f.gap === gap && f.quantity === q
                                   && f.angle_deg === angle);
            if (!meta)
                return null;
            if (!cache.has(meta.href))
                cache.set(meta.href, getField(meta.href, { signal }));
            return { meta, f: await cache.get(meta.href) };
        }));
        if (mine !== ticket || signal?.aborted)
            return;
        QUANTITIES.forEach(([q, label, si, scheme], k) => {
            const fig = parent.querySelector(`#heatmap-${q}`);
            const hit = fields[k];
            fig.hidden = !hit;
            if (!hit)
                return;
            const d = display(si);
            const caption = `${label} (${d.unit})${angles.length > 1
                ? `, shaft angle ${fmt(angle)}°` : ''}`;
            fig.querySelector('figcaption').textContent = caption;
            fig.setAttribute('aria-label', `${caption}, ${GAP_NAMES[gap]} gap`);
            let m = maps.get(q);
            if (m && m.gap === gap) {
                m.map.update(hit.f.values);
            } else {
                m?.map.destroy();
                const [xlabel, ylabel] = axisLabels(grid.kind);
                m = { gap, map: heatmap(fig.querySelector('.hm'), {
                    kind: grid.kind, grid, values: hit.f.values,
                    factor: d.factor, unit: d.unit, xlabel, ylabel,
                    interpolate: window.d3[scheme],
                }) };
                maps.set(q, m);
            }
            register(`field-${q}`, {
                kind: 'heatmap', gap, quantity: q, angle_deg: angle,
                factor: d.factor, shape: hit.meta.shape, values: hit.f.values,
                layout: grid.kind, grid, map: m.map,
            });
        });
    }

    function pickGap() {
        angles = anglesOf(gapSel.value);
        slider.max = String(angles.length - 1);
        slider.value = '0';
        parent.querySelector('#field-angle-box').hidden = angles.length < 2;
        return draw();
    }
    gapSel.addEventListener('change', () => pickGap());
    slider.addEventListener('input', () => draw());
    await pickGap();
    return () => maps.forEach((m) => m.map.destroy());
}
