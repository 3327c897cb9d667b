// Submit: a form generated from the job-spec schema the daemon serves
// (/schemas/v1/job_spec.schema.json): each field's range, default, allowed values and unit come
// from the schema itself, and only the fields the user fills are sent (the daemon fills the rest
// from the same schema). "Estimate" is POST /v1/jobs?dry_run=true; the daemon's validation
// errors (RFC 9457, one JSON pointer each) are shown at their fields. The sweep builder posts the
// same spec as the base of POST /v1/sweeps with axes × replicas. A job or sweep whose dry-run
// estimate is above an hour (cost.js: the job's dry run, or the daemon's POST /v1/sweeps?dry_run=true
// for a sweep) is queued only after the page asks, in place, and the user says yes. As the user
// edits, the form shows what the lab's stored runs expect of the spec (POST /v1/predict,
// prediction.js), before anything is queued.
import { errorNotice, explain, getJSON, token, write, ApiError } from './api.js';
import { CONFIRM_ABOVE_S, costText, humanDuration, jobCost, sweepCost } from './cost.js';
import { duration, fmt, h, notice } from './dom.js';
import { predictionLines, refusalLines } from './prediction.js';

// Unit suffixes of the schema's property names (SI unless the name says otherwise).
const UNITS = [
  ['_mJ_m2', 'mJ/m²'], ['_kg_m3', 'kg/m³'], ['_m_s', 'm/s'], ['_per_s', '1/s'], ['_um', 'µm'], ['_Pa', 'Pa'],
  ['_rad', 'rad'], ['_radii', 'sphere radii'], ['_s', 's'], ['_m', 'm'],
];
function unitOf(name) {
  const u = UNITS.find(([suffix]) => name.endsWith(suffix));
  return u ? u[1] : '';
}
const SCENE_SECTIONS = { deposition: 'deposition', collision: 'collision', pull_off: 'pull_off' };
// A first spec that runs in seconds: the form starts from it (every value is editable).
const STARTER = { scene: 'deposition', 'particles/count': 50, 'fidelity/preset': 'draft',
  'deposition/adhesion_number': 10, 'deposition/box_side_radii': 5 };
// The prediction follows the form this long after the last keystroke.
const PREDICT_AFTER_MS = 400;

