// A real `adhpackd serve` for the API tests: a free loopback port, a temporary data directory, a
// token file (mode 600) and a wait for GET /readyz 200. The same steps as
// tests/server/dashboard/daemon.mjs, without the dashboard, with --read-token-required on demand.
import { spawn } from 'node:child_process';
import { chmodSync, mkdtempSync, openSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

/** @returns {Promise<number>} a port no one listens on now */
export function freePort() {
  return new Promise((resolve, reject) => {
    const s = createServer();
    s.once('error', reject);
    s.listen(0, '127.0.0.1', () => {
      const address = s.address();
      const port = typeof address === 'object' && address ? address.port : 0;
      s.close(() => resolve(port));
    });
  });
}

/**
 * @param {{adhpackd: string, token?: string, readTokenRequired?: boolean, workers?: number}} options
 */
export async function startDaemon({ adhpackd, token, readTokenRequired = false, workers = 1 }) {
  const dir = mkdtempSync(join(tmpdir(), 'adhpack-api-'));
  const port = await freePort();
  const args = ['serve', '--listen', '127.0.0.1:' + port, '--data', dir, '--workers', String(workers),
    '--drain-timeout', '1', '--log-level', 'warn'];
  if (token) {
    const file = join(dir, 'token');
    writeFileSync(file, token + '\n');
    chmodSync(file, 0o600);
    args.push('--token-file', file);
  }
  if (readTokenRequired) args.push('--read-token-required');
  const log = join(dir, 'daemon.log');
  const out = openSync(log, 'a');
  const child = spawn(adhpackd, args, { stdio: ['ignore', out, out] });
  process.once('exit', () => child.exitCode === null && child.kill('SIGKILL'));  // never outlive the test
  const base = 'http://127.0.0.1:' + port;
  const tail = () => readFileSync(log, 'utf8').split('\n').slice(-20).join('\n');
  /** @param {string} why */
  const fail = (why) => {
    const text = why + ':\n' + tail();
    if (child.exitCode === null) child.kill('SIGKILL');  // a daemon left running would keep node (and ctest) waiting
    rmSync(dir, { recursive: true, force: true });
    return new Error(text);
  };
  const deadline = Date.now() + 20000;
  for (;;) {
    if (child.exitCode !== null) throw fail('adhpackd exited at start (' + child.exitCode + ')');
    try {
      if ((await fetch(base + '/readyz', { signal: AbortSignal.timeout(2000) })).status === 200) break;
    } catch {}
    if (Date.now() > deadline) throw fail('adhpackd did not become ready in 20 s');
    await new Promise((r) => setTimeout(r, 100));
  }
  return {
    base, port, dir, log, tail,
    /** SIGTERM, then SIGKILL after 5 s. @returns {Promise<string>} how it ended: 'exit 0' is a clean stop */
    async stop() {
      let how = child.exitCode !== null ? 'exited early (' + child.exitCode + ')' : '';
      if (!how) {
        const done = new Promise((r) => child.once('exit', r));
        child.kill('SIGTERM');
        await Promise.race([done, new Promise((r) => setTimeout(r, 5000))]);
        if (child.exitCode === null && child.signalCode === null) {
          child.kill('SIGKILL');
          how = 'killed: no exit 5 s after SIGTERM';
        } else {
          how = child.exitCode !== null ? 'exit ' + child.exitCode : 'signal ' + child.signalCode;
        }
      }
      const last = how === 'exit 0' ? '' : tail();
      rmSync(dir, { recursive: true, force: true });
      if (last) console.error('adhpackd ' + how + '; its log:\n' + last);
      return how;
    },
  };
}
