// submit_view.js: the form that submits a case (POST /v1/jobs): start from
// the reference pump and edit its main fields, or paste or upload a whole
// case as JSON.
//
// The page does not judge a case: the API does (its 422 names each bad
// field by JSON pointer, its 400 gives the line and column of bad JSON),
// and the form shows each error next to the input whose pointer it names.
// Errors on fields the form has no input for are listed above the form
// with their pointer. The form has novalidate and text inputs for numbers
// for the same reason: what was typed goes to the API as typed.
//
// A block gap's or slipper gap's finite-element influence matrix
// (docs/case-format.md, machine.deformation) is a file too large for the
// case: the form hashes it in the browser (Web Crypto), PUTs it to its
// hash's path and names it in the case, with the faces elastic: it ticks
// the elastic faces' checkbox (/machine/deformation/enabled), which is
// then what the case says, as every input of the form is; unticked, the
// API refuses the matrix at its name. One fieldset per part
// (MATRIX_PARTS), the same code. The upload's reply
// says the file's grid and extra loads: a count that does not fit the
// part (the slipper's pocket column) is said at once, since the
// submission will be refused; whether its grid is the case's is judged at
// submission, like every field: its 422 lands next to the name.

import { ApiError, getJson, hex, idempotencyKey, putMatrix, submitCase }
    from './api.js';
import { SECTIONS, fromInput, inputId, schemaDefault, setAt, shownValue,
    toInput }
    from './case_form.js';
import { markReady } from './inspect.js';
import { esc } from './units.js';

const REFERENCE = '/ui/examples/reference-75cc.json';
const OPENAPI = '/v1/openapi.json';
const DRAFT_KEY = 'swashgap.draft';
const ENABLED = '/machine/deformation/enabled';

// The parts whose faces a matrix file may give: its pointer in the case,
// the ids of its inputs (prefix-file, prefix-status, prefix-name, and
// prefix-fields for its fieldset), its legend and name, and the extra
// loads (byte 20 of the file) the solver wants for it, with what they are.
const MATRIX_PARTS = [
    { pointer: '/machine/deformation/block_matrix_sha256', prefix: 'matrix',
      title: 'Block gap', part: 'block', extra: 0, extraSays: '' },
    { pointer: '/machine/deformation/slipper_matrix_sha256',
      prefix: 'slipper-matrix', title: 'Slipper gap', part: 'slipper',
      extra: 1, extraSays: 'the pocket\'s column' },
];

// Opens the form on case c (an object): "run this design", "resubmit
// with changes". The case waits in sessionStorage for the form to take
// it, so that a reload of the form does not lose it either.
export function openInForm(c) {
    sessionStorage.setItem(DRAFT_KEY, JSON.stringify(c, null, 1));
    location.hash = '#/new';
}
const EXAMPLES = [
    ['reference-75cc.json', 'the reference pump (cycle, about a minute)'],
    ['gap-piston.json', 'piston gap (one solve)'],
    ['gap-slipper.json', 'slipper gap (one solve)'],
    ['gap-block.json', 'block gap (one solve)'],
];

function fieldHtml(f) {
    const id = inputId(f.p);
    const unit = f.unit ? ` <span class="unit">(${esc(f.unit)})</span>` : '';
    const aria = `aria-describedby="${id}-error"`;
    let input;
    if (f.type === 'bool') {
        return `<div class="field check">
  <input type="checkbox" id="${id}" data-pointer="${f.p}" ${aria}>
  <label for="${id}">${esc(f.label)}</label>
  <p class="field-error" id="${id}-error" hidden></p></div>`;
    }
    if (f.type === 'select') {
        input = `<select id="${id}" data-pointer="${f.p}" ${aria}>${
            f.options.map((o) => `<option>${esc(o)}</option>`).join('')}
          </select>`;
    } else {
        const mode = f.type === 'text' ? '' : ` inputmode="${
            f.type === 'int' ? 'numeric' : 'decimal'}"`;
        input = `<input type="text" id="${id}" data-pointer="${f.p}"${mode}
          autocomplete="off" spellcheck="false" ${aria}>`;
    }
    return `<div class="field"><label for="${id}">${esc(f.label)}${unit}</label>
  ${input}<p class="field-error" id="${id}-error" hidden></p></div>`;
}

// "1 extra load (the pocket's column)", "0 extra loads": what a file's
// count means for part m.
function extraLoads(n, m) {
    return `${n} extra load${n === 1 ? '' : 's'}${
        n === m.extra && n ? ` (${m.extraSays})` : ''}`;
}

