// The dashboard in a real browser (Debian's headless Chromium driven by puppeteer-core) against a
// real adhpackd with real small jobs. Every step asserts what a user would see:
//   every page loads with no console error; a write without the token is refused in the page;
//   a bad field shows the daemon's own message at that field; the dry run shows an estimate;
//   a deposition submitted from the form reaches `succeeded`; its packing is drawn (pixels that
//   are not background, as many spheres as the run had, rattlers hidden on demand); the results
//   table and the φ(Ad) plot hold the new run; the queue shows a running job's progress and a
//   queued job's position and expected start and finish, lists past sweeps with their points'
//   progress, and cancels both; the plots hover and open a run, read the daemon's grouped points,
//   and draw every one of 2500 stored runs as its own marker (#/plots/bins in bins); a job or sweep
//   expected to take over an hour is queued only after a yes in the page; the log axes label 20
//   as 20 (not "2"); each rattler count says which spheres it counts; under --read-token-required
//   a refused read says a token is needed to read, and entering it reloads the page; the map page
//   shows the daemon's 409 on an empty ledger and, with the soft campaign imported, draws the
//   predicted surfaces and the runs (hover, click to the run, ticks as values, the uncertainty),
//   lists the map groups and shows a small group's 409; the submit form shows what the stored runs
//   expect of its spec as it is edited, and "outside the stored runs" with the reasons beyond them.
// Usage: node dashboard_test.mjs --adhpackd BIN --dashboard DIR [--seeder adh_bench_seed_results] [--chromium BIN]
//        [--screenshots DIR]
// Exit 0: passed; 1: failed; 77: skipped because Chromium cannot start here (ctest's SKIP_RETURN_CODE).
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launchChromium, startDaemon } from './daemon.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const require = createRequire(join(here, '../../../server/dashboard/package.json'));
const puppeteer = require('puppeteer-core');

const arg = (name, fallback) => {
  const i = process.argv.indexOf('--' + name);
  return i > 0 ? process.argv[i + 1] : fallback;
};
const adhpackd = arg('adhpackd');
const dashboardDir = arg('dashboard');
const chromiumPath = arg('chromium', '/usr/bin/chromium');
const shots = arg('screenshots');
const seeder = arg('seeder'); // adh_bench_seed_results: a ledger of BIG runs for the plots page
const BIG = 2500; // runs, each its own (r_p, w, Ad): more than the 2000 markers a plot was binned above
const TOKEN = 'dashboard-test-token';
const STEP_TIMEOUT_MS = 90000;

let passed = 0;
function check(cond, what) {
  if (!cond) throw new Error('FAILED: ' + what);
  passed++;
  console.log('ok   ' + what);
}

if (!existsSync(chromiumPath)) {
  console.log('SKIP: no Chromium at ' + chromiumPath + ' (deploy/install-deps.sh installs the chromium package)');
  process.exit(77);
}
let browser;
try {
  browser = await launchChromium(puppeteer, chromiumPath);
} catch (e) {
  console.log('SKIP: Chromium cannot start here: ' + e.message.split('\n')[0]);
  process.exit(77);
}

const daemon = await startDaemon({ adhpackd, dashboardDir, token: TOKEN });
const api = async (method, path, body, token = TOKEN) => {
  const res = await fetch(daemon.base + path, {
    method, headers: { Authorization: 'Bearer ' + token, ...(body ? { 'Content-Type': 'application/json' } : {}) },
    body: body ? JSON.stringify(body) : undefined,
  });
  return { status: res.status, json: await res.json().catch(() => null) };
};

