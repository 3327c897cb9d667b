// When the stop rule by structure may watch a bed (docs/physics.md (4.5)): every sphere in the bed,
// or at most a few flyers, all above the bed's top; the simulated-time cap a bed gets; and the energy
// rule's bound for a bed held by its weight.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "api/job_spec.hpp"
#include "contact/model.hpp"
#include "core/units.hpp"
#include "scene/runner.hpp"
#include "scene/scenes.hpp"
#include "scene/stop_rule.hpp"

namespace adh::scene {
namespace {

constexpr double kTop_m = 10e-6;

struct Bed {
  std::vector<std::uint8_t> in_bed;
  std::vector<Vec3> position_m;
  void add(bool bed, double z_m) {
    in_bed.push_back(bed ? 1 : 0);
    position_m.emplace_back(0.0, 0.0, z_m);
  }
  StructureWatchable watch(std::size_t max_flyers) const { return structure_watchable(in_bed, position_m, kTop_m, max_flyers); }
};

TEST(StopRule, AWholeBedIsWatched) {
  Bed b;
  for (int i = 0; i < 10; ++i) b.add(true, 1e-6 * i);
  const StructureWatchable w = b.watch(16);
  EXPECT_TRUE(w.watchable);
  EXPECT_EQ(w.flyers, 0u);
}

TEST(StopRule, FlyersAboveTheTopAreCountedAndAllowedUpToTheLimit) {
  Bed b;
  for (int i = 0; i < 10; ++i) b.add(true, 1e-6 * i);
  for (int k = 0; k < 3; ++k) b.add(false, kTop_m + 1e-6 * (k + 1));
  const StructureWatchable w = b.watch(3);
  EXPECT_TRUE(w.watchable);
  EXPECT_EQ(w.flyers, 3u);
  EXPECT_FALSE(b.watch(2).watchable);  // one flyer more than allowed
}

TEST(StopRule, ASphereOutsideTheBedBelowItsTopKeepsTheRuleWaiting) {
  Bed b;
  for (int i = 0; i < 10; ++i) b.add(true, 1e-6 * i);
  b.add(false, kTop_m + 5e-6);
  b.add(false, kTop_m - 1e-9);  // inside the bed's height, not joined to it: the network is not one yet
  EXPECT_FALSE(b.watch(16).watchable);
}

// Without adhesion only gravity gathers a bed: its default cap holds 150 √(r_p/g) beside the contact
// times (5 µm: 107 ms), where an adhesive bed's, or one without gravity, has none of it.
TEST(DepositionCap, ABedHeldByGravityAloneGetsGravitysSettlingTime) {
  auto cap_s = [](double w_mJ, bool gravity) {
    const nlohmann::json spec = api::normalize_job_spec(
        {{"scene", "deposition"}, {"particles", {{"count", 1000}, {"radius_um", 5.0}}},
         {"material", {{"work_of_adhesion_mJ_m2", w_mJ}}}, {"model", {{"gravity", gravity}}},
         {"deposition", {{"velocity_m_s", 0.5}}}});
    const Preflight pre = preflight(spec);
    const DepositionPlan plan = plan_deposition(spec, pre);
    return plan.sim_time_cap_s - plan.insertion_time_s;
  };
  const double gravity_time_s = std::sqrt(5e-6 / 9.81);
  const double without_adhesion = cap_s(0.0, true), adhesive = cap_s(30.0, true), weightless = cap_s(0.0, false);
  EXPECT_GE(without_adhesion, 150.0 * gravity_time_s);
  EXPECT_LT(adhesive, 150.0 * gravity_time_s);
  EXPECT_LT(weightless, 150.0 * gravity_time_s);
  // The rest of the cap (three falls through H at U0, the contact times, the windows) is the same with
  // and without gravity, so the difference is the allowance alone.
  EXPECT_NEAR(without_adhesion - weightless, 150.0 * gravity_time_s, 0.01 * gravity_time_s);
}

// The dry run's estimate for a bed held by its weight alone: after its last arrival, the time its weight
// takes to gather it (40 √(r_p/g), the median of the measured runs, docs/fidelity.md "Cost estimate"), in
// place of the settle time in falls through H that adhesive beds take and of the low-Ad rebound note,
// which is about rebounds.
TEST(DepositionCap, TheEstimateGivesABedHeldByItsWeightGravitysGatheringTime) {
  auto spec = [](double w_mJ) {
    return api::normalize_job_spec({{"scene", "deposition"}, {"particles", {{"count", 1000}, {"radius_um", 5.0}}},
                                    {"material", {{"work_of_adhesion_mJ_m2", w_mJ}}}, {"model", {{"gravity", true}}},
                                    {"deposition", {{"velocity_m_s", 0.5}}}});
  };
  const nlohmann::json held = dry_run(spec(0.0), 1), adhesive = dry_run(spec(30.0), 1);
  const double gather_s = 40.0 * std::sqrt(5e-6 / 9.81);
  const double arrivals_s = plan_deposition(spec(0.0), preflight(spec(0.0))).insertion_time_s;
  ASSERT_EQ(arrivals_s, plan_deposition(spec(30.0), preflight(spec(30.0))).insertion_time_s);
  EXPECT_NEAR(held["estimate"]["sim_time_s"].get<double>(), arrivals_s + gather_s, 1e-9 * gather_s);
  const std::string basis = held["estimate"]["basis"].get<std::string>();
  EXPECT_NE(basis.find("for its weight to gather the bed"), std::string::npos) << basis;
  EXPECT_EQ(basis.find("spheres rebound"), std::string::npos) << basis;
  EXPECT_NE(adhesive["estimate"]["basis"].get<std::string>().find("s to settle"), std::string::npos);
  EXPECT_LT(adhesive["estimate"]["sim_time_s"].get<double>() - arrivals_s, 0.5 * gather_s);
}

// The bound is ½ m v² for the speed at which a sphere on a contact loaded by its weight swings by
// 0.3 of the weight's overlap. Checked against Hertz's law directly, by bisection on F(δ) = m g and a
// finite-difference stiffness (5 µm spheres of the default material: δ_w ≈ 2e-7 r_p), to 1e-6.
TEST(WeightRest, TheBoundIsASwingOfAFractionOfTheWeightsOverlap) {
  const contact::Material mat;
  const double r = 5e-6, m = mat.density_kg_m3 * sphere_volume(r), g = 9.81;
  const contact::ContactModel model = contact::compose(mat, contact::ModelFlags{false, true, true, false, false}, r, {});
  const contact::HertzNormal& hertz = model.sphere.hertz;
  const double m_pair = model.sphere.geometry.mass_kg;
  auto force = [&](double delta) { return hertz.evaluate(delta).force_N; };
  double lo = 0.0, hi = 1e-3 * r;
  for (int it = 0; it < 200; ++it) (force(0.5 * (lo + hi)) < m * g ? lo : hi) = 0.5 * (lo + hi);
  const double overlap = 0.5 * (lo + hi);
  const double k = (force(overlap * (1 + 1e-6)) - force(overlap * (1 - 1e-6))) / (2e-6 * overlap);
  const double swing = 0.3 * overlap;
  const double expected_J = 0.5 * m * std::pow(swing * std::sqrt(k / m_pair), 2);
  EXPECT_NEAR(weight_rest_energy_J(hertz, m_pair, m, g) / expected_J, 1.0, 1e-6);
  EXPECT_NEAR(overlap / r, 2.1e-7, 0.2e-7);
  // Half the swing is a quarter of the energy; a heavier world presses deeper and rings faster.
  EXPECT_NEAR(weight_rest_energy_J(hertz, m_pair, m, g, 0.15) / expected_J, 0.25, 1e-9);
  EXPECT_GT(weight_rest_energy_J(hertz, m_pair, m, 10.0 * g), weight_rest_energy_J(hertz, m_pair, m, g));
}

// The rule a deposition applies, as its result reports it: the weight's bound for a bed without
// adhesion under gravity (lower than the preset's fraction there), the fraction for an adhesive bed
// and for one without gravity (no weight, no bound). Capped runs of 20 spheres: the threshold is
// fixed before the first step.
TEST(WeightRest, ADepositionAppliesTheWeightsBoundOnlyToABedHeldByItsWeight) {
  auto result = [](double w_mJ, bool gravity) {
    const nlohmann::json spec = api::normalize_job_spec(
        {{"scene", "deposition"}, {"particles", {{"count", 20}, {"radius_um", 5.0}}},
         {"material", {{"work_of_adhesion_mJ_m2", w_mJ}}}, {"model", {{"gravity", gravity}}},
         {"deposition", {{"velocity_m_s", 0.5}, {"box_side_radii", 5}, {"max_sim_time_s", 1e-6}}}});
    const RunOutcome out = run_job(spec, RunControl{});
    EXPECT_EQ(out.status, RunStatus::succeeded) << out.error;
    return out.result;
  };
  const double r = 5e-6, m = contact::Material{}.density_kg_m3 * sphere_volume(r);
  const double fraction_bound_J = 1e-7 * 20 * 0.5 * m * 0.5 * 0.5;  // `standard`'s 1e-7 of the arrivals' energy
  const nlohmann::json held = result(0.0, true), adhesive = result(30.0, true), weightless = result(0.0, false);
  const contact::ContactModel hertz = contact::compose(contact::Material{.work_of_adhesion_J_m2 = 0.0}, {}, r, {});
  EXPECT_EQ(held["rest_energy_basis"], "weight_overlap");
  EXPECT_NEAR(held["rest_energy_threshold_J"].get<double>() /
                  (20 * weight_rest_energy_J(hertz.sphere.hertz, hertz.sphere.geometry.mass_kg, m, 9.81)), 1.0, 1e-3);
  EXPECT_LT(held["rest_energy_threshold_J"].get<double>(), 1e-3 * fraction_bound_J);
  EXPECT_EQ(adhesive["rest_energy_basis"], "rest_energy_fraction");
  EXPECT_NEAR(adhesive["rest_energy_threshold_J"].get<double>() / fraction_bound_J, 1.0, 1e-9);
  EXPECT_EQ(weightless["rest_energy_basis"], "rest_energy_fraction");
  EXPECT_NEAR(weightless["rest_energy_threshold_J"].get<double>() / fraction_bound_J, 1.0, 1e-9);
}

}  // namespace
}  // namespace adh::scene
