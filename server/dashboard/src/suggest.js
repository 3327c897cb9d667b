// The next runs that would teach the lab's map most (GET /v1/suggest, docs/predict.md), on the map
// page: a base material and a box in Ad, the K points the daemon chooses with what it expects of
// each, and a button that queues them as one sweep (the answer's own sweep body). Its cost is the
// daemon's sweep dry run; above CONFIRM_ABOVE_S it asks first, as the submit page does.
import { errorNotice, explain, getJSON, write } from './api.js';
import { CONFIRM_ABOVE_S, costText, sweepCost } from './cost.js';
import { fmt, h, notice } from './dom.js';

const field = (id, label, attrs) => h('label', { for: id }, label, h('input', { id, type: 'number', step: 'any', ...attrs }));

// The query of GET /v1/suggest from the panel's fields (empty ones left to the daemon's defaults).
export function suggestQuery(values) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(values)) if (v !== '' && v !== undefined && v !== null) q.set(k, String(v));
  return '/v1/suggest?' + q.toString();
}

export function suggestPanel() {
  const inputs = {
    n: field('suggest-n', 'runs', { min: '1', max: '50', step: '1', value: '4' }),
    ad_min: field('suggest-ad-min', 'Ad from', { min: '0', placeholder: 'stored range' }),
    ad_max: field('suggest-ad-max', 'to', { min: '0', placeholder: 'stored range' }),
    radius_um: field('suggest-radius', 'r_p (µm)', { min: '0.01', value: '5' }),
    work_of_adhesion_mJ_m2: field('suggest-w', 'w (mJ/m²)', { min: '0', value: '30' }),
    replicas: field('suggest-replicas', 'seeds each', { min: '1', max: '10', step: '1', value: '2' }),
  };
  const ask = h('button', { type: 'button', id: 'suggest-go' }, 'Suggest');
  const out = h('div', { id: 'suggest-out', 'aria-live': 'polite' });
  ask.addEventListener('click', async () => {
    out.replaceChildren(h('p', { class: 'muted' }, 'asking the map…'));
    const values = Object.fromEntries(Object.entries(inputs).map(([k, l]) => [k, l.querySelector('input').value]));
    let s;
    try {
      s = await getJSON(suggestQuery(values));
    } catch (err) {
      out.replaceChildren(errorNotice('No suggestion. ' + explain(err), err));
      return;
    }
    out.replaceChildren(table(s), queueButton(s, out));
    out.dataset.points = String(s.points.length);
  });
  return h('section', { class: 'panel', id: 'suggest' }, h('h2', {}, 'Next runs'),
    h('p', { class: 'muted' }, 'The runs whose results would remove most of the map\'s uncertainty over the box, for a base material ' +
      '(Ad set through the impact speed, a0/R through Young\'s modulus); points outside the JKR regime or the gravity envelope are left out.'),
    h('div', { class: 'toolbar' }, ...Object.values(inputs), ask), out);
}

function table(s) {
  const pm = (o) => fmt(o.mean, 3) + ' ± ' + fmt(o.sd, 2);
  return h('div', { class: 'table-scroll' }, h('table', { id: 'suggest-table' },
    h('thead', {}, h('tr', {}, ['Ad', 'E (Pa)', 'a0/R', 'expected φ', 'expected Z', 'teaches'].map((t) => h('th', { class: 'num' }, t)))),
    h('tbody', {}, s.points.map((p) => h('tr', {},
      h('td', { class: 'num' }, fmt(p.adhesion_number, 4)), h('td', { class: 'num' }, fmt(p.youngs_modulus_Pa, 3)),
      h('td', { class: 'num' }, fmt(p.a0_over_R, 3)), h('td', { class: 'num' }, pm(p.predicted.phi)),
      h('td', { class: 'num' }, pm(p.predicted.z_mean)), h('td', { class: 'num' }, fmt(p.variance_reduction, 2)))))));
}

function queueButton(s, out) {
  const go = h('button', { type: 'button', id: 'suggest-queue', class: 'primary' }, 'Queue these as one sweep');
  const queue = async () => {
    const sweep = await write('POST', '/v1/sweeps', s.sweep);
    out.append(notice('ok', 'sweep #' + sweep.id + ' queued: ' + sweep.jobs.length + ' jobs (' + sweep.created + ' new)'));
    out.dataset.sweep = String(sweep.id);
  };
  go.addEventListener('click', async () => {
    go.disabled = true;
    try {
      const cost = sweepCost(await write('POST', '/v1/sweeps?dry_run=true', s.sweep));
      if (cost.wall <= CONFIRM_ABOVE_S) return await queue();
      const yes = h('button', { type: 'button', id: 'suggest-confirm', class: 'primary' }, 'Queue anyway');
      const box = h('div', { class: 'notice confirm', id: 'suggest-confirm-box', role: 'alertdialog' },
        h('p', {}, 'This sweep: ' + costText(cost) + '.'), yes);
      yes.addEventListener('click', async () => {
        box.remove();
        try {
          await queue();
        } catch (err) {
          out.append(errorNotice('Not queued. ' + explain(err), err));
        }
      });
      out.append(box);
    } catch (err) {
      out.append(errorNotice('Not queued. ' + explain(err), err));
      go.disabled = false;
    }
  });
  return go;
}
