// case_form.js: the fields of a case that the submit form lets an
// engineer change when starting from the reference case, each with the
// JSON pointer it writes (docs/case-format.md), its label, the unit it is
// typed in and the power of ten from that unit to SI.
//
// The pointer is also how a 422's field errors find their input: the API
// names the field by the same pointer. exp is a power of ten rather than a
// factor so that "5" µm becomes exactly 5e-6 m: the number is rewritten
// as "5e-6" and parsed once, not multiplied.
//
// An optional field is one the reference case does not have (an optional
// object such as machine.deformation): its input shows the case's value
// or, where it has none, the default the API document gives for its
// pointer (schemaDefault(): the service's own api/openapi.json, generated
// from the case tables, so no copy of a default lives here), and the form
// writes it only when what was typed differs from what it showed. An
// engineer who leaves those inputs alone thus sends the case as it was,
// without an object it never had; and the API decides what an absent
// field means. A section's hint is a sentence shown above its fields.

export const SECTIONS = [
    { title: 'Case', fields: [
        { p: '/name', label: 'Name', type: 'text' },
    ] },
    { title: 'Machine', fields: [
        { p: '/machine/pistons', label: 'Pistons z', type: 'int' },
        { p: '/machine/pitch_radius_m', label: 'Pitch radius R_B',
          unit: 'mm', exp: -3 },
        { p: '/machine/swash_angle_deg', label: 'Swash plate angle β',
          unit: '°' },
    ] },
    { title: 'Piston', fields: [
        { p: '/machine/piston/diameter_m', label: 'Diameter d_K',
          unit: 'mm', exp: -3 },
        { p: '/machine/piston/clearance_m', label: 'Radial clearance',
          unit: 'µm', exp: -6 },
        { p: '/machine/piston/bushing_length_m', label: 'Bushing length l_F',
          unit: 'mm', exp: -3 },
        { p: '/machine/piston/length_m', label: 'Piston length',
          unit: 'mm', exp: -3 },
    ] },
    { title: 'Slipper', fields: [
        { p: '/machine/slipper/pocket_radius_m', label: 'Pocket radius',
          unit: 'mm', exp: -3 },
        { p: '/machine/slipper/outer_radius_m', label: 'Outer radius',
          unit: 'mm', exp: -3 },
        { p: '/machine/slipper/orifice_diameter_m', label: 'Orifice diameter',
          unit: 'mm', exp: -3 },
        { p: '/machine/slipper/orifice_length_m', label: 'Orifice length',
          unit: 'mm', exp: -3 },
        { p: '/machine/slipper/hold_down_N', label: 'Hold-down force',
          unit: 'N' },
    ] },
    { title: 'Cylinder block', fields: [
        { p: '/machine/block/spring_force_N', label: 'Spring force',
          unit: 'N' },
    ] },
    { title: 'Operating point', fields: [
        { p: '/operating/mode', label: 'Mode', type: 'select',
          options: ['pump', 'motor'] },
        { p: '/operating/speed_rpm', label: 'Shaft speed', unit: 'rpm' },
        { p: '/operating/p_high_Pa', label: 'High pressure (absolute)',
          unit: 'bar', exp: 5 },
        { p: '/operating/p_low_Pa', label: 'Low pressure (absolute)',
          unit: 'bar', exp: 5 },
        { p: '/operating/p_case_Pa', label: 'Case pressure (absolute)',
          unit: 'bar', exp: 5 },
        { p: '/operating/displacement_fraction', label: 'Displacement',
          unit: 'of full' },
    ] },
    { title: 'Fluid', fields: [
        { p: '/fluid/viscosity_Pa_s', label: 'Viscosity μ₀', unit: 'mPa s',
          exp: -3 },
        { p: '/fluid/T0_C', label: 'Reference temperature T₀', unit: '°C' },
    ] },
    { title: 'Numerics', fields: [
        { p: '/numerics/thermal', label: 'Energy equation (thermal)',
          type: 'bool' },
        { p: '/numerics/step_deg', label: 'Shaft angle step', unit: '°' },
        { p: '/numerics/revolutions', label: 'Revolutions at least',
          type: 'int' },
        { p: '/numerics/max_revolutions', label: 'Revolutions at most',
          type: 'int' },
        { p: '/numerics/periodic_tolerance', label: 'Periodicity tolerance',
          unit: 'relative' },
        { p: '/numerics/fields_every_deg', label: 'Fields every', unit: '°' },
        { p: '/numerics/grid/piston/0', label: 'Piston grid, around',
          type: 'int', unit: 'cells' },
        { p: '/numerics/grid/piston/1', label: 'Piston grid, along',
          type: 'int', unit: 'cells' },
        { p: '/numerics/grid/slipper/0', label: 'Slipper grid, around',
          type: 'int', unit: 'cells' },
        { p: '/numerics/grid/slipper/1', label: 'Slipper grid, across',
          type: 'int', unit: 'cells' },
        { p: '/numerics/grid/block/0', label: 'Block grid, around',
          type: 'int', unit: 'cells' },
        { p: '/numerics/grid/block/1', label: 'Block grid, across',
          type: 'int', unit: 'cells' },
    ] },
    { title: 'Elastic faces (machine.deformation)',
      hint: 'The slipper and block gaps\' faces bend under the film '
        + 'pressure, as half-spaces of these moduli (a matrix file below '
        + 'replaces a gap\'s). At the defaults the reference pump\'s '
        + 'slipper tips onto its rim and the run fails (docs/validation.md, '
        + '"How stiff the slipper has to be": five times stiffer runs); '
        + 'gaps "block" studies the block\'s deformation alone.',
      fields: [
        { p: '/machine/deformation/enabled', label: 'Elastic faces',
          type: 'bool', optional: true },
        { p: '/machine/deformation/gaps', label: 'Elastic gaps',
          type: 'select', options: ['both', 'slipper', 'block'],
          optional: true },
        { p: '/machine/deformation/slipper_young_modulus_Pa',
          label: 'Slipper, Young\'s modulus', unit: 'GPa', exp: 9,
          optional: true },
        { p: '/machine/deformation/slipper_poisson_ratio',
          label: 'Slipper, Poisson ratio', optional: true },
        { p: '/machine/deformation/swash_plate_young_modulus_Pa',
          label: 'Swash plate, Young\'s modulus', unit: 'GPa', exp: 9,
          optional: true },
        { p: '/machine/deformation/swash_plate_poisson_ratio',
          label: 'Swash plate, Poisson ratio', optional: true },
        { p: '/machine/deformation/block_young_modulus_Pa',
          label: 'Block face, Young\'s modulus', unit: 'GPa', exp: 9,
          optional: true },
        { p: '/machine/deformation/block_poisson_ratio',
          label: 'Block face, Poisson ratio', optional: true },
        { p: '/machine/deformation/valve_plate_young_modulus_Pa',
          label: 'Valve plate, Young\'s modulus', unit: 'GPa', exp: 9,
          optional: true },
        { p: '/machine/deformation/valve_plate_poisson_ratio',
          label: 'Valve plate, Poisson ratio', optional: true },
    ] },
];

