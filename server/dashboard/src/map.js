// The material map (Plotly, loaded only on this page): what the lab's stored runs predict of φ and
// Z over (log10 Ad, log10 a0/R) for one map group (GET /v1/material-map, docs/predict.md): the
// predicted surface as colour, or its uncertainty (the latent sd), with the measured runs on top
// (hover names a run, a click opens its page). A refusal (409: too few runs, the seed scatter
// unmeasured) is shown in the daemon's words instead of an empty plot. mapgrid.js holds the data
// logic.
import Plotly from 'plotly.js-basic-dist-min';
import { ApiError, errorNotice, explain } from './api.js';
import { askMapData } from './plots_data.js';
import { fmt, h } from './dom.js';
import { logAxisTicks } from './series.js';
import { cellSize, groupOptions, lattice, latticeAxis, nodeText, refusalNotes, runPoints, valueRange } from './mapgrid.js';
import { suggestPanel } from './suggest.js';

const mark = (name) => performance.mark('map:' + name);
const CONFIG = { responsive: true, displaylogo: false };
const OUTPUTS = {
  phi: { name: 'φ', title: 'φ (solid volume fraction)', mean: 'phi_mean', sd: 'phi_latent_sd', measured: 'phi' },
  z: { name: 'Z', title: 'Z (contacts per sphere)', mean: 'z_mean', sd: 'z_latent_sd', measured: 'z' },
};

