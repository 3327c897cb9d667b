// The dashboard's speed in headless Chromium against a real adhpackd:
//  1. first paint of every page and the time to a usable page with 10 000 stored results (seeded
//     by adh_bench_seed_results), cold cache, median of RUNS loads; the plots page's first load
//     (the daemon's caches cold: /v1/points groups and /v1/phase-diagram and /v1/mlp fit 10 000
//     runs) and the median of the next loads, with where its time went (each request's share from
//     Resource Timing, the page's timing marks; the rest is the page's own work). "All plots
//     drawn" is the time from the navigation's start (a new tab, browser cache off) until the
//     three plots are laid out, the MLP verdicts shown and the page marked ready (polled every
//     50 ms), and two animation frames after that: what was drawn is on the screen;
//  2. the packing viewer at 1e5 spheres: load to first frame, and frame time while orbiting.
//     No deposition of 1e5 spheres can run here, so the page is handed a synthetic packing in the
//     daemon's own layout (GET /v1/results/{id}/packing) through request interception: the
//     viewer's code path, buffer size and triangle count are those of a real 1e5-sphere bed;
//  3. the map page (#/map) on a daemon holding the soft campaign's 132 runs (120 on the map;
//     tests/bench/reproduction/campaign_bundle.py, imported with `adhpackd import`): the map's
//     answer, both maps drawn and the drawing's share (the page's timing marks), median of RUNS
//     cold-cache loads, and the switch of both plots to the uncertainty.
// With --before DIR (a bundle of an earlier dashboard, built by server/dashboard/build.mjs) part 1
// runs for that bundle too, in the same run, against the same seeded ledger: before and after. The
// plots page's loads alternate between the two (each bundle served by its own daemon on its own
// copy of the ledger), so a change in the machine's load falls on both alike.
// Prints one line per figure. Usage:
//   node tests/bench/dashboard/dashboard_bench.mjs BUILD_DIR [RUNS] [--before DIR]
//   PARTS=map node tests/bench/dashboard/dashboard_bench.mjs BUILD_DIR [RUNS]   (one part alone)
import { cpSync, mkdtempSync, rmSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launchChromium, startDaemon } from '../../server/dashboard/daemon.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const puppeteer = createRequire(join(here, '../../../server/dashboard/package.json'))('puppeteer-core');
const flag = (name) => { const i = process.argv.indexOf('--' + name); return i > 0 ? process.argv.splice(i, 2)[1] : undefined; };
const before = flag('before');
const build = process.argv[2] || 'build';
const RUNS = Number(process.argv[3] || 5);
const STORED = 10000, SPHERES = 100000;
const ORBIT_STEPS = Number(process.env.ORBIT_STEPS || 20); // mouse moves of one drag
const median = (xs) => { const v = xs.filter(Number.isFinite).sort((a, b) => a - b); return v[Math.floor(v.length / 2)]; };
const ms = (x) => (Number.isFinite(x) ? x.toFixed(0) + ' ms' : '—');

// PARTS=plots (or pages, viewer, map; comma-separated) runs only those parts, for quick comparisons.
const parts = (process.env.PARTS || 'pages,plots,viewer,map').split(',');
const data = mkdtempSync(join(tmpdir(), 'adhpack-dashboard-bench-'));
if (parts.some((p) => p !== 'map')) execFileSync(join(build, 'tests/bench/server/adh_bench_seed_results'), [data, String(STORED)]);
const browser = await launchChromium(puppeteer, process.env.CHROMIUM || '/usr/bin/chromium');

// Every plot drawn: the MLP verdicts shown and every plot laid out (Plotly's _fullLayout where an
// earlier page drew them, the canvas chart's state now); this dashboard also marks the page ready
// once each part is drawn (an earlier one drew the verdicts last).
const plotsDrawn = (marked) => ['plot-phi', 'plot-z', 'plot-phase'].every((id) => document.getElementById(id)?._fullLayout ||
  document.getElementById(id)?.chart) && document.getElementById('mlp-verdicts') && (!marked || document.getElementById('view').dataset.ready === 'true');

