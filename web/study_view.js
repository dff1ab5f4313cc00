// study_view.js: one study (GET /v1/studies/{id}) with live progress, and
// its results (GET /v1/studies/{id}/results) drawn as they come:
//   - one axis (or a list of points): line plots of the figures against
//     the axis (uPlot): efficiencies, torque losses per gap, power,
//     leakages per gap, smallest films, and any figure chosen;
//   - two axes in a grid: a map of one figure (η_t by default) over the
//     two axes, as filled contours (d3-contour, on the page as window.d3)
//     with every point marked; hovering a point reads out its values, a
//     click opens its job;
//   - every point in a table, with a link to its job.
// The results are fetched again (at most every REFRESH_MS) whenever the
// study's event stream says a point changed, so a map fills in as its
// points finish. Each plot and the map are registered in inspect.js with
// the numbers they hold, for the browser tests.

import { getJson, request } from './api.js';
import { save } from './downloads.js';
import { markReady, register } from './inspect.js';
import { COLOURS } from './series_plots.js';
import { axesText, cancelStudy, countsText, followStudy, studyPath }
    from './studies_view.js';
import uPlot from './vendor/uPlot.esm.js';
import { display, esc, fmt, unitOfKey } from './units.js';

const REFRESH_MS = 1500;
const SVG = 'http://www.w3.org/2000/svg';
const LEVELS = 12;

// The figures a 1-D study plots, by group; those a result lacks are
// left out (a gap study has no efficiencies, a cycle no single film).
export const GROUPS = [
    { id: 'efficiency', title: 'Efficiencies', keys: [
        ['eta_v', 'volumetric η_v'], ['eta_hm', 'hydromechanical η_hm'],
        ['eta_t', 'total η_t']] },
    { id: 'torque', title: 'Torque loss per gap', keys: [
        ['M_SK_Nm', 'pistons M_SK'], ['M_SG_Nm', 'slippers M_SG'],
        ['M_SB_Nm', 'block M_SB'], ['M_S_Nm', 'total M_S*']] },
    { id: 'power', title: 'Power loss', keys: [
        ['P_S_W', 'all gaps P_S*'], ['power_loss_W', 'the gap'],
        ['friction_power_W', 'friction'], ['flow_power_W', 'flow']] },
    { id: 'leakage', title: 'Leakage per gap', keys: [
        ['Q_SK_m3_s', 'pistons Q_SK'], ['Q_SG_m3_s', 'slippers Q_SG'],
        ['Q_SB_m3_s', 'block Q_SB'], ['Q_Se_m3_s', 'total Q_Se'],
        ['leakage_m3_s', 'the gap']] },
    { id: 'films', title: 'Smallest films', keys: [
        ['h_min_m', 'smallest'], ['h_max_m', 'largest'],
        ['h_min_piston_m', 'piston'], ['h_min_slipper_m', 'slipper'],
        ['h_min_block_m', 'block']] },
];

// How figure key is shown: efficiencies and ripple in %, the rest in the
// unit units.js gives its SI unit.
export function figureUnit(key) {
    const last = key.split('/').pop();
    if (/^eta_/.test(last) || last === 'ripple')
        return { unit: '%', factor: 100 };
    const si = unitOfKey(last);
    return si === 'l/min' ? { unit: 'l/min', factor: 1 } : display(si);
}

function numeric(v) {
    return typeof v === 'number' && Number.isFinite(v);
}

// The figure names any point has, in first order.
function figureNames(points) {
    const names = [];
    const seen = new Set();
    for (const p of points)
        for (const k of Object.keys(p.figures || {}))
            if (!seen.has(k)) {
                seen.add(k);
                names.push(k);
            }
    return names;
}

// The axis value of point p shown on a plot: the number, or the point's
// index along the axis for values that are not numbers.
function axisX(axis, v) {
    if (numeric(v))
        return v;
    const i = axis.values.findIndex((x) => JSON.stringify(x)
        === JSON.stringify(v));
    return i;
}

function axisLabel(axis) {
    const last = axis.pointer.split('/').pop();
    const d = display(unitOfKey(last));
    return { name: last, unit: d.unit, factor: d.factor };
}

