// The dashboard's data logic without a browser (node --test): the CSV reader, the plots' series
// (mean, standard error over replicas, fidelity bound in quadrature, the grouping fallback), the
// packing decoder against the layout of server/http/packing.hpp, and the cost of a submission
// that decides whether the submit form asks first (cost.js, the rule of client/cost.hpp).
import assert from 'node:assert/strict';
import test from 'node:test';
import { parseCsv } from '../../../server/dashboard/src/csv.js';
import { decodePacking } from '../../../server/dashboard/src/packing.js';
import { binAd, binCloud, grouping, logAxisTicks, MAX_SERIES, pointCount, seriesOf } from '../../../server/dashboard/src/series.js';
import { CONFIRM_ABOVE_S, costKey, costOf, costText, humanDuration, sweepSpecs } from '../../../server/dashboard/src/cost.js';

const HEADER = 'job_id,scene,ad,radius_um,work_of_adhesion_mJ_m2,fidelity,phi,z_mean,phi_fidelity_bound\r\n';

test('the CSV reader keeps quoted commas, doubled quotes and each row\'s line', () => {
  const t = parseCsv('a,b\r\n"x,y",2\r\n3,"q""r"\r\n');
  assert.deepEqual(t.columns, ['a', 'b']);
  assert.deepEqual(t.items.map((r) => [r.a, r.b]), [['x,y', '2'], ['3', 'q"r']]);
  assert.equal(t.items[0]._line, '"x,y",2\r\n');
  const fast = parseCsv(HEADER + '7,deposition,10,5,30,draft,0.5,4,0.035\r\n8,deposition,,5,30,draft,,,\r\n');
  assert.equal(fast.items.length, 2);
  assert.equal(fast.items[1].ad, '');
  assert.equal(fast.header + fast.items.map((r) => r._line).join(''), HEADER + '7,deposition,10,5,30,draft,0.5,4,0.035\r\n8,deposition,,5,30,draft,,,\r\n');
});

