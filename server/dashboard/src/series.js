// The series of the φ(Ad) and Z(Ad) plots from the daemon's points (GET /v1/points; plots.js
// draws them).
import { fmt } from './dom.js';

// One point per (r_p, w, Ad): the mean over its replicas, grouped by the daemon. Its error bar is
// the standard error over the replicas (two or more) and the largest fidelity bound among them
// combined in quadrature, as GET /v1/sweeps/{id} reports them. Series are per (r_p, w); a ledger
// with more than MAX_SERIES of those (w drawn from a continuum, say) is shown per r_p, then as
// one series, so a legend stays readable.
export const MAX_SERIES = 12;
// The plots draw every point on a canvas (chart.js: 10 000 markers in tens of milliseconds), so
// only a plot past what the daemon groups at once (its CSV row limit) is binned; #/plots/bins bins
// a plot of any size (binAd, binCloud: one marker per bin with its error bar or its count, a
// click lists its runs).
export const MAX_MARKERS = 100000;
export const BINS_PER_DECADE = 10;

// A series' points in bins of log10 Ad (BINS_PER_DECADE a decade): each bin one point at the
// geometric mean of its Ad, the mean of its points' values, and an error bar of the standard
// error over its points (their spread, Ad's within the bin included) and the largest error of its
// points, in quadrature.
export function binAd(trace, binsPerDecade = BINS_PER_DECADE) {
  const bins = new Map();
  trace.x.forEach((ad, i) => {
    const k = Math.floor(Math.log10(ad) * binsPerDecade);
    if (!bins.has(k)) bins.set(k, { logs: [], ys: [], errs: [], ids: [] });
    const b = bins.get(k);
    b.logs.push(Math.log10(ad));
    b.ys.push(trace.y[i]);
    b.errs.push(trace.error_y.array[i]);
    b.ids.push(...(trace.ids?.[i] || []));
  });
  const x = [], y = [], err = [], text = [], ids = [];
  for (const [k, b] of [...bins].sort((p, q) => p[0] - q[0])) {
    const n = b.ys.length, mean = b.ys.reduce((s, v) => s + v, 0) / n;
    const sem = n > 1 ? Math.sqrt(b.ys.reduce((s, v) => s + (v - mean) ** 2, 0) / (n - 1) / n) : 0;
    const e = Math.hypot(sem, Math.max(...b.errs));
    x.push(10 ** (b.logs.reduce((s, v) => s + v, 0) / n));
    y.push(mean);
    err.push(e);
    text.push(n + (n === 1 ? ' point' : ' points') + ', Ad ' + fmt(10 ** (k / binsPerDecade), 3) + '–' + fmt(10 ** ((k + 1) / binsPerDecade), 3) + '\n± ' + fmt(e, 3));
    ids.push(b.ids);
  }
  return { ...trace, x, y, text, ids, hover: undefined, error_y: { type: 'data', array: err, visible: true }, mode: 'markers+lines' };
}

// A cloud of (x, y) points in a cells × cells grid over its range: each occupied cell one marker
// at the mean of its points, its area growing with their count, holding their ids.
export function binCloud(xs, ys, ids, cells = 60) {
  const lo = (v) => Math.min(...v), hi = (v) => Math.max(...v);
  const x0 = lo(xs), y0 = lo(ys), dx = (hi(xs) - x0) / cells || 1, dy = (hi(ys) - y0) / cells || 1;
  const grid = new Map();
  xs.forEach((x, i) => {
    const k = Math.min(cells - 1, Math.floor((x - x0) / dx)) * cells + Math.min(cells - 1, Math.floor((ys[i] - y0) / dy));
    if (!grid.has(k)) grid.set(k, { sx: 0, sy: 0, ids: [] });
    const c = grid.get(k);
    c.sx += x;
    c.sy += ys[i];
    c.ids.push(ids[i]);
  });
  const cellsOut = [...grid.values()];
  return {
    x: cellsOut.map((c) => c.sx / c.ids.length),
    y: cellsOut.map((c) => c.sy / c.ids.length),
    size: cellsOut.map((c) => Math.min(24, 5 + 2 * Math.sqrt(c.ids.length))),
    text: cellsOut.map((c) => c.ids.length + (c.ids.length === 1 ? ' run: #' : ' runs, e.g. #') + c.ids.slice(0, 5).join(', #')),
    ids: cellsOut.map((c) => c.ids),
  };
}