function figureEl(parent, id, title) {
    const fig = document.createElement('figure');
    fig.className = 'plot';
    fig.id = `plot-${id}`;
    fig.innerHTML = `<figcaption>${esc(title)}</figcaption>
<div class="plot-body" role="img" aria-label="${esc(title)}"></div>`;
    parent.appendChild(fig);
    return fig.querySelector('.plot-body');
}

// One uPlot of keys ([key, label]) of the points against axis 0.
function linePlot(parent, id, title, study, points, keys) {
    const axis = study.axes[0];
    const xl = axisLabel(axis);
    const rows = points.filter((p) => p.figures)
        .map((p) => ({ x: axisX(axis, p.values[0]) * xl.factor, p }))
        .sort((a, b) => a.x - b.x);
    const fu = figureUnit(keys[0][0]);
    const data = [rows.map((r) => r.x)];
    const series = [{}];
    const sources = [null];
    keys.forEach(([k, label], i) => {
        data.push(rows.map((r) => (numeric(r.p.figures[k])
            ? r.p.figures[k] * fu.factor : null)));
        series.push({ label, stroke: COLOURS[i % COLOURS.length], width: 1.5,
                      points: { show: true, size: 6 } });
        sources.push({ figure: k, factor: fu.factor,
                       jobs: rows.map((r) => r.p.job) });
    });
    const body = figureEl(parent, id, title);
    const width = Math.max(260, Math.floor(body.clientWidth || 560));
    const u = new uPlot({
        width, height: 260,
        scales: { x: { time: false } },
        axes: [{ label: `${xl.name}${xl.unit ? ` (${xl.unit})` : ''}` },
               { label: fu.unit }],
        series,
    }, data, body);
    register(`study-${id}`, { kind: 'uplot', u, sources });
    return u;
}

// The positions of n samples at values vals along a pixel range: a log
// scale for an axis that came from a geometric range.
function scaleOf(axis, lo, hi) {
    const vals = axis.values.map((v, i) => (numeric(v) ? v : i));
    const geo = axis.range?.scale === 'geometric' && vals.every((v) => v > 0);
    const f = geo ? Math.log : (v) => v;
    const a = f(Math.min(...vals)), b = f(Math.max(...vals));
    const span = b - a || 1;
    const at = (v) => lo + (f(v) - a) / span * (hi - lo);
    return { vals, at,
             // grid coordinate g of d3-contour (sample k at k + 0.5) to px
             grid: (g) => {
                 const t = Math.min(Math.max(g - 0.5, 0), vals.length - 1);
                 const k = Math.min(Math.floor(t), vals.length - 2);
                 const v = vals[k] + (t - k) * (vals[k + 1] - vals[k]);
                 return at(v);
             } };
}

