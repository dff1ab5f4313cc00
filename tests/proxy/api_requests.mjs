// api_requests.mjs: what the API fuzz (api_fuzz.test.mjs) sends: one
// fast-check arbitrary of requests per operation of api/openapi.json.
//
// A generated request is a plain description, printed as it is when a
// property fails: {op, auth, path, query, headers, contentType, body,
// direct}. What depends on the daemon's state (a job's id, a design's
// ETag, a worker's lease) is not known when fast-check draws, so it is
// drawn as {known: pool, n} and looked up at send time (pool n modulo
// its size): the same seed draws the same requests, and they name the
// same things as far as the daemon's answers are the same.
//
// Bodies come in four kinds:
// - schema: a value of the operation's request schema
//   (schema_arbitrary.mjs), mostly refused by the validator's rules
//   across fields;
// - example: a valid body (api/examples/, or one built on them) with up
//   to three mutations, each at a place of the body: a value of the
//   place's own schema, a hostile value (wrong type, huge or tiny
//   numbers, long or odd strings, deep nesting), the key deleted, or an
//   extra key added;
// - hostile: the whole body a hostile value;
// - raw: bytes no JSON.stringify makes (a number token JavaScript does
//   not keep, a duplicate key, a cut text, a byte order mark, bytes
//   that are not UTF-8, a body over the route's limit). Prism cannot
//   forward those as they are (prism.mjs), so they go to the daemon
//   directly (direct: true).

import fc from '../../tools/openapi-proxy/node_modules/fast-check/lib/fast-check.js';
import { schemaArbitraries } from './schema_arbitrary.mjs';

const METHODS = ['get', 'put', 'post', 'delete', 'head'];

// Every operation of the document: {method, path, params, body: {type,
// schema} | null, pool: which known ids fill its {id}}.
export function operationsOf(doc) {
    const { resolve } = schemaArbitraries(doc);
    const ops = [];
    for (const [path, item] of Object.entries(doc.paths)) {
        for (const method of METHODS) {
            const o = item[method];
            if (!o)
                continue;
            const params = [...(item.parameters || []), ...(o.parameters || [])]
                .map(resolve);
            let body = null;
            if (o.requestBody) {
                const [type, media] = Object.entries(
                    resolve(o.requestBody).content)[0];
                body = { type, schema: media.schema };
            }
            let pool = null;
            if (/^\/v1\/(worker\/)?jobs\/\{id\}/.test(path))
                pool = 'jobs';
            else if (path.startsWith('/v1/designs/{id}'))
                pool = 'designs';
            else if (path.startsWith('/v1/studies/{id}'))
                pool = 'studies';
            ops.push({ method: method.toUpperCase(), path, params, body, pool,
                       name: `${method.toUpperCase()} ${path}` });
        }
    }
    return ops;
}

// ---- hostile values ---------------------------------------------------

const nest = (depth, leaf, wrap) => {
    let v = leaf;
    for (let i = 0; i < depth; i++)
        v = wrap(v);
    return v;
};

const hostileNumber = fc.constantFrom(
    1e308, -1e308, 1.7976931348623157e308, 5e-324, 1e-320, -1e-320, 1e-300,
    2 ** 53 + 2, -(2 ** 63), 2 ** 64, 4294967297, 2147483648, -2147483649,
    1e20, -1, 0, 0.5, -0.5, 1e-9, 360, 1e6);

export const hostileString = fc.oneof(
    fc.constantFrom('', ' ', '\u0000', 'a\u0000b', '\ud800', '\udfff',
                    'x\udc00\ud800y', '\uffff', '\ufeff', '\u202e', '\u2028',
                    'nan', 'NaN', 'inf', '-inf', 'Infinity', '1e308', '-0',
                    'null', 'true', '0', '%00', '%s%s%n', '../..', '<b>',
                    "'; drop table jobs; --", '\\', '"', 'é', '\u{1d518}',
                    'local-1', 'slurm-1', 'd_', 'j_', '/', '#', '~1'),
    fc.constantFrom(129, 256, 1024, 4096, 65536, 300000)
        .map((k) => 'x'.repeat(k)),
    fc.string({ unit: 'binary', maxLength: 40 }));