test('replicas of one (r_p, w, Ad) are one point: mean, standard error and bound in quadrature', () => {
  const rows = parseCsv(HEADER +
    '1,deposition,10,5,30,draft,0.50,4,0.035\r\n' +
    '2,deposition,10,5,30,draft,0.52,4,0.035\r\n' +
    '3,deposition,10,5,30,draft,0.54,4,0.035\r\n' +
    '4,deposition,1,5,30,draft,0.60,5,0.035\r\n' +
    '5,deposition,10,1,30,draft,0.40,3,\r\n' +
    '6,pull_off,,,,,,,\r\n').items;
  const series = seriesOf(rows, 'phi', 'phi_fidelity_bound');
  assert.deepEqual(series.map((s) => s.name), ['r_p 1 µm, w 30 mJ/m²', 'r_p 5 µm, w 30 mJ/m²']);
  const s5 = series[1];
  assert.deepEqual(s5.x, [1, 10]);
  assert.ok(Math.abs(s5.y[1] - 0.52) < 1e-12);
  const sem = Math.sqrt(((0.02 ** 2) * 2) / 2 / 3); // sample sd 0.02, n = 3
  assert.ok(Math.abs(s5.error_y.array[1] - Math.hypot(sem, 0.035)) < 1e-12, String(s5.error_y.array[1]));
  assert.equal(s5.error_y.array[0], 0.035); // one run: the bound alone
  assert.equal(series[0].error_y.array[0], 0); // no bound recorded, one run: no error claimed
  assert.match(s5.text[1], /#1, #2, #3/);
});

test('more (r_p, w) pairs than a legend can hold fall back to series per r_p, then to one', () => {
  const many = (radii) => parseCsv(HEADER + Array.from({ length: 3 * MAX_SERIES }, (_, i) =>
    `${i + 1},deposition,${i + 1},${radii(i)},${10 + i},draft,0.5,4,0.03\r\n`).join('')).items;
  const perRadius = many((i) => [1, 5, 10][i % 3]);
  assert.equal(grouping(perRadius), 'r');
  const s = seriesOf(perRadius, 'phi', 'phi_fidelity_bound');
  assert.equal(s.length, 3);
  assert.equal(s.reduce((n, t) => n + t.x.length, 0), 3 * MAX_SERIES); // every (r_p, w, Ad) still its own point
  const allRadii = many((i) => i + 1);
  assert.equal(grouping(allRadii), 'all');
  assert.equal(seriesOf(allRadii, 'phi', 'phi_fidelity_bound').length, 1);
});

test('the packing decoder reads the daemon\'s layout and refuses a truncated or foreign buffer', () => {
  const n = 3, buf = new ArrayBuffer(32 + 17 * n), dv = new DataView(buf);
  [...'ADHPACK1'].forEach((c, i) => dv.setUint8(i, c.charCodeAt(0)));
  dv.setUint32(8, n, true); dv.setUint32(12, 32, true);
  dv.setFloat32(16, 1e-4, true); dv.setFloat32(20, 2e-4, true); dv.setFloat32(24, NaN, true); dv.setFloat32(28, NaN, true);
  for (let i = 0; i < 3 * n; i++) dv.setFloat32(32 + 4 * i, i * 1e-6, true);
  for (let i = 0; i < n; i++) { dv.setFloat32(32 + 12 * n + 4 * i, 5e-6, true); dv.setUint8(32 + 16 * n + i, i + 2); }
  const p = decodePacking(buf);
  assert.equal(p.n, 3);
  assert.ok(Math.abs(p.boxSide - 1e-4) < 1e-10 && Number.isNaN(p.slabMin));
  assert.ok(Math.abs(p.position[7] - 7e-6) < 1e-12);
  assert.deepEqual([...p.z], [2, 3, 4]);
  assert.throws(() => decodePacking(buf.slice(0, 40)), /truncated/);
  const other = buf.slice(0);
  new DataView(other).setUint8(0, 0x58);
  assert.throws(() => decodePacking(other), /not an adhpack packing/);
});

test('points are counted per (r_p, w, Ad), and series can be made without hover text', () => {
  const rows = parseCsv(HEADER + '1,deposition,10,5,30,draft,0.5,4,\r\n2,deposition,10,5,30,draft,0.6,4,\r\n3,deposition,1,5,30,draft,0.6,4,\r\n4,pull_off,,,,,,,\r\n').items;
  assert.equal(pointCount(rows), 2, 'two replicas of Ad 10 are one point');
  const [s] = seriesOf(rows, 'phi', 'phi_fidelity_bound', 'rw', { text: false });
  assert.deepEqual(s.x, [1, 10]);
  assert.deepEqual(s.text, []);
});

test('the CSV reader builds only the columns asked for', () => {
  const t = parseCsv(HEADER + '7,deposition,10,5,30,draft,0.5,4,0.035\r\n', ['job_id', 'phi']);
  assert.deepEqual(Object.keys(t.items[0]).sort(), ['job_id', 'phi']);
  assert.equal(t.items[0].phi, '0.5');
  assert.equal(t.columns.length, 9, 'the header still names every column');
});

test('binned in log Ad: the mean of a bin\'s points, its standard error and largest error in quadrature', () => {
  // Ad 1.0 and 1.2 share the bin [1, 10^0.1); Ad 10 is alone in [10, 10^1.1).
  const t = binAd({ name: 's', x: [1, 1.2, 10], y: [0.5, 0.6, 0.3], error_y: { array: [0.01, 0.02, 0.03] }, text: [] }, 10);
  assert.equal(t.x.length, 2);
  assert.ok(Math.abs(t.x[0] - Math.sqrt(1.2)) < 1e-12, 'geometric mean of the bin\'s Ad');
  assert.ok(Math.abs(t.y[0] - 0.55) < 1e-12);
  const sem = Math.sqrt(((0.05 ** 2) * 2) / 1 / 2); // sample sd of 0.5, 0.6 over sqrt(2)
  assert.ok(Math.abs(t.error_y.array[0] - Math.hypot(sem, 0.02)) < 1e-12, String(t.error_y.array[0]));
  assert.ok(Math.abs(t.x[1] - 10) < 1e-12);
  assert.equal(t.y[1], 0.3);
  assert.equal(t.error_y.array[1], 0.03, 'one point: its own error');
  assert.match(t.text[0], /^2 points, Ad 1–1\.26/);
});

test('a cloud in a grid: one marker per occupied cell at the mean of its points, named by its runs', () => {
  const c = binCloud([0, 0.01, 0.02, 2], [0, 0.01, 0.02, 2], [1, 2, 3, 4], 2);
  assert.equal(c.x.length, 2, 'cells [0, 1) and [1, 2] of each axis: two are occupied');
  const first = c.text.findIndex((t) => t.startsWith('3 runs'));
  assert.ok(Math.abs(c.x[first] - 0.01) < 1e-12 && Math.abs(c.y[first] - 0.01) < 1e-12);
  assert.equal(c.text[first], '3 runs, e.g. #1, #2, #3');
  assert.equal(c.text[1 - first], '1 run: #4');
  assert.ok(c.size[first] > c.size[1 - first], 'more runs, a bigger marker');
});

test('the cost of a submission: human units, a sweep expanded as the daemon does, one dry run per point', async () => {
  assert.equal(CONFIRM_ABOVE_S, 3600);
  assert.equal(humanDuration(45), '45 s');
  assert.equal(humanDuration(750), '12 min 30 s');
  assert.equal(humanDuration(3600), '1 h 00 min');
  assert.equal(humanDuration(7500), '2 h 05 min');
  assert.equal(humanDuration(3 * 86400), '3.0 days');
  assert.equal(humanDuration(NaN), 'an unknown time');
  const base = { scene: 'deposition', seed: 5, label: 'x', deposition: { adhesion_number: 3, velocity_m_s: 0.5 }, particles: { count: 100 } };
  const specs = sweepSpecs(base, { adhesion_number: [1, 10], radius_um: [2], replicas: 2 });
  assert.deepEqual(specs.map((s) => [s.deposition.adhesion_number, s.particles.radius_um, s.seed]), [[1, 2, 5], [1, 2, 6], [10, 2, 5], [10, 2, 6]]);
  assert.ok(specs.every((s) => !('velocity_m_s' in s.deposition)), 'the Ad axis replaces the impact speed');
  assert.equal(base.deposition.velocity_m_s, 0.5, 'the base is left as it was');
  assert.equal(costKey(specs[0]), costKey(specs[1]));
  assert.notEqual(costKey(specs[0]), costKey(specs[2]));
  assert.deepEqual(sweepSpecs({ scene: 'collision' }, {}).map((s) => s.seed), [1]);
  assert.deepEqual(sweepSpecs(base, { replicas: 1001 }), [], 'the daemon refuses more than 1000 jobs');
  const asked = [];
  const c = await costOf(specs, async (s) => { asked.push(s); return { estimate: { wall_time_s: s.deposition.adhesion_number * 100, max_wall_time_s: 5000 } }; });
  assert.equal(asked.length, 2, 'replicas are estimated once');
  assert.deepEqual([c.jobs, c.wall, c.maxWall, c.longest], [4, 2 * 100 + 2 * 1000, 4 * 5000, 1000]);
  assert.equal(costText(c), '4 jobs, expected to take 36 min 40 s of run time in all (the longest 16 min 40 s; at most 5 h 33 min)');
  assert.equal(costText({ jobs: 1, wall: 7500, maxWall: 22200 }), 'expected to take 2 h 05 min of wall time (at most 6 h 10 min)');
  await assert.rejects(costOf([base], async () => { throw new Error('401'); }), /401/);
});

test('a log Ad axis labels its ticks with their values, 1-2-5 a decade over up to three decades', () => {
  assert.deepEqual(logAxisTicks([10]), { dtick: 'D2', tickformat: '~g' });
  assert.deepEqual(logAxisTicks([3, 30, 300, 3000]), { dtick: 'D2', tickformat: '~g' });
  assert.deepEqual(logAxisTicks([0.01, 100]), { dtick: 1, tickformat: '~g' });
  assert.deepEqual(logAxisTicks([]), { dtick: 'D2', tickformat: '~g' });
  assert.equal(logAxisTicks([0, -1, 5]).dtick, 'D2', 'values a log axis cannot show are left out');
});