// The map of figure over a 2-D grid study into el: filled contours of the
// points' values, the points on top. Returns what it holds.
function drawMap(el, study, points, figure, onPick) {
    const [ay, ax] = study.axes; // axis 0 varies slowest: rows
    const ny = ay.values.length, nx = ax.values.length;
    const fu = figureUnit(figure);
    const z = new Array(nx * ny).fill(NaN);
    const jobs = new Array(nx * ny).fill(null);
    for (const p of points) {
        const v = p.figures?.[figure];
        z[p.point] = numeric(v) ? v * fu.factor : NaN;
        jobs[p.point] = p.job;
    }
    const W = Math.max(320, Math.min(720, el.clientWidth || 640));
    const H = Math.round(W * 0.7);
    const m = { l: 70, r: 90, t: 10, b: 46 };
    const sx = scaleOf(ax, m.l, W - m.r);
    const sy = scaleOf(ay, H - m.b, m.t);
    const finite = z.filter(Number.isFinite);
    const lo = finite.length ? Math.min(...finite) : 0;
    const hi = finite.length ? Math.max(...finite) : 1;
    const colour = (v) => window.d3.interpolateViridis(
        hi > lo ? (v - lo) / (hi - lo) : 0.5);
    const svg = document.createElementNS(SVG, 'svg');
    svg.setAttribute('width', W);
    svg.setAttribute('height', H);
    svg.setAttribute('role', 'img');
    svg.setAttribute('aria-label', `map of ${figure}`);
    svg.classList.add('study-map');
    const add = (parent, tag, attrs) => {
        const e = document.createElementNS(SVG, tag);
        for (const [k, v] of Object.entries(attrs))
            e.setAttribute(k, v);
        parent.appendChild(e);
        return e;
    };
    let thresholds = [];
    if (finite.length && nx > 1 && ny > 1 && hi > lo) {
        thresholds = Array.from({ length: LEVELS }, (_, k) =>
            lo + (hi - lo) * k / LEVELS);
        // NaN (a point not finished, or failed) is below every level:
        // those cells stay uncoloured
        const contours = window.d3.contours().size([nx, ny])
            .thresholds(thresholds).smooth(true)(z);
        const g = add(svg, 'g', { class: 'contours' });
        for (const c of contours) {
            const d = c.coordinates.map((poly) => poly.map((ring) =>
                `M${ring.map(([gx, gy]) => `${sx.grid(gx).toFixed(1)},${
                    sy.grid(gy).toFixed(1)}`).join('L')}Z`).join(''))
                .join('');
            add(g, 'path', { d, fill: colour(c.value), 'data-level': c.value,
                             stroke: 'none' });
        }
    }
    // axes: a tick at every value of each axis
    const xl = axisLabel(ax), yl = axisLabel(ay);
    const axes = add(svg, 'g', { class: 'axes' });
    sx.vals.forEach((v) => {
        const x = sx.at(v);
        add(axes, 'line', { x1: x, x2: x, y1: H - m.b, y2: H - m.b + 5,
                            stroke: '#555' });
        add(axes, 'text', { x, y: H - m.b + 17, 'text-anchor': 'middle',
                            'font-size': 11 }).textContent = fmt(v * xl.factor, 3);
    });
    sy.vals.forEach((v) => {
        const y = sy.at(v);
        add(axes, 'line', { x1: m.l - 5, x2: m.l, y1: y, y2: y,
                            stroke: '#555' });
        add(axes, 'text', { x: m.l - 8, y: y + 4, 'text-anchor': 'end',
                            'font-size': 11 }).textContent = fmt(v * yl.factor, 3);
    });
    add(axes, 'text', { x: (m.l + W - m.r) / 2, y: H - 6,
                        'text-anchor': 'middle', 'font-size': 12 })
        .textContent = `${xl.name}${xl.unit ? ` (${xl.unit})` : ''}`;
    add(axes, 'text', { x: 14, y: (m.t + H - m.b) / 2, 'font-size': 12,
                        transform: `rotate(-90 14 ${(m.t + H - m.b) / 2})`,
                        'text-anchor': 'middle' })
        .textContent = `${yl.name}${yl.unit ? ` (${yl.unit})` : ''}`;
    // the colour bar
    const bar = add(svg, 'g', { class: 'colour-bar' });
    for (let k = 0; k < 32; k++) {
        const y0 = m.t + (H - m.t - m.b) * (1 - (k + 1) / 32);
        add(bar, 'rect', { x: W - m.r + 16, y: y0, width: 14,
                           height: (H - m.t - m.b) / 32 + 0.5,
                           fill: colour(lo + (hi - lo) * (k + 0.5) / 32) });
    }
    add(bar, 'text', { x: W - m.r + 34, y: m.t + 10, 'font-size': 11 })
        .textContent = fmt(hi, 4);
    add(bar, 'text', { x: W - m.r + 34, y: H - m.b, 'font-size': 11 })
        .textContent = fmt(lo, 4);
    add(bar, 'text', { x: W - m.r + 16, y: H - m.b + 17, 'font-size': 11 })
        .textContent = fu.unit;
    // the points
    const pts = add(svg, 'g', { class: 'points' });
    for (let iy = 0; iy < ny; iy++)
        for (let ix = 0; ix < nx; ix++) {
            const k = iy * nx + ix;
            const c = add(pts, 'circle', {
                cx: sx.at(sx.vals[ix]), cy: sy.at(sy.vals[iy]), r: 5,
                fill: Number.isFinite(z[k]) ? colour(z[k]) : '#fff',
                stroke: '#222', 'stroke-width': 1, tabindex: 0,
                'data-point': k, class: 'map-point',
            });
            const text = `${yl.name} ${fmt(sy.vals[iy] * yl.factor, 4)}, ${
                xl.name} ${fmt(sx.vals[ix] * xl.factor, 4)}: ${figure} ${
                Number.isFinite(z[k]) ? `${fmt(z[k], 4)} ${fu.unit}`
                    : 'no result'}`;
            add(c, 'title', {}).textContent = text;
            c.addEventListener('mouseenter', () => onPick(k, text, false));
            c.addEventListener('focus', () => onPick(k, text, false));
            c.addEventListener('click', () => onPick(k, text, true));
            c.addEventListener('keydown', (e) => {
                if (e.key === 'Enter')
                    onPick(k, text, true);
            });
        }
    el.replaceChildren(svg);
    return { kind: 'map', figure, unit: fu.unit, factor: fu.factor,
             x: { pointer: ax.pointer, values: ax.values },
             y: { pointer: ay.pointer, values: ay.values },
             z: z.map((v) => (Number.isFinite(v) ? v : null)), jobs,
             thresholds, range: [lo, hi] };
}

