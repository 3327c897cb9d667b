// A scatter chart on one canvas, for the plots page: markers, lines, error bars, a legend that
// shows and hides a series, hover text, a click that opens a run, and box zoom. Plotly drew these
// plots in SVG, one element a marker, after evaluating 1 MB of script: at 10 000 runs that was
// most of the page's time (docs/dashboard.md, Speed); a canvas draws every run in milliseconds,
// so none has to be binned away. The map page keeps Plotly (its plots are not this size).
//
// A trace: { name, x, y, mode: 'markers' | 'lines' | 'markers+lines' | 'markers+text',
//   error_y: { array } (optional), text: [hover lines, '\n' between them; the label drawn for
//   'markers+text'] or hover: (i) => the same, made when a point is hovered, ids: [[job ids of
//   each point]] (optional: a click opens the run, or lists them), marker: { symbol: 'circle' |
//   'circle-open' | 'diamond', size (px, or one a marker) }, line: { dash }, colour (optional: the
//   k-th trace takes the k-th of COLOURS) }.
import { fmt, h } from './dom.js';
import { extent, linearTicks, logTicks, paddedRange, tickText } from './axes.js';

// Plotly's own colour sequence, so the plots read as they did.
export const COLOURS = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b', '#e377c2', '#7f7f7f', '#bcbd22', '#17becf'];
const colourOf = (t, k) => t.colour || COLOURS[k % COLOURS.length];
const MARGIN = { l: 64, r: 16, t: 14, b: 46 };
const HEIGHT = 420;
const HIT_PX = 8; // how near a marker the pointer must be to hover it
const DRAG_PX = 4;
const TICK_PX = 44; // the room an x tick's label takes // a press that moves less than this is a click, not a zoom
const MAX_LINKS = 200; // runs listed by a click on one point (a bin can hold thousands)
const DASH = { dash: [6, 4], dot: [2, 3] };
// A trace of more markers than this draws its filled circles as rings: in Chrome's software
// canvas a ring rasterises in a quarter of a disc's time (10 000 discs took 200 ms here), and in a
// cloud of thousands overlapping rings show the density that discs would hide.
const DENSE = 1000;

// Draws the chart into `host` (emptied) and returns its state, `host.chart`, which the tests and
// the benchmark read: the traces, which are shown, the ticks, the markers drawn and where a point is.
export function scatterChart(host, { traces, x: xAxis, y: yAxis, label }) {
  const canvas = h('canvas', { role: 'img', 'aria-label': label });
  const band = h('div', { class: 'chart-band', hidden: true });
  const tip = h('div', { class: 'chart-tip', role: 'status', hidden: true });
  const reset = h('button', { type: 'button', class: 'chart-reset', hidden: true }, 'Reset zoom');
  const frame = h('div', { class: 'chart' }, canvas, band, tip, reset);
  const legend = h('div', { class: 'chart-legend' });
  host.replaceChildren(frame, legend);
  const full = {
    x: paddedRange(extent(traces.map((t) => t.x), xAxis.log), xAxis.log),
    y: paddedRange(extent(traces.map((t) => t.y), false, traces.map((t) => t.error_y?.array)), false),
  };
  // A canvas the CPU draws: in software GL (SwiftShader) a GPU canvas took seconds to raster 10 000 circles.
  const c = { canvas, ctx: canvas.getContext('2d', { willReadFrequently: true }), traces, xAxis, yAxis, view: full, size: { w: 0, h: HEIGHT }, screen: [] };
  const state = { traces, shown: traces.map(() => true), xTicks: [], yTicks: [], markers: 0 };
  const draw = () => {
    drawChart(c, state);
    host.dataset.markers = String(state.markers);
  };
  const tips = tipOf(c, tip);
  const zoom = (view) => {
    c.view = view || full;
    reset.hidden = !view;
    tips.unpin();
    draw();
  };
  pointer(c, band, tips, zoom);
  reset.addEventListener('click', () => zoom(null));
  legend.append(...legendOf(traces, state.shown, () => { tips.unpin(); draw(); }));
  state.at = (k, i) => { // a point's position on the page, for the tests
    const r = canvas.getBoundingClientRect();
    return { x: r.left + c.screen[k][2 * i], y: r.top + c.screen[k][2 * i + 1] };
  };
  draw();
  // Redrawn to the new width when the page is resized (Plotly's `responsive`).
  let width = canvas.clientWidth;
  const resized = new ResizeObserver(() => { if (canvas.clientWidth !== width) { width = canvas.clientWidth; draw(); } });
  resized.observe(frame);
  state.stop = () => resized.disconnect();
  host.chart = state;
  return state;
}

