// The dashboard's data logic without a browser (node --test): the CSV reader, the plots' series
// (from the daemon's points: one per (r_p, w), the grouping fallback) and their axes, the
// packing decoder against the layout of server/http/packing.hpp, the cost of a submission
// that decides whether the submit form asks first (cost.js, the rule of client/cost.hpp, from the
// daemon's dry runs), the map page's lattice and runs (mapgrid.js) and the submit form's
// prediction text (prediction.js).
import assert from 'node:assert/strict';
import test from 'node:test';
import { parseCsv } from '../../../server/dashboard/src/csv.js';
import { decodePacking } from '../../../server/dashboard/src/packing.js';
import { binAd, binCloud, grouping, logAxisTicks, MAX_SERIES, seriesOf } from '../../../server/dashboard/src/series.js';
import { extent, linearTicks, logTicks, paddedRange, tickText } from '../../../server/dashboard/src/axes.js';
import { CONFIRM_ABOVE_S, costText, humanDuration, jobCost, sweepCost } from '../../../server/dashboard/src/cost.js';
import { cellSize, groupOptions, lattice, latticeAxis, nodeText, refusalNotes, runPoints, valueRange } from '../../../server/dashboard/src/mapgrid.js';
import { predictionLines, refusalLines, withError } from '../../../server/dashboard/src/prediction.js';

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

// GET /v1/points' columns from one object per point (the daemon sorts them by r_p, w, Ad).
function pointsOf(list) {
  const keys = ['radius_um', 'work_of_adhesion_mJ_m2', 'ad', 'phi', 'phi_error', 'z_mean', 'z_error', 'job_ids', 'unsettled'];
  return Object.fromEntries(keys.map((k) => [k, list.map((p) => p[k] ?? (k === 'unsettled' ? 0 : null))]));
}

test('the daemon\'s points make one series per (r_p, w), each point its mean, error bar and runs', () => {
  const points = pointsOf([
    { radius_um: 1, work_of_adhesion_mJ_m2: 30, ad: 10, phi: 0.4, phi_error: 0, z_mean: 3, z_error: 0, job_ids: [5] },
    { radius_um: 5, work_of_adhesion_mJ_m2: 30, ad: 1, phi: 0.6, phi_error: 0.035, z_mean: 5, z_error: 0.2, job_ids: [4] },
    { radius_um: 5, work_of_adhesion_mJ_m2: 30, ad: 10, phi: 0.52, phi_error: 0.037, z_mean: 4, z_error: 0.1, job_ids: [1, 2, 3], unsettled: 1 },
  ]);
  assert.equal(grouping(points), 'rw');
  const series = seriesOf(points, 'phi', 'phi');
  assert.deepEqual(series.map((s) => s.name), ['r_p 1 µm, w 30 mJ/m²', 'r_p 5 µm, w 30 mJ/m²']);
  const s5 = series[1];
  assert.deepEqual(s5.x, [1, 10]);
  assert.deepEqual(s5.y, [0.6, 0.52]);
  assert.deepEqual(s5.error_y.array, [0.035, 0.037], 'the daemon\'s error bar, as it sent it');
  assert.deepEqual(s5.ids, [[4], [1, 2, 3]]);
  assert.equal(s5.mode, 'markers+lines');
  assert.equal(s5.hover(0), 'run #4\n± 0.035');
  assert.equal(s5.hover(1), '3 runs #1, #2, #3\n± 0.037\n1 of 3 not settled (stopped at the time cap)');
  const z = seriesOf(points, 'z_mean', 'z');
  assert.deepEqual(z[1].y, [5, 4]);
  assert.deepEqual(z[1].error_y.array, [0.2, 0.1]);
});

