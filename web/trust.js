// trust.js: what a job's result says about how far to trust it, as
// warnings for its page: a gap's mass or energy balance that misses by
// more than 1 %, a film that sits on its contact floor (the case's
// numerics.min_film_m, where the contact model holds the parts apart), a
// cycle that its solver reported as not settled.
//
// The cycle summary's "settling" object ({"protocol", "settled", "drift",
// "squeeze", ...}) is recent: a summary without it gives no warning on
// settling rather than a wrong one.

import { fmt } from './units.js';

export const BALANCE_TOLERANCE = 0.01;
// a film within this fraction above the floor counts as on it
const FLOOR_MARGIN = 0.01;

function num(v) {
    return typeof v === 'number' && Number.isFinite(v);
}

// |imbalance| relative to the larger of the flows (powers) that balance.
function miss(imbalance, ...terms) {
    const scale = Math.max(...terms.filter(num).map(Math.abs), 0);
    return num(imbalance) && scale > 0 ? Math.abs(imbalance) / scale : 0;
}

function floorOf(job) {
    const f = job.case?.numerics?.min_film_m;
    return num(f) ? f : 1e-7;
}

// The warnings of job (with its case) whose summary (and, for a cycle,
// series by name) are given: [{kind, text}].
export function trustWarnings(job, summary, series) {
    const out = [];
    if (!summary)
        return out;
    const gap = summary.interface || 'gap';
    const mb = summary.mass_balance;
    if (mb) {
        const m = miss(mb.imbalance_m3_s, mb.in_m3_s, mb.out_m3_s);
        if (m > BALANCE_TOLERANCE)
            out.push({ kind: 'mass', text: `The ${gap} gap's mass balance `
                + `misses by ${fmt(100 * m, 3)} % of its flow (more than `
                + `${100 * BALANCE_TOLERANCE} %): a finer grid, or the `
                + 'mass-conserving cavitation model (jfo), may change the '
                + 'leakage.' });
    }
    const eb = summary.energy_balance;
    if (eb) {
        const m = miss(eb.imbalance_W, eb.dissipated_W, eb.convected_W,
                       eb.walls_W);
        if (m > BALANCE_TOLERANCE)
            out.push({ kind: 'energy', text: `The ${gap} gap's energy `
                + `balance misses by ${fmt(100 * m, 3)} % of its heat (more `
                + `than ${100 * BALANCE_TOLERANCE} %): its temperatures `
                + 'and viscosities are uncertain.' });
    }
    const floor = floorOf(job);
    const r = summary.result || {};
    if (num(r.h_min_m) && r.h_min_m <= floor * (1 + FLOOR_MARGIN))
        out.push({ kind: 'floor', text: `The ${gap} gap's film sits on its `
            + `contact floor (smallest film ${fmt(r.h_min_m * 1e6)} µm, `
            + `floor ${fmt(floor * 1e6)} µm): the parts touch, and the `
            + 'result depends on the contact model.' });
    for (const part of ['piston', 'slipper', 'block']) {
        const s = series?.get(`h_min_${part}_m`);
        if (!s || !s.length)
            continue;
        const lo = Math.min(...s);
        if (lo <= floor * (1 + FLOOR_MARGIN))
            out.push({ kind: 'floor', text: `The ${part} film reaches its `
                + `contact floor (${fmt(lo * 1e6)} µm, floor ${
                    fmt(floor * 1e6)} µm) in the last revolution.` });
    }
    const st = r.settling;
    if (summary.analysis === 'cycle' && st && st.settled === false) {
        const why = ['drift', 'squeeze'].filter((k) => st[k] !== undefined)
            .map((k) => `${k} ${fmt(Array.isArray(st[k])
                ? Math.max(...st[k].map(Math.abs)) : st[k], 3)}`).join(', ');
        out.push({ kind: 'settling', text: 'The solver reports this cycle '
            + `as not settled${st.protocol ? ` (protocol ${st.protocol})`
                : ''}${why ? `: ${why}` : ''}: its means may still move with `
            + 'more revolutions.' });
    }
    return out;
}
