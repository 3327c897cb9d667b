// What a submission from the form is expected to cost, and whether to ask first: the same rule as
// `adhpack submit` and `adhpack sweep` (client/cost.hpp). Above CONFIRM_ABOVE_S of expected wall
// time (a sweep's jobs added up) the page asks in place before it queues anything. The figures are
// the daemon's own: a job's from POST /v1/jobs?dry_run=true, a sweep's from
// POST /v1/sweeps?dry_run=true (the daemon expands the sweep, axes or explicit points, and adds up
// one estimate a point times its replicas): the page never expands a sweep itself.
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

// The cost of one job from its dry run's answer.
export function jobCost(dryRun) {
  const e = dryRun?.estimate || {};
  const wall = e.wall_time_s ?? 0;
  return { jobs: 1, wall, maxWall: e.max_wall_time_s ?? wall, longest: wall };
}

// The cost of a sweep from the answer of POST /v1/sweeps?dry_run=true: {jobs, estimate:
// {wall_time_s, max_wall_time_s, longest_job_wall_time_s}, points: [...]}.
export function sweepCost(dryRun) {
  const e = dryRun?.estimate || {};
  const wall = e.wall_time_s ?? 0;
  return { jobs: dryRun?.jobs ?? 0, wall, maxWall: e.max_wall_time_s ?? wall, longest: e.longest_job_wall_time_s ?? wall };
}

// "expected to take 2 h 05 min of wall time (at most 6 h 10 min)"; for several jobs "12 jobs,
// expected to take 3 h 10 min of run time in all (the longest 20 min 00 s; at most 9 h 00 min)".
export function costText(c) {
  const more = c.maxWall > c.wall;
  if (c.jobs <= 1) return 'expected to take ' + humanDuration(c.wall) + ' of wall time' + (more ? ' (at most ' + humanDuration(c.maxWall) + ')' : '');
  return c.jobs + ' jobs, expected to take ' + humanDuration(c.wall) + ' of run time in all (the longest ' + humanDuration(c.longest) +
    (more ? '; at most ' + humanDuration(c.maxWall) : '') + ')';
}
