// case_diff.js: what differs between cases, field by field, by JSON
// pointer (RFC 6901): the compare view's table of inputs. Pure: no page,
// no API.

function escPointer(k) {
    return String(k).replace(/~/g, '~0').replace(/\//g, '~1');
}

// The leaves of value v by JSON pointer (arrays of numbers are one leaf:
// a grid, an eccentricity), into out.
function leaves(v, p, out) {
    if (v && typeof v === 'object' && !(Array.isArray(v)
        && v.every((x) => typeof x !== 'object'))) {
        for (const [k, x] of Object.entries(v))
            leaves(x, `${p}/${escPointer(k)}`, out);
    } else {
        out.set(p, v);
    }
    return out;
}

// The fields in which the cases differ: [{pointer, values: [per case]}],
// in the first case's order, then the others' new ones.
export function caseDiff(cases) {
    const flat = cases.map((c) => leaves(c || {}, '', new Map()));
    const pointers = [];
    const seen = new Set();
    for (const f of flat)
        for (const p of f.keys())
            if (!seen.has(p)) {
                seen.add(p);
                pointers.push(p);
            }
    return pointers.filter((p) => p !== '/name').map((p) => ({
        pointer: p, values: flat.map((f) => f.get(p)) }))
        .filter((d) => d.values.some((v) => JSON.stringify(v)
            !== JSON.stringify(d.values[0])));
}