export const hostileValue = fc.oneof(
    { weight: 3, arbitrary: hostileNumber },
    { weight: 3, arbitrary: hostileString },
    { weight: 2, arbitrary: fc.constantFrom(null, true, false, [], {}, [0],
                                            { '': 0 }) },
    // deeper goes as raw text: fast-check's printer of a counterexample
    // recurses and overflows the stack on 5000 levels
    { weight: 1, arbitrary: fc.constantFrom(10, 100, 1000).chain(
        (d) => fc.constantFrom(nest(d, 0, (v) => [v]),
                               nest(d, 0, (v) => ({ a: v })))) },
    { weight: 1, arbitrary: fc.constantFrom(1000, 100000).map(
        (n) => new Array(n).fill(1e-6)) },
    { weight: 2, arbitrary: fc.jsonValue({ maxDepth: 3 }) });

// Path segments as they go on the wire (already percent-encoded where
// they are).
const hostileSegment = fc.oneof(
    fc.constantFrom('%00', '%2e%2e', '.', '%2F', 'a%2Fb', '%ff', '%', '%zz',
                    '%ED%A0%80', '%C3%A9', ' ', '%20', ';', ':cancel', '*',
                    'j_', 'd_', 's_', 'A'.repeat(64), 'a'.repeat(63),
                    'j_' + 'a'.repeat(250), 'x'.repeat(300), '%0d%0aX: y'),
    fc.string({ unit: 'binary-ascii', minLength: 1, maxLength: 70 })
        .map((s) => encodeURIComponent(s)));

// Query values: a string to encode, or {wire} already encoded.
const hostileQuery = fc.oneof(
    fc.constantFrom('', '-1', '0', '1e308', '-0', 'NaN', '0x10', '1.5',
                    '99999999999999999999', 'abc', ',', 'queued,,running',
                    'queued,nosuch', 'me', 'anonymous', 'é', ' ',
                    'a'.repeat(200)),
    fc.constantFrom('%00', '%ED%A0%80', '%ff', '%', '%zz').map((w) =>
        ({ wire: w })),
    fc.string({ maxLength: 20 }));

const hostileEtag = fc.constantFrom('"', '""', 'W/"1"', '"1", "2"',
                                    '"99999999999999999999"', '"4294967297"',
                                    '1', '*, "1"', ' ', 'x'.repeat(300),
                                    '"-1"');

// ---- mutations of a valid body ----------------------------------------

// Every place of v as a JSON pointer (the root excluded), with whether it
// is an object (an extra key can go there).
function places(v, at = '', out = []) {
    if (v && typeof v === 'object' && !v.$fuzz_known) {
        const keys = Array.isArray(v) ? v.map((_, i) => i) : Object.keys(v);
        if (at)
            out.push({ at, object: !Array.isArray(v) });
        else if (!Array.isArray(v))
            out.push({ at: '', object: true, root: true });
        for (const k of keys)
            places(v[k], `${at}/${String(k).replace(/~/g, '~0')
                .replace(/\//g, '~1')}`, out);
    } else if (at) {
        out.push({ at, object: false });
    }
    return out;
}

function split(pointer) {
    return pointer.split('/').slice(1).map((k) =>
        k.replace(/~1/g, '/').replace(/~0/g, '~'));
}

// The schema of a place of a body whose schema is root (null if the
// document does not say); overrides maps a pointer's first key to a
// schema (a study's free "base" is a case).
function schemaAt(resolve, root, parts, overrides = {}) {
    let s = resolve(root);
    for (let i = 0; i < parts.length && s; i++) {
        const k = parts[i];
        if (i === 0 && overrides[k]) {
            s = resolve(overrides[k]);
            continue;
        }
        const branches = s.oneOf || s.anyOf;
        if (branches && !s.properties) {
            const found = branches.map((b) =>
                schemaAt(resolve, b, parts.slice(i))).find((x) => x);
            return found || null;
        }
        if (Array.isArray(s.prefixItems) && /^\d+$/.test(k))
            s = s.prefixItems[Number(k)] ?? s.items;
        else if (s.items && /^\d+$/.test(k))
            s = s.items;
        else if (s.properties?.[k])
            s = s.properties[k];
        else if (s.additionalProperties && s.additionalProperties !== true)
            s = s.additionalProperties;
        else
            return null;
        s = s && resolve(s);
    }
    return s || null;
}

// A data property, even for a key like __proto__.
function put(o, k, v) {
    Object.defineProperty(o, k, { value: v, enumerable: true, writable: true,
                                  configurable: true });
    return o;
}

