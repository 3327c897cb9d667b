// The live ETA of a deposition (scene::time_left_s) fed synthetic progress: no run, no clock. A
// synthetic inlet run fills its box at the estimate's own arrival rate (n(t) = N min(1, t/T_a)
// spheres stepped), costs wall = work / R + c0 x steps (R the machine's rate in particle-steps per
// second, c0 a fixed cost per step that does not grow with the spheres), and reports its progress
// as deposition.cpp does (work_fraction = spheres stepped so far / the dry-run estimate's
// particle_steps). Its true time left is known in closed form, so the ETA is judged against it.
//
// Tolerances: a factor 2 (the estimate's own accuracy on the campaign, docs/performance.md), from
// the report where a thousandth of the estimated work is done; 1 % where the model is exact.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "api/job_spec.hpp"
#include "scene/runner.hpp"
#include "scene/scenes.hpp"

namespace adh::scene {
namespace {

using nlohmann::json;

// The report's job: 200 000 spheres of 5 um, E 1e8 Pa, Ad 96, the reference preset (fixed step).
json big_job(double max_sim_time_s = 0.0) {
  json d = {{"adhesion_number", 96.0}, {"box_side_radii", 20}};
  if (max_sim_time_s > 0.0) d["max_sim_time_s"] = max_sim_time_s;
  return api::normalize_job_spec({{"scene", "deposition"},
                                  {"seed", 9623},
                                  {"particles", {{"count", 200000}, {"radius_um", 5.0}}},
                                  {"material",
                                   {{"youngs_modulus_Pa", 1e8}, {"poisson_ratio", 0.3}, {"restitution", 0.3}}},
                                  {"deposition", d},
                                  {"fidelity", {{"preset", "reference"}}}});
}

struct Synthetic {
  double n = 0, dt = 0, arrivals_s = 0, end_s = 0;  // spheres, step, T_a, when the run ends
  double rate = 0, per_step_s = 0;                  // R, c0
  double expected_work = 0;                         // the estimate's particle_steps