// The chart's scales at its current view and size: value to canvas pixel and back.
const pxOfX = (c, v) => MARGIN.l + ((c.xAxis.log ? Math.log10(v) : v) - c.view.x[0]) / (c.view.x[1] - c.view.x[0]) * (c.size.w - MARGIN.l - MARGIN.r);
const pxOfY = (c, v) => MARGIN.t + (c.view.y[1] - v) / (c.view.y[1] - c.view.y[0]) * (c.size.h - MARGIN.t - MARGIN.b);
const xOfPx = (c, px) => c.view.x[0] + (px - MARGIN.l) / (c.size.w - MARGIN.l - MARGIN.r) * (c.view.x[1] - c.view.x[0]);
const yOfPx = (c, py) => c.view.y[1] - (py - MARGIN.t) / (c.size.h - MARGIN.t - MARGIN.b) * (c.view.y[1] - c.view.y[0]);

function drawChart(c, state) {
  const { canvas, ctx } = c;
  c.size = { w: Math.max(200, canvas.clientWidth), h: HEIGHT };
  const dpr = window.devicePixelRatio || 1;
  canvas.width = Math.round(c.size.w * dpr);
  canvas.height = Math.round(c.size.h * dpr);
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, c.size.w, c.size.h);
  const fit = Math.max(2, Math.floor((c.size.w - MARGIN.l - MARGIN.r) / TICK_PX)); // x labels the axis holds
  state.xTicks = (c.xAxis.log ? logTicks(c.view.x, fit) : linearTicks(c.view.x)).map((value) => ({ value, text: tickText(value) }));
  state.yTicks = linearTicks(c.view.y).map((value) => ({ value, text: tickText(value) }));
  const x = (v) => pxOfX(c, v), y = (v) => pxOfY(c, v);
  drawAxes(ctx, c.size, state, x, y, c.xAxis, c.yAxis);
  ctx.save();
  ctx.beginPath();
  ctx.rect(MARGIN.l, MARGIN.t, c.size.w - MARGIN.l - MARGIN.r, c.size.h - MARGIN.t - MARGIN.b);
  ctx.clip();
  state.markers = 0;
  c.screen = c.traces.map((t, k) => {
    if (!state.shown[k]) return null;
    const xy = project(t, x, y);
    drawTrace(ctx, t, xy, y, colourOf(t, k));
    if (t.mode.includes('markers')) state.markers += t.x.length;
    return xy;
  });
  ctx.restore();
  // Labels after the clip: one above a marker at the top of the range would be cut in half.
  c.traces.forEach((t, k) => { if (c.screen[k] && t.mode.includes('text')) drawLabels(ctx, t, c.screen[k], c.size); });
}

// The nearest shown point within HIT_PX of (px, py), in canvas pixels, inside the plot's frame.
function hit(c, px, py) {
  if (px < MARGIN.l || px > c.size.w - MARGIN.r || py < MARGIN.t || py > c.size.h - MARGIN.b) return null;
  let best = null, bestD = HIT_PX * HIT_PX;
  c.screen.forEach((xy, k) => {
    if (!xy) return;
    for (let i = 0; i < xy.length; i += 2) {
      const d = (xy[i] - px) ** 2 + (xy[i + 1] - py) ** 2;
      if (d <= bestD) { bestD = d; best = { k, i: i / 2 }; }
    }
  });
  return best;
}

// The hover box: a point's series, values and text; pinned (with links to its runs) by a click on
// a point of several runs, until Close, Escape or a click elsewhere.
function tipOf(c, tip) {
  const t = { pinned: false };
  t.unpin = () => { t.pinned = false; tip.hidden = true; };
  tip.addEventListener('keydown', (e) => { if (e.key === 'Escape') t.unpin(); });
  t.show = (p, px, py, links) => {
    const tr = c.traces[p.k], ids = tr.ids?.[p.i] || [];
    const lines = [tr.name, c.xAxis.title + ' ' + fmt(tr.x[p.i]) + ', ' + c.yAxis.title + ' ' + fmt(tr.y[p.i]),
      ...((tr.hover ? tr.hover(p.i) : tr.text?.[p.i]) || '').split('\n')];
    if (ids.length && !links) lines.push(ids.length === 1 ? 'click: its run page' : 'click: links to its ' + ids.length + ' runs');
    tip.replaceChildren(...lines.filter(Boolean).map((l, j) => h('div', { class: j ? undefined : 'chart-tip-name' }, l)));
    if (links)
      tip.append(h('div', { class: 'chart-tip-links' }, ids.slice(0, MAX_LINKS).map((id) => h('a', { href: '#/run/' + id }, '#' + id)),
        ids.length > MAX_LINKS ? h('span', { class: 'muted' }, '… and ' + (ids.length - MAX_LINKS) + ' more (the Results page filters them)') : null),
      h('button', { type: 'button', class: 'chart-tip-close', onclick: t.unpin }, 'Close'));
    t.pinned = links;
    tip.hidden = false;
    tip.classList.toggle('pinned', links);
    const left = px + 14 + tip.offsetWidth > c.size.w ? Math.max(0, px - 14 - tip.offsetWidth) : px + 14;
    tip.style.left = left + 'px';
    tip.style.top = Math.min(Math.max(0, py - 10), c.size.h - Math.min(c.size.h, tip.offsetHeight)) + 'px';
  };
  return t;
}

