// modules.test.mjs: the page's pure parts, in node without a browser: the
// form's unit conversions (what is typed becomes exactly the SI number),
// JSON pointers, the event-stream parser (events split anywhere, comments,
// retry), the CSV of the downloads, number formatting, the trust signals
// of a summary (with and without the cycle's "settling") and the compare
// view's input differences.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { SECTIONS, fromInput, toInput, getAt, setAt, inputId, shownValue,
    schemaDefault }
    from '../../web/case_form.js';
import { parseChunk } from '../../web/events.js';
import { seriesCsv } from '../../web/downloads.js';
import { fmt, unitOfKey, display } from '../../web/units.js';
import { trustWarnings } from '../../web/trust.js';
import { caseDiff } from '../../web/case_diff.js';

const field = (p) => SECTIONS.flatMap((s) => s.fields).find((f) => f.p === p);

test('typed values become exactly the SI numbers, and back', () => {
    const clearance = field('/machine/piston/clearance_m');
    assert.equal(fromInput(clearance, '5'), 5e-6);
    assert.equal(fromInput(clearance, '10.5'), 10.5e-6);
    assert.equal(fromInput(clearance, '1e1'), 1e-5);
    assert.equal(toInput(clearance, 5e-6), '5');
    const p = field('/operating/p_high_Pa');
    assert.equal(fromInput(p, '220'), 220e5);
    assert.equal(toInput(p, 22000000), '220');
    const mu = field('/fluid/viscosity_Pa_s');
    assert.equal(fromInput(mu, '16.7'), 0.0167);
    assert.equal(toInput(mu, 0.0167), '16.7');
    // not a number: passed on as typed, for the API to name the field
    assert.equal(fromInput(p, 'twenty'), 'twenty');
    assert.equal(fromInput(p, ''), null);
    assert.equal(fromInput(field('/machine/pistons'), '9'), 9);
    // moduli in GPa: 550 is exactly 5.5e11 Pa; the default, from the API
    // document (every optional field has one there), shown as 110
    const doc = JSON.parse(readFileSync(
        new URL('../../api/openapi.json', import.meta.url), 'utf8'));
    const defaults = new Map();
    const optional = SECTIONS.flatMap((s) => s.fields)
        .filter((x) => x.optional);
    for (const f of optional) {
        defaults.set(f.p, schemaDefault(doc, f.p));
        assert.notEqual(defaults.get(f.p), undefined, f.p);
    }
    const e = field('/machine/deformation/slipper_young_modulus_Pa');
    assert.equal(fromInput(e, '550'), 5.5e11);
    assert.equal(toInput(e, shownValue(e, {}, defaults)), '110');
    assert.equal(shownValue(e, { machine: { deformation: {
        slipper_young_modulus_Pa: 2e11 } } }, defaults), 2e11);
    assert.equal(shownValue(field('/machine/deformation/gaps'), {}, defaults),
        'both');
    assert.equal(schemaDefault(doc, '/machine/deformation/no_such_field'),
        undefined);
    for (const f of SECTIONS.flatMap((s) => s.fields))
        assert.match(inputId(f.p), /^f-[A-Za-z0-9_-]+$/, f.p);
});

test('JSON pointers (RFC 6901) read and write the case', () => {
    const doc = { a: { 'b/c': 1, 'd~e': [10, 20] } };
    assert.equal(getAt(doc, '/a/b~1c'), 1);
    assert.equal(getAt(doc, '/a/d~0e/1'), 20);
    assert.equal(getAt(doc, '/a/x/y'), undefined);
    setAt(doc, '/numerics/grid/piston/0', 16);
    assert.deepEqual(doc.numerics, { grid: { piston: [16] } });
});