function pointsTable(study, res) {
    const names = figureNames(res.points);
    const show = ['eta_t', 'eta_v', 'eta_hm', 'P_S_W', 'Q_Se_m3_s',
                  'leakage_m3_s', 'power_loss_W', 'h_min_m']
        .filter((k) => names.includes(k)).slice(0, 4);
    const th = (t) => `<th scope="col">${esc(t)}</th>`;
    const al = study.axes.map(axisLabel);
    const head = [th('Point'),
                  ...al.map((l) => th(`${l.name}${l.unit ? ` (${l.unit})`
                      : ''}`)),
                  th('State'),
                  ...show.map((k) => th(`${k} (${figureUnit(k).unit})`)),
                  th('Job')].join('');
    const body = res.points.map((p) => `<tr data-point="${p.point}">
<td>${p.point}</td>${p.values.map((v, k) => `<td>${numeric(v)
        ? fmt(v * al[k].factor, 5) : esc(JSON.stringify(v))}</td>`).join('')}
<td><span class="state state-${esc(p.state)}">${esc(p.state)}</span>${
    p.error ? ` <span class="hint">${esc(p.error.message)}</span>` : ''}</td>
${show.map((k) => `<td>${p.figures && numeric(p.figures[k])
        ? fmt(p.figures[k] * figureUnit(k).factor) : '–'}</td>`).join('')}
<td><a href="#/jobs/${esc(p.job)}">${esc(p.job)}</a></td></tr>`).join('');
    return `<div class="table-wrap"><table class="jobs" id="study-points">
<caption>Every point, in point order</caption><thead><tr>${head}</tr></thead>
<tbody>${body}</tbody></table></div>`;
}

async function downloadCsv(id) {
    const resp = await request('GET', studyPath(id, '/results'), {
        headers: { Accept: 'text/csv' } });
    save(`${id}-results.csv`, 'text/csv', await resp.text());
}

