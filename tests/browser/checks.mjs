// checks.mjs: what a plot on the page must hold, compared with what the
// API returned (data, not pixels). The page registers every plot in
// window.swashgap (web/inspect.js) with the API series behind each line
// and the factor to the plotted unit; these checks multiply the API's
// values by the same factor and want the same numbers.

import assert from 'node:assert/strict';

// Relative tolerance: both sides are the same float32 numbers printed by
// the API with 9 significant digits, times the same factor; only the
// order of the multiplication may differ.
const TOL = 1e-9;

export function close(a, b, what) {
    const scale = Math.max(Math.abs(a), Math.abs(b), 1e-300);
    assert.ok(Math.abs(a - b) <= TOL * scale,
              `${what}: plotted ${a}, API ${b}`);
}

function byName(seriesAnswer) {
    return new Map(seriesAnswer.series.map((s) => [s.name, s.values]));
}

// Checks uPlot plot snap (window.swashgap.plot(id)) against the series of
// the jobs it shows: seriesOf maps job id to its GET .../series answer.
export function checkSeriesPlot(id, snap, seriesOf) {
    assert.equal(snap.kind, 'uplot', `${id} is a uPlot`);
    let checked = 0;
    if (snap.mode === 2) {
        snap.sources.forEach((src, k) => {
            if (!src || src.clearance !== undefined)
                return;
            const m = byName(seriesOf.get(src.job));
            const [xs, ys] = snap.data[k];
            const ax = m.get(src.x.name), ay = m.get(src.y.name);
            assert.equal(xs.length, ax.length, `${id}: points of ${src.x.name}`);
            xs.forEach((v, i) => close(v, ax[i] * src.x.factor,
                                       `${id} ${src.x.name}[${i}]`));
            ys.forEach((v, i) => close(v, ay[i] * src.y.factor,
                                       `${id} ${src.y.name}[${i}]`));
            checked++;
        });
        return checked;
    }
    const x = snap.data[0];
    snap.sources.forEach((src, k) => {
        if (k === 0)
            return;
        const m = byName(seriesOf.get(src.job));
        const ang = m.get('angle_deg'), vals = m.get(src.name);
        assert.ok(vals, `${id}: the API has ${src.name}`);
        // the plotted points of this line, by angle (a compare plot joins
        // the angles of several jobs and leaves null where a job has none)
        const plotted = new Map();
        x.forEach((a, i) => {
            if (snap.data[k][i] !== null && snap.data[k][i] !== undefined)
                plotted.set(a, snap.data[k][i]);
        });
        assert.equal(plotted.size, ang.length, `${id}: points of ${src.name}`);
        ang.forEach((a, i) => {
            assert.ok(plotted.has(a), `${id}: ${src.name} at ${a} deg`);
            close(plotted.get(a), vals[i] * src.factor, `${id} ${src.name}[${i}]`);
        });
        checked++;
    });
    return checked;
}

// Checks heat map snap against the field the API returns as JSON for the
// same gap, quantity and angle, and the grid of the result. The page
// reads the float32 values themselves (octet-stream); the JSON prints
// them with 9 digits, which round back to the same float32.
export function checkHeatmap(snap, field, grid) {
    assert.equal(snap.kind, 'heatmap');
    assert.deepEqual(snap.shape, field.shape, 'shape');
    assert.equal(snap.angle_deg, field.angle_deg, 'angle');
    assert.deepEqual(snap.grid, grid, 'grid');
    assert.equal(snap.layout, grid.kind);
    assert.equal(snap.z.length, field.values.length, 'cells');
    field.values.forEach((v, k) => {
        if (v === null)
            assert.equal(snap.z[k], null, `cell ${k}`);
        else
            close(snap.z[k], Math.fround(v) * snap.factor,
                  `${field.gap} ${field.quantity} cell ${k}`);
    });
}

// Every axis of a plot says its unit: "pressure (bar)".
export function checkLabels(id, snap) {
    for (const label of snap.axes)
        assert.match(label, /\(.+\)/, `${id}: axis "${label}" has a unit`);
}