test('more (r_p, w) pairs than a legend can hold fall back to series per r_p, then to one', () => {
  const many = (radii) => pointsOf(Array.from({ length: 3 * MAX_SERIES }, (_, i) => ({
    radius_um: radii(i), work_of_adhesion_mJ_m2: 10 + i, ad: i + 1, phi: 0.5, phi_error: 0.03, z_mean: 4, z_error: 0.1, job_ids: [i + 1] }))
    .sort((a, b) => a.radius_um - b.radius_um || a.work_of_adhesion_mJ_m2 - b.work_of_adhesion_mJ_m2));
  const perRadius = many((i) => [1, 5, 10][i % 3]);
  assert.equal(grouping(perRadius), 'r');
  const s = seriesOf(perRadius, 'phi', 'phi');
  assert.deepEqual(s.map((t) => t.name), ['r_p 1 µm', 'r_p 10 µm', 'r_p 5 µm']);
  assert.equal(s.reduce((n, t) => n + t.x.length, 0), 3 * MAX_SERIES); // every (r_p, w, Ad) still its own point
  assert.equal(s[0].mode, 'markers');
  assert.match(s[0].hover(0), /\nr_p 1 µm, w 10 mJ\/m²$/, 'hovering a point names its w');
  const allRadii = many((i) => i + 1);
  assert.equal(grouping(allRadii), 'all');
  assert.equal(seriesOf(allRadii, 'phi', 'phi').length, 1);
});

test('two values of w that read the same are one series, its line in Ad order', () => {
  const points = pointsOf([
    { radius_um: 5, work_of_adhesion_mJ_m2: 30.00001, ad: 1, phi: 0.6, phi_error: 0, z_mean: 5, z_error: 0, job_ids: [1] },
    { radius_um: 5, work_of_adhesion_mJ_m2: 30.00001, ad: 100, phi: 0.2, phi_error: 0, z_mean: 3, z_error: 0, job_ids: [2] },
    { radius_um: 5, work_of_adhesion_mJ_m2: 30.00002, ad: 10, phi: 0.4, phi_error: 0, z_mean: 4, z_error: 0, job_ids: [3], unsettled: 1 },
  ]);
  const [s] = seriesOf(points, 'phi', 'phi');
  assert.deepEqual(s.x, [1, 10, 100]);
  assert.deepEqual(s.y, [0.6, 0.4, 0.2]);
  assert.deepEqual(s.ids, [[1], [3], [2]]);
  assert.match(s.hover(1), /1 of 1 not settled/, 'the hover text follows its point when sorted');
});