export async function studyView(root, [id], ctx) {
    let study = await getJson(studyPath(id), { signal: ctx.signal });
    root.innerHTML = `
<div class="view-head"><h1 id="study-name"></h1>
  <span class="state" id="study-state"></span></div>
<p class="meta" id="study-meta"></p>
<div class="actions">
  <button type="button" id="study-cancel" hidden>Cancel the points not
    finished</button>
  <button type="button" id="study-csv">Download results (CSV)</button>
  <a href="#/studies" class="button secondary">All studies</a>
</div>
<section aria-labelledby="study-progress-label">
  <label id="study-progress-label" for="study-progress">Points done</label>
  <progress id="study-progress" max="1" value="0"></progress>
  <span id="study-stage" role="status"></span>
</section>
<section id="study-map-section" hidden>
  <h2>Map</h2>
  <label>Figure <select id="map-figure"></select></label>
  <div id="study-map"></div>
  <p id="map-readout" class="hint" role="status">Hover a point for its
    values; click it to open its job.</p>
</section>
<section id="study-lines-section" hidden>
  <h2>Over <span id="lines-axis"></span></h2>
  <label>Another figure <select id="line-figure"><option value="">
    choose…</option></select></label>
  <div class="plots" id="study-plots"></div>
</section>
<section><h2>Points</h2><div id="study-table"></div></section>`;
    const $ = (s) => root.querySelector(s);
    let plots = [];
    let res = null;
    let figure = '';
    let extra = '';
    const twoD = study.mode === 'grid' && study.axes.length === 2;

    function head(s) {
        $('#study-name').textContent = s.name;
        const st = $('#study-state');
        st.textContent = s.state;
        st.className = `state state-${s.state}`;
        $('#study-meta').innerHTML = `<code>${esc(s.id)}</code> · ${
            esc(axesText(s))} · ${s.mode} · owner ${esc(s.owner)}${
            s.design ? ` · design <a href="#/designs/${esc(s.design.id)}">${
                esc(s.design.id)}</a> revision ${s.design.revision}` : ''}`;
        $('#study-progress').value = s.progress.fraction;
        $('#study-stage').textContent = `${s.progress.done} of ${
            s.progress.total} points · ${countsText(s)}`;
        $('#study-cancel').hidden = !s.links.cancel
            || s.state === 'cancelling';
    }

    function pick(k, text, open) {
        $('#map-readout').textContent = text;
        const job = res?.points[k]?.job;
        if (open && job)
            location.hash = `#/jobs/${job}`;
    }

    function draw() {
        plots.forEach((u) => u.destroy());
        plots = [];
        const names = figureNames(res.points);
        if (twoD) {
            $('#study-map-section').hidden = false;
            const sel = $('#map-figure');
            if (!figure || !names.includes(figure))
                figure = ['eta_t', 'power_loss_W', 'P_S_W']
                    .find((k) => names.includes(k)) || names[0] || '';
            sel.innerHTML = names.map((k) => `<option${k === figure
                ? ' selected' : ''}>${esc(k)}</option>`).join('');
            if (figure) {
                const held = drawMap($('#study-map'), study, res.points,
                                     figure, pick);
                register('study-map', { kind: 'map', snapshot: () => held });
            }
        } else {
            $('#study-lines-section').hidden = false;
            $('#lines-axis').textContent = study.axes[0].pointer;
            const box = $('#study-plots');
            box.replaceChildren();
            for (const g of GROUPS) {
                const keys = g.keys.filter(([k]) => names.includes(k));
                if (keys.length)
                    plots.push(linePlot(box, g.id, g.title, study,
                                        res.points, keys));
            }
            const sel = $('#line-figure');
            sel.innerHTML = '<option value="">choose…</option>' + names.map(
                (k) => `<option${k === extra ? ' selected' : ''}>${
                    esc(k)}</option>`).join('');
            if (extra && names.includes(extra))
                plots.push(linePlot(box, 'extra', extra, study, res.points,
                                    [[extra, extra]]));
        }
        $('#study-table').innerHTML = pointsTable(study, res);
    }

    let shown = -1;
    let timer = null;
    async function refresh() {
        const version = study.version;
        if (version === shown)
            return;
        shown = version;
        res = await getJson(studyPath(id, '/results'), { signal: ctx.signal });
        draw();
        markReady(`${id}:${res.points.filter((p) => p.figures).length}`);
    }
    function later() {
        if (timer)
            return;
        timer = setTimeout(() => {
            timer = null;
            refresh().catch((e) => ctx.signal.aborted
                || ctx.banner(`results: ${e.message}`));
        }, REFRESH_MS);
    }
    $('#map-figure').addEventListener('change', (e) => {
        figure = e.target.value;
        draw();
    });
    $('#line-figure').addEventListener('change', (e) => {
        extra = e.target.value;
        draw();
    });
    $('#study-cancel').addEventListener('click', async (e) => {
        e.target.disabled = true;
        try {
            head(study = await cancelStudy(id));
        } catch (err) {
            ctx.banner(`cancel: ${err.message}`);
        }
        e.target.disabled = false;
    });
    $('#study-csv').addEventListener('click', () =>
        downloadCsv(id).catch((e) => ctx.banner(`download: ${e.message}`)));
    head(study);
    await refresh();
    if (study.links.cancel || study.state === 'cancelling')
        followStudy(id, (s, done) => {
            study = s;
            head(s);
            if (done) {
                clearTimeout(timer);
                timer = null;
                refresh().catch((e) => ctx.banner(`results: ${e.message}`));
            } else {
                later();
            }
        }, { signal: ctx.signal,
             onError: (e) => ctx.banner(`events: ${e.message}`) });
    return () => {
        clearTimeout(timer);
        plots.forEach((u) => u.destroy());
    };
}
