// The axes of the plots page's charts (chart.js): ranges and ticks, pure functions so that node's
// test runner checks them (tests/server/dashboard/logic_test.mjs).

// The smallest and largest of the values of some arrays in an axis's coordinate (log10 of the
// value on a log axis, where values ≤ 0 cannot be shown and are left out), each value ± its error
// where `errors` gives an array of them beside each array of values: [Infinity, -Infinity] for none.
export function extent(lists, log, errors = []) {
  let lo = Infinity, hi = -Infinity;
  for (let j = 0; j < lists.length; j++) {
    const values = lists[j], e = errors[j];
    for (let i = 0; i < values.length; i++) {
      const v = values[i];
      if (typeof v !== 'number') continue; // null: no value
      const d = e ? e[i] || 0 : 0, a = v - d, b = v + d;
      if (!Number.isFinite(a) || !Number.isFinite(b) || (log && a <= 0)) continue;
      if (a < lo) lo = a;
      if (b > hi) hi = b;
    }
  }
  return log && lo <= hi ? [Math.log10(lo), Math.log10(hi)] : [lo, hi];
}

// The range an axis shows for an extent (extent()), padded by 4 % each side; one value alone gets
// half a decade (log) or 5 % of itself each side, no value at all [0, 1].
export function paddedRange([lo, hi], log) {
  if (lo > hi) return [0, 1];
  if (lo === hi) {
    const d = log ? 0.5 : Math.abs(lo) * 0.05 || 1;
    return [lo - d, hi + d];
  }
  const pad = 0.04 * (hi - lo);
  return [lo - pad, hi + pad];
}

// Round-off free multiples of a step (0.1 × 3 is 0.30000000000000004).
const clean = (v) => Number(v.toPrecision(12));

// Ticks of a linear axis over [lo, hi]: about `target` of them at 1, 2 or 5 × 10^k apart.
export function linearTicks([lo, hi], target = 6) {
  const span = hi - lo;
  if (!(span > 0)) return [clean(lo)];
  const raw = span / target, mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw);
  const ticks = [];
  for (let k = Math.ceil(lo / step); k * step <= hi + 1e-9 * step; k++) ticks.push(clean(k * step));
  return ticks;
}

// Ticks of a log axis over [lo, hi] (log10 of the values): every digit a decade, else 1, 2 and 5,
// else whole decades (every second or more past eight), the densest of these that puts at most
// `most` ticks on the axis (its width over a label's), so labels never crowd; at most one digit
// a decade over more than one decade, and 1, 2, 5 over up to three. A range zoomed inside one
// step of those gets linear ticks of the values instead.
export function logTicks([lo, hi], most = 12) {
  const decades = hi - lo;
  const at = (mantissas, every = 1) => {
    const ticks = [];
    for (let e = Math.floor(lo); e <= Math.ceil(hi); e++) {
      if (((e % every) + every) % every) continue;
      for (const m of mantissas) {
        const v = clean(m * 10 ** e), c = Math.log10(v);
        if (c >= lo - 1e-9 && c <= hi + 1e-9) ticks.push(v);
      }
    }
    return ticks;
  };
  const choices = [];
  if (decades <= 1) choices.push(at([1, 2, 3, 4, 5, 6, 7, 8, 9]));
  if (decades <= 3) choices.push(at([1, 2, 5]));
  choices.push(at([1], decades <= 8 ? 1 : Math.ceil(decades / 8)));
  const ticks = choices.find((t) => t.length <= most) || choices[choices.length - 1];
  if (ticks.length >= 2) return ticks;
  return linearTicks([10 ** lo, 10 ** hi], 4).filter((v) => v > 0);
}

// A tick's label is its value (20 reads "20", never Plotly's leading digit "2"), at most six
// significant digits, with a typographic minus.
export function tickText(v) {
  return String(Number(v.toPrecision(6))).replace('-', '\u2212');
}