test('the event stream parser: events split anywhere, comments, retry', () => {
    const text = 'retry: 2000\n\n: keep-alive\n\nid: 3\nevent: progress\n'
        + 'data: {"state":"running"}\n\nid: 4\r\nevent: done\r\ndata: {"a":\r\n'
        + 'data: 1}\r\n\r\n';
    // fed one character at a time, as a network might
    const state = { buf: '', data: [], event: '', id: '', retry: 0 };
    const got = [];
    for (const c of text)
        parseChunk(state, c, (e) => got.push(e));
    assert.equal(state.retry, 2000);
    assert.deepEqual(got, [
        { id: '3', event: 'progress', data: '{"state":"running"}' },
        { id: '4', event: 'done', data: '{"a":\n1}' },
    ]);
});

test('the series CSV: a header of API names, a row per step', () => {
    const csv = seriesCsv([{ name: 'angle_deg', values: [2, 4] },
                           { name: 'p_chamber_Pa', values: [1e5, 2.5e7] }]);
    assert.equal(csv, 'angle_deg,p_chamber_Pa\n2,100000\n4,25000000\n');
});

test('units and numbers as an engineer reads them', () => {
    assert.equal(unitOfKey('Q_SK_m3_s'), 'm3/s');
    assert.equal(unitOfKey('mu_max_Pa_s'), 'Pa s');
    assert.equal(unitOfKey('p_max_Pa'), 'Pa');
    assert.equal(unitOfKey('M_SK_Nm'), 'N m');
    assert.equal(unitOfKey('eta_t'), '1');
    assert.deepEqual(display('m3/s'), { unit: 'l/min', factor: 6e4 });
    assert.equal(fmt(0.91792898), '0.9179');
    assert.equal(fmt(-27.795), '−27.8');
    assert.equal(fmt(1.6e-4), '1.6×10⁻⁴');
    assert.equal(fmt(0), '0');
});

test('trust signals: balances past 1 %, the contact floor, not settled', () => {
    const job = { case: { numerics: { min_film_m: 1e-7 } } };
    const gap = (imb, hmin) => ({ analysis: 'gap', interface: 'piston',
        result: { h_min_m: hmin }, mass_balance: { in_m3_s: 1e-6,
            out_m3_s: 1e-6 + imb, imbalance_m3_s: -imb } });
    const kinds = (w) => w.map((x) => x.kind);
    assert.deepEqual(kinds(trustWarnings(job, gap(0.9e-8, 5e-6))), []);
    assert.deepEqual(kinds(trustWarnings(job, gap(1.2e-8, 5e-6))), ['mass']);
    assert.deepEqual(kinds(trustWarnings(job, gap(0, 1.005e-7))), ['floor']);
    const cycle = (settling) => ({ analysis: 'cycle', result: { eta_t: 0.8,
        ...(settling ? { settling } : {}) } });
    // before the solver reported settling: no warning, not a wrong one
    assert.deepEqual(kinds(trustWarnings(job, cycle(null))), []);
    assert.deepEqual(kinds(trustWarnings(job, cycle({ settled: true }))), []);
    const w = trustWarnings(job, cycle({ protocol: 'paper', settled: false,
                                         drift: [0.01, -0.03], squeeze: 2 }));
    assert.deepEqual(kinds(w), ['settling']);
    assert.match(w[0].text, /protocol paper.*drift 0\.03.*squeeze 2/);
    const films = new Map([['h_min_block_m', [3e-6, 1e-7, 2e-6]]]);
    assert.deepEqual(kinds(trustWarnings(job, cycle(null), films)), ['floor']);
});

test('the inputs of compared cases differ by JSON pointer', () => {
    const a = { name: 'a', machine: { piston: { clearance_m: 1e-5 } },
                numerics: { grid: { piston: [16, 8] } } };
    const b = { name: 'b', machine: { piston: { clearance_m: 1.2e-5 },
                                      'x/y': 1 },
                numerics: { grid: { piston: [16, 8] } } };
    assert.deepEqual(caseDiff([a, b]), [
        { pointer: '/machine/piston/clearance_m', values: [1e-5, 1.2e-5] },
        { pointer: '/machine/x~1y', values: [undefined, 1] }]);
    assert.deepEqual(caseDiff([a, a]), []);
});
