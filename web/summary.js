// summary.js: the numbers of a result (GET /v1/jobs/{id}/result's
// summary) as tables an engineer reads: losses per gap, power and
// efficiency, the swash plate moment, convergence and cost; and the same
// rows side by side for several jobs, with their differences.
//
// A row names its number by its path in the summary ("result/Q_SK_m3_s")
// and the SI unit it comes in; units.js turns that into the unit shown.

import { display, esc, fmt, unitOfKey } from './units.js';

const GAPS = [['piston', 'Pistons'], ['slipper', 'Slippers'],
              ['block', 'Cylinder block']];

// Every row of a cycle's summary, in reading order.
export const CYCLE_ROWS = [
    { g: 'Leakage (all parts, mean)', path: 'result/Q_SK_m3_s',
      label: 'pistons Q_SK', si: 'm3/s' },
    { g: 'Leakage (all parts, mean)', path: 'result/Q_SG_m3_s',
      label: 'slippers Q_SG', si: 'm3/s' },
    { g: 'Leakage (all parts, mean)', path: 'result/Q_SB_m3_s',
      label: 'block Q_SB', si: 'm3/s' },
    { g: 'Leakage (all parts, mean)', path: 'result/Q_Se_m3_s',
      label: 'total Q_Se', si: 'm3/s' },
    { g: 'Torque loss (mean)', path: 'result/M_SK_Nm', label: 'pistons M_SK',
      si: 'N m' },
    { g: 'Torque loss (mean)', path: 'result/M_SG_Nm', label: 'slippers M_SG',
      si: 'N m' },
    { g: 'Torque loss (mean)', path: 'result/M_SB_Nm', label: 'block M_SB',
      si: 'N m' },
    { g: 'Torque loss (mean)', path: 'result/M_S_Nm', label: 'total M_S*',
      si: 'N m' },
    { g: 'Power', path: 'result/P_S_W', label: 'power loss P_S* (eq. 34)',
      si: 'W' },
    { g: 'Power', path: 'result/P_dissipated_W',
      label: 'dissipated in the gaps', si: 'W' },
    { g: 'Power', path: 'result/P_leak_W', label: 'pressure work of leakage',
      si: 'W' },
    { g: 'Flow', path: 'result/Q_ideal_m3_s', label: 'ideal flow',
      si: 'm3/s' },
    { g: 'Flow', path: 'result/Q_out_m3_s', label: 'outlet flow',
      si: 'm3/s' },
    { g: 'Flow', path: 'result/ripple', label: 'flow ripple', si: '%' },
    { g: 'Efficiency', path: 'result/eta_v', label: 'volumetric η_v',
      si: '%' },
    { g: 'Efficiency', path: 'result/eta_hm',
      label: 'hydromechanical η_hm', si: '%' },
    { g: 'Efficiency', path: 'result/eta_t', label: 'total η_t', si: '%' },
    { g: 'Swash plate', path: 'result/M_Sx_mean_Nm',
      label: 'mean moment M_Sx (eq. 35)', si: 'N m' },
    { g: 'Convergence', path: 'result/revolutions', label: 'revolutions run',
      si: '1' },
    { g: 'Convergence', path: 'result/periodic_residual',
      label: 'periodicity residual', si: '1' },
    { g: 'Cost', path: 'cost/wall_total_s', label: 'wall time', si: 's' },
    { g: 'Cost', path: 'cost/steps', label: 'shaft angle steps', si: '1' },
    ...GAPS.map(([k, n]) => ({ g: 'Cost', path: `cost/gap_solves/${k}`,
                               label: `gap solves, ${n.toLowerCase()}`,
                               si: '1' })),
    ...GAPS.map(([k, n]) => ({ g: 'Cost', path: `cost/newton_iterations/${k}`,
                               label: `Newton iterations, ${n.toLowerCase()}`,
                               si: '1' })),
    ...GAPS.concat([['chamber', 'Chambers']]).map(([k, n]) => ({
        g: 'Cost', path: `cost/wall_time_s/${k}`,
        label: `wall time, ${n.toLowerCase()}`, si: 's' })),
    { g: 'Cost', path: 'cost/ode_steps', label: 'position integrator steps',
      si: '1' },
    { g: 'Cost', path: 'cost/chamber_steps', label: 'chamber (CVODE) steps',
      si: '1' },
];

