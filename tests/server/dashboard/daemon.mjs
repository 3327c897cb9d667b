// Starting a real `adhpackd serve` for the browser test and the dashboard benchmark: a free
// loopback port, a temporary data directory, a token file, and a wait for /readyz.
import { spawn } from 'node:child_process';
import { mkdtempSync, openSync, rmSync, writeFileSync, chmodSync } from 'node:fs';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

export function freePort() {
  return new Promise((resolve, reject) => {
    const s = createServer();
    s.once('error', reject);
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });
}

// `extraArgs`: more flags for `adhpackd serve` (--read-token-required, say).
export async function startDaemon({ adhpackd, dashboardDir, token, data, workers = 1, extraArgs = [] }) {
  const dir = data || mkdtempSync(join(tmpdir(), 'adhpack-dashboard-'));
  const port = await freePort();
  const args = ['serve', '--listen', '127.0.0.1:' + port, '--data', dir, '--workers', String(workers),
    '--drain-timeout', '1', '--log-level', 'warn', '--dashboard-dir', dashboardDir, ...extraArgs];
  if (token) {
    const file = join(dir, 'token');
    writeFileSync(file, token + '\n');
    chmodSync(file, 0o600);
    args.push('--token-file', file);
  }
  const log = join(dir, 'daemon.log');
  const out = openSync(log, 'a');
  const child = spawn(adhpackd, args, { stdio: ['ignore', out, out] });
  const base = 'http://127.0.0.1:' + port;
  const deadline = Date.now() + 20000;
  for (;;) {
    if (child.exitCode !== null) throw new Error('adhpackd exited at start; see ' + log);
    try {
      if ((await fetch(base + '/readyz')).ok) break;
    } catch {}
    if (Date.now() > deadline) throw new Error('adhpackd did not become ready; see ' + log);
    await new Promise((r) => setTimeout(r, 100));
  }
  return {
    base, port, dir, log, child,
    async stop({ keep = false } = {}) {
      if (child.exitCode === null) {
        const done = new Promise((r) => child.once('exit', r));
        child.kill('SIGTERM');
        await Promise.race([done, new Promise((r) => setTimeout(r, 5000))]);
        if (child.exitCode === null) child.kill('SIGKILL');
      }
      if (!keep && !data) rmSync(dir, { recursive: true, force: true });
    },
  };
}

// Chromium from Debian (deploy/install-deps.sh installs it), headless, software WebGL
// (SwiftShader) so the viewer draws on a machine without a GPU.
export async function launchChromium(puppeteer, executablePath) {
  return puppeteer.launch({
    executablePath,
    headless: true,
    args: ['--no-sandbox', '--disable-dev-shm-usage', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
      '--window-size=1280,800', '--hide-scrollbars', '--disable-gpu-sandbox'],
    defaultViewport: { width: 1280, height: 800 },
  });
}
