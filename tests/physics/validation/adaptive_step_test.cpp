// The adaptive time step, docs/physics.md (3.3): coarse where nothing touches or is about to, the
// rule's resolution of the JKR neck wherever a contact moves, and the collision's measured physics
// (restitution, the sticking threshold) unchanged with it on.
#include <gtest/gtest.h>

#include <cmath>

#include "physics_helpers.hpp"
#include "scene/fidelity.hpp"
#include "scene/scenes.hpp"
#include "scene/simulation.hpp"

namespace adh::test {
namespace {

using nlohmann::json;

json adhesive_model() {
  json m = kElastic;
  m["adhesion"] = true;
  m["damping"] = true;
  return m;
}

json adaptive(json spec) {
  spec["fidelity"]["adaptive_time_step"] = true;
  return spec;
}

// The single error a refused spec gets before it runs (an empty one, and a test failure, if it runs).
api::FieldError refusal_of(const json& spec) {
  try {
    scene::preflight(api::normalize_job_spec(spec));
  } catch (const api::SpecError& e) {
    EXPECT_EQ(e.errors().size(), 1u);
    return e.errors().front();
  }
  ADD_FAILURE() << "not refused: " << spec.dump();
  return {};
}

// Two 5 µm spheres head-on at 1 m/s, started 2 r_p apart (outside the list's skin of 0.2 r_p, so
// the pair enters the list only on the way), stepped by hand: the first overlap and every change of
// the overlap while the contact holds stay within the allowed crossing, 1/10 of δ_C by default (with 5 % for
// the speed's change within a step), although the flight is stepped far coarser than the rule's
// step, and the impact at U0 at least the rule's own.
void expect_every_step_resolves_the_neck(bool floor, double crossing_fraction = 0.0) {
  json spec = collision_spec(1.0, adhesive_model());
  if (floor) spec["collision"]["target"] = "floor";
  spec = adaptive(spec);
  if (crossing_fraction > 0.0) spec["fidelity"]["adaptive_crossing_fraction"] = crossing_fraction;
  const scene::Preflight pre = scene::preflight(api::normalize_job_spec(spec));
  EXPECT_DOUBLE_EQ(pre.time_step.resolution_fraction, crossing_fraction > 0.0 ? crossing_fraction : 0.1);
  ASSERT_GT(pre.time_step.adaptive_max_s, 4.0 * pre.time_step.dt_s) << "the scene must leave room to adapt";
  const double r = pre.params.radius_m, rho = pre.params.material.density_kg_m3;
  const double delta_c = (floor ? pre.model.floor : pre.model.sphere).jkr.s.critical_overlap_m;
  const double allowed = pre.time_step.resolution_fraction * delta_c * 1.05;
  scene::SimulationSetup setup;
  setup.model = pre.model;
  setup.time_step_s = pre.time_step.dt_s;
  setup.max_time_step_s = pre.time_step.adaptive_max_s;
  setup.resolution_fraction = pre.time_step.resolution_fraction;
  setup.floor = floor;
  Particles p;
  if (floor) {
    p.add(Vec3(0, 0, 3.0 * r), Vec3(0, 0, -1.0), r, rho);
  } else {
    p.add(Vec3(-2.0 * r, 0, 10 * r), Vec3(0.5, 0, 0), r, rho);
    p.add(Vec3(2.0 * r, 0, 10 * r), Vec3(-0.5, 0, 0), r, rho);
  }
  scene::Simulation sim(setup, std::move(p));
  ASSERT_TRUE(sim.adaptive());
  auto overlap = [&] {
    const auto& x = sim.particles().position_m;
    return floor ? r - x[0].z() : 2.0 * r - (x[0] - x[1]).norm();
  };
  auto touching = [&] { return floor ? sim.bonded_floor_contacts() > 0 : !sim.bonded_pairs().empty(); };
  double previous = overlap(), first_overlap = -1.0, largest_change = 0.0, coarsest_in_flight = 0.0;
  bool was_touching = false, rebounded = false;
  std::uint64_t contact_steps = 0;
  for (int s = 0; s < 2'000'000 && !rebounded && sim.ok(); ++s) {
    if (first_overlap < 0.0) coarsest_in_flight = std::max(coarsest_in_flight, sim.time_step_s());
    sim.step();
    const double now = overlap();
    const bool touches = touching();
    if (touches && !was_touching) first_overlap = now;
    if (touches && was_touching) {
      largest_change = std::max(largest_change, std::abs(now - previous));
      ++contact_steps;
    }
    rebounded = was_touching && !touches;
    was_touching = touches;
    previous = now;
  }
  ASSERT_TRUE(sim.ok()) << sim.failure();
  ASSERT_TRUE(rebounded) << "1 m/s is far above the sticking speed: the pair must rebound";
  EXPECT_GT(first_overlap, 0.0);
  EXPECT_LE(first_overlap, allowed);
  EXPECT_LE(largest_change, allowed);
  EXPECT_GT(contact_steps, 20u) << "the impact must be resolved in many steps";
  EXPECT_GE(coarsest_in_flight, 4.0 * pre.time_step.dt_s) << "the flight should be stepped coarsely";
  EXPECT_LE(sim.time_step_tally().min_s, pre.time_step.dt_s * (1 + 1e-12)) << "the impact at U0 needs the rule's step";
  const double u0_step = pre.time_step.dt_s * pre.time_step.resolution_fraction / 0.2;  // crosses the fraction at U0
  EXPECT_GE(sim.time_step_tally().min_s, 0.25 * u0_step * (1 - 1e-9)) << "the ladder ends two octaves below it";
  EXPECT_EQ(sim.time_step_tally().steps_at_floor_needing_less, 0u);
}

TEST(AdaptiveStep, NoSpherePairCrossesMoreThanATenthOfDeltaCInOneStep) { expect_every_step_resolves_the_neck(false); }
TEST(AdaptiveStep, NoFloorContactCrossesMoreThanATenthOfDeltaCInOneStep) { expect_every_step_resolves_the_neck(true); }
// fidelity.adaptive_crossing_fraction sets that fraction: at 1/5 (the first default) and 1/20 no
// step moves a contact more.
TEST(AdaptiveStep, TheCrossingFractionSetByHandHoldsEveryStep) {
  for (double fraction : {0.2, 0.05}) {
    SCOPED_TRACE(fraction);
    expect_every_step_resolves_the_neck(false, fraction);
    expect_every_step_resolves_the_neck(true, fraction);
  }
}

// The crossing fraction belongs to the adaptive step: without it, it is refused, naming the field.
TEST(AdaptiveStep, ACrossingFractionWithoutTheAdaptiveStepIsRefused) {
  json spec = collision_spec(1.0, adhesive_model());
  spec["fidelity"]["adaptive_time_step"] = false;
  spec["fidelity"]["adaptive_crossing_fraction"] = 0.1;
  EXPECT_EQ(refusal_of(spec).pointer, "/fidelity/adaptive_crossing_fraction");
}

// The restitution of a damped impact and the JKR sticking threshold, the quantities the rule's
// step exists to resolve, agree with the fixed step: e within 1 % (Tsuji e = 0.5 is met within
// 5 % by the fixed step, collision_test.cpp), the threshold within 2 % (the fixed step's own
// error at this resolution is ~1 %).
TEST(AdaptiveStep, RestitutionAndStickingThresholdMatchTheFixedStep) {
  json damped = kElastic;
  damped["damping"] = true;
  for (double v : {0.3, 1.0, 3.0}) {
    SCOPED_TRACE(v);
    const json fixed = run_spec(collision_spec(v, damped));
    const json moving = run_spec(adaptive(collision_spec(v, damped)));
    EXPECT_NEAR(moving["restitution"].get<double>() / fixed["restitution"].get<double>(), 1.0, 0.01);
  }
  const json model = adhesive_model();
  auto threshold = [&](bool with_adaptive) {
    double lo = 0.01, hi = 1.0;  // m/s: sticks at lo, rebounds at hi (5 µm, the default material)
    for (int k = 0; k < 14; ++k) {
      const double mid = std::sqrt(lo * hi);
      json spec = collision_spec(mid, model);
      if (with_adaptive) spec = adaptive(spec);
      (run_spec(spec)["stuck"].get<bool>() ? lo : hi) = mid;
    }
    return std::sqrt(lo * hi);
  };
  const double fixed = threshold(false), moving = threshold(true);
  EXPECT_NEAR(moving / fixed, 1.0, 0.02) << "fixed " << fixed << " m/s, adaptive " << moving << " m/s";
}

TEST(AdaptiveStep, RefusedWithAnExplicitStepAndForAPullOff) {
  json spec = adaptive(collision_spec(1.0, adhesive_model()));
  spec["fidelity"]["time_step_s"] = 1e-10;
  const auto error = refusal_of(spec);
  EXPECT_EQ(error.pointer, "/fidelity/adaptive_time_step");
  EXPECT_NE(error.message.find("time_step_s"), std::string::npos) << error.message;
  EXPECT_EQ(refusal_of(adaptive({{"scene", "pull_off"}})).pointer, "/fidelity/adaptive_time_step");
}

// Without adhesion there is no neck to resolve: the rule's step is already the coarsest.
TEST(AdaptiveStep, WithoutAdhesionTheStepStaysFixed) {
  const json spec = api::normalize_job_spec(adaptive(collision_spec(1.0, kElastic)));
  const scene::Preflight pre = scene::preflight(spec);
  EXPECT_LE(pre.time_step.adaptive_max_s, pre.time_step.dt_s * (1 + 1e-12));
}

// A small inlet deposition at Ad = 10 (1 µm, 60 spheres, no gravity): with the step following the
// bed it takes fewer steps and ends in the same state of matter, settled, with the same number
// of spheres in the bed; its record says how the step moved.
TEST(AdaptiveStep, SmallDepositionTakesFewerStepsAndSettles) {
  const json base = {{"scene", "deposition"},
                     {"seed", 3},
                     {"particles", {{"count", 60}, {"radius_um", 1}}},
                     {"model", {{"gravity", false}}},
                     {"deposition", {{"adhesion_number", 10.0}, {"box_side_radii", 5}, {"insertion", "inlet"}}},
                     {"fidelity", {{"preset", "draft"}}}};
  json fixed_spec = base;
  fixed_spec["fidelity"]["adaptive_time_step"] = false;
  const json fixed = run_spec(fixed_spec);
  const json moving = run_spec(adaptive(base));
  ASSERT_TRUE(moving.contains("adaptive_time_step"));
  EXPECT_FALSE(fixed.contains("adaptive_time_step"));
  EXPECT_TRUE(fixed["settled"].get<bool>());
  EXPECT_TRUE(moving["settled"].get<bool>());
  const json& a = moving["adaptive_time_step"];
  EXPECT_GT(a["coarsest_s"].get<double>(), 2.0 * a["finest_s"].get<double>());
  EXPECT_LT(moving["steps"].get<double>(), 0.75 * fixed["steps"].get<double>())
      << "fixed " << fixed["steps"] << " steps, adaptive " << moving["steps"];
  EXPECT_EQ(moving["time_step"]["adaptive"], true);
  // The dry run counts an adaptive run's steps at its expected mean step (estimate.cpp), the bound
  // at the finest: the expectation within 25 % of the steps taken, the bound above the fixed run's.
  const json estimate = scene::dry_run(api::normalize_job_spec(adaptive(base)), 1)["estimate"];
  EXPECT_NEAR(estimate["steps"].get<double>() / moving["steps"].get<double>(), 1.0, 0.25);
  EXPECT_GT(estimate["max_wall_time_s"].get<double>(), estimate["wall_time_s"].get<double>() * 2.0);
  // The preset's bound (docs/fidelity.md) holds for the step the preset itself takes, whether it was
  // left to the preset or asked for by name; the other step voids it.
  const bool draft_adaptive = scene::preset_knobs("draft").adaptive_time_step;
  EXPECT_EQ(moving["uncertainty"]["fidelity"]["applies"].get<bool>(), draft_adaptive);
  EXPECT_EQ(moving["phi_fidelity_bound"].is_null(), !draft_adaptive);
  EXPECT_EQ(fixed["uncertainty"]["fidelity"]["applies"].get<bool>(), !draft_adaptive);
  EXPECT_EQ(fixed["phi_fidelity_bound"].is_null(), draft_adaptive);
}

// Which step a spec gets: the preset's (its table, common/scene/fidelity.cpp), where the scene allows
// it: a pull-off and an explicit time step are fixed under any preset (asking for the adaptive step
// with either is refused: the test above); a value given by hand wins.
TEST(AdaptiveStep, ThePresetChoosesTheStepWhereTheSceneAllowsIt) {
  auto adaptive_of = [](json spec) { return scene::preflight(api::normalize_job_spec(spec)).params.fidelity.adaptive_time_step; };
  json collision = collision_spec(1.0, kElastic);
  for (const char* preset : {"draft", "standard", "reference"}) {
    collision["fidelity"] = {{"preset", preset}};
    EXPECT_EQ(adaptive_of(collision), scene::preset_knobs(preset).adaptive_time_step) << preset;
    for (bool asked : {false, true}) {
      collision["fidelity"]["adaptive_time_step"] = asked;
      EXPECT_EQ(adaptive_of(collision), asked) << preset;
    }
    collision["fidelity"] = {{"preset", preset}, {"time_step_s", 1e-10}};
    EXPECT_FALSE(adaptive_of(collision)) << preset;
    EXPECT_FALSE(adaptive_of({{"scene", "pull_off"}, {"fidelity", {{"preset", preset}}}})) << preset;
  }
}

// The dry run's adaptive step follows the campaign's runs (docs/fidelity.md "Cost estimate"): near
// the coarsest rung where landings are rare (0.97-1.00 of it measured at Ad 30-96), far below it where
// fast rebounds hold the step near f δ_C / U0 (0.05-0.16 measured at Ad 0.01-0.03); below Ad 1 the
// settling is counted longer for the rebounds and the basis says so, above it not.
TEST(AdaptiveStep, TheEstimateFollowsTheStepAndTheReboundsOfTheCampaign) {
  auto estimate_at = [](double ad, bool adaptive_step) {
    json spec = {{"scene", "deposition"},
                 {"particles", {{"count", 1000}, {"radius_um", 5}}},
                 {"deposition", {{"adhesion_number", ad}}},
                 {"fidelity", {{"preset", "standard"}, {"adaptive_time_step", adaptive_step}}}};
    spec = api::normalize_job_spec(spec);
    const scene::Preflight pre = scene::preflight(spec);
    const json e = scene::dry_run(spec, 1)["estimate"];
    const double mean_step_s = e["sim_time_s"].get<double>() / e["steps"].get<double>();
    const double coarsest_s = adaptive_step ? pre.time_step.adaptive_max_s : pre.time_step.dt_s;
    return std::make_pair(mean_step_s / coarsest_s, e["basis"].get<std::string>());
  };
  const auto [fraction_96, basis_96] = estimate_at(96.0, true);
  const auto [fraction_001, basis_001] = estimate_at(0.01, true);
  EXPECT_GT(fraction_96, 0.95) << basis_96;
  EXPECT_LE(fraction_96, 1.0 + 1e-9) << basis_96;
  EXPECT_LT(fraction_001, 0.2) << basis_001;
  EXPECT_GT(fraction_001, 0.02) << basis_001;
  const std::string rebounds = "spheres rebound";
  EXPECT_NE(basis_001.find(rebounds), std::string::npos) << basis_001;
  EXPECT_EQ(basis_96.find(rebounds), std::string::npos) << basis_96;
  // The fixed step is counted at itself; the rebounds lengthen its settling alike.
  const auto [fraction_fixed, basis_fixed] = estimate_at(0.01, false);
  EXPECT_NEAR(fraction_fixed, 1.0, 1e-6) << basis_fixed;
  EXPECT_NE(basis_fixed.find(rebounds), std::string::npos) << basis_fixed;
}

}  // namespace
}  // namespace adh::test
