// units.js: the units a pump engineer reads, and how numbers are written.
//
// The API speaks SI with the unit in the name (Pa, m3/s, m); an engineer
// reads bar, l/min and µm. Every conversion of the page is a row here, so
// a plot and a table never disagree, and the browser tests use the same
// factors to compare what a plot holds with what the API returned.
//
// Each display unit is a power of ten of its SI unit (exp), except l/min,
// which is 6e4 m3/s: a factor, not a shift of the decimal point.

export const DISPLAY = {
    Pa: { unit: 'bar', factor: 1e-5 },
    'm3/s': { unit: 'l/min', factor: 6e4 },
    m: { unit: 'µm', factor: 1e6 }, // films, eccentricities
    N: { unit: 'N', factor: 1 },
    'N m': { unit: 'N m', factor: 1 },
    W: { unit: 'kW', factor: 1e-3 },
    deg: { unit: '°', factor: 1 },
    degC: { unit: '°C', factor: 1 },
    'Pa s': { unit: 'mPa s', factor: 1e3 },
    1: { unit: '', factor: 1 },
};

export function display(siUnit) {
    return DISPLAY[siUnit] || { unit: siUnit, factor: 1 };
}

// The SI unit a key of the API ends in: "Q_SK_m3_s" is m3/s,
// "p_chamber_Pa" Pa, "M_SK_Nm" N m.
const SUFFIXES = [
    ['_m3_s', 'm3/s'], ['_l_min', 'l/min'], ['_Pa_s', 'Pa s'], ['_Pa', 'Pa'],
    ['_Nm', 'N m'], ['_N', 'N'], ['_W', 'W'], ['_m2', 'm2'], ['_m', 'm'],
    ['_deg', 'deg'], ['_C', 'degC'], ['_s', 's'],
];

export function unitOfKey(key) {
    for (const [suf, unit] of SUFFIXES)
        if (key.endsWith(suf))
            return unit;
    return '1';
}

// A number for reading: four significant digits, no exponent between
// 1e-3 and 1e6, a real minus sign.
export function fmt(x, digits = 4) {
    if (x === null || x === undefined || Number.isNaN(x))
        return '–';
    if (typeof x !== 'number')
        return String(x);
    if (x === 0)
        return '0';
    const a = Math.abs(x);
    let s;
    if (a >= 1e-3 && a < 1e6) {
        s = Number(x.toPrecision(digits)).toString();
    } else {
        const [m, e] = x.toExponential(digits - 1).split('e');
        s = `${Number(m)}×10${superscript(Number(e))}`;
    }
    return s.replace('-', '−');
}

function superscript(n) {
    const map = { '-': '⁻', 0: '⁰', 1: '¹', 2: '²', 3: '³', 4: '⁴', 5: '⁵',
                  6: '⁶', 7: '⁷', 8: '⁸', 9: '⁹' };
    return String(n).split('').map((c) => map[c]).join('');
}

export function fmtPercent(x, digits = 3) {
    return x === null || x === undefined ? '–' : `${fmt(100 * x, digits)} %`;
}

// A duration in seconds as "1.2 s" or "3 min 4 s".
export function fmtSeconds(s) {
    if (!(s >= 0))
        return '–';
    if (s < 60)
        return `${fmt(s, 3)} s`;
    return `${Math.floor(s / 60)} min ${Math.round(s % 60)} s`;
}

export function fmtTime(iso) {
    if (!iso)
        return '–';
    const d = new Date(iso);
    return d.toLocaleString(undefined, {
        year: 'numeric', month: '2-digit', day: '2-digit',
        hour: '2-digit', minute: '2-digit', second: '2-digit',
    });
}

// Escapes text for innerHTML.
export function esc(s) {
    return String(s).replace(/[&<>"']/g, (c) => ({
        '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;',
    }[c]));
}