function matrixHtml(m) {
    const name = inputId(m.pointer);
    return `<fieldset class="section matrix-fields" id="${m.prefix}-fields">
    <legend>${esc(m.title)}: finite-element influence matrix (optional)</legend>
    <p class="hint">A file of the solver's format (docs/case-format.md,
      <code>machine.deformation</code>) on the case's ${m.part} grid${
          m.extra ? `, with ${esc(extraLoads(m.extra, m))}` : ''}: it is
      hashed here, stored under its SHA-256 and named in the case, with the
      faces elastic. Without one the ${m.part}'s faces are half-spaces.</p>
    <div class="row">
      <div class="field"><label for="${m.prefix}-file">Matrix file</label>
        <input type="file" id="${m.prefix}-file"
          aria-describedby="${m.prefix}-status">
      </div>
      <div class="field matrix-name" id="${m.prefix}-name">
        <label for="${name}">Its SHA-256
          <span class="unit">(64 hex digits)</span></label>
        <input type="text" id="${name}" data-pointer="${m.pointer}"
          autocomplete="off" spellcheck="false"
          aria-describedby="${name}-error">
        <p class="field-error" id="${name}-error" hidden></p>
      </div>
    </div>
    <p id="${m.prefix}-status" class="hint matrix-status" role="status"></p>
  </fieldset>
`;
}