export async function render(view) {
  const schema = await getJSON('/schemas/v1/job_spec.schema.json');
  const fields = new Map(); // JSON pointer -> {input, prop, wrap, error}
  const status = h('div', { id: 'submit-status', 'aria-live': 'polite' });
  const estimate = h('div', { id: 'estimate' });
  const prediction = h('div', { id: 'prediction', 'aria-live': 'polite' });
  const form = h('form', { id: 'spec-form', novalidate: true });

  function fieldFor(pointer, name, prop, required) {
    const id = 'f' + pointer.replaceAll('/', '-');
    const unit = unitOf(name);
    let input;
    const enumValues = prop.enum;
    if (enumValues) {
      input = h('select', { id, name: pointer },
        required ? [] : h('option', { value: '' }, prop.default !== undefined ? 'default (' + prop.default + ')' : 'default'),
        enumValues.map((v) => h('option', { value: v }, v)));
    } else if (prop.type === 'boolean') {
      input = h('select', { id, name: pointer }, h('option', { value: '' }, 'default (' + (prop.default ?? 'by scene') + ')'),
        h('option', { value: 'true' }, 'true'), h('option', { value: 'false' }, 'false'));
    } else if (prop.type === 'number' || prop.type === 'integer') {
      const min = prop.minimum ?? prop.exclusiveMinimum, max = prop.maximum ?? prop.exclusiveMaximum;
      input = h('input', { id, name: pointer, type: 'number', step: prop.type === 'integer' ? 1 : 'any', min, max,
        placeholder: prop.default !== undefined ? 'default ' + prop.default : 'default' });
    } else {
      input = h('input', { id, name: pointer, type: 'text', placeholder: prop.default ?? '' });
    }
    const range = rangeText(prop);
    const error = h('span', { class: 'field-error', id: id + '-error', role: 'alert' });
    input.setAttribute('aria-describedby', id + '-hint ' + id + '-error');
    const wrap = h('div', { class: 'field', 'data-pointer': pointer },
      h('label', { for: id }, name, unit ? h('span', { class: 'unit' }, ' (' + unit + ')') : ''),
      input,
      h('span', { class: 'hint', id: id + '-hint' }, [prop.description, range].filter(Boolean).join(' · ')),
      error);
    fields.set(pointer, { input, prop, wrap, error });
    const start = STARTER[pointer.slice(1)];
    if (start !== undefined) input.value = String(start);
    return wrap;
  }

  const top = [];
  const sections = [];
  for (const [name, prop] of Object.entries(schema.properties)) {
    if (prop.type === 'object' && prop.properties) {
      const fs = h('fieldset', { 'data-section': name }, h('legend', {}, name),
        prop.description ? h('p', { class: 'hint muted' }, prop.description) : null,
        h('div', { class: 'fields' }, Object.entries(prop.properties).map(([k, p]) => fieldFor('/' + name + '/' + k, k, p, false))));
      sections.push([name, fs]);
    } else {
      top.push(fieldFor('/' + name, name, prop, (schema.required || []).includes(name)));
    }
  }
  const sceneInput = fields.get('/scene').input;
  const showSections = () => {
    for (const [name, fs] of sections) {
      const owner = Object.values(SCENE_SECTIONS).includes(name);
      fs.hidden = owner && SCENE_SECTIONS[sceneInput.value] !== name;
    }
  };
  sceneInput.addEventListener('change', showSections);

  // The sweep builder: axes Ad × r_p (comma-separated lists) × replicas.
  const axAd = h('input', { id: 'sweep-ad', type: 'text', placeholder: 'e.g. 1, 10, 100', size: 24 });
  const axR = h('input', { id: 'sweep-radius', type: 'text', placeholder: 'e.g. 1, 5', size: 16 });
  const reps = h('input', { id: 'sweep-replicas', type: 'number', min: 1, max: 1000, step: 1, value: 1, size: 5 });
  const sweepCount = h('span', { class: 'muted', id: 'sweep-count' });
  const sweepBox = h('fieldset', { id: 'sweep-builder' }, h('legend', {}, 'Sweep (optional): axes × replicas'),
    h('div', { class: 'fields' },
      h('div', { class: 'field', 'data-pointer': '/axes/adhesion_number' }, h('label', { for: 'sweep-ad' }, 'adhesion_number values'), axAd,
        h('span', { class: 'hint' }, 'sets deposition.adhesion_number of each point'), h('span', { class: 'field-error', id: 'sweep-ad-error' })),
      h('div', { class: 'field', 'data-pointer': '/axes/radius_um' }, h('label', { for: 'sweep-radius' }, 'radius_um values ', h('span', { class: 'unit' }, '(µm)')), axR,
        h('span', { class: 'hint' }, 'sets particles.radius_um of each point'), h('span', { class: 'field-error', id: 'sweep-radius-error' })),
      h('div', { class: 'field', 'data-pointer': '/axes/replicas' }, h('label', { for: 'sweep-replicas' }, 'replicas'), reps,
        h('span', { class: 'hint' }, 'seeds base.seed + 0 … replicas − 1'), h('span', { class: 'field-error', id: 'sweep-replicas-error' }))),
    sweepCount);
  const list = (el) => el.value.split(/[,\s]+/).filter(Boolean).map(Number);
  const paintCount = () => {
    const n = Math.max(1, list(axAd).length) * Math.max(1, list(axR).length) * Math.max(1, Number(reps.value) || 1);
    sweepCount.textContent = n + ' job' + (n === 1 ? '' : 's');
  };
  for (const el of [axAd, axR, reps]) el.addEventListener('input', paintCount);

  const bEstimate = h('button', { type: 'button', id: 'btn-estimate' }, 'Estimate (dry run)');
  const bSubmit = h('button', { type: 'submit', id: 'btn-submit', class: 'primary' }, 'Submit job');
  const bSweep = h('button', { type: 'button', id: 'btn-sweep' }, 'Submit sweep');
  form.append(h('fieldset', {}, h('legend', {}, 'job'), h('div', { class: 'fields' }, top)), ...sections.map((s) => s[1]), sweepBox,
    h('div', { class: 'toolbar' }, bEstimate, bSubmit, bSweep));
  view.append(h('h1', {}, 'Submit'), h('p', { class: 'muted' }, 'Fields left empty take the schema\'s defaults. ' + (schema.description || '')),
    status, h('div', { class: 'cols' }, form, h('aside', { class: 'panel', 'aria-label': 'Estimate' },
      h('h2', {}, 'Expected from the stored runs'), prediction, h('h2', {}, 'Estimate'), estimate)));
  showSections();
  paintCount();

  function spec() {
    const out = {};
    for (const [pointer, { input, prop }] of fields) {
      const section = pointer.split('/')[1];
      if (fields.get('/scene').input.value !== section && Object.values(SCENE_SECTIONS).includes(section)) continue;
      if (input.value === '') continue;
      let v = input.value;
      if (prop.type === 'boolean') v = v === 'true';
      else if ((prop.type === 'number' || prop.type === 'integer') && !prop.enum) v = Number(v);
      const parts = pointer.split('/').slice(1);
      let o = out;
      for (const p of parts.slice(0, -1)) o = o[p] ??= {};
      o[parts[parts.length - 1]] = v;
    }
    return out;
  }
  function clearErrors() {
    for (const { wrap, error } of fields.values()) { wrap.classList.remove('invalid'); error.textContent = ''; }
    for (const id of ['sweep-ad-error', 'sweep-radius-error', 'sweep-replicas-error']) document.getElementById(id).textContent = '';
    status.replaceChildren();
  }
  // The daemon's errors at their fields: a pointer names a field or one of its parents
  // ("/deposition" for a rule across its fields); anything left over is shown above the form.
  function showProblem(err, prefix = '') {
    const loose = [];
    if (err instanceof ApiError && Array.isArray(err.problem.errors)) {
      for (const e of err.problem.errors) {
        let p = e.pointer || '';
        if (prefix && p.startsWith(prefix)) p = p.slice(prefix.length);
        const axis = { '/axes/adhesion_number': 'sweep-ad-error', '/axes/radius_um': 'sweep-radius-error', '/axes/replicas': 'sweep-replicas-error' };
        const axisKey = Object.keys(axis).find((k) => e.pointer.startsWith(k));
        let target = fields.get(p);
        while (!target && p.lastIndexOf('/') > 0) { p = p.slice(0, p.lastIndexOf('/')); target = fields.get(p); }
        if (axisKey) document.getElementById(axis[axisKey]).textContent = e.message;
        else if (target) {
          target.wrap.classList.add('invalid');
          target.error.textContent = (target.error.textContent ? target.error.textContent + ' · ' : '') + e.message;
        } else loose.push((e.pointer || '(the spec)') + ': ' + e.message);
      }
    }
    status.replaceChildren(errorNotice(explain(err), err), ...loose.map((t) => notice('error', t)));
    const first = form.querySelector('.field.invalid input, .field.invalid select');
    if (first) first.focus();
  }

  bEstimate.addEventListener('click', async () => {
    clearErrors();
    estimate.replaceChildren(h('p', { class: 'muted' }, 'estimating…'));
    try {
      // A dry run queues nothing, but it is a POST: the daemon asks for the token as for a submission.
      const e = await write('POST', '/v1/jobs?dry_run=true', spec());
      estimate.replaceChildren(estimateView(e));
    } catch (err) {
      estimate.replaceChildren();
      showProblem(err);
    }
  });
  // Above CONFIRM_ABOVE_S the submission waits for a yes in the page (#confirm-box); below, or
  // when no estimate can be had (the submission itself then says why: a bad field, the token),
  // it goes at once.
  // `what` is 'job' (the spec's dry run) or 'sweep' (the daemon's sweep dry run: it expands the
  // sweep itself, so the page adds up nothing).
  async function confirmed(what, body) {
    let cost;
    if (what === 'sweep') status.replaceChildren(h('p', { class: 'muted', id: 'sweep-estimating' }, 'Estimating the sweep\'s cost…'));
    try {
      if (what === 'job') {
        const e = await write('POST', '/v1/jobs?dry_run=true', body);
        estimate.replaceChildren(estimateView(e));
        cost = jobCost(e);
      } else {
        cost = sweepCost(await write('POST', '/v1/sweeps?dry_run=true', body));
      }
    } catch {
      status.replaceChildren();
      return true;
    } finally {
      document.getElementById('sweep-estimating')?.remove();
    }
    if (!(cost.wall > CONFIRM_ABOVE_S)) return true;
    return new Promise((resolve) => {
      const yes = h('button', { type: 'button', id: 'btn-confirm', class: 'primary' }, 'Submit anyway');
      const no = h('button', { type: 'button', id: 'btn-confirm-cancel' }, 'Cancel');
      const box = h('div', { class: 'notice confirm', id: 'confirm-box', role: 'alertdialog', 'aria-labelledby': 'confirm-text',
        'data-wall-s': cost.wall },
        h('p', { id: 'confirm-text' }, (what === 'job' ? 'This job is ' : 'This sweep: ') + costText(cost) + ', above the ' +
          humanDuration(CONFIRM_ABOVE_S) + ' that asks first. Submit it?'),
        h('div', { class: 'toolbar' }, yes, no));
      const done = (answer) => {
        if (!answer) status.replaceChildren(notice('ok', 'Not submitted; nothing was queued.'));
        else box.remove();
        resolve(answer);
      };
      yes.addEventListener('click', () => done(true));
      no.addEventListener('click', () => done(false));
      status.replaceChildren(box);
      no.focus(); // the default is no
    });
  }
  form.addEventListener('submit', async (ev) => {
    ev.preventDefault();
    clearErrors();
    bSubmit.disabled = true;
    const s = spec();
    try {
      if (await confirmed('job', s)) {
        const job = await write('POST', '/v1/jobs', s);
        status.replaceChildren(notice('ok', (job.state === 'queued' ? 'Queued as job ' : 'Already stored as job ') + job.id + '.'),
          h('p', {}, h('a', { href: '#/run/' + job.id, id: 'submitted-link' }, 'Follow job ' + job.id)));
      }
    } catch (err) {
      showProblem(err);
    }
    bSubmit.disabled = false;
  });
  bSweep.addEventListener('click', async () => {
    clearErrors();
    const axes = {};
    if (list(axAd).length) axes.adhesion_number = list(axAd);
    if (list(axR).length) axes.radius_um = list(axR);
    axes.replicas = Number(reps.value) || 1;
    const base = spec();
    try {
      if (await confirmed('sweep', { base, axes })) {
        const s = await write('POST', '/v1/sweeps', { base, axes });
        status.replaceChildren(notice('ok', 'Sweep ' + s.id + ': ' + s.created + ' job(s) queued, ' + s.existing + ' already stored.'),
          h('p', {}, h('a', { href: '#/queue' }, 'See the queue')));
      }
    } catch (err) {
      showProblem(err, '/base');
    }
  });

  // What the stored runs expect of the spec, as the user edits it (debounced); only the latest
  // answer is shown. A prediction is a POST: without the token the box says so and asks again
  // once it is entered (main.js sends adhpack:token).
  let timer = null, asked = 0, gone = false;
  async function predictNow() {
    clearTimeout(timer);
    const mine = ++asked;
    prediction.dataset.state = 'pending';
    try {
      const p = await write('POST', '/v1/predict', spec());
      if (mine === asked && !gone) paintPrediction(prediction, predictionLines(p));
    } catch (err) {
      if (mine !== asked || gone) return;
      const lines = !(err instanceof ApiError) ? [explain(err)]
        : err.status !== 401 ? refusalLines(err.status, err.problem)
          : [token() ? explain(err) : 'No prediction yet: this daemon needs a token for POST /v1/predict, as for writes. Enter it under Token; the form asks again with it.'];
      prediction.dataset.state = 'none';
      prediction.replaceChildren(...lines.map((t, i) => h('p', { class: i ? 'muted' : null, id: i ? null : 'prediction-text' }, t)));
    }
  }
  const predictLater = (ev) => {
    if (ev && ev.target && ev.target.closest && ev.target.closest('#sweep-builder')) return; // the sweep's axes are not the spec
    clearTimeout(timer);
    timer = setTimeout(predictNow, PREDICT_AFTER_MS);
  };
  form.addEventListener('input', predictLater);
  form.addEventListener('change', predictLater);
  window.addEventListener('adhpack:token', predictNow);
  predictNow();
  return () => {
    gone = true;
    clearTimeout(timer);
    window.removeEventListener('adhpack:token', predictNow);
  };
}

