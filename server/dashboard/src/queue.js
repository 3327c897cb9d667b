// Queue: running and queued jobs (queue position in submission order, as the workers take them),
// the failed and cancelled ones, and the sweeps they belong to. Running jobs follow their
// progress stream (GET /v1/jobs/{id}/events); the lists refresh every few seconds.
import { explain, getJSON, write } from './api.js';
import { duration, fmt, h, notice } from './dom.js';

const REFRESH_MS = 3000;
// A browser keeps about six HTTP/1.1 connections per origin: a few progress streams at once
// leave room for the page's own requests. Other running jobs refresh with the list.
const MAX_STREAMS = 3;

export function render(view) {
  const status = h('div', { 'aria-live': 'polite' });
  const running = h('tbody');
  const queued = h('tbody');
  const finished = h('tbody');
  const sweeps = h('tbody');
  const streams = new Map(); // job id -> EventSource
  const progressCells = new Map(); // job id -> {bar, text}
  let timer = null;
  let stopped = false;

  view.append(
    h('h1', {}, 'Queue'),
    status,
    h('h2', {}, 'Running'),
    table(['Job', 'Scene', 'Label', 'Sweep', 'Started', 'Progress', 'ETA', ''], running),
    h('h2', {}, 'Queued'),
    table(['Position', 'Job', 'Scene', 'Label', 'Sweep', 'Submitted', ''], queued),
    h('h2', {}, 'Sweeps of these jobs'),
    table(['Sweep', 'Label', 'Jobs', 'Queued', 'Running', 'Succeeded', 'Failed', 'Cancelled'], sweeps),
    h('h2', {}, 'Failed and cancelled (most recent)'),
    table(['Job', 'Scene', 'State', 'Finished', 'Reason'], finished),
  );

  function jobLink(j) {
    return h('a', { href: '#/run/' + j.id }, '#' + j.id);
  }
  function cancelButton(j) {
    return h('button', {
      type: 'button',
      'aria-label': 'Cancel job ' + j.id,
      onclick: async (e) => {
        e.target.disabled = true;
        try {
          await write('DELETE', '/v1/jobs/' + j.id);
          status.replaceChildren(notice('ok', 'Job ' + j.id + ' cancelled.'));
          refresh();
        } catch (err) {
          status.replaceChildren(notice('error', 'Cancel of job ' + j.id + ' refused. ' + explain(err)));
          e.target.disabled = false;
        }
      },
    }, 'Cancel');
  }
  function paintProgress(id, p) {
    const cells = progressCells.get(id);
    if (!cells || !p) return;
    const pct = 100 * (p.fraction ?? 0);
    cells.bar.value = p.fraction ?? 0;
    cells.text.textContent = pct.toFixed(pct < 10 ? 1 : 0) + ' %, ' + fmt(p.steps) + ' steps';
    cells.eta.textContent = duration(p.eta_s);
  }
  function follow(j) {
    if (streams.has(j.id) || streams.size >= MAX_STREAMS) return;
    const es = new EventSource('/v1/jobs/' + j.id + '/events');
    const onEvent = (ev) => {
      const data = JSON.parse(ev.data);
      paintProgress(j.id, data.progress);
      if (ev.type === 'state') {
        es.close();
        streams.delete(j.id);
        refresh();
      }
    };
    es.addEventListener('progress', onEvent);
    es.addEventListener('state', onEvent);
    es.onerror = () => {
      es.close();
      streams.delete(j.id);
    };
    streams.set(j.id, es);
  }

  async function listAll(state, limit) {
    return (await getJSON('/v1/jobs?state=' + state + '&limit=' + limit)).items;
  }

  async function refresh() {
    clearTimeout(timer);
    try {
      const [run, wait, failed, cancelled] = await Promise.all([
        listAll('running', 100),
        listAll('queued', 1000),
        listAll('failed', 1000),
        listAll('cancelled', 1000),
      ]);
      if (stopped) return;
      // A table is rebuilt only when its jobs changed (a button under the pointer stays put);
      // the running jobs' progress is painted into the cells in place.
      const same = (body, rows) => {
        const key = rows.map((j) => j.id + ':' + j.state).join(',');
        if (body.dataset.key === key) return true;
        body.dataset.key = key;
        return false;
      };
      for (const j of run) paintProgress(j.id, j.progress);
      if (!same(running, run)) running.replaceChildren(...(run.length ? run.map((j) => {
        const bar = h('progress', { max: 1, value: j.progress?.fraction ?? 0, 'aria-label': 'progress of job ' + j.id });
        const text = h('span', { class: 'muted' });
        const eta = h('td', {});
        progressCells.set(j.id, { bar, text, eta });
        const row = h('tr', { 'data-job': j.id }, h('td', {}, jobLink(j)), h('td', {}, j.scene), h('td', {}, j.label ?? ''),
          h('td', {}, j.sweep_id ?? ''), h('td', {}, (j.started_at || '').replace('T', ' ').slice(0, 19)),
          h('td', {}, bar, ' ', text), eta, h('td', {}, cancelButton(j)));
        paintProgress(j.id, j.progress);
        follow(j);
        return row;
      }) : [emptyRow(8, 'nothing running')]));
      if (!same(queued, wait)) queued.replaceChildren(...(wait.length ? wait.map((j, i) => h('tr', { 'data-job': j.id },
        h('td', { class: 'num' }, i + 1), h('td', {}, jobLink(j)), h('td', {}, j.scene), h('td', {}, j.label ?? ''),
        h('td', {}, j.sweep_id ?? ''), h('td', {}, j.created_at.replace('T', ' ').slice(0, 19)),
        h('td', {}, cancelButton(j)))) : [emptyRow(7, 'the queue is empty')]));
      const ended = failed.concat(cancelled).sort((a, b) => (b.finished_at || '').localeCompare(a.finished_at || '')).slice(0, 20);
      if (!same(finished, ended)) finished.replaceChildren(...(ended.length ? ended.map((j) => h('tr', {},
        h('td', {}, jobLink(j)), h('td', {}, j.scene), h('td', { class: 'state state-' + j.state }, j.state),
        h('td', {}, (j.finished_at || '').replace('T', ' ').slice(0, 19)), h('td', { class: 'muted' }, j.error ?? ''))) : [emptyRow(5, 'none')]));
      await paintSweeps(run.concat(wait));
      const t = new Date().toLocaleTimeString();
      if (!status.querySelector('.notice')) status.replaceChildren(h('span', { class: 'muted' }, 'updated ' + t));
    } catch (err) {
      if (!stopped) status.replaceChildren(notice('error', 'Could not read the queue. ' + explain(err)));
    }
    if (!stopped) timer = setTimeout(refresh, REFRESH_MS);
  }

  async function paintSweeps(active) {
    const ids = [...new Set(active.map((j) => j.sweep_id).filter((s) => s))].slice(0, 20);
    const rows = await Promise.all(ids.map((id) => getJSON('/v1/sweeps/' + id)));
    if (stopped) return;
    sweeps.replaceChildren(...(rows.length ? rows.map((s) => h('tr', { 'data-sweep': s.id },
      h('td', {}, '#' + s.id), h('td', {}, s.request?.label ?? ''), h('td', { class: 'num' }, s.jobs.length),
      ...['queued', 'running', 'succeeded', 'failed', 'cancelled'].map((k) => h('td', { class: 'num' }, s.counts[k] ?? 0)))) : [emptyRow(8, 'no sweep has jobs waiting or running')]));
  }

  refresh();
  return () => {
    stopped = true;
    clearTimeout(timer);
    for (const es of streams.values()) es.close();
  };
}

function table(headers, body) {
  return h('table', {}, h('thead', {}, h('tr', {}, headers.map((t) => h('th', { scope: 'col' }, t)))), body);
}
function emptyRow(span, text) {
  return h('tr', {}, h('td', { colspan: span, class: 'muted' }, text));
}