const GAP_LABELS = {
    leakage_m3_s: 'leakage to the case', power_loss_W: 'power loss',
    friction_power_W: 'friction power', flow_power_W: 'flow power',
    squeeze_power_W: 'squeeze power', h_min_m: 'smallest film',
    h_max_m: 'largest film', p_max_Pa: 'largest pressure',
    T_max_C: 'hottest film', T_mean_C: 'mean film temperature',
    M_T_Nm: 'friction torque', contact_depth_m: 'contact depth',
};

// The rows of a gap analysis: its leakage and power first, then every
// other number of its result, mass balance and cost as the API names them.
export function gapRows(summary) {
    const first = ['leakage_m3_s', 'power_loss_W', 'friction_power_W',
                   'flow_power_W', 'squeeze_power_W', 'h_min_m', 'h_max_m',
                   'p_max_Pa', 'T_max_C', 'T_mean_C'];
    const res = summary.result || {};
    const keys = first.filter((k) => k in res).concat(Object.keys(res).filter(
        (k) => !first.includes(k) && typeof res[k] === 'number'
            && !k.endsWith('_l_min')));
    // one gap's powers are watts, not the kilowatts of a whole machine
    const watts = { unit: 'W', factor: 1 };
    const rows = keys.map((k) => ({
        g: first.includes(k) ? 'Losses and films' : 'Forces, moments, flows',
        path: `result/${k}`, label: GAP_LABELS[k] || '', key: k,
        si: unitOfKey(k), show: unitOfKey(k) === 'W' ? watts : undefined }));
    for (const part of ['mass_balance', 'energy_balance', 'cost'])
        for (const [k, v] of Object.entries(summary[part] || {}))
            if (typeof v === 'number')
                rows.push({ g: part === 'cost' ? 'Cost'
                    : part.replace('_', ' '), path: `${part}/${k}`,
                            key: k, label: '',
                            si: part === 'cost' && k !== 'wall_time_s' ? '1'
                                : unitOfKey(k) });
    return rows;
}

export function rowsOf(summary) {
    return summary.analysis === 'cycle' ? CYCLE_ROWS : gapRows(summary);
}

export function rawValue(summary, path) {
    return path.split('/').reduce((v, k) => (v == null ? v : v[k]), summary);
}

// The shown value and unit of a row.
export function shown(summary, row) {
    const v = rawValue(summary, row.path);
    if (typeof v !== 'number')
        return { v: null, unit: '' };
    if (row.si === '%')
        return { v: 100 * v, unit: '%' };
    if (row.si === 's')
        return { v, unit: 's' };
    const d = row.show || display(row.si);
    return { v: v * d.factor, unit: d.unit };
}

// A row's label, with the API's name of the number where it has one: an
// engineer reading the JSON later finds it by that name.
function label(row) {
    return `${esc(row.label)}${row.key ? ` <code class="key">${esc(row.key)}</code>`
        : ''}`;
}

function perGapTable(summary) {
    const r = summary.result;
    const q = display('m3/s');
    const rows = [['Pistons', 'Q_SK', 'M_SK'], ['Slippers', 'Q_SG', 'M_SG'],
                  ['Cylinder block', 'Q_SB', 'M_SB'], ['Total', 'Q_Se', 'M_S']];
    return `<table class="pergap" id="summary-pergap">
<caption>Losses per gap: means over the last revolution, all parts</caption>
<thead><tr><th scope="col">Gap</th><th scope="col">Leakage (l/min)</th>
<th scope="col">Torque loss (N m)</th></tr></thead><tbody>${
    rows.map(([n, Q, M]) => `<tr${n === 'Total' ? ' class="total"' : ''}>
<th scope="row">${n}</th><td data-key="${Q}_m3_s">${fmt(r[`${Q}_m3_s`] * q.factor)}</td>
<td data-key="${M}_Nm">${fmt(r[`${M}_Nm`])}</td></tr>`).join('')}</tbody></table>`;
}