function paintPrediction(box, p) {
  box.dataset.state = p.inside ? 'inside' : 'outside';
  box.replaceChildren(...[
    h('p', { class: 'headline', id: 'prediction-text' }, p.headline),
    p.inside ? null : h('div', { id: 'prediction-outside' }, h('p', { class: 'warn' }, 'outside the stored runs:'),
      h('ul', {}, p.outside.map((r) => h('li', { class: 'warn' }, r)))),
    h('p', { class: 'muted' }, p.intervals),
    h('p', { class: 'muted' }, p.where),
    p.nearest ? h('p', { class: 'muted' }, 'nearest stored run: ', h('a', { href: '#/run/' + p.nearest.id, id: 'prediction-nearest' }, '#' + p.nearest.id), ' ' + p.nearest.text) : null,
    h('p', { class: 'muted' }, h('a', { href: '#/map' + (p.group ? '/' + encodeURIComponent(p.group) : '') }, 'see the map')),
  ].filter(Boolean));
}

function rangeText(p) {
  const lo = p.minimum !== undefined ? '≥ ' + p.minimum : p.exclusiveMinimum !== undefined ? '> ' + p.exclusiveMinimum : null;
  const hi = p.maximum !== undefined ? '≤ ' + p.maximum : p.exclusiveMaximum !== undefined ? '< ' + p.exclusiveMaximum : null;
  const r = [lo, hi].filter(Boolean).join(', ');
  return r ? 'range ' + r : '';
}

