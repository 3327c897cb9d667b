// A run: its state (live while it runs), spec, result, uncertainty and warnings, and for a
// deposition the packing viewer (viewer.js, loaded with three.js only on this page).
import { ApiError, errorNotice, explain, getJSON } from './api.js';
import { duration, fmt, h } from './dom.js';

const KEY_FIGURES = [
  ['phi', 'φ (slab)'], ['phi_voronoi', 'φ (Voronoi)'], ['z_mean', 'Z'], ['z_mean_no_rattlers', 'Z without the slab\'s rattlers'],
  ['n_rattlers', 'rattlers in the slab (Z < 2)'], ['n_in_slab', 'spheres in the slab'], ['analysis_valid', 'measurable'],
  ['ad', 'Ad'], ['ad_effective', 'Ad effective'],
  ['tabor_parameter', 'Tabor parameter (JKR holds above 1)'], ['a0_over_R', 'a0/R'], ['impact_over_sticking', 'U0 / sticking speed'],
  ['gravity_effect', 'gravity effect'], ['froude', 'Froude number'], ['settled', 'settled'], ['settled_by', 'settled by'],
  ['bed_height_m', 'bed height (m)'], ['sim_time_s', 'simulated time (s)'], ['steps', 'steps'], ['wall_time_s', 'wall time (s)'],
];

export async function render(view, idText) {
  const id = Number(idText);
  view.append(h('h1', {}, 'Run #' + id));
  let job;
  try {
    job = await getJSON('/v1/jobs/' + id);
  } catch (err) {
    view.append(errorNotice(err instanceof ApiError && err.status === 404 ? 'There is no job ' + id + '.' : explain(err), err));
    return;
  }
  const stateLine = h('p', { id: 'run-state' });
  view.append(stateLine);
  let es = null, viewer = null;
  const paintState = (j) => {
    const p = j.progress;
    stateLine.replaceChildren(h('span', { class: 'state state-' + j.state, 'data-state': j.state }, j.state),
      p ? ' — ' + Math.round(100 * p.fraction) + ' %, ETA ' + duration(p.eta_s) : '',
      j.error ? h('span', { class: 'bad' }, ' — ' + j.error) : '');
  };
  paintState(job);
  const terminal = (s) => s === 'succeeded' || s === 'failed' || s === 'cancelled';
  const body = h('div');
  view.append(body);
  if (!terminal(job.state)) {
    es = new EventSource('/v1/jobs/' + id + '/events');
    const onEvent = async (ev) => {
      const j = JSON.parse(ev.data);
      paintState(j);
      if (ev.type === 'state') {
        es.close();
        es = null;
        viewer = await details(body, await getJSON('/v1/jobs/' + id));
      }
    };
    es.addEventListener('progress', onEvent);
    es.addEventListener('state', onEvent);
    body.append(h('h2', {}, 'Spec'), h('pre', {}, JSON.stringify(job.spec, null, 2)));
  } else {
    viewer = await details(body, job);
  }
  return () => {
    if (es) es.close();
    if (viewer) viewer.dispose();
  };
}

async function details(body, job) {
  body.replaceChildren();
  let result = null;
  if (job.links.result) result = await getJSON(job.links.result);
  const r = result ? result.result : {};
  const dl = h('dl', { class: 'kv', id: 'run-figures' });
  for (const [k, label] of KEY_FIGURES)
    if (r[k] !== undefined && r[k] !== null) dl.append(h('dt', {}, label), h('dd', {}, typeof r[k] === 'number' ? fmt(r[k], 5) : String(r[k])));
  const u = r.uncertainty;
  const uncertainty = u ? h('dl', { class: 'kv', id: 'run-uncertainty' },
    h('dt', {}, 'fidelity preset'), h('dd', {}, (u.fidelity?.preset ?? '—') +
      (r.preset_revision ? ' (presets of ' + r.preset_revision + ')' : ' (presets before revisions were recorded)')),
    h('dt', {}, 'φ bound'), h('dd', {}, u.fidelity?.phi ?? 'none'),
    h('dt', {}, 'Z bound'), h('dd', {}, u.fidelity?.z_mean ?? 'none'),
    h('dt', {}, 'basis'), h('dd', {}, u.fidelity?.basis ?? ''),
    h('dt', {}, 'statistical'), h('dd', {}, u.statistical?.basis ?? '')) : h('p', { class: 'muted' }, 'no uncertainty recorded');
  const warnings = r.warnings || [];
  const viewerBox = h('section', { 'aria-label': 'Packing viewer' });
  body.append(
    h('div', { class: 'cols' },
      h('div', {}, viewerBox),
      h('div', { class: 'panel' },
        h('h2', {}, 'Result'), result ? dl : h('p', { class: 'muted' }, job.state === 'succeeded' ? 'no result' : 'the run has no result'),
        h('h2', {}, 'Uncertainty'), uncertainty,
        h('h2', {}, 'Warnings'), warnings.length ? h('ul', { id: 'run-warnings' }, warnings.map((w) => h('li', { class: 'warn' }, typeof w === 'string' ? w : JSON.stringify(w))))
          : h('p', { class: 'muted' }, 'none'),
        h('p', {}, job.links.snapshot ? h('a', { href: job.links.snapshot }, 'Download the H5MD snapshot') : ''))),
    h('h2', {}, 'Spec'), h('pre', { id: 'run-spec' }, JSON.stringify(job.spec, null, 2)),
    result ? h('details', {}, h('summary', {}, 'the full result'), h('pre', {}, JSON.stringify(r, null, 2))) : '');
  if (!job.links.packing) {
    viewerBox.append(h('p', { class: 'muted' }, job.scene === 'deposition' ? 'No packing stored for this run.' : 'A ' + job.scene + ' run has no packing to show.'));
    return null;
  }
  viewerBox.append(h('h2', {}, 'Packing'));
  const { mountViewer } = await import('./viewer.js');
  return mountViewer(viewerBox, job.links.packing);
}
