// Results: every stored result in one sortable, filterable table, read as the API's own CSV
// (one request for up to 100 000 rows: no JSON objects to build for 10 000 runs), a page of rows
// at a time; the filtered view downloads as CSV; each row links to its run.
import { errorNotice, explain, getText } from './api.js';
import { fmt, h } from './dom.js';
import { parseCsv } from './csv.js';

const PAGE_ROWS = 100;
// Columns shown, in order; any column the daemon adds (a submitter, say) is shown after them.
const COLUMNS = [
  ['job_id', 'Job', 'num'], ['scene', 'Scene'], ['ad', 'Ad', 'num'], ['radius_um', 'r_p (µm)', 'num'],
  ['work_of_adhesion_mJ_m2', 'w (mJ/m²)', 'num'], ['fidelity', 'Preset'], ['settled', 'Settled'],
  ['phi', 'φ', 'num'], ['z_mean', 'Z', 'num'], ['z_mean_no_rattlers', 'Z (no rattlers)', 'num'],
  ['froude', 'Fr', 'num'], ['wall_time_s', 'Wall time (s)', 'num'], ['finished_at', 'Finished'],
];
const HIDDEN = new Set(['phi_voronoi', 'sim_time_s', 'steps', 'phi_fidelity_bound', 'z_fidelity_bound']);

