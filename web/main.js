// main.js: the page's entry: the router (hash routes, so the daemon
// serves one document for every view), the token box, the error banner.
//
// Routes:
//   #/                 the jobs (jobs_view.js)
//   #/new              submit a case (submit_view.js)
//   #/jobs/ID          one job (job_view.js)
//   #/compare/ID,ID,…  two or more jobs side by side (compare_view.js)
//   #/studies          the studies (studies_view.js)
//   #/studies/ID       one study: progress, plots or map (study_view.js)
//   #/designs          the design database (designs_view.js)
//   #/designs/ID       one design: revisions, diff, jobs, studies
//
// A view is a function (root, params, ctx) that draws into root and may
// return a cleanup; ctx.signal aborts when the view is left, which ends
// its event streams and fetches.

import { setToken, token } from './api.js';
import { clear as clearPlots, clearReady } from './inspect.js';
import { jobsView } from './jobs_view.js';
import { submitView } from './submit_view.js';
import { jobView } from './job_view.js';
import { compareView } from './compare_view.js';
import { studiesView } from './studies_view.js';
import { studyView } from './study_view.js';
import { designsView, designView } from './designs_view.js';

const ROUTES = [
    [/^#?\/?$/, jobsView],
    [/^#\/jobs\/?$/, jobsView],
    [/^#\/new$/, submitView],
    [/^#\/jobs\/([A-Za-z0-9_.-]+)$/, jobView],
    [/^#\/compare\/([A-Za-z0-9_.,-]+)$/, compareView],
    [/^#\/studies\/?$/, studiesView],
    [/^#\/studies\/([A-Za-z0-9_.-]+)$/, studyView],
    [/^#\/designs\/?$/, designsView],
    [/^#\/designs\/([A-Za-z0-9_.-]+)$/, designView],
];

let current = null; // {abort, cleanup}

export function banner(text) {
    const b = document.getElementById('banner');
    b.textContent = text || '';
    b.hidden = !text;
}

async function route() {
    if (current) {
        current.abort.abort();
        if (typeof current.cleanup === 'function')
            current.cleanup();
        current = null;
    }
    clearPlots();
    clearReady();
    banner('');
    const root = document.getElementById('view');
    root.replaceChildren();
    const hash = location.hash || '#/';
    const abort = new AbortController();
    current = { abort, cleanup: null };
    for (const [re, view] of ROUTES) {
        const m = re.exec(hash);
        if (!m)
            continue;
        document.querySelectorAll('nav a').forEach((a) => {
            a.toggleAttribute('aria-current',
                              a.getAttribute('href') === hash
                              || (hash === '#/' && a.id === 'nav-jobs'));
        });
        try {
            const entry = current;
            const cleanup = await view(root, m.slice(1),
                                       { signal: abort.signal, banner });
            if (entry === current)
                entry.cleanup = cleanup;
            else if (typeof cleanup === 'function')
                cleanup();
        } catch (e) {
            // a 401 has already asked for a token (setupToken)
            if (!abort.signal.aborted && e.status !== 401)
                banner(`${e.message}${e.status ? ` (HTTP ${e.status})` : ''}`);
        }
        return;
    }
    root.innerHTML = '<h1>Not here</h1><p><a href="#/">Back to the jobs</a></p>';
}

function setupToken() {
    const box = document.getElementById('token-box');
    const form = document.getElementById('token-form');
    const input = document.getElementById('token-input');
    const summary = box.querySelector('summary');
    const show = () => {
        summary.textContent = token() ? 'Token (set)' : 'Token';
    };
    show();
    form.addEventListener('submit', (e) => {
        e.preventDefault();
        setToken(input.value.trim());
        input.value = '';
        box.open = false;
        show();
        route();
    });
    document.getElementById('token-forget').addEventListener('click', () => {
        setToken('');
        input.value = '';
        show();
        route();
    });
    // With auth on, the first call without a (valid) token answers 401:
    // open the box and say why, rather than show an empty page.
    window.addEventListener('swashgap:unauthorized', (e) => {
        box.open = true;
        banner(`The daemon needs a bearer token: ${e.detail.detail || ''} `
               + 'Paste one under Token (swashgap token create --role '
               + 'submit prints one).');
        input.focus();
    });
}

setupToken();
window.addEventListener('hashchange', route);
route();
