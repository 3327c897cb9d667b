// What a submission from the form is expected to cost, and whether to ask first: the same rule as
// `adhpack submit` and `adhpack sweep` (client/cost.hpp). Above CONFIRM_ABOVE_S of expected wall
// time (a sweep's jobs added up) the page asks in place before it queues anything.
export const CONFIRM_ABOVE_S = 3600; // an hour: client/cost.hpp, kConfirmAboveS

// "45 s", "12 min 30 s", "2 h 05 min", "3.2 days" (client/cost.cpp, human_duration).
export function humanDuration(s) {
  if (!Number.isFinite(s) || s < 0) return 'an unknown time';
  const t = Math.round(s), two = (n) => String(n).padStart(2, '0');
  if (s < 59.5) return t + ' s';
  if (t < 3600) return Math.floor(t / 60) + ' min ' + two(t % 60) + ' s';
  if (t < 2 * 86400) return Math.floor(t / 3600) + ' h ' + two(Math.floor((t % 3600) / 60)) + ' min';
  return (s / 86400).toFixed(1) + ' days';
}

// The jobs POST /v1/sweeps makes of a base spec and its axes, in the daemon's order
// (server/http/sweep.cpp): Ad × radius × replicas, replica k with seed base.seed + k.
// None above the daemon's 1000 jobs a sweep (it refuses such a sweep and says why).
export const MAX_SWEEP_JOBS = 1000;
export function sweepSpecs(base, axes) {
  const ads = axes.adhesion_number?.length ? axes.adhesion_number : [undefined];
  const radii = axes.radius_um?.length ? axes.radius_um : [undefined];
  const replicas = axes.replicas ?? 1;
  if (ads.length * radii.length * replicas > MAX_SWEEP_JOBS) return [];
  const seed = base.seed ?? 1;
  const out = [];
  for (const ad of ads)
    for (const r of radii)
      for (let k = 0; k < replicas; k++) {
        const s = structuredClone(base);
        if (ad !== undefined) {
          s.deposition = { ...(s.deposition || {}), adhesion_number: ad };
          delete s.deposition.velocity_m_s;
        }
        if (r !== undefined) s.particles = { ...(s.particles || {}), radius_um: r };
        s.seed = seed + k;
        out.push(s);
      }
  return out;
}

// Replicas of one point cost the same: a spec without its seed and label names its estimate.
export function costKey(spec) {
  const { seed, label, ...rest } = spec;
  return JSON.stringify(rest);
}

// The summed cost of `specs`, one dry run per distinct point (`dryRun(spec)` resolves to the
// daemon's answer to POST /v1/jobs?dry_run=true; what it throws is thrown). `first` is the first
// job's whole answer.
export async function costOf(specs, dryRun) {
  const copies = new Map();
  for (const s of specs) {
    const k = costKey(s);
    if (!copies.has(k)) copies.set(k, { spec: s, n: 0 });
    copies.get(k).n++;
  }
  const c = { jobs: specs.length, wall: 0, maxWall: 0, longest: 0, first: null };
  for (const { spec, n } of copies.values()) {
    const e = await dryRun(spec);
    c.first ??= e;
    const wall = e.estimate?.wall_time_s ?? 0;
    c.wall += wall * n;
    c.maxWall += (e.estimate?.max_wall_time_s ?? wall) * n;
    c.longest = Math.max(c.longest, wall);
  }
  return c;
}

// "expected to take 2 h 05 min of wall time (at most 6 h 10 min)"; for several jobs "12 jobs,
// expected to take 3 h 10 min of run time in all (the longest 20 min 00 s; at most 9 h 00 min)".
export function costText(c) {
  const more = c.maxWall > c.wall;
  if (c.jobs <= 1) return 'expected to take ' + humanDuration(c.wall) + ' of wall time' + (more ? ' (at most ' + humanDuration(c.maxWall) + ')' : '');
  return c.jobs + ' jobs, expected to take ' + humanDuration(c.wall) + ' of run time in all (the longest ' + humanDuration(c.longest) +
    (more ? '; at most ' + humanDuration(c.maxWall) : '') + ')';
}