// The pointer: hover names a point, a click opens its run (or pins its list of runs), a drag
// zooms to its box (`zoom(view)`), a double click zooms out (`zoom(null)`).
function pointer(c, band, tips, zoom) {
  const { canvas } = c;
  const local = (e) => { const r = canvas.getBoundingClientRect(); return { px: e.clientX - r.left, py: e.clientY - r.top }; };
  let press = null;
  canvas.addEventListener('pointerdown', (e) => {
    if (e.button !== 0) return;
    press = local(e);
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener('pointermove', (e) => {
    const { px, py } = local(e);
    if (press && (Math.abs(px - press.px) > DRAG_PX || Math.abs(py - press.py) > DRAG_PX)) {
      band.hidden = false;
      Object.assign(band.style, { left: Math.min(px, press.px) + 'px', top: Math.min(py, press.py) + 'px',
        width: Math.abs(px - press.px) + 'px', height: Math.abs(py - press.py) + 'px' });
      return;
    }
    if (tips.pinned) return;
    const p = hit(c, px, py);
    canvas.style.cursor = p && c.traces[p.k].ids?.[p.i]?.length ? 'pointer' : 'crosshair';
    if (p) tips.show(p, px, py, false);
    else tips.unpin();
  });
  canvas.addEventListener('pointerleave', () => { if (!tips.pinned) tips.unpin(); });
  canvas.addEventListener('pointerup', (e) => {
    if (!press) return;
    const { px, py } = local(e), from = press;
    press = null;
    if (!band.hidden) { // a drag: zoom to the box
      band.hidden = true;
      const sorted = (a, b) => (a < b ? [a, b] : [b, a]);
      return zoom({ x: sorted(xOfPx(c, from.px), xOfPx(c, px)), y: sorted(yOfPx(c, from.py), yOfPx(c, py)) });
    }
    const p = hit(c, px, py), ids = p && c.traces[p.k].ids?.[p.i];
    if (!ids?.length) return tips.unpin();
    if (ids.length === 1) location.hash = '#/run/' + ids[0];
    else tips.show(p, px, py, true);
  });
  canvas.addEventListener('dblclick', () => zoom(null));
}

// The legend: one button per series that shows or hides it.
function legendOf(traces, shown, changed) {
  return traces.map((t, k) => {
    const b = h('button', { type: 'button', 'aria-pressed': 'true', title: 'show or hide this series' },
      h('span', { class: 'chart-swatch' + (t.mode === 'lines' ? ' line' : '') }), t.name);
    b.firstChild.style.background = colourOf(t, k);
    b.addEventListener('click', () => {
      shown[k] = !shown[k];
      b.setAttribute('aria-pressed', String(shown[k]));
      changed();
    });
    return b;
  });
}

// Each point's canvas position (x, y pairs; NaN where it cannot be drawn).
function project(t, toX, toY) {
  const xy = new Float32Array(2 * t.x.length);
  for (let i = 0; i < t.x.length; i++) {
    xy[2 * i] = Number.isFinite(t.x[i]) ? toX(t.x[i]) : NaN;
    xy[2 * i + 1] = Number.isFinite(t.y[i]) ? toY(t.y[i]) : NaN;
  }
  return xy;
}

function drawAxes(ctx, size, state, toX, toY, xAxis, yAxis) {
  const { l, r, t, b } = MARGIN, right = size.w - r, bottom = size.h - b;
  ctx.font = '12px system-ui, sans-serif';
  ctx.lineWidth = 1;
  ctx.strokeStyle = '#e3e7ee';
  ctx.fillStyle = '#444';
  ctx.textAlign = 'center';
  ctx.textBaseline = 'top';
  for (const { value, text } of state.xTicks) {
    const x = Math.round(toX(value)) + 0.5;
    ctx.beginPath(); ctx.moveTo(x, t); ctx.lineTo(x, bottom); ctx.stroke();
    ctx.fillText(text, x, bottom + 5);
  }
  ctx.textAlign = 'right';
  ctx.textBaseline = 'middle';
  for (const { value, text } of state.yTicks) {
    const y = Math.round(toY(value)) + 0.5;
    ctx.beginPath(); ctx.moveTo(l, y); ctx.lineTo(right, y); ctx.stroke();
    ctx.fillText(text, l - 6, y);
  }
  ctx.strokeStyle = '#888';
  ctx.strokeRect(l + 0.5, t + 0.5, right - l, bottom - t);
  ctx.font = '13px system-ui, sans-serif';
  ctx.fillStyle = '#222';
  ctx.textAlign = 'center';
  ctx.textBaseline = 'bottom';
  ctx.fillText(xAxis.title, (l + right) / 2, size.h - 4);
  ctx.save();
  ctx.translate(14, (t + bottom) / 2);
  ctx.rotate(-Math.PI / 2);
  ctx.textBaseline = 'middle';
  ctx.fillText(yAxis.title, 0, 0);
  ctx.restore();
}

// One trace: error bars under the line, the line under the markers. Each is one path, so ten
// thousand markers are one stroke or fill.
function drawTrace(ctx, t, xy, toY, colour) {
  ctx.strokeStyle = colour;
  ctx.fillStyle = colour;
  ctx.lineWidth = 1;
  if (t.error_y?.array) drawErrorBars(ctx, t, xy, toY);
  if (t.mode.includes('lines')) drawLine(ctx, t, xy);
  if (t.mode.includes('markers')) drawMarkers(ctx, t, xy);
}

const drawable = (xy, i) => !Number.isNaN(xy[2 * i]) && !Number.isNaN(xy[2 * i + 1]);

function drawErrorBars(ctx, t, xy, toY) {
  const err = t.error_y.array;
  ctx.beginPath();
  for (let i = 0; i < t.x.length; i++) {
    const e = err[i];
    if (!(e > 0) || !drawable(xy, i)) continue;
    const x = xy[2 * i], lo = toY(t.y[i] - e), hi = toY(t.y[i] + e);
    ctx.moveTo(x, lo); ctx.lineTo(x, hi);
    ctx.moveTo(x - 3, lo); ctx.lineTo(x + 3, lo);
    ctx.moveTo(x - 3, hi); ctx.lineTo(x + 3, hi);
  }
  ctx.stroke();
}

function drawLine(ctx, t, xy) {
  ctx.beginPath();
  ctx.setLineDash(DASH[t.line?.dash] || []);
  ctx.lineWidth = 2;
  let open = false;
  for (let i = 0; i < t.x.length; i++) {
    if (!drawable(xy, i)) { open = false; continue; }
    if (open) ctx.lineTo(xy[2 * i], xy[2 * i + 1]);
    else ctx.moveTo(xy[2 * i], xy[2 * i + 1]);
    open = true;
  }
  ctx.stroke();
  ctx.setLineDash([]);
  ctx.lineWidth = 1;
}

function drawMarkers(ctx, t, xy) {
  const n = t.x.length, size = t.marker?.size || 6;
  const radius = Array.isArray(size) ? (i) => size[i] / 2 : () => size / 2; // a size per marker: a bin's, by its count
  const symbol = t.marker?.symbol === 'circle' || !t.marker?.symbol ? (n > DENSE ? 'circle-open' : 'circle') : t.marker.symbol;
  ctx.beginPath();
  for (let i = 0; i < n; i++) {
    if (!drawable(xy, i)) continue;
    const x = xy[2 * i], y = xy[2 * i + 1], r = radius(i);
    if (symbol === 'diamond') {
      // No closePath: with thousands of subpaths Chrome took seconds over it; a fill closes each.
      ctx.moveTo(x, y - r); ctx.lineTo(x + r, y); ctx.lineTo(x, y + r); ctx.lineTo(x - r, y); ctx.lineTo(x, y - r);
    } else {
      ctx.moveTo(x + r, y);
      ctx.arc(x, y, r, 0, 2 * Math.PI);
    }
  }
  if (symbol === 'circle-open') ctx.stroke();
  else ctx.fill();
}

// The labels of a 'markers+text' trace, above their markers, inside the canvas.
function drawLabels(ctx, t, xy, size) {
  const r = (Number(t.marker?.size) || 6) / 2;
  ctx.font = '12px system-ui, sans-serif';
  ctx.textAlign = 'center';
  ctx.textBaseline = 'bottom';
  ctx.fillStyle = '#222';
  for (let i = 0; i < t.x.length; i++) {
    const x = xy[2 * i], y = xy[2 * i + 1];
    if (Number.isNaN(x) || Number.isNaN(y) || x < MARGIN.l || x > size.w - MARGIN.r) continue;
    ctx.fillText(t.text?.[i] || '', x, Math.max(14, y - r - 2));
  }
}
