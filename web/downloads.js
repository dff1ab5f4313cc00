// downloads.js: a job's result as JSON and its series as CSV, saved by the
// browser.
//
// Both are fetched (with the token) and handed over as a Blob, rather than
// linked: a plain link cannot carry the Authorization header that a daemon
// with auth on wants.

import { getJson, jobPath, request } from './api.js';

// Hands text to the browser as a download named name.
export function save(name, type, text) {
    const url = URL.createObjectURL(new Blob([text], { type }));
    const a = document.createElement('a');
    a.href = url;
    a.download = name;
    document.body.appendChild(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 10000);
}

// The CSV of a series answer: one row per shaft angle step, one column per
// series, named as the API names them (the unit is in the name), values
// as the API gave them (SI, float32 precision).
export function seriesCsv(series) {
    const cols = series.filter((s) => s.values && s.values.length);
    if (!cols.length)
        return '';
    const n = Math.max(...cols.map((s) => s.values.length));
    const lines = [cols.map((s) => s.name).join(',')];
    for (let k = 0; k < n; k++)
        lines.push(cols.map((s) => (s.values[k] == null ? ''
            : String(s.values[k]))).join(','));
    return lines.join('\n') + '\n';
}

export async function downloadResult(id) {
    const resp = await request('GET', jobPath(id, '/result'));
    save(`${id}-result.json`, 'application/json', await resp.text());
}

export async function downloadSeries(id) {
    const s = await getJson(jobPath(id, '/series'));
    save(`${id}-series.csv`, 'text/csv', seriesCsv(s.series));
}