// A copy of root with the value at parts replaced by fn(value), or
// deleted if fn is undefined.
function setAt(root, parts, fn) {
    if (!parts.length)
        return fn(root);
    if (!root || typeof root !== 'object')
        return root;
    const [k, ...rest] = parts;
    const copy = Array.isArray(root) ? [...root] : put({ ...root }, k, root[k]);
    if (!rest.length && fn === undefined) {
        if (Array.isArray(copy))
            copy.splice(Number(k), 1);
        else
            delete copy[k];
        return copy;
    }
    return put(copy, k, setAt(root[k], rest, fn));
}

// The arbitrary of one valid base mutated 0 to 3 times: {json, mutations:
// [{at, what}]}.
function mutatedArb(base, ctx) {
    const all = places(base);
    const leaves = all.filter((p) => !p.root);
    const objects = all.filter((p) => p.object);
    const valueAt = (p) => {
        const s = schemaAt(ctx.resolve, ctx.schema, split(p.at), ctx.overrides);
        const own = s ? ctx.arbitrary(s) : null;
        return own ? fc.oneof(own, hostileValue) : hostileValue;
    };
    const one = fc.oneof(
        { weight: 4, arbitrary: fc.constantFrom(...leaves).chain((p) =>
            valueAt(p).map((value) => ({ at: p.at, what: 'set', value }))) },
        { weight: 1, arbitrary: fc.constantFrom(...leaves).map((p) =>
            ({ at: p.at, what: 'delete' })) },
        { weight: 1, arbitrary: fc.tuple(
            fc.constantFrom(...objects),
            fc.oneof(fc.constantFrom('no_such_key', 'name', '', '\u0000',
                                     '__proto__', 'machine', 'design'),
                     fc.string({ maxLength: 12 })),
            fc.oneof(hostileValue, fc.jsonValue({ maxDepth: 1 })))
            .map(([p, key, value]) => ({ at: p.at, what: 'add', key, value }))
        });
    return fc.array(one, { maxLength: 3 }).map((ms) => {
        let json = base;
        for (const m of ms) {
            const parts = split(m.at);
            if (m.what === 'set')
                json = setAt(json, parts, () => m.value);
            else if (m.what === 'delete')
                json = setAt(json, parts, undefined);
            else
                json = setAt(json, parts, (o) => (o && typeof o === 'object'
                    && !Array.isArray(o) ? put({ ...o }, m.key, m.value) : o));
        }
        return { kind: 'example', json,
                 mutations: ms.map(({ at, what, key }) =>
                     (key === undefined ? { at, what } : { at, what, key })) };
    });
}

// ---- raw bodies -------------------------------------------------------

// Texts JSON.stringify never makes, from a valid base's text: a byte
// string (latin1, one char a byte).
function rawArb(base, limit) {
    const text = Buffer.from(JSON.stringify(base), 'utf8').toString('latin1');
    const numbers = [...text.matchAll(/-?\d+(\.\d+)?([eE][-+]?\d+)?/g)];
    const firstKey = /"([^"]+)":/.exec(text);
    const edits = [
        fc.tuple(fc.nat(numbers.length - 1),
                 fc.constantFrom('1e999', '-1e999', '-0', '-0.0', '1e-320',
                                 '0e0', '1E+2', '00', '01', '.5', '+1', '1.',
                                 'NaN', 'Infinity', '0x10', '1_000',
                                 '1e308', '123456789012345678901234567890',
                                 '4.9e-324', '2.4e-320'))
            .map(([i, tok]) => {
                const m = numbers[i];
                return text.slice(0, m.index) + tok
                    + text.slice(m.index + m[0].length);
            }),
        fc.nat(text.length - 1).map((n) => text.slice(0, n)),
        fc.constantFrom('\xef\xbb\xbf' + text, text + 'x', text + ',{}',
                        text + '\x00', ' \t\r\n' + text + '\n', '', ' ',
                        'null', '[]', '"x"', '{', '{}', '{"a":1,"a":2}',
                        'x'.repeat(limit + 1),
                        ' '.repeat(limit) + '{}',
                        '{"name":"' + 'x'.repeat(limit) + '"}'),
        // a duplicate of the first key
        fc.constant(firstKey ? text.replace(firstKey[0],
                                            `${firstKey[0]}0,${firstKey[0]}`)
            : text),
        // bytes that are not UTF-8 inside the first string
        fc.constantFrom('\xff', '\xc0\xaf', '\xed\xa0\x80', '\xe2\x82', '\x80',
                        '\xf4\x90\x80\x80', '\x01', '\x1f')
            .map((b) => text.replace(/"([^"]*)"/, `"$1${b}"`)),
        // an escape JSON does not have, or a bad \u
        fc.constantFrom('\\x41', '\\u12', '\\uD800\\u0041', '\\uDC00',
                        '\\u0000', '\\ud83d\\ude00', '\\')
            .map((e) => text.replace(/"([^"]*)"/, `"$1${e}"`)),
        fc.constantFrom(1000, 100000).map((d) =>
            '['.repeat(d) + ']'.repeat(d)),
    ];
    return fc.oneof(...edits).map((raw) => ({ kind: 'raw', raw }));
}