async function loadPage(base, hash, ready, arg) {
  const page = await browser.newPage();
  await page.setCacheEnabled(false);
  await page.goto(base + '/' + hash, { waitUntil: 'domcontentloaded' });
  if (typeof ready === 'string') await page.waitForSelector(ready, { timeout: 300000 });
  else await page.waitForFunction(ready, { timeout: 300000, polling: 50 }, arg);
  // Two animation frames: what was drawn is on the screen.
  const t = await page.evaluate(() => new Promise((res) => requestAnimationFrame(() => requestAnimationFrame(() => res({
    fcp: performance.getEntriesByName('first-contentful-paint')[0]?.startTime,
    now: performance.now(),
    rows: document.querySelector('#results-count')?.textContent,
    series: (document.getElementById('plot-phi')?.data || document.getElementById('plot-phi')?.chart?.traces)?.length,
    markers: ['plot-phi', 'plot-z', 'plot-phase'].map((id) => {
      const el = document.getElementById(id);
      return el?.chart ? el.chart.markers : (el?.data || []).filter((t) => /markers/.test(t.mode)).reduce((n, t) => n + t.x.length, 0);
    }).join('/'),
    marks: performance.getEntriesByType('mark').filter((m) => m.name.startsWith('plots:')).map((m) => m.name.slice(6) + ' ' + m.startTime.toFixed(0)).join(', '),
    types: document.getElementById('plot-phi')?.chart ? 'canvas' : 'Plotly ' + [...new Set((document.getElementById('plot-phi')?.data || []).map((d) => d.type))].join(','),
    requests: performance.getEntriesByType('resource').filter((r) => r.name.includes('/v1/'))
      .map((r) => ({ path: new URL(r.name).pathname + new URL(r.name).search, start: r.startTime, end: r.responseEnd })),
  })))));
  await page.close();
  return t;
}

async function pages(label, dashboardDir) {
  const daemon = await startDaemon({ adhpackd: join(build, 'server/adhpackd'), dashboardDir, data, workers: 1 });
  try {
    for (const [hash, ready] of [['#/results', '#results-table tbody tr[data-job]'], ['#/queue', '#view[data-page=queue] table'],
      ['#/submit', '#spec-form']]) {
      const fcp = [], usable = [];
      for (let i = 0; i < RUNS; i++) {
        const t = await loadPage(daemon.base, hash, ready);
        fcp.push(t.fcp);
        usable.push(t.now);
        if (i === 0 && t.rows) console.log(label + ': results table: ' + t.rows);
      }
      console.log(label + ': ' + hash + ' with ' + STORED + ' stored results: first contentful paint ' + ms(median(fcp)) +
        ', page usable ' + ms(median(usable)) + ' (median of ' + RUNS + ', cold cache)');
    }
  } finally {
    await daemon.stop();
  }
}