let failed = false;
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 800 });
  // Console errors fail the test, except the browser's own line for an answer the step expects
  // (the 401 of a write without the token, the 422 of a bad field), and the submit form's
  // predictions that the daemon refuses (no map for the spec yet, no token, a field being typed):
  // the form shows why, which the steps below check.
  const errors = [];
  let expected = [];
  page.on('console', (m) => {
    if (m.type() !== 'error') return;
    const text = m.text();
    if (expected.some((code) => text.includes('status of ' + code))) return;
    if (/\/v1\/predict$/.test(m.location()?.url || '') && /status of (401|409|422)/.test(text)) return;
    errors.push(text);
  });
  page.on('pageerror', (e) => errors.push('page error: ' + e.message));
  // The page's writes, to see which requests a step made.
  const asks = [];
  page.on('request', (r) => { if (r.method() === 'POST') asks.push({ url: r.url(), body: r.postData(), at: Date.now() }); });
  const noErrors = (where) => check(errors.length === 0, 'no console errors on ' + where + (errors.length ? ': ' + errors.join(' | ') : ''));
  // The screenshots of docs/dashboard.md, at the 1280×800 viewport (a whole page where it is longer).
  const shot = async (name, fullPage = false) => {
    if (!shots) return;
    mkdirSync(shots, { recursive: true });
    await page.evaluate(() => window.scrollTo(0, 0));
    await page.screenshot({ path: join(shots, 'dashboard-' + name + '.png'), fullPage });
  };
  // Readable at 1280×800: no page is wider than the window (a wide table scrolls inside its box).
  const fitsWidth = async (where) => {
    const w = await page.evaluate(() => document.documentElement.scrollWidth);
    check(w <= 1280, where + ' fits 1280 px without sideways scrolling (' + w + ' px)');
  };
  const go = async (hash, ready) => {
    await page.goto(daemon.base + '/' + hash, { waitUntil: 'load' });
    await page.waitForSelector(ready, { timeout: STEP_TIMEOUT_MS });
    await fitsWidth(hash);
  };

  // ---- every page loads ----
  await go('#/queue', '#view[data-page=queue] table');
  check((await page.$$eval('header nav a', (as) => as.map((a) => a.textContent))).join(',') === 'Queue,Submit,Results,Plots,Map', 'the navigation names the five pages');
  noErrors('the queue page');
  await go('#/results', '#results-table tbody tr');
  noErrors('the results page (empty ledger)');
  await go('#/plots', '#view[data-ready] #plot-phi canvas');
  noErrors('the plots page (empty ledger)');
  // The map of an empty ledger: the daemon's 409, in its words, and no empty plot.
  expected = [409];
  await go('#/map', '#view[data-ready] #map-status .notice.error');
  const emptyMap = await page.$eval('#map-status', (el) => el.textContent);
  check(/needs 8/.test(emptyMap) && /409/.test(emptyMap) && !(await page.$('#map-phi')),
    'the map page of an empty ledger shows the daemon\'s 409 instead of a plot: "' + emptyMap.slice(0, 120) + '"');
  expected = [];
  noErrors('the map page (empty ledger)');
  await go('#/submit', '#spec-form');
  noErrors('the submit page');
  // A prediction is a POST: without the token the form says so in place of one.
  await page.waitForSelector('#prediction[data-state="none"]', { timeout: STEP_TIMEOUT_MS });
  const noToken = await page.$eval('#prediction', (el) => el.textContent);
  check(/needs a token/.test(noToken), 'without the token the form\'s prediction says a token is needed: "' + noToken + '"');

  // ---- the form comes from the schema ----
  const schema = await (await fetch(daemon.base + '/schemas/v1/job_spec.schema.json')).json();
  const count = await page.$eval('#f-particles-count', (el) => ({ min: el.min, max: el.max, placeholder: el.placeholder }));
  const cp = schema.properties.particles.properties.count;
  check(count.min === String(cp.minimum) && count.max === String(cp.maximum) && count.placeholder === 'default ' + cp.default,
    'particles.count takes its range and default from the schema (' + JSON.stringify(count) + ')');
  check((await page.$eval('label[for=f-particles-radius_um]', (l) => l.textContent)).includes('(µm)'), 'radius_um is labelled in µm');

  // A small real deposition: 50 spheres, draft preset, a released column, 1.5 ms simulated.
  const setField = async (id, value) => {
    await page.$eval(id, (el, v) => { el.value = v; el.dispatchEvent(new Event('input', { bubbles: true })); el.dispatchEvent(new Event('change', { bubbles: true })); }, String(value));
  };
  await setField('#f-particles-count', 50);
  await setField('#f-fidelity-preset', 'draft');
  await setField('#f-deposition-adhesion_number', 10);
  await setField('#f-deposition-box_side_radii', 5);
  await setField('#f-deposition-insertion', 'column');
  await setField('#f-deposition-initial_volume_fraction', 0.3);
  await setField('#f-deposition-max_sim_time_s', 0.0015);
  await setField('#f-seed', 7);

  // ---- a write without the token is refused, in the page ----
  expected = [401];
  await page.click('#btn-submit');
  await page.waitForSelector('#submit-status .notice.error', { timeout: STEP_TIMEOUT_MS });
  const refusal = await page.$eval('#submit-status', (el) => el.textContent);
  check(/401/.test(refusal) && /token/.test(refusal), 'a submission without the token is refused in the page: "' + refusal + '"');
  check((await api('GET', '/v1/jobs')).json.items.length === 0, 'and nothing was queued');
  await shot('token-refused');
  expected = [];

  await page.type('#token-input', TOKEN);
  await page.click('#token-save');
  check((await page.$eval('#token-state', (el) => el.textContent)) === 'token set for this tab', 'the token is kept for this tab');
  check(!page.url().includes(TOKEN) && (await page.evaluate(() => sessionStorage.getItem('adhpack.token'))) === TOKEN,
    'the token lives in sessionStorage, not in the URL');
  // With the token the form asks again: an empty ledger has no map, and the daemon says how many runs it needs.
  await page.waitForFunction(() => /needs 8/.test(document.querySelector('#prediction')?.textContent || ''), { timeout: STEP_TIMEOUT_MS });
  check(true, 'with the token, the prediction says why there is none: "' + (await page.$eval('#prediction-text', (el) => el.textContent)).slice(0, 90) + '"');

  // ---- a bad field shows the daemon's message at that field ----
  expected = [422];
  await setField('#f-particles-count', 0);
  await page.click('#btn-submit');
  await page.waitForSelector('.field.invalid[data-pointer="/particles/count"]', { timeout: STEP_TIMEOUT_MS });
  const shown = await page.$eval('#f-particles-count-error', (el) => el.textContent);
  const bad = await api('POST', '/v1/jobs?dry_run=true', { scene: 'deposition', particles: { count: 0 } });
  const daemonMsg = bad.json.errors.find((e) => e.pointer === '/particles/count').message;
  check(bad.status === 422 && shown === daemonMsg, 'the field shows the daemon\'s own message: "' + shown + '"');
  await shot('submit-error');
  expected = [];
  await setField('#f-particles-count', 50);

  // ---- the dry-run estimate ----
  await page.click('#btn-estimate');
  await page.waitForSelector('#estimate-figures dd', { timeout: STEP_TIMEOUT_MS });
  const est = await page.$eval('#estimate-figures', (el) => el.textContent);
  check(/time step/.test(est) && /expected steps/.test(est) && /expected wall time/.test(est), 'the dry run shows Δt, steps and wall time');
  check((await api('GET', '/v1/jobs')).json.items.length === 0, 'the estimate queued nothing');
  await shot('submit', true);
  noErrors('the submit steps');

  // ---- above an hour, the page asks before it queues (cost.js) ----
  const small = {};
  for (const id of ['#f-particles-count', '#f-fidelity-preset', '#f-deposition-insertion', '#f-deposition-initial_volume_fraction',
    '#f-deposition-max_sim_time_s']) small[id] = await page.$eval(id, (el) => el.value);
  await setField('#f-particles-count', 20000); // the inlet, the standard preset, no time cap: hours
  await setField('#f-fidelity-preset', 'standard');
  for (const id of ['#f-deposition-insertion', '#f-deposition-initial_volume_fraction', '#f-deposition-max_sim_time_s']) await setField(id, '');
  const jobsNow = async () => (await api('GET', '/v1/jobs')).json.items;
  await page.click('#btn-submit');
  await page.waitForSelector('#confirm-box', { timeout: STEP_TIMEOUT_MS });
  const asked = await page.$eval('#confirm-box', (el) => ({ text: el.textContent, wall: Number(el.dataset.wallS) }));
  check(asked.wall > 3600 && /This job is expected to take (\d+ h \d\d min|\d+\.\d days) of wall time/.test(asked.text) && /Submit it\?/.test(asked.text),
    'a job expected to take ' + (asked.wall / 3600).toFixed(1) + ' h asks first, in human units: "' + asked.text.slice(0, 110) + '"');
  check((await jobsNow()).length === 0, 'and nothing is queued while it asks');
  check(/expected wall time/.test(await page.$eval('#estimate-figures', (el) => el.textContent)), 'the estimate beside the form is the one asked about');
  await page.click('#btn-confirm-cancel');
  await page.waitForFunction(() => /Not submitted/.test(document.querySelector('#submit-status')?.textContent || ''), { timeout: 10000 });
  check((await jobsNow()).length === 0, 'Cancel queues nothing');
  await setField('#sweep-ad', '3, 30');
  await setField('#sweep-replicas', 2);
  const sweepClickAt = Date.now();
  await page.click('#btn-sweep');
  await page.waitForSelector('#confirm-box', { timeout: STEP_TIMEOUT_MS });
  const sweepAsked = await page.$eval('#confirm-box', (el) => ({ text: el.querySelector('#confirm-text').textContent, wall: Number(el.dataset.wallS) }));
  check(/^This sweep: 4 jobs, expected to take .* of run time in all/.test(sweepAsked.text), 'a sweep of them asks too: "' + sweepAsked.text.slice(0, 90) + '"');
  // The figure asked about is the daemon's own expansion and sum: the page sent the sweep request
  // itself to POST /v1/sweeps?dry_run=true (and no job dry run), and shows that answer's total.
  const sweepAsks = asks.filter((r) => r.url.endsWith('/v1/sweeps?dry_run=true'));
  check(sweepAsks.length === 1 && !asks.some((r) => r.url.endsWith('/v1/jobs?dry_run=true') && r.at > sweepClickAt),
    'the sweep was estimated in one request, POST /v1/sweeps?dry_run=true');
  const sweepDry = (await api('POST', '/v1/sweeps?dry_run=true', JSON.parse(sweepAsks[0].body))).json;
  check(sweepDry.jobs === 4 && Math.abs(sweepAsked.wall - sweepDry.estimate.wall_time_s) <= 1e-9 * sweepDry.estimate.wall_time_s,
    'the sweep\'s cost is the daemon\'s sweep dry run: ' + sweepAsked.wall.toFixed(0) + ' s against ' + sweepDry.estimate.wall_time_s.toFixed(0) + ' s');
  await page.click('#btn-confirm-cancel');
  check((await jobsNow()).length === 0 && (await api('GET', '/v1/sweeps')).json.items.length === 0, 'and, cancelled, queues nothing');
  await setField('#sweep-ad', '');
  await setField('#sweep-replicas', 1);
  await page.click('#btn-submit');
  await page.waitForSelector('#btn-confirm', { timeout: STEP_TIMEOUT_MS });
  await page.click('#btn-confirm');
  await page.waitForSelector('#submitted-link', { timeout: STEP_TIMEOUT_MS });
  const bigId = Number((await page.$eval('#submitted-link', (a) => a.getAttribute('href'))).split('/').pop());
  check((await api('GET', '/v1/jobs/' + bigId)).json.spec.particles.count === 20000, 'Submit anyway queues it (job ' + bigId + ')');
  await api('DELETE', '/v1/jobs/' + bigId);
  for (const [id, v] of Object.entries(small)) await setField(id, v);
  noErrors('the confirmation steps');

  // ---- submit; the run reaches succeeded ----
  await page.click('#btn-submit');
  await page.waitForSelector('#submitted-link', { timeout: STEP_TIMEOUT_MS });
  const jobId = Number((await page.$eval('#submitted-link', (a) => a.getAttribute('href'))).split('/').pop());
  const job = (await api('GET', '/v1/jobs/' + jobId)).json;
  check(job.spec.particles.count === 50 && job.spec.fidelity.preset === 'draft' && job.spec.deposition.insertion === 'column',
    'the daemon holds job ' + jobId + ' with the form\'s values');

  // ---- the sweep builder: axes × replicas from the same form ----
  await setField('#sweep-ad', '3, 30');
  await setField('#sweep-replicas', 2);
  check((await page.$eval('#sweep-count', (el) => el.textContent)) === '4 jobs', 'the sweep builder counts 2 Ad × 2 replicas = 4 jobs');
  await page.click('#btn-sweep');
  await page.waitForFunction(() => /Sweep \d+/.test(document.querySelector('#submit-status')?.textContent || ''), { timeout: STEP_TIMEOUT_MS });
  const sweepId = Number((await page.$eval('#submit-status', (el) => el.textContent)).match(/Sweep (\d+)/)[1]);
  const sweep = (await api('GET', '/v1/sweeps/' + sweepId)).json;
  const sweepSpecs = await Promise.all(sweep.jobs.map(async (j) => (await api('GET', '/v1/jobs/' + j.id)).json.spec));
  check(sweep.jobs.length === 4 && sweepSpecs.map((sp) => sp.deposition.adhesion_number + '/' + sp.seed).sort().join(',') === '3/7,3/8,30/7,30/8',
    'sweep ' + sweepId + ' holds Ad 3 and 30, seeds 7 and 8, each with the form\'s spec');
  for (const j of sweep.jobs) await api('DELETE', '/v1/jobs/' + j.id);
  await page.goto(daemon.base + '/#/run/' + jobId, { waitUntil: 'load' });
  await page.waitForSelector('#run-state [data-state=succeeded]', { timeout: STEP_TIMEOUT_MS });
  check(true, 'job ' + jobId + ' reached succeeded on its run page');
  await page.waitForSelector('#run-uncertainty');
  const presetShown = await page.$eval('#run-uncertainty', (dl) => dl.textContent);
  check(/draft \(presets of \d{4}-\d{2}-\d{2}[a-z]?\)/.test(presetShown), 'the run page names the preset and its table\'s revision: ' + presetShown.slice(0, 60));
  const pageText = await page.$eval('body', (b) => b.textContent);
  check(/Tabor parameter \(JKR holds above 1\)\s*[\d.]+/.test(pageText) && /U0 \/ sticking speed\s*[\d.]+/.test(pageText),
    'the run page shows the contact regime (Tabor parameter, U0 over the sticking speed)');

  // ---- the viewer draws the packing ----
  await page.waitForFunction(() => Number(document.querySelector('#packing-canvas')?.dataset.frames) > 0, { timeout: STEP_TIMEOUT_MS });
  const packing = new Uint8Array(await (await fetch(daemon.base + '/v1/results/' + jobId + '/packing')).arrayBuffer());
  const n = new DataView(packing.buffer).getUint32(8, true);
  const z = packing.slice(32 + 16 * n, 32 + 17 * n);
  const rattlers = z.filter((v) => v < 2).length;
  const drawn = await page.$eval('#packing-canvas', (c) => ({ ...c.dataset }));
  check(n === 50 && Number(drawn.spheres) === n, 'the viewer draws all ' + n + ' spheres (drew ' + drawn.spheres + ')');
  check(Number(drawn.triangles) >= n * Number(drawn.trianglesPerSphere), 'the renderer drew ' + drawn.triangles + ' triangles, at least ' + n + ' × ' + drawn.trianglesPerSphere);
  const readPixels = () => page.$eval('#packing-canvas', (c) => {
    const t = document.createElement('canvas');
    t.width = c.width; t.height = c.height;
    const g = t.getContext('2d');
    g.drawImage(c, 0, 0);
    const d = g.getImageData(0, 0, t.width, t.height).data;
    let lit = 0;
    const colours = new Set();
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - 0x10) + Math.abs(d[i + 1] - 0x14) + Math.abs(d[i + 2] - 0x18) > 24) lit++;
      colours.add((d[i] >> 3) << 10 | (d[i + 1] >> 3) << 5 | d[i + 2] >> 3);
    }
    return { lit: lit / (d.length / 4), colours: colours.size };
  });
  const pixels = await readPixels();
  check(pixels.lit > 0.01 && pixels.colours > 20, 'the canvas is not blank: ' + (100 * pixels.lit).toFixed(1) + ' % of pixels lit, ' + pixels.colours + ' colours');
  // Two rattler counts, each saying which spheres it counts (they differ: the slab's, the bed's).
  const figures = await page.$eval('#run-figures', (el) => el.textContent);
  const countsLine = await page.$eval('#packing-counts', (el) => el.textContent);
  check(figures.includes('rattlers in the slab (Z < 2)') && countsLine.includes(rattlers + ' rattlers in the whole bed (Z < 2)'),
    'the result panel counts the slab\'s rattlers, the viewer the whole bed\'s: "' + countsLine + '"');
  const legend = await page.$$eval('#packing-legend [data-z]', (els) => els.map((e) => Number(e.dataset.z)));
  check(legend.length > 0 && legend.every((v) => z.includes(v)), 'the legend lists the contact numbers present (' + legend.join(', ') + ')');
  await fitsWidth('the run page');
  // Every control of the viewer is reached with Tab alone, in order, the picture included.
  await page.evaluate(() => document.querySelector('header a.brand').focus());
  const reached = new Set();
  for (let i = 0; i < 40; i++) {
    await page.keyboard.press('Tab');
    const id = await page.evaluate(() => document.activeElement?.id || '');
    if (id) reached.add(id);
  }
  const controls = ['colour-by', 'hide-rattlers', 'show-slab', 'zoom-in', 'zoom-out', 'reset-view', 'packing-canvas'];
  check(controls.every((c) => reached.has(c)), 'Tab reaches every viewer control: ' + controls.filter((c) => reached.has(c)).join(', '));
  // The keyboard turns and zooms the picture: each key asks for a new frame.
  const framesAt = () => page.$eval('#packing-canvas', (c) => Number(c.dataset.frames));
  let before = await framesAt();
  await page.focus('#packing-canvas');
  await page.keyboard.down('Shift');
  await page.keyboard.press('ArrowLeft');
  await page.keyboard.up('Shift');
  await page.keyboard.press('+');
  await page.waitForFunction((f) => Number(document.querySelector('#packing-canvas').dataset.frames) >= f + 1, { timeout: 10000 }, before);
  check(true, 'Shift+arrow and + on the focused picture redraw it');
  before = await framesAt();
  await page.click('#zoom-out');
  await page.waitForFunction((f) => Number(document.querySelector('#packing-canvas').dataset.frames) > f, { timeout: 10000 }, before);
  check(true, 'the zoom-out button redraws it');
  await page.click('#reset-view');
  await page.click('#hide-rattlers');
  await page.waitForFunction((want) => document.querySelector('#packing-canvas').dataset.spheres === String(want), { timeout: 10000 }, n - rattlers);
  check(true, 'hiding rattlers draws ' + (n - rattlers) + ' spheres (' + rattlers + ' have Z < 2)');
  await page.click('#hide-rattlers');
  // Drawn as point sprites (the default from 50 000 spheres): one point per sphere, still lit.
  check((await page.$eval('#draw-as', (el) => el.value)) === 'mesh', 'a small bed is drawn as meshes by default');
  await page.select('#draw-as', 'points');
  await page.waitForFunction((want) => { const d = document.querySelector('#packing-canvas').dataset; return d.drawAs === 'points' && d.points === String(want); }, { timeout: 10000 }, n);
  const spritePixels = await readPixels();
  check(spritePixels.lit > 0.01, 'drawn as points: ' + n + ' points, ' + (100 * spritePixels.lit).toFixed(1) + ' % of pixels lit');
  await page.select('#draw-as', 'mesh');
  await page.select('#colour-by', 'height');
  await page.waitForSelector('#packing-legend .bar', { timeout: 10000 });
  check(true, 'colour by height shows a height scale');
  await page.select('#colour-by', 'z');
  await page.waitForFunction((want) => document.querySelector('#packing-canvas').dataset.spheres === String(want), { timeout: 10000 }, n);
  await shot('run');
  noErrors('the run page');

  // ---- results and plots hold the new run ----
  await go('#/results', '#results-table tbody tr[data-job="' + jobId + '"]');
  const row = await page.$eval('#results-table tbody tr[data-job="' + jobId + '"]', (tr) => tr.textContent);
  check(row.includes('deposition') && row.includes('draft'), 'the results table lists job ' + jobId + ': ' + row.slice(0, 80));
  await page.click('#results-table th:nth-child(3) button');
  check((await page.$eval('#results-table th:nth-child(3)', (th) => th.getAttribute('aria-sort'))) === 'ascending', 'the table sorts by Ad');
  await setField('#f-ad-min', 11);
  check((await page.$$('#results-table tbody tr[data-job]')).length === 0, 'filtering Ad ≥ 11 hides the run (Ad 10)');
  await setField('#f-ad-min', '');
  await setField('#f-preset', 'draft');
  check((await page.$$('#results-table tbody tr[data-job]')).length === 1, 'filtering by preset draft shows it');
  await shot('results');
  noErrors('the results page');
  await page.evaluate(() => performance.clearResourceTimings()); // the page is one document: only the plots page's requests
  await go('#/plots', '#view[data-ready] #mlp-verdicts');
  const traces = await page.$eval('#plot-phi', (el) => el.chart.traces.map((t) => ({ x: t.x, y: t.y, ids: t.ids })));
  const phi = (await api('GET', '/v1/results/' + jobId)).json.phi;
  check(typeof phi === 'number', 'the run measured φ = ' + phi);
  const at = traces.map((t) => t.ids.findIndex((ids) => ids.includes(jobId)));
  const k = at.findIndex((i) => i >= 0);
  check(k >= 0 && traces[k].x[at[k]] === 10 && Math.abs(traces[k].y[at[k]] - phi) < 1e-9,
    'the φ(Ad) plot holds job ' + jobId + ' at Ad 10, φ ' + phi);
  check((await page.evaluate(() => performance.getEntriesByType('resource').map((r) => new URL(r.name).pathname)))
    .filter((u) => u.startsWith('/v1/')).sort().join(' ') === '/v1/mlp /v1/phase-diagram /v1/points',
  'the plots page reads the daemon\'s grouped points (GET /v1/points), the phase diagram and the MLP check, and no results CSV');
  // Hovering the run's marker names it; a click opens its run page.
  const spot = await page.evaluate((k, i) => document.getElementById('plot-phi').chart.at(k, i), k, at[k]);
  await page.mouse.move(spot.x, spot.y);
  await page.waitForSelector('#plot-phi .chart-tip:not([hidden])', { timeout: 10000 });
  const tip = await page.$eval('#plot-phi .chart-tip', (el) => el.innerText);
  check(tip.includes('run #' + jobId) && tip.includes('Ad 10') && tip.includes('click: its run page'), 'hovering the run\'s marker names it: ' + tip.replace(/\n/g, ' | '));
  await page.mouse.click(spot.x, spot.y);
  await page.waitForFunction((id) => location.hash === '#/run/' + id, { timeout: 10000 }, jobId);
  check(true, 'a click on the marker opens the run page of job ' + jobId);
  await page.goBack();
  await page.waitForSelector('#view[data-ready] #mlp-verdicts', { timeout: STEP_TIMEOUT_MS });
  // Every tick label of the log Ad axis reads as its value: 20 as 20, not as the digit 2.
  const ticks = await page.$eval('#plot-phi', (el) => el.chart.xTicks);
  check(ticks.length >= 2 && ticks.every((t) => Math.abs(Number(t.text.replace('\u2212', '-')) - t.value) <= 1e-6 * t.value),
    'the log Ad axis labels each tick with its value: ' + ticks.map((t) => t.text).join(', '));
  const stored = await page.$eval('#plot-phase', (el) => {
    const t = el.chart.traces.find((tr) => tr.name === 'stored runs');
    return t.ids.map((ids, i) => ({ ids, hover: t.hover(i) }));
  });
  check(stored.some((p) => p.ids.includes(jobId) && p.hover.startsWith('#' + jobId)), 'the phase diagram holds the run');
  await shot('plots', true);
  noErrors('the plots page');
  // #/plots/bins draws bins whatever the size: the run's bin holds it alone, at its own Ad and φ.
  await go('#/plots/bins', '#view[data-ready] #mlp-verdicts');
  const binned = await page.$eval('#plot-phi', (el) => el.chart.traces.map((t) => ({ x: t.x, y: t.y, text: t.text, ids: t.ids })));
  check(binned.some((t) => t.x.some((x, i) => Math.abs(x - 10) < 1e-9 && Math.abs(t.y[i] - phi) < 1e-9 && t.text[i].startsWith('1 point, Ad 10') &&
    t.ids[i].includes(jobId))), 'binned, the φ(Ad) plot has the bin of Ad 10 holding the run alone: ' + JSON.stringify(binned.map((t) => t.text)).slice(0, 120));
  const cloud = await page.$eval('#plot-phase', (el) => el.chart.traces.find((t) => t.name === 'stored runs (binned)').text);
  check(cloud.length === 1 && cloud[0] === '1 run: #' + jobId, 'the binned phase diagram holds the run: ' + cloud.join(' | '));
  check((await page.$eval('#bin-note', (el) => el.textContent)).includes('bins a decade of Ad'), 'the page says the plots are binned');
  noErrors('the plots page, binned');

  // ---- the queue: progress of a running job, position of a queued one, cancel ----
  const long = { scene: 'deposition', seed: 11, particles: { count: 2000 }, fidelity: { preset: 'standard' }, deposition: { adhesion_number: 10 } };
  const queuedSweep = (await api('POST', '/v1/sweeps', { base: long, label: 'two seeds', axes: { replicas: 2 } })).json;
  const [a, b] = queuedSweep.jobs.map((j) => j.id);
  await go('#/queue', '#view[data-page=queue] tr[data-job="' + b + '"]');
  await page.waitForSelector('tr[data-sweep="' + queuedSweep.id + '"]', { timeout: 10000 });
  const sweepRow = await page.$eval('tr[data-sweep="' + queuedSweep.id + '"]', (tr) => tr.textContent);
  check(sweepRow && sweepRow.includes('two seeds'), 'the queue lists sweep ' + queuedSweep.id + ' with its label and counts: ' + sweepRow);
  await page.waitForSelector('tr[data-job="' + a + '"] progress', { timeout: STEP_TIMEOUT_MS });
  const pos = await page.$eval('tr[data-job="' + b + '"] td', (td) => td.textContent);
  check(pos === '1', 'job ' + b + ' waits at queue position 1');
  // Its expected start and finish: the daemon's forecast (the running job's ETA, then its own
  // estimate's wall time), shown in the row.
  await page.waitForFunction((id) => document.querySelector('tr[data-job="' + id + '"]')?.dataset.wallS, { timeout: STEP_TIMEOUT_MS }, b);
  const queuedRow = await page.$eval('tr[data-job="' + b + '"]', (tr) => ({ ...tr.dataset, start: tr.querySelector('.expected-start').textContent,
    finish: tr.querySelector('.expected-finish').textContent }));
  const estimate = (await api('POST', '/v1/jobs?dry_run=true', { ...long, seed: 12 })).json.estimate.wall_time_s;
  check(Number(queuedRow.wallS) === estimate && Math.abs(Number(queuedRow.finishInS) - Number(queuedRow.startInS) - estimate) <= 1e-6 * estimate,
    'job ' + b + ' is expected to run its estimate\'s ' + estimate.toFixed(0) + ' s: start "' + queuedRow.start + '", finish "' + queuedRow.finish + '"');
  check(/^in \d/.test(queuedRow.finish), 'its expected finish reads as a time from now: ' + queuedRow.finish);
  // Past sweeps are listed too: the sweep builder's sweep, all of its jobs cancelled above.
  const past = await page.$eval('tr[data-sweep="' + sweepId + '"]', (tr) => ({ state: tr.dataset.state, text: tr.textContent }));
  check(past.state === 'finished' && past.text.includes('2 of 2 finished, 0 succeeded'),
    'the queue lists past sweep ' + sweepId + ' with its points\' progress: ' + past.text);
  await page.waitForFunction((id) => Number(document.querySelector('tr[data-job="' + id + '"] progress')?.value) > 0, { timeout: STEP_TIMEOUT_MS }, a);
  const prog = await page.$eval('tr[data-job="' + a + '"]', (tr) => tr.textContent);
  check(/%/.test(prog), 'job ' + a + ' shows live progress: ' + prog.slice(0, 90));
  await shot('queue');
  await page.$eval('tr[data-job="' + b + '"] button', (el) => el.click());
  await page.$eval('tr[data-job="' + a + '"] button', (el) => el.click());
  const ended = async (id) => { for (let i = 0; i < 200; i++) { const s = (await api('GET', '/v1/jobs/' + id)).json.state; if (s === 'cancelled') return true; await new Promise((r) => setTimeout(r, 100)); } return false; };
  check(await ended(a) && await ended(b), 'the Cancel buttons cancelled both jobs');
  noErrors('the queue page');

  // ---- the material map and the form's prediction, with the soft campaign imported ----
  const bundleOf = (sets) => {
    const dir = join(daemon.dir, 'bundle-' + sets);
    execFileSync('python3', [join(here, '../../bench/reproduction/campaign_bundle.py'), dir, '--sets', sets], { stdio: 'ignore' });
    const manifest = JSON.parse(readFileSync(join(dir, 'manifest.json')));
    const files = {};
    for (const f of manifest.files) files[f.path] = readFileSync(join(dir, f.path)).toString('base64');
    return { manifest, files };
  };
  const imported = await api('POST', '/v1/import', bundleOf('soft'));
  check(imported.status === 200 && imported.json.imported === 132, 'the soft campaign\'s 132 runs are imported (' + imported.status + ')');
  const mapAnswer = (await api('GET', '/v1/material-map?points=30')).json;
  await go('#/map', '#view[data-ready] #map-facts dl');
  // Drawn from a fresh load (the navigations above change the hash alone), for its time.
  await page.reload({ waitUntil: 'load' });
  await page.waitForSelector('#view[data-ready] #map-facts dl', { timeout: STEP_TIMEOUT_MS });
  const mapDrawn = await page.evaluate(() => performance.getEntriesByName('map:drawn')[0]?.startTime);
  const mapRender = await page.$eval('#view', (v) => Number(v.dataset.drawMs));
  const drawn2 = await page.$eval('#map-phi', (el) => ({
    lattice: el.data[0].x.length, values: el.data[0].marker.color, size: el.data[0].marker.size,
    runs: el.data[1].customdata, runText: el.data[1].text, markers: el.querySelectorAll('.scatterlayer .point').length,
    width: el._fullLayout.xaxis._length }));
  check(drawn2.lattice === 900 && drawn2.values.every((v) => v > 0 && v < 0.74) && drawn2.markers === 900 + mapAnswer.runs.length,
    'the φ map draws the 30 × 30 predicted surface and the runs: ' + drawn2.markers + ' markers, cells ' + drawn2.size + ' px (page drawn ' +
    Math.round(mapDrawn) + ' ms after the page\'s load began, ' + mapRender + ' ms of it drawing)');
  check(drawn2.size * 30 >= drawn2.width, 'the surface\'s squares cover the plot\'s width (' + drawn2.size + ' px × 30 ≥ ' + Math.round(drawn2.width) + ' px)');
  check(JSON.stringify([...drawn2.runs].sort((a, b) => a - b)) === JSON.stringify(mapAnswer.runs.map((r) => r.job_id).sort((a, b) => a - b)) && mapAnswer.runs.length === 120,
    'the measured runs on the map are the daemon\'s 120 runs of the group');
  const someRun = mapAnswer.runs[0];
  const someText = drawn2.runText[drawn2.runs.indexOf(someRun.job_id)];
  check(someText.startsWith('run #' + someRun.job_id + '<br>φ ') && /Z [\d.]+<br>Ad [\d.]+, a0\/R [\d.]+/.test(someText), 'a run\'s hover names its job, φ, Z, Ad and a0/R: ' + someText);
  const zValues = await page.$eval('#map-z', (el) => el.data[0].marker.color);
  check(zValues.length === 900 && Math.abs(zValues[0] - mapAnswer.surface.z_mean[0][0]) < 1e-12, 'the Z map draws the predicted Z surface');
  for (const axis of ['x', 'y']) {
    const t = await page.$$eval('#map-phi .' + axis + 'tick text', (ts, a) => ts.map((e) => ({ text: e.textContent, v: e.__data__?.x })), axis);
    check(t.length >= 2 && t.every((e) => Math.abs(Number(e.text.replace('\u2212', '-')) - 10 ** e.v) <= 1e-6 * 10 ** e.v),
      'the map\'s log ' + (axis === 'x' ? 'Ad' : 'a0/R') + ' axis labels each tick with its value: ' + t.map((e) => e.text).join(', '));
  }
  const titles = await page.$$eval('#map-phi .g-xtitle, #map-phi .g-ytitle', (ts) => ts.map((e) => e.textContent));
  check(titles.length === 2 && titles.every((e) => /dimensionless/.test(e)), 'the axes are labelled with their units: ' + titles.join(' | '));
  const groupsShown = await page.$$eval('#map-group option', (os) => os.map((o) => ({ value: o.value, text: o.textContent, selected: o.selected })));
  check(groupsShown.length === mapAnswer.groups.length && groupsShown[0].selected && groupsShown[0].value === mapAnswer.group && groupsShown[0].text.endsWith('(120 runs)'),
    'the group selector lists the daemon\'s groups, the largest chosen: ' + groupsShown.map((g) => g.text).join(' | '));
  await page.select('#map-show', 'sd');
  await page.waitForSelector('#view[data-ready][data-show="sd"]', { timeout: STEP_TIMEOUT_MS });
  const sdShown = await page.$eval('#map-phi', (el) => el.data[0].marker.color);
  check(Math.abs(sdShown[0] - mapAnswer.surface.phi_latent_sd[0][0]) < 1e-12, 'the uncertainty toggle colours the map by the latent sd');
  await shot('map');
  noErrors('the map page');
  // The next runs: the panel asks GET /v1/suggest with its fields, shows the daemon's points, and
  // queues them as one sweep from the answer's own sweep body (cancelled at once: they are real runs).
  const suggestWant = (await api('GET', '/v1/suggest?n=2&radius_um=5&work_of_adhesion_mJ_m2=30&replicas=1')).json;
  await page.$eval('#suggest-n', (el) => { el.value = '2'; });
  await page.$eval('#suggest-replicas', (el) => { el.value = '1'; });
  await page.click('#suggest-go');
  await page.waitForSelector('#suggest-out[data-points="2"] #suggest-table tbody tr', { timeout: STEP_TIMEOUT_MS });
  const suggestedAd = await page.$$eval('#suggest-table tbody tr', (trs) => trs.map((tr) => Number(tr.children[0].textContent)));
  check(suggestedAd.length === 2 && suggestedAd.every((ad, i) => Math.abs(ad / suggestWant.points[i].adhesion_number - 1) < 1e-3),
    'the next-runs panel shows the daemon\'s two suggested points: Ad ' + suggestedAd.join(', '));
  await page.click('#suggest-queue');
  await page.waitForFunction(() => document.querySelector('#suggest-out')?.dataset.sweep || document.querySelector('#suggest-confirm'),
    { timeout: STEP_TIMEOUT_MS });
  if (await page.$('#suggest-confirm')) await page.click('#suggest-confirm');
  await page.waitForSelector('#suggest-out[data-sweep]', { timeout: STEP_TIMEOUT_MS });
  const suggestedSweep = (await api('GET', '/v1/sweeps/' + await page.$eval('#suggest-out', (el) => el.dataset.sweep))).json;
  for (const j of suggestedSweep.jobs) await api('DELETE', '/v1/jobs/' + j.id);
  const suggestedE = await Promise.all(suggestedSweep.jobs.map(async (j) => (await api('GET', '/v1/jobs/' + j.id)).json.spec.material.youngs_modulus_Pa));
  check(suggestedSweep.jobs.length === 2 && suggestedE.every((e, i) => Math.abs(e / suggestWant.points[i].youngs_modulus_Pa - 1) < 1e-9),
    'queued from the panel, the sweep holds the suggested points (E ' + suggestedE.map((e) => e.toPrecision(3)).join(', ') + ' Pa)');
  noErrors('the next-runs panel');
  // A click on a run opens its page (replicas sit on one spot: any run under the pointer). The
  // campaign's runs come without their snapshots, so their run pages' packing requests are 404s.
  await page.$eval('#map-phi', (el) => el.scrollIntoView({ block: 'center' }));  // the next-runs panel scrolled it away
  const target = await page.evaluate(() => {
    const el = document.querySelector('#map-phi');
    const xa = el._fullLayout.xaxis, ya = el._fullLayout.yaxis, r = el.querySelector('.nsewdrag').getBoundingClientRect();
    const t = el.data[1];
    const px = t.x.map((x, i) => [r.left + xa.l2p(Math.log10(x)), r.top + ya.l2p(Math.log10(t.y[i]))]);
    const at = px[Math.floor(px.length / 2)];
    return { x: at[0], y: at[1], ids: t.customdata.filter((id, i) => Math.hypot(px[i][0] - at[0], px[i][1] - at[1]) < 3) };
  });
  expected = [404];
  await page.mouse.move(target.x, target.y);
  await page.mouse.click(target.x, target.y);
  await page.waitForFunction(() => /^#\/run\/\d+$/.test(location.hash), { timeout: 10000 });
  const opened = Number((await page.evaluate(() => location.hash)).split('/').pop());
  await page.waitForFunction(() => /could not be read|No packing stored/.test(document.querySelector('section[aria-label="Packing viewer"]')?.textContent || ''),
    { timeout: STEP_TIMEOUT_MS });
  check(target.ids.includes(opened), 'clicking a run on the map opens its run page: #' + opened + ' (under the pointer: #' + target.ids.join(', #') + ')');
  expected = [];
  // Another set brings groups of six runs each: listed, and one shows the daemon's 409.
  check((await api('POST', '/v1/import', bundleOf('unknowns'))).status === 200, 'the unknowns set is imported beside it');
  const groups = (await api('GET', '/v1/material-map?points=2')).json.groups;
  await go('#/map', '#view[data-ready] #map-facts dl');
  check((await page.$$eval('#map-group option', (os) => os.length)) === groups.length && groups.length > 2,
    'the group selector lists all ' + groups.length + ' groups');
  const smallGroup = groups.filter((g) => g.runs < 8).sort((p, q) => q.runs - p.runs)[0];
  expected = [409];
  await page.select('#map-group', smallGroup.group);
  await page.waitForSelector('#view[data-ready] #map-status .notice.error', { timeout: STEP_TIMEOUT_MS });
  const smallSaid = await page.$eval('#map-status', (el) => el.textContent);
  check(/needs 8/.test(smallSaid) && (await page.$eval('#map-group', (el) => el.value)) === smallGroup.group && !(await page.$('#map-phi')),
    'a group of ' + smallGroup.runs + ' runs shows the daemon\'s 409: "' + smallSaid.slice(0, 100) + '"');
  expected = [];
  noErrors('the map page of a small group');

  // The form shows the prediction before anything is queued: inside the map, then beyond it.
  await go('#/submit', '#spec-form');
  const soft = { '#f-particles-count': 1000, '#f-fidelity-preset': 'standard', '#f-deposition-box_side_radii': '', '#f-particles-radius_um': 5,
    '#f-material-youngs_modulus_Pa': 1e8, '#f-material-work_of_adhesion_mJ_m2': 30, '#f-deposition-adhesion_number': 10 };
  for (const [id, v] of Object.entries(soft)) await setField(id, v);
  const softSpec = { scene: 'deposition', particles: { count: 1000, radius_um: 5 }, fidelity: { preset: 'standard' },
    material: { youngs_modulus_Pa: 1e8, work_of_adhesion_mJ_m2: 30 }, deposition: { adhesion_number: 10 } };
  const want = (await api('POST', '/v1/predict', softSpec)).json;
  await page.waitForSelector('#prediction[data-state="inside"]', { timeout: STEP_TIMEOUT_MS });
  const inside = await page.$eval('#prediction-text', (el) => el.textContent);
  const m = inside.match(/^expected φ ([\d.]+) ± ([\d.]+), Z ([\d.]+) ± ([\d.]+) \(from (\d+) stored runs\)$/);
  check(m && Math.abs(Number(m[1]) - want.phi.mean) <= Number(m[2]) / 2 && Math.abs(Number(m[3]) - want.z_mean.mean) <= Number(m[4]) / 2 &&
    Number(m[5]) === want.map.runs, 'a spec inside the map: "' + inside + '"');
  await setField('#f-deposition-adhesion_number', 3000);
  await page.waitForSelector('#prediction[data-state="outside"]', { timeout: STEP_TIMEOUT_MS });
  await shot('submit-prediction');
  const outside = await page.$eval('#prediction-outside', (el) => [...el.querySelectorAll('li')].map((li) => li.textContent));
  const wantOut = (await api('POST', '/v1/predict', { ...softSpec, deposition: { adhesion_number: 3000 } })).json;
  check(wantOut.inside_map === false && JSON.stringify(outside) === JSON.stringify(wantOut.outside_reasons),
    'beyond the stored runs the form says "outside the stored runs" with the daemon\'s reasons: ' + outside.join(' | '));
  check((await api('GET', '/v1/jobs?state=queued')).json.items.length === 0, 'and nothing was queued for either');
  noErrors('the submit page\'s prediction');

  // ---- a large ledger: the plots draw every one of its runs as its own marker, none binned away ----
  if (seeder) {
    const bigData = mkdtempSync(join(tmpdir(), 'adhpack-dashboard-big-'));
    execFileSync(seeder, [bigData, String(BIG)], { stdio: 'ignore' });
    const big = await startDaemon({ adhpackd, dashboardDir, data: bigData });
    try {
      const tab = await browser.newPage();
      await tab.setViewport({ width: 1280, height: 800 });
      await tab.goto(big.base + '/#/plots', { waitUntil: 'load' });
      await tab.waitForSelector('#view[data-ready] #mlp-verdicts', { timeout: STEP_TIMEOUT_MS });
      // Each plot's points and the runs they name (Plotly's traces, el.data, where an older page drew them).
      const drawn = await tab.evaluate(() => ['plot-phi', 'plot-z', 'plot-phase'].map((id) => {
        const el = document.getElementById(id);
        const traces = (el.chart ? el.chart.traces : el.data || []).filter((t) => /stored runs|r_p|all runs/.test(t.name));
        const runs = new Set();
        for (const t of traces)
          for (const i of t.ids ? t.ids.flat() : (t.text || []).flatMap((x) => [...String(x).matchAll(/#(\d+)/g)].map((m) => m[1]))) runs.add(Number(i));
        return { id, points: traces.reduce((n, t) => n + t.x.length, 0), runs: runs.size, every: runs.size > 0 && Math.max(...runs) };
      }));
      for (const d of drawn)
        check(d.points === BIG && d.runs === BIG && d.every === BIG, d.id + ' draws every one of the ' + BIG + ' stored runs as its own marker, ' +
          'each naming its run (' + d.points + ' markers, ' + d.runs + ' runs named)');
      check(!(await tab.$('#bin-note')), 'and says nothing of bins: none are drawn');
      await tab.close();
    } finally {
      await big.stop();
      rmSync(bigData, { recursive: true, force: true });
    }
  } else console.log('skip: no --seeder (adh_bench_seed_results is built with the benchmarks): the plots of ' + BIG + ' runs are not checked');

  // ---- a daemon that needs the token to read: the page says so, and reads again once it is in ----
  const closed = await startDaemon({ adhpackd, dashboardDir, token: TOKEN, extraArgs: ['--read-token-required'] });
  try {
    for (const [hash, ready] of [['#/results', '#results-table'], ['#/queue', '#view[data-page=queue] .muted']]) {
      const tab = await browser.newPage(); // a tab of its own: no token in its sessionStorage
      await tab.setViewport({ width: 1280, height: 800 });
      await tab.goto(closed.base + '/' + hash, { waitUntil: 'load' });
      await tab.waitForSelector('#view .notice.error', { timeout: STEP_TIMEOUT_MS });
      const said = await tab.$eval('#view .notice.error', (el) => el.textContent);
      check(/needs a token to read/.test(said) && !/for writes/.test(said), hash + ' without the token says a token is needed to read: "' + said + '"');
      await tab.type('#token-input', TOKEN);
      await tab.click('#token-save');
      await tab.waitForFunction((sel) => document.querySelector(sel) && !document.querySelector('#view .notice.error'), { timeout: STEP_TIMEOUT_MS }, ready);
      check(tab.url().endsWith(hash), 'entering the token clears the error and reads ' + hash + ' again, without leaving it');
      await tab.close();
    }
  } finally {
    await closed.stop();
  }
  console.log(passed + ' passed, 0 failed');
} catch (e) {
  failed = true;
  console.log(e.stack || String(e));
  console.log(passed + ' passed, 1 failed');
  console.log('daemon log: ' + daemon.log);
} finally {
  await browser.close();
  await daemon.stop({ keep: failed });
}
process.exit(failed ? 1 : 0);