function estimateView(e) {
  const dl = h('dl', { class: 'kv', id: 'estimate-figures' });
  const add = (k, v) => { if (v !== undefined && v !== null && v !== '') dl.append(h('dt', {}, k), h('dd', {}, v)); };
  const est = e.estimate || {}, ts = e.time_step || {};
  add('time step Δt', fmt(ts.time_step_s) + ' s' + (ts.limited_by ? ' (limited by ' + ts.limited_by + ')' : ''));
  add('simulated time', fmt(est.sim_time_s) + ' s');
  add('expected steps', fmt(est.steps));
  add('particle-steps', fmt(est.particle_steps));
  add('expected wall time', duration(est.wall_time_s) + (est.max_wall_time_s ? ' (at most ' + duration(est.max_wall_time_s) + ')' : ''));
  add('basis', est.basis);
  const warnings = e.warnings || [];
  return h('div', {}, dl,
    h('h2', {}, 'Warnings'),
    warnings.length ? h('ul', { id: 'estimate-warnings' }, warnings.map((w) => h('li', { class: 'warn' }, typeof w === 'string' ? w : JSON.stringify(w))))
      : h('p', { class: 'muted' }, 'none'),
    h('details', {}, h('summary', {}, 'everything the daemon returned'), h('pre', {}, JSON.stringify(e, null, 2))));
}
