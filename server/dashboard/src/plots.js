// Plots (chart.js, a canvas each): φ(Ad) and Z(Ad) of the stored depositions with error bars, one
// series per (r_p, w); the phase diagram (GET /v1/phase-diagram: the EOS branches, the RCP/RLP/MLP
// points and the stored runs on it); the MLP check (GET /v1/mlp) with its verdicts. Every point is
// drawn and a click on it opens its run (#/plots/bins draws bins instead: series.js, binAd and
// binCloud); each part is drawn as soon as its own answer is in, so a slow one does not hold up
// the others.
import { errorNotice, explain } from './api.js';
import { COLOURS, scatterChart } from './chart.js';
import { askPlotData } from './plots_data.js';
import { fmt, h } from './dom.js';
import { binAd, binCloud, BINS_PER_DECADE, grouping, MAX_MARKERS, MAX_SERIES, seriesOf } from './series.js';

// Timing marks (performance.mark, read by the benchmark and by Chrome's profiler): the module
// loaded, each answer read, each plot drawn.
const mark = (name) => performance.mark('plots:' + name);
mark('module');

// #/plots/bins draws the plots in bins whatever their size (the browser test uses it with a
// small ledger; a user may prefer it too).
export async function render(view, arg) {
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
  // Each part is drawn when its answer arrives.
  const asked = askPlotData();
  const parts = [
    asked.points.then((answer) => { mark('points-read'); return drawAd(status, phiPlot, zPlot, answer, bins); })
      .then(() => mark('ad-drawn')),
    asked.phase.then((phase) => { mark('phase-read'); return drawPhase(phasePlot, phase, bins); }).then(() => mark('phase-drawn')),
    asked.mlp.then((mlp) => drawMlp(mlpBox, mlp)).then(() => mark('mlp-drawn')),
  ];
  await Promise.all(parts.map((p) => p.catch(failed)));
  view.dataset.ready = 'true'; // every part drawn (or its error shown): for the tests and the benchmark
  return () => [phiPlot, zPlot, phasePlot].forEach((el) => el.chart?.stop()); // leaving: no more redraws on resize
}

function drawAd(status, phiPlot, zPlot, answer, forceBins) {
  const points = answer.points, level = grouping(points), nPoints = answer.count;
  const binned = forceBins || nPoints > MAX_MARKERS;
  let phiSeries = seriesOf(points, 'phi', 'phi', level);
  let zSeries = seriesOf(points, 'z_mean', 'z', level);
  mark('ad-series');
  if (binned) {
    phiSeries = phiSeries.map((t) => binAd(t));
    zSeries = zSeries.map((t) => binAd(t));
    status.append(h('p', { class: 'muted', id: 'bin-note' }, nPoints + ' (r_p, w, Ad) points: each series is shown as the mean over ' +
      BINS_PER_DECADE + ' bins a decade of Ad (the error bar: the standard error over a bin\'s points and their largest error, in ' +
      'quadrature); the phase diagram\'s runs in a grid, a marker\'s size their count. A click on a bin lists its runs. ',
      h('a', { href: '#/plots' }, 'Draw every point'), '.'));
  }
  if (answer.truncated)
    status.append(h('p', { class: 'muted', id: 'truncated-note' }, 'The plots hold the first ' + answer.runs + ' depositions stored; ' +
      'the ledger holds more than the daemon groups in one answer.'));
  if (level !== 'rw')
    status.append(h('p', { class: 'muted', id: 'series-note' }, 'More than ' + MAX_SERIES + ' (r_p, w) pairs are stored: the series are ' +
      (level === 'r' ? 'per r_p' : 'all runs together') + ', each point still one (r_p, w, Ad); hover a point for its w.'));
  if (!phiSeries.length) status.append(h('p', { class: 'muted' }, 'No deposition has a φ yet: submit one.'));
  const ad = { title: 'Ad', log: true };
  scatterChart(phiPlot, { traces: phiSeries, x: ad, y: { title: 'φ' }, label: 'φ against Ad of the stored depositions' });
  scatterChart(zPlot, { traces: zSeries, x: ad, y: { title: 'Z' }, label: 'Z against Ad of the stored depositions' });
}

function drawPhase(phasePlot, phase, forceBins) {
  const b = phase.branches, lm = phase.landmarks;
  const line = (pts, name, dash) => ({ x: pts.map((p) => p.z), y: pts.map((p) => p.phi), name, mode: 'lines', line: { dash } });
  const runs = phase.stored, z = [], phi = [], ids = [];
  for (const p of runs) { z.push(p.z); phi.push(p.phi); ids.push([p.job_id]); }
  const stored = forceBins || runs.length > MAX_MARKERS
    ? (({ x, y, size, text, ids: cells }) => ({ x, y, text, ids: cells, name: 'stored runs (binned)', mode: 'markers', marker: { size, symbol: 'circle-open' } }))(
      binCloud(z, phi, runs.map((p) => p.job_id)))
    : { x: z, y: phi, ids, hover: (i) => '#' + runs[i].job_id + ', Ad ' + fmt(runs[i].ad), name: 'stored runs', mode: 'markers', marker: { size: 7, symbol: 'circle-open' } };
  // The runs first, so the theory's lines and landmarks are drawn over the cloud, not under it;
  // each in the colour it had when it was drawn after them.
  scatterChart(phasePlot, { x: { title: 'Z' }, y: { title: 'φ' }, label: 'The phase diagram: φ against Z, the EOS branches and the stored runs', traces: [
    { ...stored, colour: COLOURS[4] },
    { ...line(b.adhesive, 'adhesive branch (EOS)'), colour: COLOURS[0] },
    { ...line(b.frictional, 'frictional branch', 'dash'), colour: COLOURS[1] },
    { ...line(b.rcp_line, 'RCP line', 'dot'), colour: COLOURS[2] },
    { x: ['rlp', 'rcp', 'mlp'].map((k) => lm[k].z), y: ['rlp', 'rcp', 'mlp'].map((k) => lm[k].phi), text: ['RLP', 'RCP', 'MLP'],
      name: 'RLP, RCP, MLP', mode: 'markers+text', marker: { size: 11, symbol: 'diamond' }, colour: COLOURS[3] },
  ] });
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
