// Engine contracts: determinism for a seed, history across neighbour-list rebuilds, failures
// reported as failures, a role switched off leaves no trace.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "driven_pair.hpp"
#include "core/box.hpp"
#include "physics_helpers.hpp"

namespace adh::test {
namespace {

using nlohmann::json;

json small_deposition(std::uint64_t seed) {
  return {{"scene", "deposition"},
          {"seed", seed},
          {"particles", {{"count", 120}, {"radius_um", 5}}},
          // Determinism needs no settled bed: a capped run through the first impacts is enough.
          {"deposition", {{"adhesion_number", 5.0}, {"box_side_radii", 8}, {"initial_volume_fraction", 0.1},
                          {"max_sim_time_s", 3e-4}}},
          {"fidelity", {{"preset", "draft"}}}};
}

TEST(Engine, SameSeedSameResultDifferentSeedDifferentBed) {
  const json a = run_spec(small_deposition(7));
  const json b = run_spec(small_deposition(7));
  const json c = run_spec(small_deposition(8));
  for (const char* key : {"steps", "sim_time_s", "kinetic_energy_J", "bed_height_m", "z_distribution", "phi"}) {
    EXPECT_EQ(a[key], b[key]) << key;  // bit-identical on one thread
  }
  EXPECT_NE(a["bed_height_m"], c["bed_height_m"]);
}

TEST(Engine, ThreadedForceLoopIsBitIdenticalPerThreadCountAndMatchesSerial) {
  json raw = small_deposition(5);
  raw["deposition"]["max_sim_time_s"] = 5e-5;  // short: barriers are slow when ctest shares the cores
  const json spec = api::normalize_job_spec(raw);
  scene::RunControl two;
  two.threads = 2;
  const json a = scene::run_job(spec, two).result, b = scene::run_job(spec, two).result;
  for (const char* key : {"steps", "kinetic_energy_J", "bed_height_m", "z_distribution"}) EXPECT_EQ(a[key], b[key]) << key;
  EXPECT_EQ(a["threads"], 2);

  // One force evaluation of a dense stack: serial and two members differ only by regrouped sums.
  DrivenPair pair(contact::ModelFlags{});
  scene::SimulationSetup setup;
  setup.model = pair.model;
  setup.time_step_s = 1e-10;
  setup.box = Box{10 * 2 * DrivenPair::kRadius};
  Particles p;
  const double spacing = 2 * DrivenPair::kRadius - pair.zero_load_overlap() * 1.5;
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 10; ++i)
        p.add(Vec3((i + 0.5) * spacing, (j + 0.5) * spacing, DrivenPair::kRadius + k * spacing),
              Vec3(1e-3 * i, -2e-3 * j, 0), DrivenPair::kRadius, 2500);
  scene::SimulationSetup threaded = setup;
  threaded.threads = 2;
  scene::Simulation serial_sim(setup, p), threaded_sim(threaded, p);
  serial_sim.run(20);
  threaded_sim.run(20);
  double worst = 0, scale = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    worst = std::max(worst, (serial_sim.particles().force_N[i] - threaded_sim.particles().force_N[i]).norm());
    scale = std::max(scale, serial_sim.particles().force_N[i].norm());
  }
  ASSERT_GT(scale, 0.0);
  EXPECT_LT(worst, 1e-9 * scale);
}

TEST(Engine, ContactHistorySurvivesNeighbourListRebuilds) {
  DrivenPair pair(only(true, false, false));
  scene::Simulation sim = pair.make();
  sim.particles().velocity_m_s[1] = Vec3(0, 1e-3, 0);
  sim.run(100);
  sim.particles().velocity_m_s[1] = Vec3::Zero();
  sim.run(1);
  const Vec3 before = sim.particles().force_N[1];
  ASSERT_GT(std::abs(before.y()), 0.0);
  const auto builds = sim.neighbor_builds();
  sim.refresh_forces();  // rebuilds the list
  EXPECT_GT(sim.neighbor_builds(), builds);
  EXPECT_NEAR((sim.particles().force_N[1] - before).norm(), 0.0, 1e-12 * before.norm());
}

TEST(Engine, NonFiniteStateFailsWithAReason) {
  DrivenPair pair(only(false, false, false));
  scene::Simulation sim = pair.make();
  sim.particles().velocity_m_s[1] = Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0);
  sim.step();
  EXPECT_FALSE(sim.ok());
  EXPECT_NE(sim.failure().find("non-finite"), std::string::npos) << sim.failure();
}

TEST(Engine, AnExplicitTimeStepAboveTheStabilityBoundIsRefusedNamingTheKnob) {
  json spec = collision_spec(10.0, kElastic);
  spec["collision"]["target"] = "floor";
  spec["fidelity"] = {{"time_step_s", 2e-7}};  // 2 µm per step at 10 m/s; t_H ≈ 2e-8 s
  const scene::RunOutcome out = scene::run_job(api::normalize_job_spec(spec), {});
  EXPECT_EQ(out.status, scene::RunStatus::failed);
  EXPECT_NE(out.error.find("/fidelity/time_step_s"), std::string::npos) << out.error;
  EXPECT_NE(out.error.find("stability bound"), std::string::npos) << out.error;
  EXPECT_FALSE(out.result.contains("restitution"));
}

TEST(Engine, TooLargeATimeStepFailsInsteadOfReturningAResult) {
  // Past the guards (the engine itself): a sphere that crosses the floor in one step.
  contact::Material mat;
  scene::SimulationSetup setup;
  setup.model = contact::compose(mat, {false, false, false, false, false}, 5e-6);
  setup.time_step_s = 2e-6;
  Particles p;
  p.add(Vec3(0, 0, 5.5e-6), Vec3(0, 0, -10.0), 5e-6, 2500);
  scene::Simulation sim(setup, p);
  sim.run(10);
  EXPECT_FALSE(sim.ok());
  EXPECT_FALSE(sim.failure().empty());
}

TEST(Engine, RoleSwitchedOffLeavesNoTrace) {
  // Rolling on vs off with a spin that only rolling resists: no torque at all when it is off.
  for (bool rolling : {true, false}) {
    DrivenPair pair(only(false, false, rolling));
    scene::Simulation sim = pair.make();
    sim.particles().spin_rad_s[0] = Vec3(0, 0, 1e3);
    sim.particles().spin_rad_s[1] = Vec3(0, 0, -1e3);
    sim.run(10);
    const double torque = sim.particles().torque_Nm[1].norm();
    if (rolling) EXPECT_GT(torque, 0.0);
    else EXPECT_EQ(torque, 0.0);
  }
}

}  // namespace
}  // namespace adh::test