// The plots page of each bundle ([label, dir]), its loads alternating between them: the first
// load of each meets its daemon's caches cold, the next ones warm. The page is drawn once it is
// marked ready (every part drawn), which a dashboard from 63ea60a on does; MARKED=0 waits for the
// plots' layout alone, for an older --before bundle (Plotly lays out before it has drawn).
const marked = process.env.MARKED !== '0';
async function plots(bundles) {
  const daemons = [], copies = [];
  try {
    for (const [i, [, dir]] of bundles.entries()) {
      const copy = i === 0 ? data : mkdtempSync(join(tmpdir(), 'adhpack-dashboard-bench-'));
      if (i > 0) cpSync(data, copy, { recursive: true }), copies.push(copy);
      daemons.push(await startDaemon({ adhpackd: join(build, 'server/adhpackd'), dashboardDir: dir, data: copy, workers: 1 }));
    }
    const loads = bundles.map(() => []);
    for (let round = 0; round < Math.max(2, RUNS + 1); round++)
      for (const [i] of bundles.entries()) loads[i].push(await loadPage(daemons[i].base, '#/plots', plotsDrawn, marked));
    const share = (t) => t.requests.map((r) => r.path.split('?')[0].replace('/v1/', '') + ' ' + ms(r.end - r.start)).join(', ');
    const last = (t) => Math.max(...t.requests.map((r) => r.end));
    for (const [i, [label]] of bundles.entries()) {
      const [cold, ...warm] = loads[i];
      console.log(label + ': #/plots with ' + STORED + ' stored results, first load (daemon caches cold): first contentful paint ' + ms(cold.fcp) +
        ', all plots drawn ' + ms(cold.now) + ' (' + cold.series + ' φ series, ' + cold.types + ', markers φ/Z/phase ' + cold.markers +
        '; requests: ' + share(cold) + ')' + (cold.marks ? '; marks (ms from navigation): ' + cold.marks : ''));
      console.log(label + ': #/plots warm, median of ' + warm.length + ': first contentful paint ' + ms(median(warm.map((t) => t.fcp))) +
        ', all plots drawn ' + ms(median(warm.map((t) => t.now))) + ' (each: ' + warm.map((t) => t.now.toFixed(0)).join(', ') +
        '), of which after the last answer arrived (reading and drawing) ' + ms(median(warm.map((t) => t.now - last(t)))) +
        ' (requests of one: ' + share(warm[0]) + ')' + (warm[0].marks ? '; its marks (ms from navigation): ' + warm[0].marks : ''));
    }
  } finally {
    for (const d of daemons) await d.stop();
    for (const c of copies) rmSync(c, { recursive: true, force: true });
  }
}

try {
  if (parts.includes('pages')) {
    if (before) await pages('before', before);
    await pages(before ? 'after' : 'this build', join(build, 'dashboard'));
  }
  if (parts.includes('plots')) await plots(before ? [['before', before], ['after', join(build, 'dashboard')]] : [['this build', join(build, 'dashboard')]]);
  if (before && parts.includes('viewer')) await viewer('before', before);
  if (parts.includes('viewer')) await viewer(before ? 'after' : 'this build', join(build, 'dashboard'));
  if (parts.includes('map')) await mapPage('this build', join(build, 'dashboard'));
} finally {
  await browser.close();
  rmSync(data, { recursive: true, force: true });
}

async function viewer(label, dashboardDir) {
  const daemon = await startDaemon({ adhpackd: join(build, 'server/adhpackd'), dashboardDir, data, workers: 1 });
  try {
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
  const runFcp = await page.evaluate(() => performance.getEntriesByName('first-contentful-paint')[0]?.startTime);
  console.log(label + ': viewer, ' + first.spheres + ' spheres drawn as ' + first.drawAs + ' (' + (buf.byteLength / 1e6).toFixed(1) +
    ' MB packing): run page first contentful paint ' + ms(runFcp) + ', navigation to first frame ' + loaded + ' ms, first frame ' + first.frameMs + ' ms; renderer ' + renderer);
  if (process.env.SHOT) await page.screenshot({ path: process.env.SHOT });
  // Orbit: a drag across the canvas; every controls change asks for one frame.
  const orbit = async (as) => {
    const box = await (await page.$('#packing-canvas')).boundingBox();
    const before = Number(await page.$eval('#packing-canvas', (c) => c.dataset.frames));
    const t1 = Date.now(), times = [], ratios = [];
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    for (let i = 0; i < ORBIT_STEPS; i++) {
      await page.mouse.move(box.x + box.width / 2 + 10 * (i + 1), box.y + box.height / 2);
      await page.waitForFunction((f) => Number(document.querySelector('#packing-canvas').dataset.frames) > f, { timeout: 120000 }, before + i);
      const f = await page.$eval('#packing-canvas', (c) => ({ ms: c.dataset.frameMs, ratio: c.dataset.pixelRatio }));
      times.push(Number(f.ms));
      if (f.ratio) ratios.push(f.ratio);
    }
    const framesBeforeUp = Number(await page.$eval('#packing-canvas', (c) => c.dataset.frames));
    await page.mouse.up();
    // The frame after the motion ends (a full-resolution one where the drag was drawn at less).
    await page.waitForFunction((f) => Number(document.querySelector('#packing-canvas').dataset.frames) > f, { timeout: 120000 }, framesBeforeUp)
      .catch(() => {});
    const d = await page.$eval('#packing-canvas', (c) => ({ ...c.dataset }));
    console.log(label + ': viewer orbit, ' + d.spheres + ' spheres as ' + as + ' (' + (d.drawAs === 'points' ? d.points + ' points' : d.triangles + ' triangles') +
      '; pixel ratio while dragging ' + (ratios.length ? [...new Set(ratios)].join('/') : '1') + ', after ' + (d.pixelRatio || '1') + '): median frame ' + median(times).toFixed(0) + ' ms, ' + (1000 * ORBIT_STEPS / (Date.now() - t1)).toFixed(1) + ' frames/s over a ' + ORBIT_STEPS + '-step drag');
  };
  await orbit(first.drawAs);
  await page.select('#draw-as', first.drawAs === 'points' ? 'mesh' : 'points');
  await page.waitForFunction((f) => Number(document.querySelector('#packing-canvas').dataset.frames) > f, { timeout: 600000 }, Number(first.frames) + ORBIT_STEPS);
  await orbit(first.drawAs === 'points' ? 'mesh' : 'points');
  } finally {
    await daemon.stop();
  }
}

