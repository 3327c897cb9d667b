// The cost of a run before it runs: expected simulated time, steps and wall time.
// The deposition's constants are calibrated on measured runs (docs/fidelity.md, "Cost estimate").
#include <algorithm>
#include <cmath>
#include <string>

#include "core/units.hpp"
#include "scene/scenes.hpp"

namespace adh::scene {

using nlohmann::json;

namespace {

// A settled deposition ends after about (1.1 + 1.0 (1 - λ^(2/5))) fall times of its column top
// [project, fitted to the fidelity study's 50 runs, docs/fidelity.md]: at full stiffness the bed is
// at rest soon after the last sphere lands; under reduction its contacts ring λ^(-2/5) slower and it
// takes up to twice as long. Beds that bounce (Ad ≪ 1 under strong reduction) take longer still:
// max_wall_time_s, at the cap, bounds them.
constexpr double kSettleFallTimesAtFullStiffness = 1.1;
constexpr double kSettleFallTimesAddedByReduction = 1.0;

double settle_fall_times(double lambda) {
  return kSettleFallTimesAtFullStiffness + kSettleFallTimesAddedByReduction * (1.0 - std::pow(lambda, 0.4));
}

// Single-thread throughput of a deposition on the project's 2-core VM (AMD EPYC), spheres in free
// flight and in the bed together, with the default build (ADH_NATIVE), counted as the estimate
// counts particle-steps (N/2 spheres during the arrivals, N after, coasted steps left out)
// [project: the median over the stored runs of the engine of contacts four at a time
// (docs/data/reproduction; 5.5-20.6 M between their 10th and 90th percentiles, as a machine shared
// with a second run and other work gives them), fitted by tests/bench/reproduction/estimate_check.py
// --calibrate; docs/performance.md "The cost estimate re-calibrated" has the fit and its history];
// other machines scale it.
constexpr double kDepositionParticleStepsPerS = 12.5e6;

// Two-sphere scenes: a step of two spheres costs about as much as this many sphere-steps of a bed
// [project: 0.27 µs a step for the default pull-off, 0.36-0.56 µs for collisions at 0.01 and 1 m/s,
// one core, 3.4-7 sphere-steps at kDepositionParticleStepsPerS].
constexpr double kTwoSphereStepCostParticleSteps = 4.5;

// Threads pay off only once the force loop has enough pairs (docs/performance.md: 1.81-2.00× at
// 1e4, 1.95-2.08× at 1e5 spheres on 2 threads; below 1e4 not measured, so taken to fall off).
double thread_speedup(int threads, double particles) {
  if (threads <= 1) return 1.0;
  const double efficiency = 0.8 * std::min(1.0, particles / 1e4);  // the lowest measured at 1e4, 0.81
  return 1.0 + efficiency * (threads - 1);
}

// A bed without adhesion under gravity is gathered by its weight alone after its last arrival, on
// the time scale √(r_p/g), until the energy rule's weight bound holds (docs/physics.md (4.5)). The
// six paper-scale runs without adhesion (5 µm, U0 0.5 m/s, μ 0, 0.3 and 1, two seeds each) took 28 to
// 59 of these after their last arrival, median 39 (docs/fidelity.md "Cost estimate").
constexpr double kGravityGatherTimes = 40.0;

// Spheres that land above the sticking speed rebound, up to the lid, and the bed settles over many
// flights: after its last arrival an adhesive inlet bed takes H(Ad) = 1 + (Ad_H / Ad)^p_H times the
// settle allowance [project, fitted by least squares in ln to the paper-scale campaign's settled runs
// at s = 2 by tests/bench/reproduction/estimate_check.py --fit; docs/fidelity.md "Cost estimate"].
constexpr double kReboundSettleAd = 0.8;
constexpr double kReboundSettleExponent = 1.0;

double rebound_settle_factor(double ad) {
  return ad > 0.0 ? 1.0 + std::pow(kReboundSettleAd / ad, kReboundSettleExponent) : 1.0;
}

// What an inlet run takes after its last arrival: a bed held by its weight alone, kGravityGatherTimes
// √(r_p/g); any other, the column's settle time in falls through H plus the three windows of the
// stop rule by structure, lengthened by the rebounds.
double settle_after_arrivals_s(const DepositionPlan& plan, const Preflight& pre, double fall_times, double ad) {
  if (plan.held_by_gravity_alone) return kGravityGatherTimes * std::sqrt(pre.params.radius_m / kGravity_m_s2);
  return (fall_times * plan.fall_time_s + plan.structure_quiet_windows * plan.structure_window_s) *
         rebound_settle_factor(ad);
}

// An inlet run: the arrivals with the box filling up (N/2 spheres stepped on average), then the
// last fall through H and the settling, with all N stepped. Coasting over a bed at rest between
// arrivals is not counted, so at low arrival rates this is an upper estimate. A cap that ends the
// run while spheres still arrive (a shortened job, max_sim_time_s) ends it with N t/T_a of them in
// the box, so the filling's mean is N t/(2 T_a), not N/2: counted at N/2, a 200 000-sphere job
// capped at 0.05 s was estimated 187x its own work, and its live ETA, a share of that work, with it.
CostEstimate inlet_cost(const DepositionPlan& plan, double settle_s, double dt, double dt_finest, double rate) {
  CostEstimate e;
  const double n = static_cast<double>(plan.particle_count);
  e.sim_time_s = std::min(plan.insertion_time_s + settle_s, plan.sim_time_cap_s);
  e.steps = std::ceil(e.sim_time_s / dt);
  const double insertion_steps = std::ceil(plan.insertion_time_s / dt);
  const double filling_steps = std::min(e.steps, insertion_steps);
  const double filled_share = insertion_steps > 0.0 ? filling_steps / insertion_steps : 1.0;  // of N, at its end
  e.particle_steps = filling_steps * 0.5 * n * filled_share + (e.steps - filling_steps) * n;
  e.wall_time_s = e.particle_steps / rate;
  e.max_wall_time_s = std::ceil(plan.sim_time_cap_s / dt_finest) * n / rate;
  e.settle_s = settle_s;
  e.basis = "inlet: " + three_digits(plan.insertion_time_s) + " s of arrivals (N/2 spheres on average), then " +
            three_digits(settle_s) + (plan.held_by_gravity_alone ? " s for its weight to gather the bed" : " s to settle") +
            ", at " + three_digits(rate) +
            " particle-steps/s (calibrated on the project's 2-core VM; coasting between arrivals not counted)";
  return e;
}

// The adaptive step's mean over a run [project, fitted as kReboundSettleAd is]: the run takes the
// coarsest rung while its contacts close slowly and finer rungs while spheres land or rebound fast,
// and the mean behaves as the harmonic mean of the coarsest rung and k(Ad) times the step that holds
// a contact closing at U0 to the allowed crossing (f δ_C / U0). k is least near Ad_b ≈ 0.16, where
// rebounds are fast and many; above it the landings take a shrinking part of the run (the mean is
// 0.99 of the coarsest at Ad 96), below it fewer spheres stay in flight (0.04-0.06 of the coarsest
// at Ad 0.01, 5 and 10 µm). The expected steps and wall time are counted at that mean;
// max_wall_time_s (what a batch system's time limit is set from) stays at the finest step, a bound.
constexpr double kFineStepMultipleAtBreak = 20.0;
constexpr double kFineStepBreakAd = 0.158;
constexpr double kFineStepExponentBelowBreak = 0.2;   // k = k_b (Ad / Ad_b)^-0.2 below Ad_b
constexpr double kFineStepExponentAboveBreak = 0.68;  // k = k_b (Ad / Ad_b)^0.68 above

double mean_adaptive_step_s(const TimeStep& t, double ad) {
  const double u0_step_s = 5.0 * t.resolution_cap_s * t.resolution_fraction;  // f δ_C / U0
  if (!(u0_step_s > 0.0) || !(ad > 0.0)) return t.adaptive_max_s;  // no neck to resolve: the rule's step
  const double x = ad / kFineStepBreakAd;
  const double multiple = kFineStepMultipleAtBreak * (x <= 1.0 ? std::pow(x, -kFineStepExponentBelowBreak)
                                                               : std::pow(x, kFineStepExponentAboveBreak));
  return 1.0 / (1.0 / t.adaptive_max_s + 1.0 / (multiple * u0_step_s));
}

double expected_step_s(const TimeStep& t, double ad) {
  return t.adaptive_max_s > 0.0 ? mean_adaptive_step_s(t, ad) : t.dt_s;
}

CostEstimate with_adaptive_note(CostEstimate e, const TimeStep& t, double dt) {
  if (t.adaptive_max_s > 0.0) {
    e.basis += "; adaptive step: counted at its expected mean, " + three_digits(dt / t.adaptive_max_s) +
               " of its coarsest step, " + three_digits(t.adaptive_max_s / t.dt_s) +
               "x the finest (the bound counts the finest)";
  }
  return e;
}

// Below Ad 1 single runs scatter about the estimate: rebounds set how long the bed takes to settle,
// and one sphere that climbs to the lid and back can double it. Said in the basis, with the spread
// the campaign measured.
constexpr double kReboundScatterBelowAd = 1.0;
CostEstimate with_rebound_note(CostEstimate e, const DepositionPlan& plan, double ad) {
  if (!plan.held_by_gravity_alone && plan.inlet && ad > 0.0 && ad < kReboundScatterBelowAd) {
    e.basis += "; below Ad 1 spheres rebound and the settling is counted " + three_digits(rebound_settle_factor(ad)) +
               "x longer; single runs there have taken 0.5x to 2x the expected steps; max_wall_time_s bounds them";
  }
  return e;
}

CostEstimate deposition_cost(const json& spec, const Preflight& pre, int threads) {
  const DepositionPlan plan = plan_deposition(spec, pre);
  const double ad = adhesion_number(pre.params, plan.velocity_m_s);
  const double dt = expected_step_s(pre.time_step, ad), dt_finest = pre.time_step.dt_s;
  const double n = static_cast<double>(plan.particle_count);
  const double rate = kDepositionParticleStepsPerS * thread_speedup(threads, n);
  const double fall_times = settle_fall_times(pre.params.fidelity.stiffness_reduction);
  CostEstimate e;
  if (plan.inlet) {
    e = inlet_cost(plan, settle_after_arrivals_s(plan, pre, fall_times, ad), dt, dt_finest, rate);
  } else {
    e.sim_time_s = std::min(fall_times * plan.fall_time_s, plan.sim_time_cap_s);
    e.steps = std::ceil(e.sim_time_s / dt);
    e.particle_steps = e.steps * n;
    e.wall_time_s = e.particle_steps / rate;
    e.max_wall_time_s = std::ceil(plan.sim_time_cap_s / dt_finest) * n / rate;
    e.basis = "a deposition settles after about " + three_digits(fall_times) + " fall times at " +
              three_digits(rate) + " particle-steps/s (calibrated on the project's 2-core VM)";
  }
  e.mean_step_s = dt;
  if (plan.inlet) e.rebound_factor = plan.held_by_gravity_alone ? 1.0 : rebound_settle_factor(ad);
  return with_rebound_note(with_adaptive_note(e, pre.time_step, dt), plan, ad);
}

CostEstimate two_sphere_cost(double steps, double dt, const std::string& basis) {
  CostEstimate e;
  e.steps = steps;
  e.sim_time_s = steps * dt;
  e.particle_steps = 2.0 * steps;
  e.wall_time_s = steps * kTwoSphereStepCostParticleSteps / kDepositionParticleStepsPerS;
  e.max_wall_time_s = e.wall_time_s;
  e.mean_step_s = dt;
  e.basis = basis;
  return e;
}

}  // namespace

CostEstimate estimate_cost(const json& spec, const Preflight& pre, int threads) {
  const double dt = pre.time_step.dt_s;
  if (pre.params.scene == "deposition") return deposition_cost(spec, pre, threads);
  if (pre.params.scene == "pull_off") {
    return two_sphere_cost(spec["pull_off"]["pull_steps"].get<double>(), dt, "the pull to -delta_C takes pull_steps");
  }
  // Collision: ten steps of approach, then one contact; the rebound leaves at once.
  const double contact = std::max(pre.time_step.hertz_s, std::isfinite(pre.time_step.neck_period_s) ? pre.time_step.neck_period_s : 0.0);
  return two_sphere_cost(std::ceil(10.0 + 2.0 * contact / dt), dt, "approach of ten steps and one contact time");
}

json estimate_json(const CostEstimate& e) {
  json out = {{"sim_time_s", e.sim_time_s},
              {"steps", e.steps},
              {"particle_steps", e.particle_steps},
              {"wall_time_s", e.wall_time_s},
              {"max_wall_time_s", e.max_wall_time_s},
              {"mean_step_s", e.mean_step_s},
              {"basis", e.basis}};
  if (e.rebound_factor > 0.0) {
    out["settle_after_arrivals_s"] = e.settle_s;
    out["rebound_settle_factor"] = e.rebound_factor;
  }
  return out;
}

}  // namespace adh::scene
