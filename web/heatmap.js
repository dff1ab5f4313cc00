// heatmap.js: one field of one gap as a heat map, drawn on a uPlot chart
// (its axes, scales, cursor and canvas) with the colour maps of
// d3-scale-chromatic: the piston gap unwrapped (around the bore × along
// the bushing), the slipper and block gaps as rings, every cell painted
// as the annular sector it is.
//
// Why not Plotly: its cartesian bundle (1.5 MB) took 0.7 s to load and
// start on this machine before it drew anything, most of the 1 s a job
// page may take to open; uPlot is on the page already and a 128x64 field
// paints in a few milliseconds (docs/web.md).
//
// Grid conventions (docs/case-format.md): cell (j, i) is value j*ni + i;
// cell i spans angles [i, i+1]·360°/ni, counter-clockwise from x; cell j
// spans s_face_m[j]..s_face_m[j+1] across (z along the bushing for the
// piston, the radius for slipper and block).

import uPlot from './vendor/uPlot.esm.js';
import { fmt } from './units.js';

const LUT_SIZE = 256;
const BAR_WIDTH = 64;

// 256 colours of interpolator f (t in [0, 1] to a CSS colour).
function lut(f) {
    return Array.from({ length: LUT_SIZE }, (_, k) => f(k / (LUT_SIZE - 1)));
}

function range(z) {
    let lo = Infinity, hi = -Infinity;
    for (const v of z)
        if (Number.isFinite(v)) {
            if (v < lo)
                lo = v;
            if (v > hi)
                hi = v;
        }
    if (lo > hi)
        return [0, 1];
    return [lo, hi];
}

// The colour index of every cell, -1 where the value is not finite.
function colourIndex(z, lo, hi) {
    const idx = new Int16Array(z.length);
    const span = hi - lo;
    for (let k = 0; k < z.length; k++) {
        const v = z[k];
        idx[k] = !Number.isFinite(v) ? -1 : span > 0
            ? Math.round((v - lo) / span * (LUT_SIZE - 1)) : LUT_SIZE >> 1;
    }
    return idx;
}

// Cells batched by colour: one fill per colour, not one per cell.
function paint(u, h) {
    const { ni, nj } = h.grid;
    const s = h.grid.s_face_m;
    const paths = new Map();
    const pathOf = (c) => {
        let p = paths.get(c);
        if (!p)
            paths.set(c, p = new Path2D());
        return p;
    };
    const X = (v) => u.valToPos(v, 'x', true);
    const Y = (v) => u.valToPos(v, 'y', true);
    if (h.kind === 'unwrapped') {
        const xs = Array.from({ length: ni + 1 }, (_, i) => X(i * 360 / ni));
        const ys = s.map((v) => Y(v * 1e3));
        for (let j = 0; j < nj; j++)
            for (let i = 0; i < ni; i++) {
                const c = h.colour[j * ni + i];
                if (c >= 0)
                    pathOf(c).rect(xs[i], ys[j + 1], xs[i + 1] - xs[i] + 0.5,
                                   ys[j] - ys[j + 1] + 0.5);
            }
    } else {
        const cx = X(0), cy = Y(0);
        const px = X(1) - cx; // canvas pixels per mm
        const rs = s.map((v) => v * 1e3 * px);
        const th = Array.from({ length: ni + 1 }, (_, i) => -i * 2 * Math.PI / ni);
        for (let j = 0; j < nj; j++)
            for (let i = 0; i < ni; i++) {
                const c = h.colour[j * ni + i];
                if (c < 0)
                    continue;
                // canvas y points down: angles turn the other way
                const p = pathOf(c);
                p.moveTo(cx + rs[j + 1] * Math.cos(th[i]),
                         cy + rs[j + 1] * Math.sin(th[i]));
                p.arc(cx, cy, rs[j + 1], th[i], th[i + 1], true);
                p.arc(cx, cy, rs[j], th[i + 1], th[i], false);
                p.closePath();
            }
    }
    const ctx = u.ctx;
    ctx.save();
    ctx.beginPath();
    ctx.rect(u.bbox.left, u.bbox.top, u.bbox.width, u.bbox.height);
    ctx.clip();
    ctx.lineWidth = 0.6; // closes the hairline seams of antialiasing
    for (const [c, p] of paths) {
        ctx.fillStyle = h.colours[c];
        ctx.strokeStyle = h.colours[c];
        ctx.fill(p);
        ctx.stroke(p);
    }
    ctx.restore();
}

// The cell under data coordinates (x, y), or -1.
function cellAt(h, x, y) {
    const { ni, s_face_m: s } = h.grid;
    let ang, across;
    if (h.kind === 'unwrapped') {
        ang = x;
        across = y / 1e3;
    } else {
        across = Math.hypot(x, y) / 1e3;
        ang = Math.atan2(y, x) * 180 / Math.PI;
        if (ang < 0)
            ang += 360;
    }
    if (!(ang >= 0 && ang < 360) || across < s[0] || across > s[s.length - 1])
        return -1;
    let j = 0;
    while (j < s.length - 2 && s[j + 1] <= across)
        j++;
    return j * ni + Math.min(ni - 1, Math.floor(ang / 360 * ni));
}

