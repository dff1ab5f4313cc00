// daemon.mjs: the real daemon for the browser tests: build/swashgap serve
// on a loopback port chosen by the kernel (--port 0, the URL read back
// from --ready-file), a fresh SQLite file in a temp dir, real local
// workers. No mocks: the page talks to exactly what `make run` starts.

import { spawn, execFileSync } from 'node:child_process';
import { mkdtempSync, openSync, readFileSync, existsSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';

export const ROOT = resolve(new URL('../..', import.meta.url).pathname);
export const BUILD = resolve(ROOT, process.env.SWASHGAP_BUILD || 'build');
export const BIN = join(BUILD, 'swashgap');

const alive = new Set();
process.on('exit', () => alive.forEach((p) => p.kill('SIGKILL')));

// Starts the daemon with extra serve options; resolves to {url, db, dir,
// log, stop()}. beforeStart(db) runs first (e.g. to make a token).
export async function startDaemon(args = [], beforeStart) {
    const dir = mkdtempSync(join(tmpdir(), 'swashgap-browser-'));
    const db = join(dir, 'swashgap.db');
    const ready = join(dir, 'ready');
    const log = join(dir, 'daemon.log');
    if (beforeStart)
        beforeStart(db);
    const out = openSync(log, 'a');
    const proc = spawn(BIN, ['serve', '--listen', '127.0.0.1', '--port', '0',
                             '--db', db, '--ready-file', ready,
                             '--no-request-log', ...args],
                       { stdio: ['ignore', out, out] });
    alive.add(proc);
    const t0 = Date.now();
    while (!existsSync(ready) || !readFileSync(ready, 'utf8').trim()) {
        if (proc.exitCode !== null)
            throw new Error(`swashgap serve exited with ${proc.exitCode}: ${
                readFileSync(log, 'utf8')}`);
        if (Date.now() - t0 > 15000)
            throw new Error('swashgap serve did not start in 15 s');
        await new Promise((r) => setTimeout(r, 20));
    }
    const url = readFileSync(ready, 'utf8').trim();
    return {
        url, db, dir, log, proc,
        async stop() {
            if (proc.exitCode === null) {
                const done = new Promise((r) => proc.once('exit', r));
                proc.kill('SIGTERM');
                const timer = setTimeout(() => proc.kill('SIGKILL'), 15000);
                await done;
                clearTimeout(timer);
            }
            alive.delete(proc);
            if (!process.env.SWASHGAP_KEEP)
                rmSync(dir, { recursive: true, force: true });
        },
    };
}

// `swashgap token create` on the database: the token it prints.
export function makeToken(db, role) {
    const out = execFileSync(BIN, ['token', 'create', '--role', role,
                                   '--db', db], { encoding: 'utf8' });
    const m = /swg_[A-Za-z0-9_]+/.exec(out);
    if (!m)
        throw new Error(`no token in: ${out}`);
    return m[0];
}

// The API from the test's side (node's fetch): what the page is checked
// against.
export function client(url, token) {
    const headers = token ? { Authorization: `Bearer ${token}` } : {};
    return {
        async get(path) {
            const r = await fetch(url + path, { headers });
            if (!r.ok)
                throw new Error(`GET ${path}: ${r.status} ${await r.text()}`);
            return r.json();
        },
        async submit(caseJson) {
            const r = await fetch(url + '/v1/jobs', {
                method: 'POST', body: typeof caseJson === 'string' ? caseJson
                    : JSON.stringify(caseJson),
                headers: { ...headers, 'Content-Type': 'application/json' },
            });
            if (r.status !== 202)
                throw new Error(`submit: ${r.status} ${await r.text()}`);
            return (await r.json()).id;
        },
        async waitFor(id, states, timeoutMs = 60000) {
            const t0 = Date.now();
            for (;;) {
                const j = await this.get(`/v1/jobs/${id}`);
                if (states.includes(j.state))
                    return j;
                if (Date.now() - t0 > timeoutMs)
                    throw new Error(`job ${id} still ${j.state}`);
                await new Promise((r) => setTimeout(r, 100));
            }
        },
    };
}

export function readCase(rel) {
    return JSON.parse(readFileSync(join(ROOT, rel), 'utf8'));
}