// The id of the input for pointer p: "/machine/piston/clearance_m" is
// "f-machine-piston-clearance_m".
export function inputId(p) {
    return 'f' + p.replace(/\//g, '-');
}

// RFC 6901: a pointer's tokens, with ~1 and ~0 undone.
function tokens(p) {
    return p.split('/').slice(1).map((t) =>
        t.replace(/~1/g, '/').replace(/~0/g, '~'));
}

export function getAt(doc, p) {
    let v = doc;
    for (const t of tokens(p)) {
        if (v === null || typeof v !== 'object')
            return undefined;
        v = v[t];
    }
    return v;
}

export function setAt(doc, p, value) {
    const ts = tokens(p);
    let v = doc;
    ts.slice(0, -1).forEach((t, i) => {
        if (v[t] === null || typeof v[t] !== 'object')
            v[t] = /^\d+$/.test(ts[i + 1]) ? [] : {};
        v = v[t];
    });
    v[ts[ts.length - 1]] = value;
}

// The default that the OpenAPI document doc gives for the case field at
// pointer p: its schema reached from components/schemas/Case through
// properties, each $ref followed; undefined where it has none.
export function schemaDefault(doc, p) {
    const schemas = doc?.components?.schemas ?? {};
    const deref = (s) => {
        for (let k = 0; s?.$ref && k < 16; k++)
            s = schemas[s.$ref.replace('#/components/schemas/', '')];
        return s;
    };
    let s = deref(schemas.Case);
    for (const t of tokens(p))
        s = deref(s?.properties?.[t]);
    return s?.default;
}

// The SI value field f's input shows for case c: the case's, or, for an
// optional field the case lacks, its default in defaults (a Map from
// pointer to schemaDefault()).
export function shownValue(f, c, defaults) {
    const v = getAt(c, f.p);
    return v !== undefined || !f.optional ? v : defaults?.get(f.p);
}

// What an input shows for the SI value v.
export function toInput(f, v) {
    if (v === undefined || v === null)
        return '';
    if (f.type === 'bool' || f.type === 'text' || f.type === 'select')
        return v;
    return f.exp ? String(Number((v * 10 ** -f.exp).toPrecision(12)))
        : String(v);
}

// The SI value of what was typed: a number where a number is wanted,
// or the text itself when it is not one, so that the API names the
// field (its 422 is the one place where a case is judged).
export function fromInput(f, text) {
    if (f.type === 'bool' || f.type === 'text' || f.type === 'select')
        return text;
    const s = String(text).trim();
    if (s === '')
        return null;
    if (!/^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$/.test(s))
        return s;
    if (!f.exp)
        return Number(s);
    const m = /^(.*?)(?:[eE]([-+]?\d+))?$/.exec(s);
    return Number(`${m[1]}e${Number(m[2] || 0) + f.exp}`);
}
