// series_plots.js: the paper's plots over shaft angle (uPlot), for one job
// or overlaid for several: chamber pressure, leakage per gap and total,
// friction forces, piston eccentricities and their shifting curves (x–y,
// paper Fig. 9), slipper and block film heights, outlet flow, swash plate
// moment, torque losses, power loss, smallest films.
//
// Every plot is one row of PLOTS: the API series it shows, with their
// labels, and the SI unit they share, which units.js turns into the
// plotted unit. Each plot is registered in inspect.js with the factor of
// every series, so a test can check that it holds the API's numbers.

import uPlot from './vendor/uPlot.esm.js';
import { register } from './inspect.js';
import { display, esc } from './units.js';

export const PLOTS = [
    { id: 'pressure', title: 'Chamber pressure (paper Fig. 6)', si: 'Pa',
      what: 'pressure', series: [
          ['p_chamber_Pa', 'chamber of piston 0'],
          ['p_hp_port_Pa', 'high-pressure port']] },
    { id: 'leakage', title: 'Leakage per gap and total (Fig. 13, 18, 19, 23)',
      si: 'm3/s', what: 'leakage', series: [
          ['Q_SK_m3_s', 'pistons Q_SK'], ['Q_SG_m3_s', 'slippers Q_SG'],
          ['Q_SB_m3_s', 'block Q_SB'], ['Q_Se_m3_s', 'total Q_Se'],
          ['Q_SK_piston_m3_s', 'one piston', false],
          ['Q_SG_slipper_m3_s', 'one slipper', false]] },
    { id: 'friction', title: 'Friction forces (Fig. 14)', si: 'N',
      what: 'force', series: [
          ['F_TKx_N', 'piston, around F_TKx'],
          ['F_TKy_N', 'piston, axial F_TKy'],
          ['F_TG_N', 'slipper F_TG']] },
    { id: 'eccentricity', title: 'Piston eccentricities (Fig. 9)', si: 'm',
      what: 'eccentricity', series: [
          ['e1_m', 'e1, chamber end x'], ['e2_m', 'e2, chamber end y'],
          ['e3_m', 'e3, case end x'], ['e4_m', 'e4, case end y']] },
    { id: 'shifting', title: 'Piston shifting curves (Fig. 9)', si: 'm',
      what: 'eccentricity', xy: [
          ['e1_m', 'e2_m', 'chamber end (e1, e2)'],
          ['e3_m', 'e4_m', 'case end (e3, e4)']] },
    { id: 'slipper', title: 'Slipper film heights (Fig. 15)', si: 'm',
      what: 'film height', series: [
          ['h_slipper1_m', 'point 1'], ['h_slipper2_m', 'point 2'],
          ['h_slipper3_m', 'point 3']] },
    { id: 'block', title: 'Cylinder block film heights (Fig. 22)', si: 'm',
      what: 'film height', series: [
          ['h_block1_m', 'point 1'], ['h_block2_m', 'point 2'],
          ['h_block3_m', 'point 3']] },
    { id: 'outlet', title: 'Outlet flow (Fig. 24)', si: 'm3/s', what: 'flow',
      series: [['Q_outlet_m3_s', 'outlet']] },
    { id: 'moment', title: 'Swash plate moment (Fig. 26)', si: 'N m',
      what: 'moment', series: [['M_Sx_Nm', 'M_Sx']] },
    { id: 'torque', title: 'Torque loss per gap', si: 'N m',
      what: 'torque', series: [
          ['M_SK_Nm', 'pistons M_SK'], ['M_SG_Nm', 'slippers M_SG'],
          ['M_SB_Nm', 'block M_SB']] },
    { id: 'power', title: 'Power loss', si: 'W', what: 'power',
      series: [['P_loss_W', 'all gaps']] },
    { id: 'hmin', title: 'Smallest film of each gap', si: 'm',
      what: 'film height', series: [
          ['h_min_piston_m', 'piston'], ['h_min_slipper_m', 'slipper'],
          ['h_min_block_m', 'block']] },
];

