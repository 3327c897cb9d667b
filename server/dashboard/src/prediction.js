// What the submit form says the stored runs expect of its spec (POST /v1/predict, docs/predict.md):
// "expected φ 0.296 ± 0.009, Z 3.14 ± 0.04 (from 120 stored runs)", where the spec sits on the
// map, and "outside the stored runs" with the daemon's reasons; or why there is no prediction.
import { fmt } from './dom.js';

// A value with its standard deviation, the sd to one significant digit (two when it starts with 1)
// and the value to the same decimal place: 0.296 ± 0.009, 3.14 ± 0.04, 0.30 ± 0.012.
export function withError(mean, sd) {
  if (!Number.isFinite(mean)) return '—';
  if (!Number.isFinite(sd) || sd <= 0) return fmt(mean, 3);
  let lead = Math.floor(Math.log10(sd));
  let first = Math.round(sd / 10 ** lead);
  if (first >= 10) { lead += 1; first = 1; } // 0.0096 rounds to 0.010
  const digits = Math.max(0, -lead + (first < 2 ? 1 : 0));
  return mean.toFixed(digits) + ' ± ' + sd.toFixed(digits);
}

// The lines of a 200 answer of POST /v1/predict.
export function predictionLines(p) {
  const runs = p.map?.runs;
  const headline = 'expected φ ' + withError(p.phi.mean, p.phi.sd) + ', Z ' + withError(p.z_mean.mean, p.z_mean.sd) +
    (runs !== undefined ? ' (from ' + runs + ' stored run' + (runs === 1 ? '' : 's') + ')' : '');
  const i95 = (o) => o.interval_95 ? fmt(o.interval_95[0], 3) + ' to ' + fmt(o.interval_95[1], 3) : '—';
  const intervals = '± one sd of a new run (68 %); 95 %: φ ' + i95(p.phi) + ', Z ' + i95(p.z_mean);
  const c = p.coordinates || {};
  const where = 'at Ad ' + fmt(c.ad, 3) + (c.ad_nominal !== undefined && Math.abs(c.ad_nominal - c.ad) > 1e-3 * c.ad_nominal ? ' (nominal ' + fmt(c.ad_nominal, 3) + ')' : '') +
    ', a0/R ' + fmt(c.a0_over_R, 3) + (c.tabor_parameter !== undefined ? ', Tabor parameter ' + fmt(c.tabor_parameter, 3) : '');
  const nearest = (p.nearest || [])[0];
  return {
    headline, intervals, where,
    inside: p.inside_map !== false,
    outside: p.inside_map === false ? (p.outside_reasons?.length ? p.outside_reasons : ['the daemon gave no reason']) : [],
    nearest: nearest ? { id: nearest.job_id, text: '(φ ' + fmt(nearest.phi, 3) + ', Z ' + fmt(nearest.z_mean, 3) + ')' } : null,
    group: p.map?.group,
  };
}

// Why there is no prediction, from the refusal's status and problem document: the daemon's detail
// (too few runs in this spec's map group, the seed scatter unmeasured, a scene the map does not
// hold), the first field error of an invalid spec, and for too few runs the group that has a map.
export function refusalLines(status, problem) {
  const p = problem || {};
  if (status === 422 && Array.isArray(p.errors) && p.errors.length && /invalid-spec/.test(p.type || ''))
    return ['No prediction until the spec is valid: ' + (p.errors[0].pointer ? p.errors[0].pointer + ': ' : '') + p.errors[0].message];
  const lines = ['No prediction: ' + (p.detail || p.title || 'HTTP ' + status)];
  if (Array.isArray(p.groups) && p.needed !== undefined) {
    const mapped = p.groups.filter((g) => g.runs >= p.needed && g.group !== p.group).sort((a, b) => b.runs - a.runs);
    if (mapped.length)
      lines.push('The stored runs make a map for ' + (mapped.length === 1 ? 'one other group' : mapped.length + ' other groups, the largest') + ': ' +
        mapped[0].group + ' (' + mapped[0].runs + ' runs); a spec of that group is predicted.');
  }
  return lines;
}
