// inspect.js: what every plot on the page holds, by name, in
// window.swashgap, so that a test (or a curious engineer in the console)
// can compare it with what the API returned: data, not pixels.
//
// A uPlot entry keeps its uPlot object (u.data are the plotted arrays) and
// sources: for each plotted series after x, the job, the API series name
// and the factor from SI to the plotted unit. A heat map keeps the values
// it paints (z, in the shown unit, one per grid cell) and the field and
// grid it was drawn from. The registry is cleared when a view is left.

const plots = new Map();

export function register(id, entry) {
    plots.set(id, entry);
}

export function clear() {
    plots.clear();
}

// A plain, cloneable copy of plot id: {kind, data, sources, ...}.
function snapshot(id) {
    const p = plots.get(id);
    if (!p)
        return null;
    if (p.snapshot)
        return structuredClone(p.snapshot());
    if (p.kind === 'uplot') {
        // uPlot.join marks "no point at this x" as undefined: null here
        const plain = (a) => Array.from(a, (v) => (v === undefined ? null : v));
        const data = p.u.data.map((s) => (s === null ? null
            : Array.isArray(s[0]) || ArrayBuffer.isView(s[0])
                ? s.map(plain) : plain(s)));
        return { kind: p.kind, mode: p.mode || 1, data, sources: p.sources,
                 labels: p.u.series.map((s) => s.label),
                 axes: p.u.axes.map((a) => a.label || '') };
    }
    return {
        kind: p.kind, gap: p.gap, quantity: p.quantity, angle_deg: p.angle_deg,
        factor: p.factor, shape: p.shape, layout: p.layout, grid: p.grid,
        z: Array.from(p.map.z, (v) => (Number.isFinite(v) ? v : null)),
        source: Array.from(p.values, (v) => (Number.isFinite(v) ? v : null)),
        range: p.map.range,
        axes: p.map.u.axes.map((a) => a.label || ''),
    };
}

window.swashgap = {
    ids: () => Array.from(plots.keys()),
    plot: snapshot,
    ready: null, // the id of the job whose view has finished drawing
};

export function markReady(what) {
    window.swashgap.ready = what;
    document.body.dataset.ready = what;
}

export function clearReady() {
    window.swashgap.ready = null;
    delete document.body.dataset.ready;
}