function drawBar(canvas, colours, lo, hi, labels) {
    const ctx = canvas.getContext('2d');
    const h = canvas.height;
    for (let y = 0; y < h; y++) {
        ctx.fillStyle = colours[Math.round((1 - y / (h - 1)) * (LUT_SIZE - 1))];
        ctx.fillRect(0, y, canvas.width, 1);
    }
    labels.hi.textContent = fmt(hi);
    labels.mid.textContent = fmt((lo + hi) / 2);
    labels.lo.textContent = fmt(lo);
}

// Draws the heat map into el (emptied). opts: kind ('unwrapped' or
// 'polar'), grid (the API's grid of the gap), values (the field, SI),
// factor (SI to the shown unit), unit, axis labels, interpolator. Returns
// {z, update(values), destroy()}; z are the painted values.
export function heatmap(el, opts) {
    const polar = opts.kind === 'polar';
    el.innerHTML = `<div class="hm-row"><div class="hm-plot"></div>
<div class="colorbar" aria-hidden="true"><span class="cb-unit"></span>
<div class="cb-body"><canvas width="14" height="200"></canvas>
<div class="cb-ticks"><span class="cb-hi"></span><span class="cb-mid"></span>
<span class="cb-lo"></span></div></div></div></div>
<output class="hm-readout"></output>`;
    const plotEl = el.querySelector('.hm-plot');
    const readout = el.querySelector('.hm-readout');
    const bar = el.querySelector('.colorbar canvas');
    el.querySelector('.cb-unit').textContent = opts.unit;
    const labels = { hi: el.querySelector('.cb-hi'),
                     mid: el.querySelector('.cb-mid'),
                     lo: el.querySelector('.cb-lo') };
    const s = opts.grid.s_face_m;
    const R = s[s.length - 1] * 1e3;
    const h = { kind: opts.kind, grid: opts.grid, colours: lut(opts.interpolate),
                colour: null, z: null };
    const size = () => {
        const w = Math.max(220, Math.floor((el.clientWidth || 420) - BAR_WIDTH));
        return polar ? { width: Math.min(w, 420), height: Math.min(w, 420) }
            : { width: w, height: 260 };
    };
    const xr = polar ? [-R, R] : [0, 360];
    const yr = polar ? [-R, R] : [s[0] * 1e3, R];
    const u = new uPlot({
        ...size(),
        legend: { show: false },
        cursor: { points: { show: false }, drag: { x: false, y: false } },
        scales: { x: { time: false, range: xr }, y: { range: yr } },
        axes: [
            { label: opts.xlabel, values: polar ? undefined : (uu, v) => v,
              splits: polar ? undefined : () => [0, 60, 120, 180, 240, 300,
                                                 360] },
            { label: opts.ylabel, size: 56 },
        ],
        series: [{}, { stroke: 'transparent', points: { show: false } }],
        hooks: {
            draw: [(uu) => paint(uu, h)],
            setCursor: [(uu) => {
                const { left, top } = uu.cursor;
                if (left == null || left < 0) {
                    readout.textContent = '';
                    return;
                }
                const x = uu.posToVal(left, 'x'), y = uu.posToVal(top, 'y');
                const c = cellAt(h, x, y);
                readout.textContent = c < 0 ? '' : `${polar
                    ? `x ${fmt(x, 3)} mm, y ${fmt(y, 3)} mm`
                    : `φ ${fmt(x, 3)}°, z ${fmt(y, 3)} mm`}: ${fmt(h.z[c])} ${
                    opts.unit}`;
            }],
        },
    }, [xr, yr], plotEl);

    function update(values) {
        const z = new Float64Array(values.length);
        for (let k = 0; k < values.length; k++)
            z[k] = Number.isFinite(values[k]) ? values[k] * opts.factor : NaN;
        const [lo, hi] = range(z);
        h.z = z;
        h.lo = lo;
        h.hi = hi;
        h.colour = colourIndex(z, lo, hi);
        bar.height = Math.max(60, size().height - 70);
        bar.style.height = `${bar.height}px`;
        drawBar(bar, h.colours, lo, hi, labels);
        u.redraw(false, false);
        return { z, lo, hi };
    }
    const ro = new ResizeObserver(() => {
        const sz = size();
        if (sz.width !== u.width)
            u.setSize(sz);
    });
    ro.observe(el);
    update(opts.values);
    return {
        u, update,
        get z() { return h.z; },
        get range() { return [h.lo, h.hi]; },
        destroy() {
            ro.disconnect();
            u.destroy();
        },
    };
}
