// Plots (Plotly, loaded only on this page): φ(Ad) and Z(Ad) of the stored depositions with error
// bars, one series per (r_p, w); the phase diagram (GET /v1/phase-diagram: the EOS branches, the
// RCP/RLP/MLP points and the stored runs on it); the MLP check (GET /v1/mlp) with its verdicts.
import Plotly from 'plotly.js-basic-dist-min';
import { explain, getJSON, getText } from './api.js';
import { fmt, h, notice } from './dom.js';
import { parseCsv } from './csv.js';
import { grouping, MAX_ERROR_BARS, MAX_SERIES, seriesOf } from './series.js';

const LAYOUT = { margin: { l: 60, r: 20, t: 40, b: 50 }, legend: { orientation: 'h', y: -0.2 }, font: { size: 13 } };
const CONFIG = { responsive: true, displaylogo: false };

export async function render(view) {
  const status = h('div', { 'aria-live': 'polite' });
  const phiPlot = h('div', { class: 'plot', id: 'plot-phi' });
  const zPlot = h('div', { class: 'plot', id: 'plot-z' });
  const phasePlot = h('div', { class: 'plot', id: 'plot-phase' });
  const mlpBox = h('div', { id: 'mlp-check' });
  view.append(h('h1', {}, 'Plots'), status,
    h('div', { class: 'cols' }, h('section', {}, h('h2', {}, 'φ(Ad)'), phiPlot), h('section', {}, h('h2', {}, 'Z(Ad)'), zPlot)),
    h('div', { class: 'cols' }, h('section', {}, h('h2', {}, 'Phase diagram'), phasePlot), h('section', { class: 'panel' }, h('h2', {}, 'MLP check'), mlpBox)));
  let data, phase, mlp;
  try {
    [data, phase, mlp] = await Promise.all([getText('/v1/results?format=csv&scene=deposition').then(parseCsv),
      getJSON('/v1/phase-diagram'), getJSON('/v1/mlp')]);
  } catch (err) {
    status.append(notice('error', 'Could not read the data to plot. ' + explain(err)));
    return;
  }
  const axisAd = { title: { text: 'Ad' }, type: 'log' };
  const level = grouping(data.items);
  const phiSeries = seriesOf(data.items, 'phi', 'phi_fidelity_bound', level);
  const zSeries = seriesOf(data.items, 'z_mean', 'z_fidelity_bound', level);
  const nPoints = phiSeries.reduce((n, t) => n + t.x.length, 0);
  if (nPoints > MAX_ERROR_BARS) {
    for (const t of phiSeries.concat(zSeries)) t.error_y.visible = false;
    status.append(h('p', { class: 'muted', id: 'error-bar-note' }, nPoints + ' points: error bars are drawn up to ' + MAX_ERROR_BARS +
      ' points a plot; hover a point for its error, or filter the runs on the Results page.'));
  }
  if (level !== 'rw')
    status.append(h('p', { class: 'muted', id: 'series-note' }, 'More than ' + MAX_SERIES + ' (r_p, w) pairs are stored: the series are ' +
      (level === 'r' ? 'per r_p' : 'all runs together') + ', each point still one (r_p, w, Ad); hover a point for its w.'));
  if (!phiSeries.length) status.append(h('p', { class: 'muted' }, 'No deposition has a φ yet: submit one.'));
  await Plotly.newPlot(phiPlot, phiSeries, { ...LAYOUT, xaxis: axisAd, yaxis: { title: { text: 'φ' } } }, CONFIG);
  await Plotly.newPlot(zPlot, zSeries, { ...LAYOUT, xaxis: axisAd, yaxis: { title: { text: 'Z' } } }, CONFIG);

  const b = phase.branches, lm = phase.landmarks;
  const line = (pts, name, dash) => ({ x: pts.map((p) => p.z), y: pts.map((p) => p.phi), name, mode: 'lines', type: 'scatter', line: { dash } });
  await Plotly.newPlot(phasePlot, [
    line(b.adhesive, 'adhesive branch (EOS)'),
    line(b.frictional, 'frictional branch', 'dash'),
    line(b.rcp_line, 'RCP line', 'dot'),
    { x: ['rlp', 'rcp', 'mlp'].map((k) => lm[k].z), y: ['rlp', 'rcp', 'mlp'].map((k) => lm[k].phi), text: ['RLP', 'RCP', 'MLP'],
      name: 'RLP, RCP, MLP', mode: 'markers+text', textposition: 'top center', type: 'scatter', marker: { size: 11, symbol: 'diamond' } },
    { x: phase.stored.map((p) => p.z), y: phase.stored.map((p) => p.phi), text: phase.stored.map((p) => '#' + p.job_id + ', Ad ' + fmt(p.ad)),
      name: 'stored runs', mode: 'markers', type: 'scatter', marker: { size: 7, symbol: 'circle-open' } },
  ], { ...LAYOUT, xaxis: { title: { text: 'Z' } }, yaxis: { title: { text: 'φ' } } }, CONFIG);

  const fit = mlp.fit;
  mlpBox.append(
    h('dl', { class: 'kv' },
      h('dt', {}, 'target φ_MLP'), h('dd', {}, fmt(mlp.phi_mlp)),
      h('dt', {}, 'theory φ at Z = 2'), h('dd', {}, fmt(mlp.theory_phi_at_z2)),
      h('dt', {}, 'runs used'), h('dd', {}, mlp.n_points + ' (preset ' + (mlp.runs?.fidelity || '—') + '), ' + mlp.n_excluded + ' left out'),
      h('dt', {}, 'fitted c3'), h('dd', {}, fit ? fmt(fit.c3) + (fit.c3_stderr ? ' ± ' + fmt(fit.c3_stderr) : '') + ' (paper ' + fmt(mlp.c3_paper) + ')' : 'no fit'),
      h('dt', {}, 'nearest run to MLP'), h('dd', {}, mlp.nearest ? '#' + mlp.nearest.job_id + ' (Z ' + fmt(mlp.nearest.z) + ', φ ' + fmt(mlp.nearest.phi) + ')' : '—')),
    h('h2', {}, 'Verdict'),
    h('ul', { class: 'verdicts', id: 'mlp-verdicts' }, (mlp.verdicts || []).map((v) => h('li', {}, v))));
}