export async function render(view) {
  const status = h('div', { 'aria-live': 'polite' });
  view.append(h('h1', {}, 'Results'), status);
  let data;
  try {
    data = parseCsv(await getText('/v1/results?format=csv'));
  } catch (err) {
    status.append(errorNotice('Could not read the results. ' + explain(err), err));
    return;
  }
  const extra = data.columns.filter((c) => !COLUMNS.some(([k]) => k === c) && !HIDDEN.has(c)).map((c) => [c, c]);
  const columns = COLUMNS.filter(([k]) => data.columns.includes(k)).concat(extra);
  const numeric = new Set(columns.filter((c) => c[2] === 'num').map((c) => c[0]));
  const presets = [...new Set(data.items.map((r) => r.fidelity).filter(Boolean))].sort();
  const scenes = [...new Set(data.items.map((r) => r.scene).filter(Boolean))].sort();

  const f = {
    text: h('input', { type: 'text', id: 'f-text', placeholder: 'any text in the row', size: 16 }),
    scene: select('f-scene', ['', ...scenes]),
    preset: select('f-preset', ['', ...presets]),
    settled: select('f-settled', ['', 'true', 'false']),
    adMin: h('input', { type: 'number', id: 'f-ad-min', step: 'any', min: 0, size: 7 }),
    adMax: h('input', { type: 'number', id: 'f-ad-max', step: 'any', min: 0, size: 7 }),
    radius: h('input', { type: 'number', id: 'f-radius', step: 'any', min: 0, size: 6 }),
    w: h('input', { type: 'number', id: 'f-w', step: 'any', min: 0, size: 6 }),
  };
  const download = h('button', { type: 'button', id: 'csv-download' }, 'Download CSV');
  const count = h('span', { class: 'muted', id: 'results-count' });
  view.append(h('div', { class: 'toolbar', role: 'search' },
    lab('Search', f.text), lab('Scene', f.scene), lab('Preset', f.preset), lab('Settled', f.settled),
    lab('Ad ≥', f.adMin), lab('Ad ≤', f.adMax), lab('r_p (µm)', f.radius), lab('w (mJ/m²)', f.w), download, count));

  let sortKey = 'job_id', sortDir = -1, page = 0, shown = [];
  const headRow = h('tr');
  const body = h('tbody');
  const pager = h('div', { class: 'pager' });
  view.append(h('div', { style: 'overflow-x:auto' }, h('table', { id: 'results-table' }, h('thead', {}, headRow), body)), pager);

  function paintHead() {
    headRow.replaceChildren(...columns.map(([k, label, cls]) => {
      const dir = sortKey === k ? (sortDir > 0 ? 'ascending' : 'descending') : 'none';
      return h('th', { scope: 'col', class: cls, 'aria-sort': dir },
        h('button', { type: 'button', onclick: () => { sortDir = sortKey === k ? -sortDir : 1; sortKey = k; page = 0; update(); } },
          label + (dir === 'ascending' ? ' ▲' : dir === 'descending' ? ' ▼' : '')));
    }));
  }
  function matches(r) {
    const num = (el) => (el.value === '' ? null : Number(el.value));
    const close = (a, b) => Math.abs(a - b) <= 1e-9 * Math.max(1, Math.abs(b));
    if (f.scene.value && r.scene !== f.scene.value) return false;
    if (f.preset.value && r.fidelity !== f.preset.value) return false;
    if (f.settled.value && r.settled !== f.settled.value) return false;
    const ad = r.ad === '' ? null : Number(r.ad);
    if (num(f.adMin) !== null && !(ad !== null && ad >= num(f.adMin))) return false;
    if (num(f.adMax) !== null && !(ad !== null && ad <= num(f.adMax))) return false;
    if (num(f.radius) !== null && !(r.radius_um !== '' && close(Number(r.radius_um), num(f.radius)))) return false;
    if (num(f.w) !== null && !(r.work_of_adhesion_mJ_m2 !== '' && close(Number(r.work_of_adhesion_mJ_m2), num(f.w)))) return false;
    const q = f.text.value.trim().toLowerCase();
    return !q || r._line.toLowerCase().includes(q);
  }
  function update() {
    const key = sortKey, dir = sortDir, isNum = numeric.has(key);
    shown = data.items.filter(matches).sort((a, b) => {
      if (isNum) {
        const x = a[key] === '' ? -Infinity : Number(a[key]), y = b[key] === '' ? -Infinity : Number(b[key]);
        return dir * (x - y);
      }
      return dir * String(a[key]).localeCompare(String(b[key]));
    });
    paintHead();
    paintPage();
  }
  function paintPage() {
    const pages = Math.max(1, Math.ceil(shown.length / PAGE_ROWS));
    page = Math.min(page, pages - 1);
    const rows = shown.slice(page * PAGE_ROWS, (page + 1) * PAGE_ROWS);
    body.replaceChildren(...(rows.length ? rows.map((r) => h('tr', { 'data-job': r.job_id }, columns.map(([k, , cls]) => {
      if (k === 'job_id') return h('td', { class: 'num' }, h('a', { href: '#/run/' + r.job_id }, '#' + r.job_id));
      if (k === 'finished_at') return h('td', {}, r[k].replace('T', ' ').slice(0, 19));
      return h('td', { class: cls }, cls === 'num' ? fmt(r[k]) : r[k]);
    }))) : [h('tr', {}, h('td', { colspan: columns.length, class: 'muted' }, data.items.length ? 'no result matches the filters' : 'no results stored yet'))]));
    count.textContent = shown.length + ' of ' + data.items.length + ' results';
    pager.replaceChildren(
      h('button', { type: 'button', disabled: page === 0, onclick: () => { page--; paintPage(); } }, '← Previous'),
      h('span', {}, 'page ' + (page + 1) + ' of ' + pages),
      h('button', { type: 'button', disabled: page >= pages - 1, onclick: () => { page++; paintPage(); } }, 'Next →'));
  }
  for (const el of Object.values(f)) el.addEventListener('input', () => { page = 0; update(); });
  download.addEventListener('click', () => {
    const blob = new Blob([data.header, ...shown.map((r) => r._line)], { type: 'text/csv' });
    const a = h('a', { href: URL.createObjectURL(blob), download: 'adhpack-results.csv' });
    document.body.append(a);
    a.click();
    setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
  });
  update();
}

function select(id, values) {
  return h('select', { id }, values.map((v) => h('option', { value: v }, v === '' ? 'any' : v)));
}
function lab(text, el) {
  return h('label', { for: el.id }, text, el);
}
