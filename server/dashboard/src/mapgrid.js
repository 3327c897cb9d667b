// The map page's data logic (map.js draws it with Plotly): the daemon's predicted surface
// (GET /v1/material-map: a lattice over log10 Ad and log10 a0/R, rows by a0/R, columns by Ad) as
// one square marker a lattice node, sized to cover its cell, and the measured runs as points on
// top. Plotly's basic bundle has no heat map trace; a scatter of squares coloured by value is one.
import { fmt } from './dom.js';

// The lattice flattened into marker arrays: x = Ad, y = a0/R (the values, for log axes), c = the
// surface's `key` (phi_mean, phi_latent_sd, z_mean, z_latent_sd) at each node.
export function lattice(surface, key) {
  const xs = surface.log10_ad, ys = surface.log10_a0_over_R, v = surface[key];
  const x = [], y = [], c = [];
  ys.forEach((ly, i) => xs.forEach((lx, j) => {
    x.push(10 ** lx);
    y.push(10 ** ly);
    c.push(v[i][j]);
  }));
  return { x, y, c };
}

// A log axis over evenly spaced log10 nodes: its step and the range (log10 units, as Plotly's log
// axes take it) that holds every node's cell, half a step beyond the first and last.
export function latticeAxis(logs) {
  const n = logs.length;
  const step = n > 1 ? (logs[n - 1] - logs[0]) / (n - 1) : 0.1;
  return { step, range: [logs[0] - step / 2, logs[n - 1] + step / 2] };
}

// The side in pixels of a square marker that covers a cell step × step of an axis `span` long
// drawn over `length` pixels (in x and in y); one pixel more, so neighbours leave no seam. Where a
// cell is not square on screen the square covers its longer side (the next marker drawn overlaps it).
export function cellSize(x, y) {
  const px = (a) => (a.length * a.step) / a.span;
  return Math.max(2, Math.ceil(Math.max(px(x), px(y))) + 1);
}

// One colour range for the surface and the runs drawn on it, so a run's fill compares with the
// surface under it.
export function valueRange(...arrays) {
  let lo = Infinity, hi = -Infinity;
  for (const a of arrays) for (const v of a) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (!Number.isFinite(lo)) return [0, 1];
  return lo === hi ? [lo - 0.5, hi + 0.5] : [lo, hi];
}

// The hover text of a lattice node: where it is, the mean and the surface's own uncertainty.
export function nodeText(surface, output) {
  const mean = surface[output === 'phi' ? 'phi_mean' : 'z_mean'], sd = surface[output === 'phi' ? 'phi_latent_sd' : 'z_latent_sd'];
  const name = output === 'phi' ? 'φ' : 'Z';
  const out = [];
  surface.log10_a0_over_R.forEach((ly, i) => surface.log10_ad.forEach((lx, j) => {
    out.push('Ad ' + fmt(10 ** lx, 3) + ', a0/R ' + fmt(10 ** ly, 3) + '<br>predicted ' + name + ' ' + fmt(mean[i][j], 3) +
      ' (latent sd ' + fmt(sd[i][j], 2) + ')');
  }));
  return out;
}

// The measured runs as points: x = Ad, y = a0/R, their φ and Z, the job id (customdata: a click
// opens its run page) and the hover text naming all of it.
export function runPoints(runs) {
  return {
    x: runs.map((r) => 10 ** r.log10_ad),
    y: runs.map((r) => 10 ** r.log10_a0_over_R),
    phi: runs.map((r) => r.phi),
    z: runs.map((r) => r.z_mean),
    ids: runs.map((r) => r.job_id),
    text: runs.map((r) => 'run #' + r.job_id + '<br>φ ' + fmt(r.phi, 3) + ', Z ' + fmt(r.z_mean, 3) + '<br>Ad ' + fmt(10 ** r.log10_ad, 3) +
      ', a0/R ' + fmt(10 ** r.log10_a0_over_R, 3)),
  };
}

// The group selector's options: every group the daemon knows, the most runs first (its default),
// each with its run count; `current` is kept even when the daemon lists no such group.
export function groupOptions(groups, current) {
  const out = [...(groups || [])].sort((a, b) => b.runs - a.runs || (a.group < b.group ? -1 : 1))
    .map((g) => ({ value: g.group, label: g.group + ' (' + g.runs + (g.runs === 1 ? ' run)' : ' runs)') }));
  if (current && !out.some((o) => o.value === current)) out.unshift({ value: current, label: current + ' (no runs)' });
  return out;
}

// What a refusal of GET /v1/material-map (409 too-few-results, seed-scatter-unmeasured) says in the
// page beyond the daemon's detail: the counts, and where the runs left off the map went.
export function refusalNotes(problem) {
  const notes = [];
  if (problem.needed !== undefined && problem.runs !== undefined)
    notes.push('This map group holds ' + problem.runs + ' run' + (problem.runs === 1 ? '' : 's') + ' on the map; a map needs ' + problem.needed + '.');
  if (problem.degrees_of_freedom !== undefined && problem.needed !== undefined && problem.runs === undefined)
    notes.push('Replicate degrees of freedom: ' + problem.degrees_of_freedom + ' of the ' + problem.needed + ' needed.');
  const left = Object.entries(problem.excluded || {});
  if (left.length) notes.push('Stored runs left off the map: ' + left.map(([why, n]) => n + ' (' + why + ')').join(', ') + '.');
  if (problem.groups && !problem.groups.length) notes.push('No stored run is on the map yet: the map is made of settled, valid depositions (docs/predict.md).');
  return notes;
}