// The series' names: r_p and w are numbers (null where a run had none).
const label = {
  rw: (r, w) => 'r_p ' + fmt(r) + ' µm, w ' + fmt(w) + ' mJ/m²',
  r: (r) => 'r_p ' + fmt(r) + ' µm',
  all: () => 'all runs',
};
// Names are made once per distinct value of what they name (r_p and w, r_p alone, or nothing),
// not per point, and keyed by the numbers themselves: a double's text is a slow conversion, and
// a name per (r_p, w) where it names r_p alone made 10 000 of them for ten thousand w values.
function labeller(level) {
  if (level === 'all') return () => label.all();
  const byR = new Map();
  return (r, w) => {
    let byW = byR.get(r);
    if (!byW) byR.set(r, (byW = new Map()));
    const k = level === 'rw' ? w : 0;
    let v = byW.get(k);
    if (v === undefined) byW.set(k, (v = label[level](r, w)));
    return v;
  };
}
// The series level the points need: per (r_p, w) if there are at most MAX_SERIES of those, else
// per r_p if there are at most that many radii, else one series.
export function grouping(points) {
  const { radius_um: r, work_of_adhesion_mJ_m2: w } = points;
  for (const level of ['rw', 'r']) {
    const names = new Set(), name = labeller(level);
    let fits = true;
    // Stops at the first name past MAX_SERIES: a ledger of 10 000 w values needs 13 points, not all.
    for (let i = 0; i < r.length && fits; i++) fits = names.add(name(r[i], w[i])).size <= MAX_SERIES;
    if (fits) return level;
  }
  return 'all';
}

// The daemon sends the points sorted by (r_p, w, Ad), so each series of any level is a run of
// consecutive points: its columns are slices, and no per-point work is done in the page (10 000
// points pushed one by one were a tenth of a second on a loaded machine, the code run once, cold).
function runs(points, level) {
  const { radius_um: r, work_of_adhesion_mJ_m2: w } = points;
  const name = labeller(level), out = [];
  for (let i = 0; i < r.length; i++) {
    if (i > 0 && r[i] === r[i - 1] && w[i] === w[i - 1]) continue;
    const s = name(r[i], w[i]);
    if (out.length && out[out.length - 1].name === s) continue;
    if (out.length) out[out.length - 1].end = i;
    out.push({ name: s, start: i, end: r.length });
  }
  return out;
}

// φ(Ad) (field 'phi') or Z(Ad) ('z_mean') of the daemon's points (the answer's "points" columns),
// one trace per series, sorted by name; `errors` names the columns of its error bar ('phi':
// phi_error, the standard error and the bound in quadrature; 'z': z_error). Each point keeps the
// ids of its runs (`ids`: a click opens the run, or lists them); its hover text is made when it
// is hovered (`hover(i)`): 10 000 labels made up front were a third of the page's work.
export function seriesOf(points, field, errors, level = grouping(points)) {
  const { radius_um: r, work_of_adhesion_mJ_m2: w, unsettled } = points, rwName = labeller('rw');
  const traces = runs(points, level).map(({ name, start, end }) => {
    const x = points.ad.slice(start, end), y = points[field].slice(start, end), err = points[errors + '_error'].slice(start, end);
    const ids = points.job_ids.slice(start, end);
    // Two (r_p, w) of one name (w differing past its fourth digit) are two sorted runs: one line.
    let at = null; // each point's index in the columns, where sorting moved them
    if (level === 'rw' && x.some((v, k) => k > 0 && v < x[k - 1])) sortBy(x, [y, err, ids, (at = x.map((_, k) => start + k))]);
    const hover = (k) => {
      const i = at ? at[k] : start + k, n = ids[k].length;
      return (n === 1 ? 'run ' : n + ' runs ') + ids[k].slice(0, 8).map((j) => '#' + j).join(', ') + (n > 8 ? ' …' : '') +
        '\n± ' + fmt(err[k], 3) + (unsettled[i] ? '\n' + unsettled[i] + ' of ' + n + ' not settled (stopped at the time cap)' : '') +
        (level === 'rw' ? '' : '\n' + rwName(r[i], w[i]));
    };
    return { name, x, y, ids, hover, error_y: { type: 'data', array: err, visible: true }, mode: level === 'rw' ? 'markers+lines' : 'markers' };
  });
  return traces.sort((a, b) => (a.name < b.name ? -1 : a.name > b.name ? 1 : 0));
}

// Sorts x and, in the same order, the arrays beside it.
function sortBy(x, others) {
  const order = x.map((_, k) => k).sort((a, b) => x[a] - x[b]);
  for (const a of [x, ...others]) {
    const copy = a.slice();
    order.forEach((k, j) => { a[j] = copy[k]; });
  }
}

// The ticks of a log Ad axis over these Ad values. Plotly's own ticks between two decades are
// labelled with their leading digit only ("2 3 4" for 20, 30, 40), which reads as Ad 2, 3, 4:
// every tick here is labelled with its value (tickformat), at 1, 2 and 5 per decade over up to
// three decades and one per decade beyond, so the labels never crowd.
export function logAxisTicks(xs) {
  const pos = xs.filter((x) => Number.isFinite(x) && x > 0);
  const decades = pos.length ? Math.log10(Math.max(...pos) / Math.min(...pos)) : 0;
  return { dtick: decades <= 3 ? 'D2' : 1, tickformat: '~g' };
}