test('the charts\' axes: padded ranges, 1-2-5 log ticks labelled with their values, round linear ticks', () => {
  assert.deepEqual(extent([[0.5, 0.6], [0.4]], false, [[0.01, 0.02]]), [0.4, 0.62]);
  assert.deepEqual(extent([[0, 10, 100]], true), [1, 2], 'a log axis leaves out what it cannot show');
  assert.deepEqual(extent([[null, 2, Infinity, NaN, 3]], false), [2, 3], 'nor does any axis take a missing or infinite value');
  assert.deepEqual(paddedRange([1, 2], true), [0.96, 2.04]);
  assert.deepEqual(paddedRange([3, 3], true), [2.5, 3.5]);
  assert.deepEqual(paddedRange([Infinity, -Infinity], false), [0, 1]);
  assert.deepEqual(logTicks([Math.log10(3), Math.log10(3000)]), [5, 10, 20, 50, 100, 200, 500, 1000, 2000]);
  assert.deepEqual(logTicks([-2.1, 2.1]), [0.01, 0.1, 1, 10, 100], 'one a decade beyond three decades');
  assert.deepEqual(logTicks([-10, 10]), [1e-9, 1e-6, 1e-3, 1, 1e3, 1e6, 1e9], 'every third decade over twenty');
  assert.deepEqual(logTicks([Math.log10(0.04), Math.log10(0.14)]), [0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.1], 'zoomed to a decade: every digit');
  assert.deepEqual(logTicks([Math.log10(11), Math.log10(19)]), [12, 14, 16, 18], 'zoomed inside a step: the values\' own ticks');
  assert.deepEqual(logTicks([Math.log10(3), Math.log10(31)], 5), [5, 10, 20], 'where the digits would crowd the axis, 1, 2 and 5');
  assert.deepEqual(linearTicks([0.15, 0.61]), [0.2, 0.3, 0.4, 0.5, 0.6]);
  assert.deepEqual(linearTicks([1.9, 6.1]), [2, 3, 4, 5, 6]);
  assert.equal(tickText(20), '20');
  assert.equal(tickText(0.30000000000000004), '0.3');
  assert.equal(tickText(-0.5), '\u22120.5');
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

test('the cost of a submission: human units, a job\'s dry run and the daemon\'s sweep dry run as they come', () => {
  assert.equal(CONFIRM_ABOVE_S, 3600);
  assert.equal(humanDuration(45), '45 s');
  assert.equal(humanDuration(750), '12 min 30 s');
  assert.equal(humanDuration(3600), '1 h 00 min');
  assert.equal(humanDuration(7500), '2 h 05 min');
  assert.equal(humanDuration(3 * 86400), '3.0 days');
  assert.equal(humanDuration(NaN), 'an unknown time');
  assert.deepEqual(jobCost({ estimate: { wall_time_s: 7500, max_wall_time_s: 22200 } }), { jobs: 1, wall: 7500, maxWall: 22200, longest: 7500 });
  assert.deepEqual(jobCost({ estimate: { wall_time_s: 10 } }), { jobs: 1, wall: 10, maxWall: 10, longest: 10 }, 'no upper bound: the estimate');
  // POST /v1/sweeps?dry_run=true: the daemon expands the sweep (axes or explicit points) and adds up.
  const sweep = { dry_run: true, jobs: 4, estimate: { wall_time_s: 2200, max_wall_time_s: 20000, longest_job_wall_time_s: 1000 },
    points: [{ first_job: 0, replicas: 2, wall_time_s: 100 }, { first_job: 2, replicas: 2, wall_time_s: 1000 }] };
  const c = sweepCost(sweep);
  assert.deepEqual([c.jobs, c.wall, c.maxWall, c.longest], [4, 2200, 20000, 1000]);
  assert.equal(costText(c), '4 jobs, expected to take 36 min 40 s of run time in all (the longest 16 min 40 s; at most 5 h 33 min)');
  assert.equal(costText(jobCost({ estimate: { wall_time_s: 7500, max_wall_time_s: 22200 } })), 'expected to take 2 h 05 min of wall time (at most 6 h 10 min)');
  assert.equal(costText(sweepCost({ jobs: 1, estimate: { wall_time_s: 45 } })), 'expected to take 45 s of wall time');
});

// The daemon's GET /v1/material-map answer, small: 3 nodes in Ad × 2 in a0/R, rows by a0/R.
const SURFACE = {
  log10_ad: [0, 0.5, 1], log10_a0_over_R: [-1.2, -0.8],
  phi_mean: [[0.5, 0.4, 0.3], [0.45, 0.35, 0.25]], phi_latent_sd: [[0.01, 0.002, 0.003], [0.004, 0.005, 0.02]],
  z_mean: [[4.5, 4, 3], [4.4, 3.8, 2.9]], z_latent_sd: [[0.1, 0.02, 0.03], [0.04, 0.05, 0.2]],
};

test('the map\'s lattice: one square a node at its Ad and a0/R, coloured by the surface, sized to cover its cell', () => {
  const l = lattice(SURFACE, 'phi_mean');
  assert.equal(l.x.length, 6);
  assert.deepEqual(l.c, [0.5, 0.4, 0.3, 0.45, 0.35, 0.25], 'rows by a0/R, columns by Ad');
  assert.ok(Math.abs(l.x[1] - 10 ** 0.5) < 1e-12 && Math.abs(l.y[4] - 10 ** -0.8) < 1e-12);
  assert.deepEqual(lattice(SURFACE, 'z_latent_sd').c, [0.1, 0.02, 0.03, 0.04, 0.05, 0.2]);
  const ax = latticeAxis(SURFACE.log10_ad);
  assert.ok(Math.abs(ax.step - 0.5) < 1e-12);
  assert.deepEqual(ax.range, [-0.25, 1.25], 'half a cell beyond the first and last node');
  assert.equal(latticeAxis([-1]).range.length, 2, 'one node still has a range');
  // 30 cells over 450 px wide (15 px each) and 360 px high (12 px): the square covers the longer side, one pixel more.
  assert.equal(cellSize({ length: 450, step: 0.1, span: 3 }, { length: 360, step: 0.1, span: 3 }), 16);
  assert.equal(cellSize({ length: 10, step: 0.1, span: 30 }, { length: 10, step: 0.1, span: 30 }), 2, 'never below 2 px');
  assert.deepEqual(valueRange([0.3, NaN, 0.5], [0.2]), [0.2, 0.5], 'one colour range over the surface and the runs');
  assert.deepEqual(valueRange([3]), [2.5, 3.5], 'a flat surface still has a scale');
  assert.deepEqual(valueRange([]), [0, 1]);
  const hover = nodeText(SURFACE, 'z');
  assert.equal(hover.length, 6);
  assert.equal(hover[5], 'Ad 10, a0/R 0.158<br>predicted Z 2.9 (latent sd 0.2)');
});

test('the map\'s runs: hover names job, φ, Z, Ad and a0/R; the groups listed largest first; a refusal\'s counts', () => {
  const r = runPoints([{ job_id: 12, log10_ad: 1, log10_a0_over_R: -1, phi: 0.30123, z_mean: 3.1456 }]);
  assert.deepEqual(r.ids, [12]);
  assert.ok(Math.abs(r.x[0] - 10) < 1e-12 && Math.abs(r.y[0] - 0.1) < 1e-12);
  assert.deepEqual([r.phi[0], r.z[0]], [0.30123, 3.1456]);
  assert.equal(r.text[0], 'run #12<br>φ 0.301, Z 3.15<br>Ad 10, a0/R 0.1');
  const g = groupOptions([{ group: 'b', runs: 6 }, { group: 'a', runs: 120 }, { group: 'c', runs: 1 }], 'a');
  assert.deepEqual(g.map((o) => o.value), ['a', 'b', 'c']);
  assert.deepEqual(g.map((o) => o.label), ['a (120 runs)', 'b (6 runs)', 'c (1 run)']);
  assert.deepEqual(groupOptions([], 'x').map((o) => o.label), ['x (no runs)'], 'a group asked for by name stays listed');
  assert.deepEqual(groupOptions(undefined, undefined), []);
  const empty = refusalNotes({ runs: 0, needed: 8, groups: [], excluded: {} });
  assert.equal(empty[0], 'This map group holds 0 runs on the map; a map needs 8.');
  assert.match(empty[1], /No stored run is on the map yet/);
  const left = refusalNotes({ runs: 6, needed: 8, groups: [{ group: 'g', runs: 6 }], excluded: { 'gravity effect above 3 %': 12 } });
  assert.deepEqual(left, ['This map group holds 6 runs on the map; a map needs 8.', 'Stored runs left off the map: 12 (gravity effect above 3 %).']);
  assert.deepEqual(refusalNotes({ degrees_of_freedom: 1, needed: 3 }), ['Replicate degrees of freedom: 1 of the 3 needed.']);
});

test('the form\'s prediction: a value and its sd to the sd\'s first digit, the runs it comes from, the reasons it is outside', () => {
  assert.equal(withError(0.29614, 0.0087), '0.296 ± 0.009');
  assert.equal(withError(3.1382, 0.0358), '3.14 ± 0.04');
  assert.equal(withError(0.3, 0.012), '0.300 ± 0.012', 'a leading 1 keeps two digits');
  assert.equal(withError(0.3, 0.0096), '0.300 ± 0.010', '0.0096 rounds up to 0.010');
  assert.equal(withError(12.34, 2.6), '12 ± 3');
  assert.equal(withError(0.5, 0), '0.5');
  assert.equal(withError(NaN, 0.1), '—');
  const answer = {
    phi: { mean: 0.2971, sd: 0.0093, interval_95: [0.2788, 0.3154] }, z_mean: { mean: 3.138, sd: 0.0358, interval_95: [3.068, 3.208] },
    inside_map: true, outside_reasons: [], coordinates: { ad: 9.9189, ad_nominal: 10, a0_over_R: 0.1446, tabor_parameter: 22.35 },
    map: { group: 'standard; …', runs: 120 }, nearest: [{ job_id: 67, phi: 0.3022, z_mean: 3.0826 }],
  };
  const p = predictionLines(answer);
  assert.equal(p.headline, 'expected φ 0.297 ± 0.009, Z 3.14 ± 0.04 (from 120 stored runs)');
  assert.ok(p.inside);
  assert.deepEqual(p.outside, []);
  assert.equal(p.where, 'at Ad 9.92 (nominal 10), a0/R 0.145, Tabor parameter 22.4');
  assert.match(p.intervals, /95 %: φ 0.279 to 0.315, Z 3.07 to 3.21$/);
  assert.deepEqual(p.nearest, { id: 67, text: '(φ 0.302, Z 3.08)' });
  assert.equal(p.group, 'standard; …');
  const out = predictionLines({ ...answer, inside_map: false, outside_reasons: ['log10 Ad 2.94 is outside the stored runs\' range'], coordinates: { ad: 10, ad_nominal: 10, a0_over_R: 0.1 } });
  assert.ok(!out.inside);
  assert.deepEqual(out.outside, ['log10 Ad 2.94 is outside the stored runs\' range']);
  assert.equal(out.where, 'at Ad 10, a0/R 0.1', 'no nominal Ad where it is the effective one');
  assert.deepEqual(predictionLines({ ...answer, inside_map: false, outside_reasons: [] }).outside, ['the daemon gave no reason']);
});

test('why the form has no prediction: the daemon\'s detail, a field error, the group that has a map', () => {
  const tooFew = { type: 'https://adhpack.dev/problems/too-few-results', detail: 'the map group of this spec holds 0 settled, valid runs and needs 8 (group: draft)',
    group: 'draft', runs: 0, needed: 8, groups: [{ group: 'standard', runs: 120 }, { group: 'mu 0.1', runs: 6 }] };
  assert.deepEqual(refusalLines(409, tooFew), ['No prediction: ' + tooFew.detail,
    'The stored runs make a map for one other group: standard (120 runs); a spec of that group is predicted.']);
  assert.deepEqual(refusalLines(409, { ...tooFew, groups: [] }), ['No prediction: ' + tooFew.detail]);
  assert.deepEqual(refusalLines(422, { type: 'https://adhpack.dev/problems/invalid-spec', detail: 'the job spec failed validation',
    errors: [{ pointer: '/particles/count', message: 'Expected number greater than or equal to 1' }] }),
  ['No prediction until the spec is valid: /particles/count: Expected number greater than or equal to 1']);
  assert.deepEqual(refusalLines(422, { type: 'https://adhpack.dev/problems/not-on-the-map', detail: 'the map cannot place this spec: a collision', errors: [] }),
    ['No prediction: the map cannot place this spec: a collision']);
  assert.deepEqual(refusalLines(500, null), ['No prediction: HTTP 500']);
});

test('a log Ad axis labels its ticks with their values, 1-2-5 a decade over up to three decades', () => {
  assert.deepEqual(logAxisTicks([10]), { dtick: 'D2', tickformat: '~g' });
  assert.deepEqual(logAxisTicks([3, 30, 300, 3000]), { dtick: 'D2', tickformat: '~g' });
  assert.deepEqual(logAxisTicks([0.01, 100]), { dtick: 1, tickformat: '~g' });
  assert.deepEqual(logAxisTicks([]), { dtick: 'D2', tickformat: '~g' });
  assert.equal(logAxisTicks([0, -1, 5]).dtick, 'D2', 'values a log axis cannot show are left out');
});