function groupTables(summary, rows) {
    const groups = [];
    for (const row of rows) {
        let g = groups.find((x) => x.name === row.g);
        if (!g)
            groups.push(g = { name: row.g, rows: [] });
        g.rows.push(row);
    }
    return groups.map((g) => `<table class="kv">
<caption>${esc(g.name)}</caption><tbody>${g.rows.map((row) => {
        const s = shown(summary, row);
        return `<tr><th scope="row">${label(row)}</th><td data-path="${
            esc(row.path)}">${fmt(s.v)}</td><td class="unit">${
            esc(s.unit)}</td></tr>`;
    }).join('')}</tbody></table>`).join('');
}

// Draws one job's summary into el.
export function renderSummary(el, summary) {
    if (summary.analysis === 'cycle') {
        const rest = CYCLE_ROWS.filter((r) => !r.g.startsWith('Leakage')
            && !r.g.startsWith('Torque'));
        el.innerHTML = perGapTable(summary)
            + `<div class="kv-grid">${groupTables(summary, rest)}</div>`;
    } else {
        el.innerHTML = `<p class="hint">${esc(summary.interface)} gap, one
  steady solve at the prescribed state.</p><div class="kv-grid">${
            groupTables(summary, gapRows(summary))}</div>`;
    }
}

// Several summaries side by side: one column per job, then per job after
// the first its difference from the first, absolute and relative; a
// quantity shown in % (an efficiency, the ripple) differs in percentage
// points, with no relative figure, which would read as a percent of a
// percent.
export function renderCompareTable(el, jobs, summaries) {
    const rows = [];
    const seen = new Set();
    for (const s of summaries)
        for (const r of rowsOf(s))
            if (!seen.has(r.path)) {
                seen.add(r.path);
                rows.push(r);
            }
    const head = jobs.map((j, i) => `<th scope="col">${esc(j.name)}<div
  class="id">${esc(j.id)}</div></th>${i ? `<th scope="col">Δ vs first</th>`
        : ''}`).join('');
    const body = rows.map((row) => {
        const base = shown(summaries[0], row);
        const unit = base.unit || shown(summaries.find((s) =>
            shown(s, row).v !== null) || summaries[0], row).unit;
        const cells = summaries.map((s, i) => {
            const x = shown(s, row);
            let d = '';
            if (i) {
                if (x.v === null || base.v === null)
                    d = '<td>–</td>';
                else {
                    const diff = x.v - base.v;
                    const pp = row.si === '%';
                    const rel = pp ? ' pp' : base.v !== 0 ? ` (${
                        diff >= 0 ? '+' : ''}${
                        fmt(100 * diff / Math.abs(base.v), 3)} %)` : '';
                    d = `<td class="diff" data-path="${esc(row.path)}" data-job="${
                        i}" data-diff="${diff}">${diff >= 0 ? '+' : ''}${
                        fmt(diff)}${rel}</td>`;
                }
            }
            return `<td data-path="${esc(row.path)}" data-job="${i}">${
                fmt(x.v)}</td>${d}`;
        }).join('');
        return `<tr><th scope="row">${label(row)}</th><td class="unit">${
            esc(unit)}</td>${cells}</tr>`;
    }).join('');
    el.innerHTML = `<div class="table-wrap"><table class="compare"
  id="compare-table"><caption>Summaries side by side</caption><thead><tr>
  <th scope="col">Quantity</th><th scope="col">Unit</th>${head}</tr></thead>
  <tbody>${body}</tbody></table></div>`;
}