// The map page at the soft campaign's size: its own ledger, the campaign imported offline.
async function mapPage(label, dashboardDir) {
  const dir = mkdtempSync(join(tmpdir(), 'adhpack-dashboard-bench-map-'));
  try {
    execFileSync('python3', [join(here, '../reproduction/campaign_bundle.py'), join(dir, 'bundle'), '--sets', 'soft'], { stdio: 'ignore' });
    execFileSync(join(build, 'server/adhpackd'), ['import', join(dir, 'bundle'), '--data', join(dir, 'data')], { stdio: 'ignore' });
    const daemon = await startDaemon({ adhpackd: join(build, 'server/adhpackd'), dashboardDir, data: join(dir, 'data'), workers: 1 });
    try {
      let t0 = performance.now();
      const answer = await (await fetch(daemon.base + '/v1/material-map?points=30')).json();
      console.log(label + ': GET /v1/material-map, first after the import (the group fitted): ' + ms(performance.now() - t0) + ', ' +
        answer.runs.length + ' runs on the map of ' + answer.groups.length + ' group(s)');
      const loads = [];
      let page;
      for (let i = 0; i < RUNS; i++) {
        page = await browser.newPage();
        await page.setCacheEnabled(false);
        await page.goto(daemon.base + '/#/map', { waitUntil: 'domcontentloaded' });
        await page.waitForSelector('#view[data-ready="true"] #map-facts dl', { timeout: 300000 });
        loads.push(await page.evaluate(() => {
          const mark = (n) => performance.getEntriesByName('map:' + n)[0]?.startTime;
          const req = performance.getEntriesByType('resource').find((r) => r.name.includes('/v1/material-map'));
          return { fcp: performance.getEntriesByName('first-contentful-paint')[0]?.startTime, read: mark('read'), drawn: mark('drawn'),
            drawing: Number(document.getElementById('view').dataset.drawMs), request: req ? req.responseEnd - req.startTime : NaN,
            markers: document.querySelectorAll('#map-phi .scatterlayer .point').length };
        }));
        if (i < RUNS - 1) await page.close();
      }
      t0 = performance.now();
      await page.select('#map-show', 'sd');
      await page.waitForSelector('#view[data-ready="true"][data-show="sd"]', { timeout: 300000 });
      const toggle = performance.now() - t0;
      await page.close();
      const m = (k) => ms(median(loads.map((t) => t[k])));
      console.log(label + ': #/map, ' + loads[0].markers + ' markers a panel, median of ' + RUNS + ' (cold cache; ms from navigation): ' +
        'first contentful paint ' + m('fcp') + ', the map\'s request ' + m('request') + ', answer read (Plotly loaded) ' + m('read') +
        ', both maps drawn ' + m('drawn') + ', of which drawing ' + m('drawing') + '; the switch to the uncertainty ' + ms(toggle));
    } finally {
      await daemon.stop();
    }
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}