// Okabe–Ito: told apart by colour-blind readers too.
export const COLOURS = ['#0072B2', '#D55E00', '#009E73', '#CC79A7', '#E69F00',
                 '#56B4E9', '#000000', '#F0E442'];
const DASHES = [[], [6, 3], [2, 2], [8, 3, 2, 3], [1, 3], [10, 5]];

export function seriesNames() {
    const n = new Set(['angle_deg']);
    for (const p of PLOTS) {
        (p.series || []).forEach(([s]) => n.add(s));
        (p.xy || []).forEach(([x, y]) => { n.add(x); n.add(y); });
    }
    return Array.from(n);
}

function sizeOf(el, square) {
    const w = Math.max(260, Math.floor(el.clientWidth || 600));
    return { width: w, height: square ? Math.min(w, 420) : Math.min(300,
        Math.max(200, Math.round(w * 0.45))) };
}

// A path through the points in their order (uPlot's own line builders
// assume x grows; a shifting curve goes round).
function xyPath(u, si, i0, i1) {
    const [xs, ys] = u.data[si];
    const s = u.series[si];
    const p = new Path2D();
    for (let i = 0; i < xs.length; i++) {
        const x = u.valToPos(xs[i], s.facets[0].scale, true);
        const y = u.valToPos(ys[i], s.facets[1].scale, true);
        if (i === 0)
            p.moveTo(x, y);
        else
            p.lineTo(x, y);
    }
    void i0;
    void i1;
    return { stroke: p, fill: null, clip: null };
}

function figure(parent, spec) {
    const fig = document.createElement('figure');
    fig.className = 'plot';
    fig.id = `plot-${spec.id}`;
    fig.innerHTML = `<figcaption>${esc(spec.title)}</figcaption>
<div class="plot-body" role="img" aria-label="${esc(spec.title)}"></div>`;
    parent.appendChild(fig);
    return fig.querySelector('.plot-body');
}

function byName(list) {
    const m = new Map();
    for (const s of list)
        m.set(s.name, s.values);
    return m;
}

// The plots to draw: PLOTS, with the leakage of each gap on its own axis
// if split (a comparison: the block's leakage is a hundredth of the
// slippers', and would be a flat line beside it).
function specsOf(split) {
    if (!split)
        return PLOTS;
    return PLOTS.flatMap((p) => (p.id !== 'leakage' ? [p]
        : p.series.filter(([, , show]) => show !== false).map(([n, l]) => ({
            ...p, id: `leakage-${n}`, title: `Leakage, ${l}`,
            series: [[n, l]] }))));
}