  // Spheres stepped from 0 to t: the integral of n(t) over the steps.
  double work(double t) const {
    const double filling = std::min(t, arrivals_s);
    return n / dt * (filling * filling / (2.0 * arrivals_s) + std::max(0.0, t - arrivals_s));
  }
  double wall(double t) const { return work(t) / rate + per_step_s * t / dt; }
  Progress at(double t) const {
    Progress p;
    p.sim_time_s = t;
    p.steps = static_cast<std::uint64_t>(t / dt);
    p.fraction = std::min(1.0, t / arrivals_s);  // deposited: every arrival joins the bed (Ad 96)
    p.wall_time_s = wall(t);
    p.particle_steps = work(t);
    p.work_fraction = p.particle_steps / expected_work;
    return p;
  }
  double left(double t) const { return wall(end_s) - wall(t); }
};

Synthetic synthetic_of(const json& spec, double rate, double per_step_s) {
  const Preflight pre = preflight(spec);
  const DepositionPlan plan = plan_deposition(spec, pre);
  const CostEstimate e = estimate_cost(spec, pre, 1);
  EXPECT_FALSE(pre.time_step.adaptive_max_s > 0.0) << "the reference preset steps at a fixed step";
  return {static_cast<double>(plan.particle_count), pre.time_step.dt_s, plan.insertion_time_s, e.sim_time_s, rate,
          per_step_s, e.particle_steps};
}

// Reports at geometrically spaced simulated times from `first_s` to the end.
std::vector<double> report_times(const Synthetic& s, double first_s) {
  std::vector<double> t;
  for (double x = first_s; x < s.end_s; x *= 1.05) t.push_back(x);
  return t;
}

double off_by(double predicted, double truth) { return std::max(predicted / truth, truth / predicted); }

constexpr double kEstimateRate = 12.5e6;  // estimate.cpp's kDepositionParticleStepsPerS (the ratio is what counts)

TEST(LiveEtaSynthetic, AWholeBigJobsEtaFollowsTheMachineAndStaysWithinTwiceTheEstimate) {
  for (const double machine : {0.6, 1.0, 1.6}) {  // this machine's speed over the estimate's
    // 2 us a step for the stop rule's bookkeeping, the inlet and the neighbour list's cell sweep:
    // what dominates while the box holds a few spheres.
    const Synthetic s = synthetic_of(big_job(), machine * kEstimateRate, 2e-6);
    const double estimate_s = s.expected_work / kEstimateRate;
    double worst_truth = 1.0, worst_estimate = 1.0;
    int judged = 0;
    for (const double t : report_times(s, 1e-4)) {
      const Progress p = s.at(t);
      const auto eta = time_left_s(p);
      ASSERT_TRUE(eta.has_value()) << "t " << t;
      if (p.work_fraction < 1e-3 || p.work_fraction > 0.999) continue;
      worst_truth = std::max(worst_truth, off_by(*eta, s.left(t)));
      if (machine == 1.0) worst_estimate = std::max(worst_estimate, off_by(p.wall_time_s + *eta, estimate_s));
      ++judged;
    }
    EXPECT_GT(judged, 50);
    EXPECT_LE(worst_truth, 2.0) << "machine " << machine << "x the estimate's rate";
    EXPECT_LE(worst_estimate, 2.0) << "at the estimate's rate, wall so far + ETA against the dry run's wall time";
  }
}

TEST(LiveEtaSynthetic, TheDepositedFractionWouldHaveShownTheReportedEtaFarBelowTheEstimate) {
  // What the report saw: at 0.6 % deposited the deposited fraction's ETA, done x (1 - f) / f, is
  // about f times the time left (the cost of an arrival grows with the spheres already in), ~160x short.
  const Synthetic s = synthetic_of(big_job(), kEstimateRate, 0.0);
  const double t = 0.006 * s.arrivals_s;
  const Progress p = s.at(t);
  const double by_fraction = p.wall_time_s * (1.0 - p.fraction) / p.fraction;
  EXPECT_GT(s.left(t) / by_fraction, 100.0);
  EXPECT_LT(off_by(*time_left_s(p), s.left(t)), 1.01) << "the work share gives the time left at a steady rate";
}

TEST(LiveEtaSynthetic, AShortenedBigJobIsEstimatedAtItsOwnWorkAndItsEtaWithIt) {
  // max_sim_time_s 0.05 s ends a job whose arrivals take 9.4 s after ~1000 of its 200 000 spheres:
  // its work is N t^2 / (2 T_a dt), not N t / (2 dt).
  const Synthetic s = synthetic_of(big_job(0.05), kEstimateRate, 0.0);
  ASSERT_LT(s.end_s, s.arrivals_s);
  EXPECT_LT(off_by(s.expected_work, s.work(s.end_s)), 1.01) << "estimated " << s.expected_work << ", done " << s.work(s.end_s);
  for (const double t : report_times(s, 1e-3)) {
    const Progress p = s.at(t);
    if (p.work_fraction < 1e-3 || p.work_fraction > 0.999) continue;
    EXPECT_LT(off_by(*time_left_s(p), s.left(t)), 1.01) << "t " << t << ", work " << p.work_fraction;
  }
}

TEST(LiveEtaSynthetic, PastItsEstimateTheEtaFallsBackToTheDepositedFractionAndBeforeAnyProgressThereIsNone) {
  Progress p;
  p.wall_time_s = 100.0;
  EXPECT_FALSE(time_left_s(p).has_value());  // nothing done, no work share: no ETA
  p.work_fraction = 1.5;                      // past the estimate
  p.fraction = 0.8;
  ASSERT_TRUE(time_left_s(p).has_value());
  EXPECT_DOUBLE_EQ(*time_left_s(p), 25.0);  // 100 x 0.2 / 0.8
  p.work_fraction = 0.25;
  EXPECT_DOUBLE_EQ(*time_left_s(p), 300.0);  // 100 x 0.75 / 0.25
}

}  // namespace
}  // namespace adh::scene
