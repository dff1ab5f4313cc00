// schema_arbitrary.mjs: fast-check arbitraries of the values a schema of
// api/openapi.json admits, for the API fuzz (api_fuzz.test.mjs).
//
// It maps the subset of JSON Schema 2020-12 the document uses, and no
// more: $ref (to #/components/...), type (one or a list, "null"
// included), enum, const, properties / required / additionalProperties,
// items, prefixItems, minItems / maxItems, minimum / maximum and their
// exclusive forms, minLength / maxLength, pattern, format (date-time),
// oneOf / anyOf. A keyword it does not know is an error, so that a
// document that grows one cannot make the fuzz quietly send less than
// it thinks.
//
// The values are valid for the schema alone: the validator's rules
// across fields (docs/case-format.md) are not in the document, so most
// generated cases are still refused with 422, which is what the fuzz
// wants to see answered well. Nesting is capped (depth 8, then only the
// required properties and the fewest items) so that a recursive or
// wide schema gives a finite value.

// fast-check is installed with Prism in tools/openapi-proxy/, not on the
// path node resolves bare names from
import fc from '../../tools/openapi-proxy/node_modules/fast-check/lib/fast-check.js';

// Keywords read here, and those that carry no constraint on a value.
const KNOWN = new Set([
    '$ref', 'type', 'enum', 'const', 'properties', 'required',
    'additionalProperties', 'items', 'prefixItems', 'minItems', 'maxItems',
    'minimum', 'maximum', 'exclusiveMinimum', 'exclusiveMaximum',
    'minLength', 'maxLength', 'pattern', 'format', 'oneOf', 'anyOf',
    'description', 'default', 'title', 'examples', 'contentEncoding',
    'contentMediaType', 'deprecated', 'readOnly', 'writeOnly',
]);
const MAX_DEPTH = 8;
const MAX_EXTRA_ITEMS = 4;

