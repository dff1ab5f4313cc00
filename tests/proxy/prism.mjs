// prism.mjs: Stoplight Prism as a validating proxy in front of a daemon
// (`prism proxy api/openapi.json <daemon>` on a loopback port the kernel
// picks), and a client that sends every request through it and reads
// back what Prism found wrong.
//
// What Prism 5.14 does (read in its source, @stoplight/prism-http-server
// and prism-core, and seen on the wire): without --errors it forwards
// every request, the invalid ones too, and hands back the daemon's answer
// unchanged, adding a header `sl-violations` that lists, as JSON, each
// violation of the request (location starts with "request") and of the
// response ("response"), with its severity, code and message; a request
// whose path and method the document lacks is forwarded with the warning
// "Selected route not found". With --errors it would answer an invalid
// request itself (422, or 401 for security) without forwarding it, and
// replace a response with an error severity violation by its own
// problem: both hide what the daemon said, so the header, which keeps
// the daemon's status and body and names each violation, is the signal.
// Prism cuts the header at 8 KiB ("Too many violations! ..."): that is
// reported as it is.
//
// The limits of Prism 5.14 the tests work within (api_fuzz.test.mjs sends
// what they cover to the daemon directly):
// - a JSON request body is parsed by Prism and re-serialized with
//   JSON.stringify before it is forwarded, and one that does not parse
//   is answered by Prism itself (400 `invalid_json`, not problem+json):
//   the daemon's malformed-json 400 cannot be reached through it;
// - any other body, request or response, is read as UTF-8 text and
//   forwarded re-encoded, so bytes that are not UTF-8 arrive changed (an
//   influence matrix of real doubles reaches the daemon with another
//   SHA-256). The test's matrix is a valid file whose every byte is ASCII;
// - a path with a malformed percent escape (`/v1/jobs/%`, `%zz`) ends the
//   proxy: uri-template-lite's decodeURIComponent throws a URIError that
//   nothing catches, and every later request is refused;
// - a Content-Type that does not parse as a media type (300 x's) gets
//   Prism's own 500;
// - an event stream that has not ended is never forwarded: Prism reads
//   the daemon's whole answer first (no headers within 3 s of a queued
//   job's /events, where the daemon sends them at once);
// - a large body that the daemon refuses from its headers alone (413,
//   and 415 or 401 too) ends in a reset while Prism still sends it, and
//   Prism answers its own 500 (`write ECONNRESET`).

import { spawn } from 'node:child_process';
import { openSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { ROOT } from '../browser/daemon.mjs';

export const PRISM = join(ROOT, 'tools/openapi-proxy/node_modules/.bin/prism');
const DOC = join(ROOT, 'api/openapi.json');

const alive = new Set();
process.on('exit', () => alive.forEach((p) => p.kill('SIGKILL')));

// Starts the proxy in front of upstream (the daemon's URL), its log in
// logFile; resolves to {url, log, stop()} once Prism says it listens.
export async function startPrism(upstream, logFile) {
    const out = openSync(logFile, 'a');
    const proc = spawn(PRISM, ['proxy', DOC, upstream, '--host', '127.0.0.1',
                               '--port', '0'],
                       { stdio: ['ignore', out, out] });
    alive.add(proc);
    const t0 = Date.now();
    let m;
    for (;;) {
        m = /Prism is listening on (http:\/\/[0-9.:]+)/.exec(
            readFileSync(logFile, 'utf8'));
        if (m)
            break;
        if (proc.exitCode !== null)
            throw new Error(`prism exited with ${proc.exitCode}: ${
                readFileSync(logFile, 'utf8')}`);
        if (Date.now() - t0 > 30000)
            throw new Error('prism did not start in 30 s');
        await new Promise((r) => setTimeout(r, 50));
    }
    return {
        url: m[1], log: logFile,
        async stop() {
            if (proc.exitCode === null) {
                const done = new Promise((r) => proc.once('exit', r));
                proc.kill('SIGTERM');
                await done;
            }
            alive.delete(proc);
        },
    };
}

// The violations of one answer: [{location, severity, code, message}],
// or one entry holding the raw header if Prism cut it.
export function violationsOf(res) {
    const h = res.headers.get('sl-violations');
    if (!h)
        return [];
    try {
        return JSON.parse(h);
    } catch {
        return [{ location: ['header'], severity: 'Error', code: 'cut',
                  message: h }];
    }
}