// runs: [{job, series: [{name, values}], clearance_m, tag}] (one for a
// job view, several to compare; tag, "A", "B"…, names a run in the
// legends, so that they stay short). Draws every plot that has data into
// parent (opts.splitLeakage: one plot per gap's leakage); returns a
// cleanup.
export function drawSeriesPlots(parent, runs, opts = {}) {
    runs.forEach((r, k) => { r.tag = r.tag || String.fromCharCode(65 + k); });
    const plots = [];
    const many = runs.length > 1;
    const maps = runs.map((r) => byName(r.series));
    for (const spec of specsOf(opts.splitLeakage)) {
        const d = display(spec.si);
        const ylabel = `${spec.what} (${d.unit})`;
        if (spec.xy) {
            const have = spec.xy.filter(([x, y]) =>
                maps.some((m) => m.has(x) && m.has(y)));
            if (!have.length)
                continue;
            const body = figure(parent, spec);
            const data = [null];
            const series = [{}];
            const sources = [null];
            let lim = 0;
            runs.forEach((run, j) => {
                have.forEach(([x, y, label], k) => {
                    const m = maps[j];
                    if (!m.has(x) || !m.has(y))
                        return;
                    const xs = Array.from(m.get(x), (v) => v * d.factor);
                    const ys = Array.from(m.get(y), (v) => v * d.factor);
                    xs.forEach((v, i) => {
                        lim = Math.max(lim, Math.abs(v), Math.abs(ys[i]));
                    });
                    data.push([xs, ys]);
                    series.push({
                        label: many ? `${run.tag}: ${label}` : label,
                        stroke: COLOURS[(many ? j : k) % COLOURS.length],
                        dash: DASHES[(many ? k : 0) % DASHES.length],
                        width: 1.5, paths: xyPath,
                        facets: [{ scale: 'x', auto: false },
                                 { scale: 'y', auto: false }],
                    });
                    sources.push({ job: run.job.id, x: { name: x, factor:
                        d.factor }, y: { name: y, factor: d.factor } });
                });
                if (run.clearance_m) {
                    // the bore: the piston's axis cannot leave this circle
                    const c = run.clearance_m * d.factor;
                    lim = Math.max(lim, c);
                    const t = Array.from({ length: 73 }, (_, i) =>
                        i * Math.PI / 36);
                    data.push([t.map((a) => c * Math.cos(a)),
                               t.map((a) => c * Math.sin(a))]);
                    series.push({
                        label: many ? `${run.tag}: clearance`
                            : 'clearance', stroke: '#888', width: 1,
                        dash: [3, 3], paths: xyPath,
                        facets: [{ scale: 'x', auto: false },
                                 { scale: 'y', auto: false }],
                    });
                    sources.push({ job: run.job.id, clearance: c });
                }
            });
            lim = lim > 0 ? lim * 1.05 : 1;
            const u = new uPlot({
                mode: 2, ...sizeOf(body, true),
                scales: { x: { time: false, range: [-lim, lim] },
                          y: { range: [-lim, lim] } },
                axes: [{ label: `x (${d.unit})`, scale: 'x' },
                       { label: `y (${d.unit})`, scale: 'y' }],
                legend: { live: false },
                cursor: { drag: { x: false, y: false }, points: {
                    show: false } },
                series,
            }, data, body);
            register(spec.id, { kind: 'uplot', mode: 2, u, sources });
            plots.push({ u, body, square: true });
            continue;
        }
        const have = spec.series.filter(([n]) => maps.some((m) => m.has(n)));
        if (!have.length)
            continue;
        const body = figure(parent, spec);
        // one x for all runs: uPlot.join puts the runs' angles together and
        // leaves null where a run has no value (another step_deg)
        const tables = runs.map((run, j) => {
            const m = maps[j];
            const ang = m.get('angle_deg') || [];
            const cols = have.filter(([n]) => m.has(n));
            return { cols, table: [Array.from(ang)].concat(cols.map(([n]) =>
                Array.from(m.get(n), (v) => v * d.factor))) };
        });
        const data = tables.length > 1 ? uPlot.join(tables.map((t) =>
            t.table)) : tables[0].table;
        const series = [{ label: 'shaft angle (°)' }];
        const sources = [{ name: 'angle_deg', factor: 1 }];
        tables.forEach((t, j) => t.cols.forEach(([n, label, show], k) => {
            series.push({
                label: many ? `${runs[j].tag}: ${label}` : label,
                stroke: COLOURS[(many ? j : k) % COLOURS.length],
                dash: DASHES[(many ? k : 0) % DASHES.length],
                width: 1.5, spanGaps: true, show: show !== false,
                value: (u, v) => (v == null ? '–' : v.toPrecision(4)),
            });
            sources.push({ job: runs[j].job.id, name: n, factor: d.factor });
        }));
        const u = new uPlot({
            ...sizeOf(body, false),
            scales: { x: { time: false, range: [0, 360] } },
            axes: [{ label: 'shaft angle φ (°)', values: (u, v) => v },
                   { label: ylabel, size: 70 }],
            series,
        }, data, body);
        register(spec.id, { kind: 'uplot', u, sources });
        plots.push({ u, body, square: false });
    }
    // plots follow the width of the page (a phone turned, a window resized)
    const ro = new ResizeObserver(() => plots.forEach((p) => {
        const size = sizeOf(p.body, p.square);
        if (size.width !== p.u.width)
            p.u.setSize(size);
    }));
    plots.forEach((p) => ro.observe(p.body));
    return () => {
        ro.disconnect();
        plots.forEach((p) => p.u.destroy());
    };
}