// #/map draws the group with the most runs; #/map/GROUP (the group's name, URI-encoded) another.
export async function render(view, group, asked) {
  const started = performance.now();
  const status = h('div', { 'aria-live': 'polite', id: 'map-status' });
  const groupSelect = h('select', { id: 'map-group' });
  const showSelect = h('select', { id: 'map-show' },
    h('option', { value: 'mean' }, 'the predicted mean'),
    h('option', { value: 'sd' }, 'its uncertainty (latent sd)'));
  const toolbar = h('div', { class: 'toolbar' },
    h('label', { for: 'map-group' }, 'map group', groupSelect),
    h('label', { for: 'map-show' }, 'colour shows', showSelect));
  const phiPlot = h('div', { class: 'plot', id: 'map-phi' });
  const zPlot = h('div', { class: 'plot', id: 'map-z' });
  const facts = h('div', { id: 'map-facts' });
  view.append(h('h1', {}, 'Map'),
    h('p', { class: 'muted' }, 'What the stored runs predict of φ and Z for a new run, over the adhesion number at impact ' +
      '(Ad = w / (2 ρ U0² r_p), effective) and the material\'s a0/R (the JKR contact radius at zero load over the reduced radius): ' +
      'Gaussian-process regression over the runs of one map group (same preset, friction, restitution, rolling, insertion and bed). ' +
      'The colour is the predicted surface; circles are the measured runs (hover for their figures, click to open one).'),
    toolbar, status);
  groupSelect.addEventListener('change', () => { location.hash = '#/map/' + encodeURIComponent(groupSelect.value); });
  const fillGroups = (groups, current) => {
    groupSelect.replaceChildren(...groupOptions(groups, current).map((o) => h('option', { value: o.value }, o.label)));
    if (current) groupSelect.value = current;
    groupSelect.disabled = !groupSelect.options.length;
  };

  let map;
  try {
    map = await (asked || askMapData(group));
    mark('read');
  } catch (err) {
    // A refusal names the group it is about and the counts; the selector still lists every group
    // the daemon knows, so another can be chosen.
    const p = err instanceof ApiError ? err.problem : {};
    fillGroups(p.groups, p.group || group);
    showSelect.disabled = true;
    status.append(errorNotice('No map to draw. ' + explain(err), err), ...(err instanceof ApiError ? refusalNotes(p) : []).map((t) => h('p', { class: 'muted' }, t)));
    view.dataset.ready = 'true';
    return;
  }
  fillGroups(map.groups, map.group);
  view.append(h('div', { class: 'cols even' },
    h('section', {}, h('h2', {}, 'φ over (Ad, a0/R)'), phiPlot),
    h('section', {}, h('h2', {}, 'Z over (Ad, a0/R)'), zPlot)), facts);

  const s = map.surface;
  const ax = latticeAxis(s.log10_ad), ay = latticeAxis(s.log10_a0_over_R);
  const runs = runPoints(map.runs);
  const hover = { phi: nodeText(s, 'phi'), z: nodeText(s, 'z') };
  const nodes = {};
  for (const k of Object.keys(OUTPUTS)) nodes[k] = { mean: lattice(s, OUTPUTS[k].mean), sd: lattice(s, OUTPUTS[k].sd) };
  const xTicks = logAxisTicks(nodes.phi.mean.x), yTicks = logAxisTicks(nodes.phi.mean.y);

  // A first guess of the cells' size from the box's width; fitted to the drawn axes below.
  const guess = (el) => cellSize({ length: Math.max(200, el.clientWidth - 190), step: ax.step, span: ax.range[1] - ax.range[0] },
    { length: 440 - 85, step: ay.step, span: ay.range[1] - ay.range[0] });
  const traces = (k, show, size) => {
    const o = OUTPUTS[k], grid = nodes[k][show];
    const [cmin, cmax] = show === 'mean' ? valueRange(grid.c, runs[o.measured]) : valueRange(grid.c);
    return [
      { type: 'scatter', mode: 'markers', name: 'predicted', x: grid.x, y: grid.y, text: hover[k], hoverinfo: 'text',
        marker: { symbol: 'square', size, color: grid.c, cmin, cmax, colorscale: show === 'mean' ? 'Viridis' : 'Cividis', line: { width: 0 },
          showscale: true, colorbar: { title: { text: show === 'mean' ? 'predicted ' + o.name : 'latent sd of ' + o.name, side: 'right' }, thickness: 14 } } },
      { type: 'scatter', mode: 'markers', name: 'stored runs', x: runs.x, y: runs.y, text: runs.text, customdata: runs.ids, hoverinfo: 'text',
        // Filled with their measured value on the surface's scale (a run unlike the surface under
        // it stands out); over the uncertainty, plain white.
        marker: show === 'mean'
          ? { symbol: 'circle', size: 9, color: runs[o.measured], cmin, cmax, colorscale: 'Viridis', showscale: false, line: { width: 1.5, color: '#ffffff' } }
          : { symbol: 'circle', size: 8, color: '#ffffff', line: { width: 1.5, color: '#1d2330' } } },
    ];
  };
  const layout = (k) => ({
    height: 440, margin: { l: 70, r: 10, t: 10, b: 60 }, font: { size: 13 }, showlegend: false, hovermode: 'closest',
    xaxis: { title: { text: 'Ad, effective (dimensionless; log scale)' }, type: 'log', range: ax.range, ...xTicks, showgrid: false, zeroline: false },
    yaxis: { title: { text: 'a0/R (dimensionless; log scale)' }, type: 'log', range: ay.range, ...yTicks, showgrid: false, zeroline: false },
    meta: k,
  });
  // The marker that covers a cell, from the axes as drawn (after a resize or a zoom too).
  const fit = (el) => {
    const fl = el._fullLayout;
    if (!fl?.xaxis?._length) return;
    const size = cellSize({ length: fl.xaxis._length, step: ax.step, span: fl.xaxis.range[1] - fl.xaxis.range[0] },
      { length: fl.yaxis._length, step: ay.step, span: fl.yaxis.range[1] - fl.yaxis.range[0] });
    if (el.data[0].marker.size !== size) return Plotly.restyle(el, { 'marker.size': size }, [0]);
  };
  const plots = [['phi', phiPlot], ['z', zPlot]];
  await Promise.all(plots.map(async ([k, el]) => {
    await Plotly.newPlot(el, traces(k, 'mean', guess(el)), layout(k), CONFIG);
    await fit(el);
    el.on('plotly_relayout', () => fit(el));
    el.on('plotly_click', (ev) => {
      const run = (ev.points || []).find((p) => p.curveNumber === 1);
      if (run) location.hash = '#/run/' + run.customdata;
    });
  }));
  showSelect.addEventListener('change', async () => {
    delete view.dataset.ready;
    await Promise.all(plots.map(([k, el]) => Plotly.react(el, traces(k, showSelect.value, el.data[0].marker.size), layout(k), CONFIG)));
    view.dataset.show = showSelect.value;
    view.dataset.ready = 'true';
  });

  const m = map.map || {}, sc = m.seed_scatter || {}, hp = m.hyperparameters || {};
  const ell = (o) => o ? fmt(o.length_scale_log10_ad, 2) + ' decades in Ad, ' + fmt(o.length_scale_log10_a0_over_R, 2) + ' in a0/R' : '—';
  const range = (r) => r ? fmt(10 ** r[0], 3) + ' to ' + fmt(10 ** r[1], 3) : '—';
  facts.append(h('div', { class: 'cols' },
    h('section', { class: 'panel' }, h('h2', {}, 'The fit'),
      h('dl', { class: 'kv' },
        h('dt', {}, 'runs on the map'), h('dd', { id: 'map-runs' }, String(m.runs ?? map.runs.length) + (m.pooled ? ' (pooled in cells)' : '')),
        h('dt', {}, 'Ad (effective)'), h('dd', {}, range(m.range?.log10_ad)),
        h('dt', {}, 'a0/R'), h('dd', {}, range(m.range?.log10_a0_over_R)),
        h('dt', {}, 'seed scatter'), h('dd', {}, 'φ ' + fmt(sc.phi_sd, 2) + ', Z ' + fmt(sc.z_mean_sd, 2) + (sc.basis ? ' (' + sc.basis + ')' : '')),
        h('dt', {}, 'length scales, φ'), h('dd', {}, ell(hp.phi)),
        h('dt', {}, 'length scales, Z'), h('dd', {}, ell(hp.z_mean)))),
    h('section', {}, h('details', {}, h('summary', {}, 'the ' + map.runs.length + ' runs on this map'),
      h('div', { class: 'table-scroll map-runs' }, h('table', { id: 'map-runs-table' },
        h('thead', {}, h('tr', {}, ['job', 'Ad', 'a0/R', 'φ', 'Z'].map((t, i) => h('th', { class: i ? 'num' : null }, t)))),
        h('tbody', {}, map.runs.map((r, i) => h('tr', {},
          h('td', {}, h('a', { href: '#/run/' + r.job_id }, '#' + r.job_id)),
          h('td', { class: 'num' }, fmt(runs.x[i], 3)), h('td', { class: 'num' }, fmt(runs.y[i], 3)),
          h('td', { class: 'num' }, fmt(r.phi, 3)), h('td', { class: 'num' }, fmt(r.z_mean, 3)))))))))));
  view.append(suggestPanel());
  mark('drawn');
  view.dataset.drawMs = String(Math.round(performance.now() - started));
  view.dataset.show = 'mean';
  view.dataset.ready = 'true';
}
