// Plots (Plotly, loaded only on this page): φ(Ad) and Z(Ad) of the stored depositions with error
// bars, one series per (r_p, w); the phase diagram (GET /v1/phase-diagram: the EOS branches, the
// RCP/RLP/MLP points and the stored runs on it); the MLP check (GET /v1/mlp) with its verdicts.
// Large plots are drawn in bins (series.js: binAd, binCloud); each part is drawn as soon as its
// own answer is in, so a slow one does not hold up the others.
import Plotly from 'plotly.js-basic-dist-min';
import { errorNotice, explain } from './api.js';
import { askPlotData } from './plots_data.js';
import { fmt, h } from './dom.js';
import { parseCsv } from './csv.js';
import { binAd, binCloud, BINS_PER_DECADE, grouping, logAxisTicks, MAX_MARKERS, MAX_SERIES, pointCount, seriesOf } from './series.js';

// Timing marks (performance.mark, read by the benchmark and by Chrome's profiler): the module
// loaded (Plotly parsed), each answer read, each plot drawn.
const mark = (name) => performance.mark('plots:' + name);
mark('module');

// The CSV columns the φ(Ad) and Z(Ad) series read (series.js).
const PLOTTED = ['job_id', 'scene', 'ad', 'radius_um', 'work_of_adhesion_mJ_m2', 'phi', 'z_mean', 'phi_fidelity_bound', 'z_fidelity_bound'];

const LAYOUT = { margin: { l: 60, r: 20, t: 40, b: 50 }, legend: { orientation: 'h', y: -0.2 }, font: { size: 13 } };
const CONFIG = { responsive: true, displaylogo: false };

// #/plots/bins draws the plots in bins whatever their size (the browser test uses it with a
// small ledger; a user may prefer it too).
export async function render(view, arg, requests) {
  const bins = arg === 'bins';
  const status = h('div', { 'aria-live': 'polite' });
  const phiPlot = h('div', { class: 'plot', id: 'plot-phi' });
  const zPlot = h('div', { class: 'plot', id: 'plot-z' });
  const phasePlot = h('div', { class: 'plot', id: 'plot-phase' });
  const mlpBox = h('div', { id: 'mlp-check' });
  view.append(h('h1', {}, 'Plots'), status,
    h('div', { class: 'cols' }, h('section', {}, h('h2', {}, 'φ(Ad)'), phiPlot), h('section', {}, h('h2', {}, 'Z(Ad)'), zPlot)),
    h('div', { class: 'cols' }, h('section', {}, h('h2', {}, 'Phase diagram'), phasePlot), h('section', { class: 'panel' }, h('h2', {}, 'MLP check'), mlpBox)));
  const failed = (err) => status.append(errorNotice('Could not read the data to plot. ' + explain(err), err));
  // The three answers were asked for before this module (Plotly) loaded (plots_data.js); each
  // part is drawn when its answer arrives.
  const asked = requests || askPlotData();
  const parts = [
    asked.results.then((text) => parseCsv(text, PLOTTED)).then((data) => { mark('results-read'); return drawAd(status, phiPlot, zPlot, data, bins); })
      .then(() => mark('ad-drawn')),
    asked.phase.then((phase) => { mark('phase-read'); return drawPhase(phasePlot, phase, bins); }).then(() => mark('phase-drawn')),
    asked.mlp.then((mlp) => drawMlp(mlpBox, mlp)).then(() => mark('mlp-drawn')),
  ];
  await Promise.all(parts.map((p) => p.catch(failed)));
  view.dataset.ready = 'true'; // every part drawn (or its error shown): for the tests and the benchmark
}

function drawAd(status, phiPlot, zPlot, data, forceBins) {
  const level = grouping(data.items);
  const nPoints = pointCount(data.items);
  const binned = forceBins || nPoints > MAX_MARKERS;
  let phiSeries = seriesOf(data.items, 'phi', 'phi_fidelity_bound', level, { text: !binned });
  let zSeries = seriesOf(data.items, 'z_mean', 'z_fidelity_bound', level, { text: !binned });
  if (binned) {
    phiSeries = phiSeries.map((t) => binAd(t));
    zSeries = zSeries.map((t) => binAd(t));
    status.append(h('p', { class: 'muted', id: 'bin-note' }, nPoints + ' (r_p, w, Ad) points: each series is shown as the mean over ' +
      BINS_PER_DECADE + ' bins a decade of Ad (the error bar: the standard error over a bin\'s points and their largest error, in ' +
      'quadrature); the phase diagram\'s runs in a grid, a marker\'s size their count. Filter the runs on the Results page to see each.'));
  }
  if (level !== 'rw')
    status.append(h('p', { class: 'muted', id: 'series-note' }, 'More than ' + MAX_SERIES + ' (r_p, w) pairs are stored: the series are ' +
      (level === 'r' ? 'per r_p' : 'all runs together') + ', each point still one (r_p, w, Ad); hover a point for its w.'));
  if (!phiSeries.length) status.append(h('p', { class: 'muted' }, 'No deposition has a φ yet: submit one.'));
  const axisAd = { title: { text: 'Ad' }, type: 'log', ...logAxisTicks(phiSeries.concat(zSeries).flatMap((t) => t.x)) };
  return Promise.all([
    Plotly.newPlot(phiPlot, phiSeries, { ...LAYOUT, xaxis: axisAd, yaxis: { title: { text: 'φ' } } }, CONFIG),
    Plotly.newPlot(zPlot, zSeries, { ...LAYOUT, xaxis: axisAd, yaxis: { title: { text: 'Z' } } }, CONFIG),
  ]);
}

function drawPhase(phasePlot, phase, forceBins) {
  const b = phase.branches, lm = phase.landmarks;
  const line = (pts, name, dash) => ({ x: pts.map((p) => p.z), y: pts.map((p) => p.phi), name, mode: 'lines', type: 'scatter', line: { dash } });
  const z = phase.stored.map((p) => p.z), phi = phase.stored.map((p) => p.phi);
  const stored = forceBins || phase.stored.length > MAX_MARKERS
    ? (({ x, y, size, text }) => ({ x, y, text, name: 'stored runs (binned)', mode: 'markers', type: 'scatter', marker: { size, symbol: 'circle-open' } }))(
      binCloud(z, phi, phase.stored.map((p) => p.job_id)))
    : { x: z, y: phi, text: phase.stored.map((p) => '#' + p.job_id + ', Ad ' + fmt(p.ad)), name: 'stored runs', mode: 'markers', type: 'scatter',
      marker: { size: 7, symbol: 'circle-open' } };
  return Plotly.newPlot(phasePlot, [
    line(b.adhesive, 'adhesive branch (EOS)'),
    line(b.frictional, 'frictional branch', 'dash'),
    line(b.rcp_line, 'RCP line', 'dot'),
    { x: ['rlp', 'rcp', 'mlp'].map((k) => lm[k].z), y: ['rlp', 'rcp', 'mlp'].map((k) => lm[k].phi), text: ['RLP', 'RCP', 'MLP'],
      name: 'RLP, RCP, MLP', mode: 'markers+text', textposition: 'top center', type: 'scatter', marker: { size: 11, symbol: 'diamond' } },
    stored,
  ], { ...LAYOUT, xaxis: { title: { text: 'Z' } }, yaxis: { title: { text: 'φ' } } }, CONFIG);
}

function drawMlp(mlpBox, mlp) {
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
