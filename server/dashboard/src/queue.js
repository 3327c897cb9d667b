// Queue: running and queued jobs (queue position in submission order, as the workers take them,
// and the daemon's forecast of when each queued job starts and ends), the failed and cancelled
// ones, and the sweeps, active and past (GET /v1/sweeps, newest first) with their points' progress.
// Running jobs follow their progress stream (GET /v1/jobs/{id}/events); the lists refresh every
// few seconds.
import { errorNotice, explain, getJSON, write } from './api.js';
import { duration, fmt, h, notice } from './dom.js';

const REFRESH_MS = 3000;
// A browser keeps about six HTTP/1.1 connections per origin: a few progress streams at once
// leave room for the page's own requests. Other running jobs refresh with the list.
const MAX_STREAMS = 3;
const SWEEPS_SHOWN = 20; // the most recent sweeps, active or past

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
    table(['Position', 'Job', 'Scene', 'Label', 'Sweep', 'Submitted', 'Expected start', 'Expected finish', ''], queued),
    h('p', { class: 'muted' }, 'Expected times: the workers take the queue in order, each job for the wall time of its dry-run estimate, ' +
      'after the running jobs\' ETA; as good as the estimates.'),
    h('h2', {}, 'Sweeps (most recent ' + SWEEPS_SHOWN + ', active and past)'),
    table(['Sweep', 'Label', 'State', 'Created', 'Jobs', 'Queued', 'Running', 'Succeeded', 'Failed', 'Cancelled', 'Points'], sweeps),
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
          status.replaceChildren(errorNotice('Cancel of job ' + j.id + ' refused. ' + explain(err), err));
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

  // The daemon's forecast of a queued job, painted into its row on every refresh (the times move
  // with the running jobs' ETA): "in 5 min 10 s" with the clock time on hover.
  function paintForecast(row, f) {
    if (!row) return;
    const start = row.querySelector('.expected-start'), finish = row.querySelector('.expected-finish');
    if (!f) {
      start.textContent = finish.textContent = '—';
      return;
    }
    const clock = (t) => new Date(t).toLocaleString();
    start.textContent = f.start_in_s < 1 ? 'next free worker' : 'in ' + duration(f.start_in_s);
    start.title = clock(f.start_at);
    finish.textContent = 'in ' + duration(f.finish_in_s);
    finish.title = clock(f.finish_at) + ' (runs about ' + duration(f.wall_time_s) + ')';
    Object.assign(row.dataset, { startInS: f.start_in_s, finishInS: f.finish_in_s, wallS: f.wall_time_s });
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
      // The order the workers take them (a job put back after a shutdown goes first), not id order.
      wait.sort((x, y) => (x.queue_position ?? Infinity) - (y.queue_position ?? Infinity) || x.id - y.id);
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
        h('td', { class: 'num' }, (j.queue_position ?? i) + 1), h('td', {}, jobLink(j)), h('td', {}, j.scene), h('td', {}, j.label ?? ''),
        h('td', {}, j.sweep_id ?? ''), h('td', {}, j.created_at.replace('T', ' ').slice(0, 19)),
        h('td', { class: 'expected-start' }), h('td', { class: 'expected-finish' }),
        h('td', {}, cancelButton(j)))) : [emptyRow(9, 'the queue is empty')]));
      for (const j of wait) paintForecast(queued.querySelector('tr[data-job="' + j.id + '"]'), j.forecast);
      const ended = failed.concat(cancelled).sort((a, b) => (b.finished_at || '').localeCompare(a.finished_at || '')).slice(0, 20);
      if (!same(finished, ended)) finished.replaceChildren(...(ended.length ? ended.map((j) => h('tr', {},
        h('td', {}, jobLink(j)), h('td', {}, j.scene), h('td', { class: 'state state-' + j.state }, j.state),
        h('td', {}, (j.finished_at || '').replace('T', ' ').slice(0, 19)), h('td', { class: 'muted' }, j.error ?? ''))) : [emptyRow(5, 'none')]));
      await paintSweeps();
      const t = new Date().toLocaleTimeString();
      if (!status.querySelector('.notice')) status.replaceChildren(h('span', { class: 'muted' }, 'updated ' + t));
    } catch (err) {
      if (!stopped) status.replaceChildren(errorNotice('Could not read the queue. ' + explain(err), err));
    }
    if (!stopped) timer = setTimeout(refresh, REFRESH_MS);
  }

  async function paintSweeps() {
    const rows = (await getJSON('/v1/sweeps?order=newest_first&limit=' + SWEEPS_SHOWN)).items;
    if (stopped) return;
    sweeps.replaceChildren(...(rows.length ? rows.map((s) => {
      const p = s.points;
      const points = h('td', {}, h('progress', { max: Math.max(p.total, 1), value: p.finished, 'aria-label': 'points of sweep ' + s.id + ' finished' }),
        ' ', h('span', { class: 'muted' }, p.finished + ' of ' + p.total + ' finished, ' + p.succeeded + ' succeeded'));
      return h('tr', { 'data-sweep': s.id, 'data-state': s.state },
        h('td', {}, '#' + s.id), h('td', {}, s.label ?? ''), h('td', { class: 'state state-' + s.state }, s.state),
        h('td', {}, s.created_at.replace('T', ' ').slice(0, 19)), h('td', { class: 'num' }, s.jobs),
        ...['queued', 'running', 'succeeded', 'failed', 'cancelled'].map((k) => h('td', { class: 'num' }, s.counts[k] ?? 0)), points);
    }) : [emptyRow(11, 'no sweep yet')]));
  }

  refresh();
  return () => {
    stopped = true;
    clearTimeout(timer);
    for (const es of streams.values()) es.close();
  };
}

// A table in a box that scrolls sideways if it is wider than the window (the page itself does not).
function table(headers, body) {
  return h('div', { class: 'table-scroll' },
    h('table', {}, h('thead', {}, h('tr', {}, headers.map((t) => h('th', { scope: 'col' }, t)))), body));
}
function emptyRow(span, text) {
  return h('tr', {}, h('td', { colspan: span, class: 'muted' }, text));
}
