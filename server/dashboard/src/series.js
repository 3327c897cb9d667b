// The series of the φ(Ad) and Z(Ad) plots from the results CSV's rows (plots.js draws them).
import { fmt } from './dom.js';

// One point per (r_p, w, Ad): the mean over its replicas. Its error bar is the standard error
// over the replicas (two or more) and the preset's fidelity bound combined in quadrature, as
// GET /v1/sweeps/{id} reports them; the bound is each run's (the CSV's phi_fidelity_bound).
// Series are per (r_p, w); a ledger with more than MAX_SERIES of those (w drawn from a
// continuum, say) is shown per r_p, then as one series, so a legend stays readable and the plot
// fast (one SVG trace per series).
export const MAX_SERIES = 12;
// Above MAX_MARKERS markers a plot (10 000 runs, each its own (r_p, w, Ad)) Plotly's SVG, one
// element a marker, takes seconds; the points are then shown in bins (binAd, binCloud): one
// marker per bin, with its error bar or its count, so a plot of any size stays a few hundred
// markers. Plotly's WebGL scatter would keep every marker, but its bundle that runs under this
// page's Content-Security-Policy (no eval) is 5 MB, and in software GL it was slower (docs/dashboard.md).
export const MAX_MARKERS = 2000;
export const BINS_PER_DECADE = 10;

// A series' points in bins of log10 Ad (BINS_PER_DECADE a decade): each bin one point at the
// geometric mean of its Ad, the mean of its points' values, and an error bar of the standard
// error over its points (their spread, Ad's within the bin included) and the largest error of its
// points, in quadrature.
export function binAd(trace, binsPerDecade = BINS_PER_DECADE) {
  const bins = new Map();
  trace.x.forEach((ad, i) => {
    const k = Math.floor(Math.log10(ad) * binsPerDecade);
    if (!bins.has(k)) bins.set(k, { logs: [], ys: [], errs: [] });
    const b = bins.get(k);
    b.logs.push(Math.log10(ad));
    b.ys.push(trace.y[i]);
    b.errs.push(trace.error_y.array[i]);
  });
  const x = [], y = [], err = [], text = [];
  for (const [k, b] of [...bins].sort((p, q) => p[0] - q[0])) {
    const n = b.ys.length, mean = b.ys.reduce((s, v) => s + v, 0) / n;
    const sem = n > 1 ? Math.sqrt(b.ys.reduce((s, v) => s + (v - mean) ** 2, 0) / (n - 1) / n) : 0;
    const e = Math.hypot(sem, Math.max(...b.errs));
    x.push(10 ** (b.logs.reduce((s, v) => s + v, 0) / n));
    y.push(mean);
    err.push(e);
    text.push(n + (n === 1 ? ' point' : ' points') + ', Ad ' + fmt(10 ** (k / binsPerDecade), 3) + '–' + fmt(10 ** ((k + 1) / binsPerDecade), 3) + '<br>± ' + fmt(e, 3));
  }
  return { ...trace, x, y, text, error_y: { type: 'data', array: err, visible: true }, mode: 'markers+lines' };
}

// A cloud of (x, y) points in a cells × cells grid over its range: each occupied cell one marker
// at the mean of its points, its area growing with their count.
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
  };
}

const label = {
  rw: (r) => 'r_p ' + fmt(r.radius_um) + ' µm, w ' + fmt(r.work_of_adhesion_mJ_m2) + ' mJ/m²',
  r: (r) => 'r_p ' + fmt(r.radius_um) + ' µm',
  all: () => 'all runs',
};
// Labels depend only on the CSV's text of r_p and w: made once per distinct text, not per row.
function labeller(level) {
  const cache = new Map();
  return (r) => {
    const k = r.radius_um + '|' + r.work_of_adhesion_mJ_m2;
    let v = cache.get(k);
    if (v === undefined) cache.set(k, (v = label[level](r)));
    return v;
  };
}
export function grouping(items) {
  const runs = items.filter((r) => r.scene === 'deposition' && r.ad !== '');
  for (const level of ['rw', 'r']) {
    const names = new Set(), name = labeller(level);
    // Stops at the first name past MAX_SERIES: a ledger of 10 000 w values needs 13 rows, not all.
    if (runs.every((r) => names.add(name(r)).size <= MAX_SERIES)) return level;
  }
  return 'all';
}
// How many (r_p, w, Ad) points the rows make: decides whether the plots are binned before the
// series are made (binned, they need no hover text per point).
export function pointCount(items) {
  const keys = new Set();
  for (const r of items) if (r.scene === 'deposition' && r.ad !== '') keys.add(r.radius_um + '|' + r.work_of_adhesion_mJ_m2 + '|' + r.ad);
  return keys.size;
}
// `text: false` leaves out each point's hover text (binAd writes its own).
export function seriesOf(items, field, boundField, level = grouping(items), { text: withText = true } = {}) {
  const series = new Map();
  const name = labeller(level), rwName = labeller('rw');
  for (const r of items) {
    if (r.scene !== 'deposition' || r[field] === '' || r.ad === '') continue;
    const s = name(r);
    if (!series.has(s)) series.set(s, new Map());
    const points = series.get(s);
    const key = r.radius_um + '|' + r.work_of_adhesion_mJ_m2 + '|' + r.ad;
    if (!points.has(key)) points.set(key, { ad: Number(r.ad), values: [], bound: 0, ids: [], row: r });
    const pt = points.get(key);
    pt.values.push(Number(r[field]));
    pt.ids.push(r.job_id);
    if (r[boundField] !== undefined && r[boundField] !== '') pt.bound = Math.max(pt.bound, Number(r[boundField]));
  }
  return [...series].sort().map(([seriesName, points]) => {
    const x = [], y = [], err = [], text = [];
    for (const { ad, values, bound, ids, row } of [...points.values()].sort((p, q) => p.ad - q.ad)) {
      const n = values.length, mean = values.reduce((s, v) => s + v, 0) / n;
      const sem = n > 1 ? Math.sqrt(values.reduce((s, v) => s + (v - mean) ** 2, 0) / (n - 1) / n) : 0;
      const e = Math.hypot(sem, bound);
      x.push(ad); y.push(mean); err.push(e);
      if (withText)
        text.push('runs ' + ids.slice(0, 8).map((i) => '#' + i).join(', ') + (ids.length > 8 ? ' …' : '') + '<br>± ' + fmt(e, 3) +
          (level === 'rw' ? '' : '<br>' + rwName(row)));
    }
    return { name: seriesName, x, y, text, error_y: { type: 'data', array: err, visible: true },
      mode: level === 'rw' ? 'markers+lines' : 'markers', type: 'scatter' };
  });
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
