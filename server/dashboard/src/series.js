// The series of the φ(Ad) and Z(Ad) plots from the results CSV's rows (plots.js draws them).
import { fmt } from './dom.js';

// One point per (r_p, w, Ad): the mean over its replicas. Its error bar is the standard error
// over the replicas (two or more) and the preset's fidelity bound combined in quadrature, as
// GET /v1/sweeps/{id} reports them; the bound is each run's (the CSV's phi_fidelity_bound).
// Series are per (r_p, w); a ledger with more than MAX_SERIES of those (w drawn from a
// continuum, say) is shown per r_p, then as one series, so a legend stays readable and the plot
// fast (one SVG trace per series).
export const MAX_SERIES = 12;
// Error bars are drawn up to this many points a plot (beyond it they are a grey smear that costs
// seconds of SVG); each point's hover text always gives its error.
export const MAX_ERROR_BARS = 2000;
const label = {
  rw: (r) => 'r_p ' + fmt(r.radius_um) + ' µm, w ' + fmt(r.work_of_adhesion_mJ_m2) + ' mJ/m²',
  r: (r) => 'r_p ' + fmt(r.radius_um) + ' µm',
  all: () => 'all runs',
};
export function grouping(items) {
  const runs = items.filter((r) => r.scene === 'deposition' && r.ad !== '');
  for (const level of ['rw', 'r']) if (new Set(runs.map(label[level])).size <= MAX_SERIES) return level;
  return 'all';
}
export function seriesOf(items, field, boundField, level = grouping(items)) {
  const series = new Map();
  for (const r of items) {
    if (r.scene !== 'deposition' || r[field] === '' || r.ad === '') continue;
    const name = label[level](r);
    if (!series.has(name)) series.set(name, new Map());
    const points = series.get(name);
    const key = r.radius_um + '|' + r.work_of_adhesion_mJ_m2 + '|' + r.ad;
    if (!points.has(key)) points.set(key, { ad: Number(r.ad), values: [], bound: 0, ids: [], rw: label.rw(r) });
    const pt = points.get(key);
    pt.values.push(Number(r[field]));
    pt.ids.push(r.job_id);
    if (r[boundField] !== undefined && r[boundField] !== '') pt.bound = Math.max(pt.bound, Number(r[boundField]));
  }
  return [...series].sort().map(([name, points]) => {
    const x = [], y = [], err = [], text = [];
    for (const { ad, values, bound, ids, rw } of [...points.values()].sort((p, q) => p.ad - q.ad)) {
      const n = values.length, mean = values.reduce((s, v) => s + v, 0) / n;
      const sem = n > 1 ? Math.sqrt(values.reduce((s, v) => s + (v - mean) ** 2, 0) / (n - 1) / n) : 0;
      x.push(ad); y.push(mean); err.push(Math.hypot(sem, bound));
      text.push('runs ' + ids.slice(0, 8).map((i) => '#' + i).join(', ') + (ids.length > 8 ? ' …' : '') + '<br>± ' + fmt(Math.hypot(sem, bound), 3) +
        (level === 'rw' ? '' : '<br>' + rw));
    }
    return { name, x, y, text, error_y: { type: 'data', array: err, visible: true },
      mode: level === 'rw' ? 'markers+lines' : 'markers', type: 'scatter' };
  });
}