export async function submitView(root, _params, ctx) {
    root.innerHTML = `
<div class="view-head"><h1>Submit a case</h1></div>
<form id="submit-form" novalidate>
  <fieldset class="source">
    <legend>Start from</legend>
    <label><input type="radio" name="source" value="reference"
      id="src-reference" checked> the reference pump: edit its main
      fields</label>
    <label><input type="radio" name="source" value="json" id="src-json">
      a whole case as JSON: paste or upload</label>
  </fieldset>
  <div id="problem" class="problem" role="alert" tabindex="-1" hidden></div>
  <div id="ref-fields">
    <p class="hint">The 75 cm³ pump of the paper (api/examples/reference-75cc.json);
      every field not shown keeps its value there. Pressures are absolute.</p>
    <div class="sections">${SECTIONS.map((s) => `
      <fieldset class="section"><legend>${esc(s.title)}</legend>${
          s.hint ? `<p class="hint">${esc(s.hint)}</p>` : ''}
      ${s.fields.map(fieldHtml).join('')}</fieldset>`).join('')}
    </div>
  </div>
  <div id="json-fields" hidden>
    <div class="field wide">
      <label for="case-json">Case (JSON, docs/case-format.md)</label>
      <textarea id="case-json" rows="18" spellcheck="false"
        aria-describedby="case-json-error"></textarea>
      <div class="field-error" id="case-json-error" hidden></div>
    </div>
    <div class="row">
      <div class="field"><label for="case-file">Upload a file</label>
        <input type="file" id="case-file" accept=".json,application/json">
      </div>
      <div class="field"><label for="case-example">Or load an example</label>
        <select id="case-example"><option value="">choose…</option>${
            EXAMPLES.map(([f, t]) => `<option value="${f}">${esc(t)}</option>`)
                .join('')}</select>
      </div>
    </div>
  </div>
  ${MATRIX_PARTS.map(matrixHtml).join('')}
  <div class="actions">
    <button type="submit" id="submit">Submit</button>
    <span id="submit-status" class="hint" role="status"></span>
  </div>
</form>`;

    const form = root.querySelector('#submit-form');
    const [reference, api] = await Promise.all([
        getJson(REFERENCE, { signal: ctx.signal }),
        getJson(OPENAPI, { signal: ctx.signal })]);
    const fields = SECTIONS.flatMap((s) => s.fields);
    // the optional fields' defaults, from the service's own document
    const defaults = new Map(fields.filter((f) => f.optional)
        .map((f) => [f.p, schemaDefault(api, f.p)]));
    const inputOf = (f) => root.querySelector(`#${CSS.escape(inputId(f.p))}`);
    for (const f of fields) {
        const el = inputOf(f);
        const v = shownValue(f, reference, defaults);
        if (f.type === 'bool')
            el.checked = !!v;
        else
            el.value = toInput(f, v);
    }
    const textarea = root.querySelector('#case-json');
    const enabledBox = root.querySelector(`#${CSS.escape(inputId(ENABLED))}`);

    function mode() {
        return root.querySelector('input[name=source]:checked').value;
    }
    function showMode() {
        root.querySelector('#ref-fields').hidden = mode() !== 'reference';
        root.querySelector('#json-fields').hidden = mode() !== 'json';
        // the pasted case names its matrices itself (an upload writes them)
        root.querySelectorAll('.matrix-name').forEach((el) => {
            el.hidden = mode() !== 'reference';
        });
    }
    root.querySelectorAll('input[name=source]').forEach((r) =>
        r.addEventListener('change', showMode));

    root.querySelector('#case-file').addEventListener('change', async (e) => {
        const file = e.target.files[0];
        if (file)
            textarea.value = await file.text();
    });
    root.querySelector('#case-example').addEventListener('change', async (e) => {
        if (!e.target.value)
            return;
        const resp = await fetch(`/ui/examples/${e.target.value}`);
        textarea.value = await resp.text();
    });

    // The matrix sha is in the case: the reference form's name input, and
    // the pasted case when it is JSON (else it says what to add).
    function useMatrix(m, nameInput, sha) {
        nameInput.value = sha;
        enabledBox.checked = true;
        if (mode() !== 'json')
            return '';
        let c = null;
        try {
            c = JSON.parse(textarea.value);
        } catch (e) {
            // not JSON (yet): the engineer adds the name
        }
        if (!c || typeof c !== 'object' || Array.isArray(c))
            return ` The case above is not a JSON object: set ${m.pointer} `
                + `in it (and ${ENABLED} true).`;
        setAt(c, ENABLED, true);
        setAt(c, m.pointer, sha);
        textarea.value = JSON.stringify(c, null, 1);
        return ' The case above names it.';
    }
    // What the daemon said of a stored file, and whether its extra loads
    // fit part m (else the submission will be refused: said now).
    function storedSays(m, file, sha, { created, info }) {
        const g = info.grid || {};
        const n = info.extra_loads;
        const fits = n === undefined || n === m.extra;
        const text = `${created ? 'Uploaded' : 'Already stored'}: ${
            file.name}, ${info.bytes} bytes, a ${g.kind} grid of ${g.ni}x${
            g.nj} cells, ${extraLoads(n ?? 0, m)}, SHA-256 ${sha}.`;
        if (fits)
            return { text, bad: false };
        return { bad: true, text: `${text} Not a ${m.part}'s matrix: the ${
            m.part} gap needs ${extraLoads(m.extra, m)}, so a case naming it `
            + `there will be refused at ${m.pointer}.` };
    }
    // Part m's file input, name input and status line.
    function wireMatrix(m) {
        const nameInput = root.querySelector(
            `#${CSS.escape(inputId(m.pointer))}`);
        // a typed name is a matrix named too
        nameInput.addEventListener('input', () => {
            if (nameInput.value.trim() !== '')
                enabledBox.checked = true;
        });
        const status = root.querySelector(`#${m.prefix}-status`);
        function says(text, bad = false) {
            status.textContent = text;
            status.classList.toggle('bad', bad);
        }
        let uploads = 0; // only the last file chosen speaks
        root.querySelector(`#${m.prefix}-file`).addEventListener('change',
                                                               async (e) => {
            const file = e.target.files[0];
            const seq = ++uploads;
            if (!file)
                return;
            if (!crypto.subtle) {
                says('This page is not a secure context (HTTPS or '
                    + 'localhost), so the browser cannot hash the file: store '
                    + 'it with curl (docs/service.md) and type its SHA-256.',
                    true);
                return;
            }
            says(`hashing and uploading ${file.name}…`);
            try {
                const bytes = await file.arrayBuffer();
                const sha = hex(await crypto.subtle.digest('SHA-256', bytes));
                const reply = await putMatrix(sha, bytes);
                if (seq !== uploads)
                    return;
                const { text, bad } = storedSays(m, file, sha, reply);
                says(text + useMatrix(m, nameInput, sha), bad);
            } catch (err) {
                if (seq !== uploads)
                    return;
                const p = err.problem || {};
                says(`Not stored${err.status ? ` (HTTP ${err.status})` : ''}: ${
                    p.detail || err.message}`, true);
            }
        });
        return nameInput;
    }
    const matrixNames = MATRIX_PARTS.map(wireMatrix);

    function caseFromFields() {
        const c = structuredClone(reference);
        for (const f of fields) {
            const el = inputOf(f);
            const v = f.type === 'bool' ? el.checked : fromInput(f, el.value);
            // a field the case may lack, left as shown, stays as the case
            // has it (case_form.js)
            if (f.optional && v === shownValue(f, reference, defaults))
                continue;
            setAt(c, f.p, v);
        }
        MATRIX_PARTS.forEach((m, k) => {
            if (matrixNames[k].value !== '')
                setAt(c, m.pointer, matrixNames[k].value);
        });
        return JSON.stringify(c, null, 1);
    }

    function clearErrors() {
        root.querySelectorAll('.field-error').forEach((p) => {
            p.hidden = true;
            p.textContent = '';
        });
        root.querySelectorAll('[aria-invalid]').forEach((el) =>
            el.removeAttribute('aria-invalid'));
        const box = root.querySelector('#problem');
        box.hidden = true;
        box.replaceChildren();
    }

    // The input an error's pointer names: the same pointer, or the first
    // input inside the object or array it names.
    function inputFor(pointer) {
        const all = Array.from(form.querySelectorAll('[data-pointer]'));
        return all.find((el) => el.dataset.pointer === pointer)
            || all.find((el) => el.dataset.pointer.startsWith(pointer + '/'));
    }

    function showErrors(err) {
        const p = err.problem || {};
        const list = p.errors || [];
        const box = root.querySelector('#problem');
        const loose = [];
        let first = null;
        if (mode() === 'json') {
            const out = root.querySelector('#case-json-error');
            const where = p.line ? `line ${p.line}, column ${p.column}: ` : '';
            const items = list.length ? list.map((e) =>
                `<li><code>${esc(e.pointer || e.parameter || '')}</code> ${
                    esc(e.detail)}</li>`).join('')
                : `<li>${esc(where + (p.detail || err.message))}</li>`;
            out.innerHTML = `<ul>${items}</ul>`;
            out.hidden = false;
            textarea.setAttribute('aria-invalid', 'true');
            if (typeof p.offset === 'number')
                textarea.setSelectionRange(p.offset, p.offset);
            first = textarea;
        } else {
            for (const e of list) {
                const el = e.pointer !== undefined && inputFor(e.pointer);
                if (!el) {
                    loose.push(e);
                    continue;
                }
                const msg = root.querySelector(`#${CSS.escape(el.id)}-error`);
                msg.textContent = msg.textContent
                    ? `${msg.textContent}; ${e.detail}` : e.detail;
                msg.hidden = false;
                el.setAttribute('aria-invalid', 'true');
                first = first || el;
            }
            if (!list.length)
                loose.push({ detail: p.detail || err.message });
        }
        if (loose.length || mode() === 'reference') {
            box.innerHTML = `<p>${esc(p.title || 'Not accepted')}${
                err.status ? ` (HTTP ${err.status})` : ''}: ${
                esc(list.length ? `${list.length} field${
                    list.length > 1 ? 's' : ''} to change`
                    : p.detail || err.message)}</p>${loose.length ? `<ul>${
                loose.map((e) => `<li>${e.pointer ? `<code>${
                    esc(e.pointer)}</code> ` : ''}${esc(e.detail)}</li>`)
                    .join('')}</ul>` : ''}`;
            box.hidden = false;
        }
        (first || box).focus();
    }

    let pending = null; // {body, key}: reused only to retry a lost answer
    form.addEventListener('submit', async (e) => {
        e.preventDefault();
        clearErrors();
        const body = mode() === 'reference' ? caseFromFields()
            : textarea.value;
        if (!pending || pending.body !== body)
            pending = { body, key: idempotencyKey() };
        const button = root.querySelector('#submit');
        const status = root.querySelector('#submit-status');
        button.disabled = true;
        status.textContent = 'submitting…';
        try {
            const job = await submitCase(body, pending.key);
            pending = null;
            location.hash = `#/jobs/${job.id}`;
        } catch (err) {
            status.textContent = '';
            if (err instanceof ApiError)
                showErrors(err);
            else
                ctx.banner(`submit: ${err.message}`);
        } finally {
            button.disabled = false;
        }
    });
    const draft = sessionStorage.getItem(DRAFT_KEY);
    if (draft) {
        sessionStorage.removeItem(DRAFT_KEY);
        root.querySelector('#src-json').checked = true;
        textarea.value = draft;
    }
    showMode();
    markReady('new');
}
