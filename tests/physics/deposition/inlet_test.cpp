// The inlet protocol of a deposition (docs/physics-notes.md, "Deposition"): spheres enter one by
// one, clear of each other, at U0 through a plane H above the bed; the gravity effect on the
// impact speed is measured and reported beside the nominal Ad; the stop rule by structure.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <thread>

#include "../validation/driven_pair.hpp"
#include "../validation/physics_helpers.hpp"
#include "scene/insertion.hpp"
#include "scene/scenes.hpp"
#include "scene/simulation.hpp"

namespace adh::test {
namespace {

using nlohmann::json;

// Arrivals at k / rate, every centre at the inlet height, none within 2 r of another (a crowded
// inlet: 400 spheres at a high rate into a 6 r box, the earlier ones held where they entered).
TEST(Inlet, ArrivalsAreOnTimeAndNeverOverlap) {
  const double r = 1e-6, side = 6 * r, rate = 1e6, z = 20 * r;
  const Box box{side};
  scene::Inlet inlet(400, rate, r, side, 7);
  std::vector<Vec3> all;
  for (int call = 0; call < 4000 && inlet.remaining() > 0; ++call) {
    const double t = call * 1e-7;
    // Existing spheres move down by 2.5 r per call, out of the inlet's way.
    for (Vec3& x : all) x.z() -= 2.5 * r;
    for (const Vec3& x : inlet.take_due(t, z, all, box)) {
      EXPECT_DOUBLE_EQ(x.z(), z);
      EXPECT_GE(x.x(), 0.0);
      EXPECT_LT(x.x(), side);
      all.push_back(x);
    }
    // Never ahead of the schedule: at most the arrivals due by t (k / rate ≤ t).
    EXPECT_LE(inlet.inserted(), static_cast<std::size_t>(std::floor(t * rate * (1 + 1e-12))) + 1);
  }
  ASSERT_EQ(all.size(), 400u);
  double closest = 1e9;
  for (std::size_t a = 0; a < all.size(); ++a)
    for (std::size_t b = a + 1; b < all.size(); ++b) closest = std::min(closest, box.separation(all[a], all[b]).norm());
  EXPECT_GE(closest, 2.0 * r);
}

// An inlet whose plane is covered waits instead of overlapping: with a 2 r_p box holding one sphere
// at the inlet height, no spot is free (every point of the plane is within 2 r of it), so the due
// sphere is deferred and counted; once the plane is clear it enters at the next call.
TEST(Inlet, ACoveredInletDefersTheArrivalAndCountsIt) {
  const double r = 1e-6, side = 2 * r, z = 20 * r;
  const Box box{side};
  scene::Inlet inlet(2, 1e6, r, side, 3);
  const std::vector<Vec3> first = inlet.take_due(0.0, z, {}, box);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_TRUE(inlet.take_due(1e-6, z, first, box).empty());
  EXPECT_EQ(inlet.deferred_insertions(), 1u);
  EXPECT_EQ(inlet.remaining(), 1u);
  const std::vector<Vec3> moved{first[0] - Vec3(0, 0, 3 * r)};
  const std::vector<Vec3> second = inlet.take_due(2e-6, z, moved, box);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_GE(box.separation(second[0], moved[0]).norm(), 2 * r);
  EXPECT_EQ(inlet.remaining(), 0u);
}

// A sphere added between steps joins without disturbing the others: the stack's forces after 20
// more steps equal those of the same stack stepped without it (relative 1e-12; no pair between the
// stack and the newcomer), and the newcomer falls freely, z = z0 - u t - g t²/2 (relative 1e-9).
TEST(Inlet, ASphereAddedBetweenStepsLeavesTheRestUnchangedAndFallsFreely) {
  DrivenPair pair(contact::ModelFlags{});
  auto [setup, p] = pair.stack(6, 3);
  setup.gravity_m_s2 = Vec3(0, 0, -9.81);
  const double spacing = 2 * DrivenPair::kRadius - pair.zero_load_overlap() * 1.5;
  scene::Simulation plain(setup, p), fed(setup, p);
  plain.run(20);
  fed.run(20);
  const Vec3 start(3 * spacing, 3 * spacing, 40 * DrivenPair::kRadius);
  const double u = 0.5;
  fed.add_spheres({start}, Vec3(0, 0, -u), DrivenPair::kRadius, 2500);
  plain.run(20);
  fed.run(20);
  ASSERT_TRUE(plain.ok() && fed.ok());
  ASSERT_EQ(fed.particles().size(), p.size() + 1);
  double worst = 0, scale = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    worst = std::max(worst, (plain.particles().force_N[i] - fed.particles().force_N[i]).norm());
    scale = std::max(scale, plain.particles().force_N[i].norm());
  }
  EXPECT_LE(worst, 1e-12 * scale);
  const double t = 20 * setup.time_step_s;
  const double expected = start.z() - u * t - 0.5 * 9.81 * t * t;
  EXPECT_NEAR(fed.particles().position_m.back().z(), expected, 1e-9 * expected);
}

// 40 spheres of 1 µm through the inlet at Ad = 10 without gravity: every one inserted, a bed at
// rest, the inlet's figures in the result, and no gravity effect (measured |effect| < 1e-3).
json inlet_bed(double ad) {
  return {{"scene", "deposition"},
          {"seed", 5},
          {"particles", {{"count", 40}, {"radius_um", 1}}},
          {"deposition", {{"adhesion_number", ad}, {"box_side_radii", 6}}},
          {"model", {{"gravity", false}}},
          {"fidelity", {{"preset", "draft"}}}};
}

TEST(Inlet, ADepositionThroughTheInletInsertsEverySphereAndSettles) {
  const json r = run_spec(inlet_bed(10.0));
  std::printf("phi %.4f Z %.3f settled by %s, %s steps, gravity effect %.2e, Ad_effective %.4f\n",
              r["phi"].is_number() ? r["phi"].get<double>() : -1.0, r["z_mean"].is_number() ? r["z_mean"].get<double>() : -1.0,
              r["settled_by"].dump().c_str(), r["steps"].dump().c_str(), r["gravity_effect"].get<double>(),
              r["ad_effective"].get<double>());
  EXPECT_EQ(r["insertion"], "inlet");
  EXPECT_EQ(r["particles_inserted"], 40);
  ASSERT_TRUE(r["settled"].get<bool>()) << r.dump();
  EXPECT_TRUE(r["settled_by"] == "kinetic_energy" || r["settled_by"] == "structure") << r["settled_by"];
  EXPECT_NEAR(r["inlet"]["volume_fraction"].get<double>(), api::kDefaultInletVolumeFraction, 1e-12);
  EXPECT_GT(r["impacts_measured"].get<int>(), 30);
  EXPECT_LT(std::abs(r["gravity_effect"].get<double>()), 1e-3);
  EXPECT_EQ(r["gravity_effect_predicted"], 0.0);
  EXPECT_TRUE(r["froude"].is_null());
  // The nominal and the effective Ad agree when nothing sped the spheres up (relative 2e-3).
  EXPECT_NEAR(r["ad_effective"].get<double>(), 10.0, 2e-2);
}

// Without gravity every sphere lands at U0 exactly, so the measured gravity effect is zero to
// round-off (|effect| < 1e-9), also where spheres rebound between two checks (200 steps): free
// flight keeps ½ v² − g·x and the horizontal velocity, so a contact that came and went is found
// and the speed before it counted, not the rebound's. 300 spheres of 1 µm at Ad = 10 in the
// paper's 20 r_p box at `standard`: the first rule, contacts seen only at the checks, read
// -0.79 % here (and -0.2 % in the 1000-sphere runs of the reproduction).
TEST(Inlet, WithoutGravityEveryFirstImpactIsAtU0EvenWhenSpheresRebound) {
  json raw = inlet_bed(10.0);
  raw["seed"] = 3;
  raw["particles"]["count"] = 300;
  raw["deposition"]["box_side_radii"] = 20;
  raw["deposition"]["max_sim_time_s"] = 1.2e-3;
  raw["fidelity"]["preset"] = "standard";
  const json r = run_spec(raw);
  std::printf("300 spheres, Ad 10, no gravity: %d impacts, effect %.2e\n", r["impacts_measured"].get<int>(),
              r["gravity_effect"].get<double>());
  EXPECT_EQ(r["impacts_measured"].get<int>(), 300);
  EXPECT_LT(std::abs(r["gravity_effect"].get<double>()), 1e-9);
}

// 10 µm spheres at Ad = 50 under gravity, H = 10 r_p: U0 = 0.110 m/s and g H / U0² = 0.082, so a
// sphere that falls H to the bed's surface lands 7.9 % faster than U0 (Fr = 3.5). The dry run
// predicts it and warns; the run measures it (from 0.8 of the prediction, the spheres that stop on
// a high point, to the fall of H + 4 r_p: a thin bed's valleys reach down to the floor), reports
// Ad_effective = w / (2 ρ v² r_p) at the measured mean speed (relative 1e-9) and warns with the
// measured figure. When written: predicted 0.0787, measured 0.0818 over 30 impacts.
TEST(Inlet, GravityEffectIsPredictedMeasuredAndWarnedAboveThreePercent) {
  json raw = inlet_bed(50.0);
  raw["particles"] = {{"count", 30}, {"radius_um", 10}};
  raw["model"]["gravity"] = true;
  const json spec = api::normalize_job_spec(raw);
  const json dry = scene::dry_run(spec, 1);
  ASSERT_FALSE(dry["warnings"].empty());
  EXPECT_NE(dry["warnings"].dump().find("gravity"), std::string::npos) << dry["warnings"];
  const json r = run_spec(raw);
  const double predicted = r["gravity_effect_predicted"].get<double>();
  EXPECT_NEAR(predicted, std::sqrt(1.0 + 2.0 * 9.81 * 1e-4 / std::pow(r["velocity_m_s"].get<double>(), 2)) - 1.0, 1e-12);
  EXPECT_GT(predicted, 0.07);
  const double measured = r["gravity_effect"].get<double>();
  std::printf("gravity effect predicted %.4f, measured %.4f over %d impacts; Ad_effective %.2f (nominal 50)\n", predicted,
              measured, r["impacts_measured"].get<int>(), r["ad_effective"].get<double>());
  const double u0 = r["velocity_m_s"].get<double>();
  EXPECT_GT(measured, 0.8 * predicted);
  EXPECT_LT(measured, std::sqrt(1.0 + 2.0 * 9.81 * 14e-5 / (u0 * u0)) - 1.0);
  const double v = r["impact_speed_mean_m_s"].get<double>();
  EXPECT_NEAR(r["ad_effective"].get<double>(), 0.03 / (2.0 * 2500 * v * v * 1e-5), 1e-9 * r["ad_effective"].get<double>());
  EXPECT_LT(r["ad_effective"].get<double>(), 50.0 / 1.1);
  bool warned = false;
  for (const auto& w : r["warnings"]) warned = warned || w.get<std::string>().find("mean impact speed") != std::string::npos;
  EXPECT_TRUE(warned) << r["warnings"];
}

// A rest threshold no bed can meet (1e-15 of N ½ m U0²) leaves the stop rule by structure to end
// the run: it must say so, with three quiet windows whose figures are within the rule's bounds.
TEST(Inlet, TheStopRuleByStructureEndsARunTheEnergyRuleCannot) {
  json raw = inlet_bed(30.0);
  raw["fidelity"]["rest_energy_fraction"] = 1e-15;
  const json r = run_spec(raw);
  ASSERT_TRUE(r["settled"].get<bool>()) << r.dump();
  std::printf("settled by %s after %s steps: %s\n", r["settled_by"].dump().c_str(), r["steps"].dump().c_str(),
              r["structure"].dump().c_str());
  EXPECT_EQ(r["settled_by"], "structure");
  const json& s = r["structure"];
  EXPECT_GE(s["quiet_windows"].get<int>(), 3);
  EXPECT_LE(s["phi_change"].get<double>(), s["phi_change_bound"].get<double>());
  EXPECT_TRUE(s["max_move_radii"].is_number());
  EXPECT_LE(s["contact_change_per_sphere"].get<double>(), s["contact_change_per_sphere_bound"].get<double>());
  EXPECT_LE(s["kinetic_energy_fraction"].get<double>(), s["kinetic_energy_fraction_bound"].get<double>());
}

}  // namespace
}  // namespace adh::test