// ---- one operation's requests -----------------------------------------

const AUTHS = [
    { weight: 12, arbitrary: fc.constant('right') },
    { weight: 1, arbitrary: fc.constantFrom('none', 'read', 'submit', 'admin',
                                            'worker', 'unknown', 'malformed',
                                            'basic', 'lowercase') },
];

// Mostly what the routes serve, so that a wrong one does not hide them.
const ACCEPTS = fc.oneof(
    { weight: 3, arbitrary: fc.constantFrom('application/json', '*/*',
                                            'application/octet-stream') },
    { weight: 1, arbitrary: fc.constantFrom(
        'text/csv', 'application/problem+json', 'text/event-stream',
        'text/html', 'image/png', 'application/json;q=0', ';;',
        'x'.repeat(300)) });

// The fuzz's requests for one operation. ctx: {doc, bases (operation name
// -> valid bodies), webFiles, limits (operation name -> body limit)}.
export function requestArb(op, ctx) {
    const { arbitrary, resolve } = schemaArbitraries(ctx.doc);
    const caseSchema = { $ref: '#/components/schemas/Case' };

    const pathParams = {};
    for (const p of op.params.filter((x) => x.in === 'path')) {
        let own;
        if (p.name === 'id')
            own = fc.oneof({ weight: 6, arbitrary: fc.nat().map((n) =>
                ({ known: op.pool, n })) },
                           { weight: 2, arbitrary: arbitrary(p.schema) });
        else if (p.name === 'sha256')
            own = fc.oneof({ weight: 4, arbitrary: fc.nat().map((n) =>
                ({ known: 'matrices', n })) },
                           { weight: 2, arbitrary: arbitrary(p.schema) },
                           ...(op.method === 'PUT'
                               ? [{ weight: 6, arbitrary: fc.constant(
                                   { ofBody: true }) }] : []));
        else if (p.name === 'file')
            own = fc.constantFrom(...ctx.webFiles);
        else if (p.name === 'quantity')
            own = fc.oneof({ weight: 4, arbitrary: fc.constantFrom(
                'pressure', 'film', 'temperature', 'viscosity', 'theta') },
                           { weight: 1, arbitrary: arbitrary(p.schema) });
        else
            own = arbitrary(p.schema);
        pathParams[p.name] = fc.oneof({ weight: 5, arbitrary: own },
                                      { weight: 1, arbitrary: hostileSegment
                                          .map((w) => ({ wire: w })) });
    }

    const queryNames = op.params.filter((x) => x.in === 'query');
    const queryValue = (p) => {
        let own = arbitrary(p.schema).map((v) => String(v));
        if (p.name === 'page_token')
            own = fc.nat().map((n) => ({ known: 'pageTokens', n }));
        else if (p.name === 'design')
            own = fc.nat().map((n) => ({ known: 'designs', n }));
        else if (p.name === 'study')
            own = fc.nat().map((n) => ({ known: 'studies', n }));
        else if (p.name === 'state')
            own = fc.subarray(['queued', 'running', 'cancelling', 'succeeded',
                               'failed', 'cancelled'], { minLength: 1 })
                .map((s) => s.join(','));
        else if (p.name === 'owner')
            own = fc.oneof(fc.constantFrom('me', 'anonymous'),
                           fc.nat().map((n) => ({ known: 'owners', n })));
        else if (p.name === 'from' || p.name === 'to' || p.name === 'revision')
            own = fc.integer({ min: 1, max: 4 }).map(String);
        return fc.oneof({ weight: 4, arbitrary: own },
                        { weight: 1, arbitrary: hostileQuery });
    };
    const query = fc.array(fc.oneof(
        { weight: 8, arbitrary: queryNames.length
            ? fc.constantFrom(...queryNames).chain((p) =>
                queryValue(p).map((v) => [p.name, v]))
            : fc.constant(null) },
        { weight: 1, arbitrary: fc.tuple(fc.constantFrom('no_such', '',
                                                         'page_size[]'),
                                         hostileQuery) }),
                           { maxLength: queryNames.length ? 4 : 1 })
        .map((q) => q.filter((x) => x));

    const headerModel = {};
    for (const p of op.params.filter((x) => x.in === 'header')) {
        const n = p.name;
        let own = arbitrary(p.schema);
        if (n === 'If-None-Match' || n === 'If-Match')
            own = fc.oneof({ weight: 4, arbitrary: fc.nat().map((k) =>
                ({ known: 'etags', k })) },
                           fc.constant('*'), hostileEtag);
        else if (n === 'Idempotency-Key')
            own = fc.oneof(fc.constantFrom('fuzz-1', 'fuzz-2', 'fuzz-3'),
                           fc.string({ unit: 'binary-ascii', maxLength: 140 }));
        else if (n === 'Last-Event-ID')
            own = fc.oneof(fc.nat().map(String), hostileEtag);
        else if (n === 'Accept')
            own = ACCEPTS;
        headerModel[n] = own;
    }
    headerModel.Accept ??= ACCEPTS;
    const headers = fc.record(headerModel, { requiredKeys: [] });

    let body = fc.constant(null);
    let contentType = fc.constant(null);
    if (op.body) {
        const bases = ctx.bases[op.name] || [];
        const mctx = { resolve, arbitrary, schema: op.body.schema,
                       overrides: op.path === '/v1/studies'
                           ? { base: caseSchema } : {} };
        const kinds = [];
        if (op.body.type === 'application/json') {
            kinds.push({ weight: 2, arbitrary: arbitrary(op.body.schema).map(
                (json) => ({ kind: 'schema', json })) });
            kinds.push({ weight: 1, arbitrary: hostileValue.map(
                (json) => ({ kind: 'hostile', json })) });
            if (bases.length) {
                kinds.push({ weight: 6, arbitrary: fc.oneof(
                    ...bases.map((b) => mutatedArb(b, mctx))) });
                kinds.push({ weight: 1, arbitrary: fc.oneof(
                    ...bases.map((b) => rawArb(b, ctx.limits[op.name]))) });
            }
        } else {
            // an influence matrix: the valid file, or one byte of it
            // changed, cut, or grown; its bytes ASCII but for the last
            // kind, which goes direct
            kinds.push({ weight: 3, arbitrary: fc.constant({ kind: 'matrix' }) });
            kinds.push({ weight: 3, arbitrary: fc.tuple(
                fc.nat(127), fc.integer({ min: 0, max: 0x7f }))
                .map(([at, byte]) => ({ kind: 'matrix', at, byte })) });
            kinds.push({ weight: 1, arbitrary: fc.nat(127).map((cut) =>
                ({ kind: 'matrix', cut })) });
            kinds.push({ weight: 1, arbitrary: fc.uint8Array({ maxLength: 256 })
                .map((u) => ({ kind: 'raw',
                               raw: Buffer.from(u).toString('latin1') })) });
        }
        body = fc.oneof(...kinds);
        contentType = fc.oneof(
            { weight: 10, arbitrary: fc.constant(op.body.type) },
            { weight: 1, arbitrary: fc.constantFrom(
                null, `${op.body.type}; charset=utf-8`,
                op.body.type.toUpperCase(), 'text/plain',
                'application/x-www-form-urlencoded', 'application/jsonl',
                'application/json', 'application/octet-stream',
                'application/problem+json', 'multipart/form-data; boundary=x',
                ';', 'x'.repeat(300)) });
    } else if (op.method === 'POST' || op.method === 'DELETE') {
        // a body where the route takes none: mostly none
        body = fc.oneof({ weight: 8, arbitrary: fc.constant(null) },
                        { weight: 1, arbitrary: fc.constantFrom('{}', 'x',
                                                                'x'.repeat(2000))
                            .map((raw) => ({ kind: 'raw', raw })) });
        contentType = fc.constantFrom(null, 'application/json');
    }

    return fc.record({
        op: fc.constant(op.name),
        auth: fc.oneof(...AUTHS),
        path: fc.record(pathParams),
        query,
        headers,
        contentType,
        body,
        direct: fc.nat(99).map((n) => n < 15),
    });
}