// The arbitraries of one document: arbitrary(schema) for any schema in it
// (a $ref is followed), resolve(schema) for the schema a $ref names.
export function schemaArbitraries(doc) {
    function resolve(schema) {
        let s = schema;
        for (let hops = 0; s && s.$ref; hops++) {
            if (hops > 32)
                throw new Error(`$ref loop at ${schema.$ref}`);
            if (!s.$ref.startsWith('#/'))
                throw new Error(`external $ref ${s.$ref}`);
            s = s.$ref.slice(2).split('/').reduce(
                (o, k) => o?.[k.replace(/~1/g, '/').replace(/~0/g, '~')],
                doc);
            if (s === undefined)
                throw new Error(`dangling $ref ${schema.$ref}`);
        }
        return s;
    }

    function check(s) {
        for (const k of Object.keys(s))
            if (!KNOWN.has(k))
                throw new Error(`schema keyword ${k} is not mapped: ${
                    JSON.stringify(s).slice(0, 200)}`);
    }

    function numberArb(s, integer) {
        let min = s.minimum ?? s.exclusiveMinimum;
        let max = s.maximum ?? s.exclusiveMaximum;
        if (integer) {
            if (s.exclusiveMinimum !== undefined)
                min = Math.floor(s.exclusiveMinimum) + 1;
            if (s.exclusiveMaximum !== undefined)
                max = Math.ceil(s.exclusiveMaximum) - 1;
            return fc.integer({
                min: Math.max(min ?? -(2 ** 31), Number.MIN_SAFE_INTEGER),
                max: Math.min(max ?? 2 ** 31 - 1, Number.MAX_SAFE_INTEGER) });
        }
        return fc.double({
            min: min ?? -Number.MAX_VALUE, max: max ?? Number.MAX_VALUE,
            minExcluded: s.exclusiveMinimum !== undefined,
            maxExcluded: s.exclusiveMaximum !== undefined,
            noNaN: true, noDefaultInfinity: true })
            // -0 is JSON's 0 once sent: keep the arbitrary honest
            .map((x) => (Object.is(x, -0) ? 0 : x));
    }

    function stringArb(s) {
        if (s.format === 'date-time')
            return fc.date({ min: new Date('1970-01-01T00:00:00Z'),
                             max: new Date('2100-01-01T00:00:00Z'),
                             noInvalidDate: true })
                .map((d) => d.toISOString());
        if (s.pattern)
            return fc.stringMatching(new RegExp(s.pattern));
        const minLength = s.minLength ?? 0;
        return fc.string({ minLength,
                           maxLength: Math.min(s.maxLength ?? minLength + 24,
                                               minLength + 64),
                           unit: 'grapheme' });
    }

    // An object of properties, `required` always there, the others
    // maybe; oneOf / anyOf branches that only add `required` (the Case's
    // machine-or-design) choose which of their keys are present.
    function objectArb(s, depth) {
        const branches = s.oneOf || s.anyOf;
        if (branches && s.properties
            && branches.every((b) => Object.keys(b).every((k) =>
                k === 'required'))) {
            const all = new Set(branches.flatMap((b) => b.required));
            return fc.oneof(...branches.map((b) => {
                const props = { ...s.properties };
                for (const k of all)
                    if (!b.required.includes(k))
                        delete props[k];
                return objectArb({ ...s, oneOf: undefined, anyOf: undefined,
                                   properties: props,
                                   required: [...(s.required || []),
                                              ...b.required] }, depth);
            }));
        }
        const required = s.required || [];
        const model = {};
        for (const [k, sub] of Object.entries(s.properties || {})) {
            if (depth >= MAX_DEPTH && !required.includes(k))
                continue;
            model[k] = arb(sub, depth + 1);
        }
        const known = fc.record(model, { requiredKeys: required.filter(
            (k) => k in model) });
        if (s.additionalProperties === false || s.properties)
            return known;
        // a free object (a summary, a study's base): a few small values
        const extra = s.additionalProperties && s.additionalProperties !== true
            ? arb(s.additionalProperties, depth + 1)
            : fc.jsonValue({ maxDepth: 2 });
        return fc.dictionary(fc.string({ maxLength: 12 }), extra,
                             { maxKeys: depth >= MAX_DEPTH ? 0 : 4 });
    }

    function arrayArb(s, depth) {
        const minLength = s.minItems ?? 0;
        const cap = depth >= MAX_DEPTH ? minLength : minLength + MAX_EXTRA_ITEMS;
        const maxLength = Math.min(s.maxItems ?? cap, cap);
        if (s.prefixItems) {
            const head = s.prefixItems.map((p) => arb(p, depth + 1));
            if (s.items === false || !s.items)
                return fc.tuple(...head);
            return fc.tuple(fc.tuple(...head),
                            fc.array(arb(s.items, depth + 1),
                                     { maxLength: MAX_EXTRA_ITEMS }))
                .map(([h, t]) => [...h, ...t]);
        }
        const item = s.items ? arb(s.items, depth + 1)
            : fc.jsonValue({ maxDepth: 1 });
        return fc.array(item, { minLength, maxLength });
    }

    function ofType(s, type, depth) {
        switch (type) {
        case 'null': return fc.constant(null);
        case 'boolean': return fc.boolean();
        case 'integer': return numberArb(s, true);
        case 'number': return numberArb(s, false);
        case 'string': return stringArb(s);
        case 'array': return arrayArb(s, depth);
        case 'object': return objectArb(s, depth);
        default: throw new Error(`type ${type}`);
        }
    }

    function arb(schema, depth = 0) {
        const s = resolve(schema);
        check(s);
        if (s.const !== undefined)
            return fc.constant(s.const);
        if (s.enum)
            return fc.constantFrom(...s.enum);
        if ((s.oneOf || s.anyOf) && !s.properties)
            return fc.oneof(...(s.oneOf || s.anyOf).map((b) =>
                arb(b, depth + 1)));
        let types = s.type;
        if (types === undefined)
            types = s.properties ? 'object' : null;
        if (types === null)   // no type at all: any JSON value
            return fc.jsonValue({ maxDepth: 2 });
        if (Array.isArray(types))
            return fc.oneof(...types.map((t) => ofType(s, t, depth)));
        return ofType(s, types, depth);
    }

    return { arbitrary: (schema) => arb(schema), resolve };
}

// The JSON type of a value as a schema's `type` names it.
export function jsonType(v) {
    if (v === null)
        return 'null';
    if (Array.isArray(v))
        return 'array';
    if (typeof v === 'number')
        return Number.isInteger(v) ? 'integer' : 'number';
    return typeof v;
}
