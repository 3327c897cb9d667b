// The dashboard's speed in headless Chromium against a real adhpackd:
//  1. first paint and a usable results table with 10 000 stored results (seeded by
//     adh_bench_seed_results), cold cache, median of RUNS loads; the queue page's first paint too;
//  2. the packing viewer at 1e5 spheres: load to first frame, and frame time while orbiting.
//     No deposition of 1e5 spheres can run here, so the page is handed a synthetic packing in the
//     daemon's own layout (GET /v1/results/{id}/packing) through request interception: the
//     viewer's code path, buffer size and triangle count are those of a real 1e5-sphere bed.
// Prints one line per figure. Usage:
//   node tests/bench/dashboard/dashboard_bench.mjs BUILD_DIR [RUNS]
import { mkdtempSync, rmSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launchChromium, startDaemon } from '../../server/dashboard/daemon.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const puppeteer = createRequire(join(here, '../../../server/dashboard/package.json'))('puppeteer-core');
const build = process.argv[2] || 'build';
const RUNS = Number(process.argv[3] || 5);
const STORED = 10000, SPHERES = 100000;
const median = (xs) => { const v = xs.filter(Number.isFinite).sort((a, b) => a - b); return v[Math.floor(v.length / 2)]; };

const data = mkdtempSync(join(tmpdir(), 'adhpack-dashboard-bench-'));
execFileSync(join(build, 'tests/bench/server/adh_bench_seed_results'), [data, String(STORED)]);
const daemon = await startDaemon({ adhpackd: join(build, 'server/adhpackd'), dashboardDir: join(build, 'dashboard'), data, workers: 1 });
const browser = await launchChromium(puppeteer, process.env.CHROMIUM || '/usr/bin/chromium');
try {
  // ---- 1. first paint with 10 000 stored results ----
  for (const [hash, ready] of [['#/results', '#results-table tbody tr[data-job]'], ['#/queue', '#view[data-page=queue] table']]) {
    const fcp = [], usable = [];
    for (let i = 0; i < RUNS; i++) {
      const page = await browser.newPage();
      await page.setCacheEnabled(false);
      await page.goto(daemon.base + '/' + hash, { waitUntil: 'domcontentloaded' });
      await page.waitForSelector(ready, { timeout: 60000 });
      const t = await page.evaluate(() => ({
        fcp: performance.getEntriesByName('first-contentful-paint')[0]?.startTime,
        now: performance.now(),
        rows: document.querySelector('#results-count')?.textContent,
      }));
      fcp.push(t.fcp);
      usable.push(t.now);
      if (i === 0 && t.rows) console.log('results table: ' + t.rows);
      await page.close();
    }
    console.log(hash + ' with ' + STORED + ' stored results: first contentful paint ' + median(fcp).toFixed(0) +
      ' ms, page usable ' + median(usable).toFixed(0) + ' ms (median of ' + RUNS + ', cold cache)');
  }

  // The plots page draws every stored run (10 000 markers in each of three plots): one load.
  {
    const page = await browser.newPage();
    await page.setCacheEnabled(false);
    await page.goto(daemon.base + '/#/plots', { waitUntil: 'domcontentloaded' });
    await page.waitForSelector('#mlp-verdicts', { timeout: 300000 });
    const t = await page.evaluate(() => ({ fcp: performance.getEntriesByName('first-contentful-paint')[0]?.startTime, now: performance.now(),
      series: document.getElementById('plot-phi').data.length }));
    console.log('#/plots with ' + STORED + ' stored results: first contentful paint ' + t.fcp.toFixed(0) + ' ms, all three plots drawn ' +
      t.now.toFixed(0) + ' ms (' + t.series + ' series)');
    await page.close();
  }

  // ---- 2. the viewer at 1e5 spheres ----
  const n = SPHERES, side = 120; // radii: a 120 r_p box, spheres on a jittered cubic lattice of spacing 2.2 r_p
  const buf = new ArrayBuffer(32 + 17 * n), dv = new DataView(buf);
  'ADHPACK1'.split('').forEach((c, i) => dv.setUint8(i, c.charCodeAt(0)));
  const r = 5e-6, perLayer = Math.floor(side / 2.2) ** 2, layers = Math.ceil(n / perLayer);
  dv.setUint32(8, n, true); dv.setUint32(12, 32, true);
  dv.setFloat32(16, side * r, true); dv.setFloat32(20, (layers * 2.2 + 2) * r, true);
  dv.setFloat32(24, 5 * r, true); dv.setFloat32(28, (layers * 2.2 - 5) * r, true);
  const pos = new Float32Array(buf, 32, 3 * n), rad = new Float32Array(buf, 32 + 12 * n, n), z = new Uint8Array(buf, 32 + 16 * n, n);
  const row = Math.floor(side / 2.2);
  let seed = 1;
  const rnd = () => ((seed = (seed * 16807) % 2147483647) / 2147483647);
  for (let i = 0; i < n; i++) {
    const l = Math.floor(i / perLayer), k = i % perLayer;
    pos[3 * i] = ((k % row) * 2.2 + 1.1 + 0.2 * rnd()) * r;
    pos[3 * i + 1] = (Math.floor(k / row) * 2.2 + 1.1 + 0.2 * rnd()) * r;
    pos[3 * i + 2] = (l * 2.2 + 1.1 + 0.2 * rnd()) * r;
    rad[i] = r;
    z[i] = Math.floor(rnd() * 9);
  }
  const id = 999999;
  const job = { id, state: 'succeeded', scene: 'deposition', spec: { scene: 'deposition', particles: { count: n } }, progress: null,
    links: { self: '/v1/jobs/' + id, result: '/v1/results/' + id, packing: '/v1/results/' + id + '/packing' } };
  const page = await browser.newPage();
  await page.setRequestInterception(true);
  page.on('request', (req) => {
    const u = new URL(req.url());
    if (u.pathname === '/v1/jobs/' + id) return req.respond({ status: 200, contentType: 'application/json', body: JSON.stringify(job) });
    if (u.pathname === '/v1/results/' + id) return req.respond({ status: 200, contentType: 'application/json', body: JSON.stringify({ job_id: id, result: {} }) });
    if (u.pathname === '/v1/results/' + id + '/packing') return req.respond({ status: 200, contentType: 'application/vnd.adhpack.packing', body: Buffer.from(buf) });
    return req.continue();
  });
  const t0 = Date.now();
  await page.goto(daemon.base + '/#/run/' + id, { waitUntil: 'domcontentloaded' });
  await page.waitForFunction(() => Number(document.querySelector('#packing-canvas')?.dataset.frames) > 0, { timeout: 600000 });
  const loaded = Date.now() - t0;
  const renderer = await page.evaluate(() => {
    const gl = document.createElement('canvas').getContext('webgl2');
    const ext = gl && gl.getExtension('WEBGL_debug_renderer_info');
    return ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : 'unknown';
  });
  const first = await page.$eval('#packing-canvas', (c) => ({ ...c.dataset }));
  console.log('viewer, ' + first.spheres + ' spheres drawn as ' + first.drawAs + ' (' + (buf.byteLength / 1e6).toFixed(1) +
    ' MB packing): navigation to first frame ' + loaded + ' ms, first frame ' + first.frameMs + ' ms; renderer ' + renderer);
  if (process.env.SHOT) await page.screenshot({ path: process.env.SHOT });
  // Orbit: a drag across the canvas; every controls change asks for one frame.
  const orbit = async (label) => {
    const box = await (await page.$('#packing-canvas')).boundingBox();
    const before = Number(await page.$eval('#packing-canvas', (c) => c.dataset.frames));
    const t1 = Date.now(), times = [];
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    for (let i = 0; i < 20; i++) {
      await page.mouse.move(box.x + box.width / 2 + 10 * (i + 1), box.y + box.height / 2);
      await page.waitForFunction((f) => Number(document.querySelector('#packing-canvas').dataset.frames) > f, { timeout: 120000 }, before + i);
      times.push(Number(await page.$eval('#packing-canvas', (c) => c.dataset.frameMs)));
    }
    await page.mouse.up();
    const d = await page.$eval('#packing-canvas', (c) => ({ ...c.dataset }));
    console.log('viewer orbit, ' + d.spheres + ' spheres as ' + label + ' (' + (d.drawAs === 'points' ? d.points + ' points' : d.triangles + ' triangles') +
      '): median frame ' + median(times).toFixed(0) + ' ms, ' + (20000 / (Date.now() - t1)).toFixed(1) + ' frames/s over a 20-step drag');
  };
  await orbit(first.drawAs);
  await page.select('#draw-as', first.drawAs === 'points' ? 'mesh' : 'points');
  await page.waitForFunction((f) => Number(document.querySelector('#packing-canvas').dataset.frames) > f, { timeout: 600000 }, Number(first.frames) + 20);
  await orbit(first.drawAs === 'points' ? 'mesh' : 'points');
} finally {
  await browser.close();
  await daemon.stop();
  rmSync(data, { recursive: true, force: true });
}
