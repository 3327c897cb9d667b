// Engine contracts: determinism for a seed, history across neighbour-list rebuilds, failures
// reported as failures, a role switched off leaves no trace.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <random>
#include <utility>

#include "contact/contact_kernel.hpp"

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
          {"deposition", {{"adhesion_number", 5.0}, {"box_side_radii", 8}, {"insertion", "column"}, {"initial_volume_fraction", 0.1},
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
  const auto [setup, p] = pair.stack(10, 4);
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

TEST(Engine, ForceLoopPassesGiveTheOnePassEvaluatorsLoads) {
  // The force loop splits each contact over three passes (roots, springs, loads). A cluster of
  // driven spheres (their motion is known: x advances by Δt v each step) sliding, rolling and
  // twisting against each other, making and breaking contacts, is followed by a brute-force
  // reference that evaluates every pair in one call of ContactEvaluator::evaluate with its own
  // history; the engine's forces and torques must match it at every step.
  DrivenPair pair(contact::ModelFlags{});
  scene::SimulationSetup setup;
  setup.model = pair.model;
  setup.time_step_s = 1e-10;
  setup.floor = false;
  const double r = DrivenPair::kRadius, spacing = 2 * r - 1.5 * pair.zero_load_overlap();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Particles p;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) {
        p.add(Vec3(i * spacing, j * spacing, k * spacing), Vec3(u(rng), u(rng), u(rng)) * 2e-2, r, 2500);
        p.spin_rad_s.back() = Vec3(u(rng), u(rng), u(rng)) * 4e3;
        p.driven.back() = 1;
      }
  scene::Simulation sim(setup, p);

  using Eval = contact::ContactEvaluator<contact::roles::Jkr, contact::roles::Damping, contact::roles::Sliding,
                                        contact::roles::Twisting, contact::roles::Rolling>;
  std::map<std::pair<std::size_t, std::size_t>, contact::ContactRecord> history;
  int made = 0, broken = 0;
  double worst_force = 0, worst_torque = 0, force_scale = 0, torque_scale = 0;
  // One reference evaluation at the current positions, compared with the engine's last forces.
  auto compare = [&] {
    std::vector<Vec3> force(p.size(), Vec3::Zero()), torque(p.size(), Vec3::Zero());
    for (std::size_t i = 0; i < p.size(); ++i) {
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const Vec3 d = p.position_m[i] - p.position_m[j];
        const double dist = d.norm(), overlap = 2 * r - dist;
        if (overlap < -r) continue;
        contact::ContactRecord& h = history[{i, j}];
        const bool was_bonded = h.bonded;
        const double lever = r - 0.5 * overlap;
        const contact::PairKinematics kin{d / dist, overlap, p.velocity_m_s[i] - p.velocity_m_s[j],
                                          lever * (p.spin_rad_s[i] + p.spin_rad_s[j]), p.spin_rad_s[i] - p.spin_rad_s[j],
                                          lever, lever};
        contact::PairLoad load;
        const bool touching = Eval::evaluate(setup.model.sphere, h, kin, setup.time_step_s, load);
        made += touching && !was_bonded;
        broken += was_bonded && !touching;
        if (!touching) continue;
        force[i] += load.force_i;
        force[j] -= load.force_i;
        torque[i] += load.torque_i;
        torque[j] += load.torque_j;
      }
    }
    for (std::size_t i = 0; i < p.size(); ++i) {
      worst_force = std::max(worst_force, (sim.particles().force_N[i] - force[i]).norm());
      worst_torque = std::max(worst_torque, (sim.particles().torque_Nm[i] - torque[i]).norm());
      force_scale = std::max(force_scale, force[i].norm());
      torque_scale = std::max(torque_scale, torque[i].norm());
    }
  };
  compare();  // the forces of the constructor
  for (int step = 0; step < 3000; ++step) {
    sim.step();
    ASSERT_TRUE(sim.ok()) << sim.failure();
    for (std::size_t i = 0; i < p.size(); ++i) p.position_m[i] += setup.time_step_s * p.velocity_m_s[i];
    compare();
  }
  ASSERT_GT(made, 0);
  ASSERT_GT(broken, 0);  // contacts were made and broken, not only held
  ASSERT_GT(torque_scale, 0.0);
  RecordProperty("contacts_made", made);
  RecordProperty("contacts_broken", broken);
  char relative[64];
  std::snprintf(relative, sizeof relative, "force %.3g, torque %.3g", worst_force / force_scale, worst_torque / torque_scale);
  RecordProperty("worst_relative_difference", relative);
  // Both sides compute the same kinematics with differently fused arithmetic: round-off (6e-16
  // and 2e-15 measured; carrying the springs after the loads instead of before gives 4e-8).
  EXPECT_LT(worst_force, 1e-12 * force_scale);
  EXPECT_LT(worst_torque, 1e-12 * torque_scale);
}

TEST(Engine, FloorLoopOverSpheresNearTheFloorGivesEverySpheresFloorLoad) {
  // The floor loop visits only the spheres that were bonded to the floor or within a skin of it
  // when the list was built. Driven spheres (x advances by Δt v each step), far apart from each
  // other: half start in contact and pull away, half start 0.4 to 1.4 skins above the floor and
  // fall at 2.5 to 5 m/s, so most reach it only after a later build of the list; a reference
  // evaluates every sphere's floor contact each step with its own record.
  DrivenPair pair(contact::ModelFlags{});
  scene::SimulationSetup setup;
  setup.model = pair.model;
  setup.time_step_s = 1e-10;
  const double r = DrivenPair::kRadius, delta_c = pair.model.floor.jkr.s.critical_overlap_m;
  const int steps = 3000;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles p;
  for (int i = 0; i < 40; ++i) {
    const bool rising = i % 2 == 1;
    const double speed = 2.5 + 2.5 * u(rng), travel = speed * steps * setup.time_step_s;  // up to 1.5 skins
    // A falling sphere ends at most 0.6 of its travel deep (0.18 r, below the overlap bound).
    const double gap = rising ? -0.5 * delta_c : travel * (0.4 + 0.55 * u(rng));
    p.add(Vec3(3.0 * r * i, 0, r + gap), Vec3(0, 0, rising ? speed : -speed), r, 2500);
    p.spin_rad_s.back() = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 4e3;
    p.driven.back() = 1;
  }
  scene::Simulation sim(setup, p);
  using Eval = contact::ContactEvaluator<contact::roles::Jkr, contact::roles::Damping, contact::roles::Sliding,
                                        contact::roles::Twisting, contact::roles::Rolling>;
  std::vector<contact::ContactRecord> floor(p.size());
  int made = 0, broken = 0;
  double worst = 0, scale = 0;
  auto compare = [&] {
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double overlap = r - p.position_m[i].z(), lever = r - overlap;
      const bool was_bonded = floor[i].bonded;
      const contact::PairKinematics kin{Vec3(0, 0, 1), overlap, p.velocity_m_s[i], lever * p.spin_rad_s[i],
                                        p.spin_rad_s[i], lever, 0.0};
      contact::PairLoad load;
      const bool touching = Eval::evaluate(pair.model.floor, floor[i], kin, setup.time_step_s, load);
      made += touching && !was_bonded;
      broken += was_bonded && !touching;
      const Vec3 expected = touching ? load.force_i : Vec3::Zero();
      worst = std::max(worst, (sim.particles().force_N[i] - expected).norm());
      scale = std::max(scale, expected.norm());
    }
  };
  compare();
  for (int step = 0; step < steps; ++step) {
    sim.step();
    ASSERT_TRUE(sim.ok()) << sim.failure();
    for (std::size_t i = 0; i < p.size(); ++i) p.position_m[i] += setup.time_step_s * p.velocity_m_s[i];
    compare();
  }
  EXPECT_EQ(made, 40) << "every sphere touched the floor: the rising ones at the start, the falling ones later";
  ASSERT_GT(broken, 0);
  ASSERT_GT(sim.neighbor_builds(), 2u) << "the spheres crossed the skin between builds";
  ASSERT_GT(scale, 0.0);
  // The same arithmetic on both sides: equal to round-off.
  EXPECT_LT(worst, 1e-12 * scale);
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

// A sphere resting in floor contact (the "bed") and free spheres above it, with gravity, a lid
// and a periodic box: the setting of Simulation::coast.
struct CoastScene {
  static constexpr double kR = 5e-6;
  scene::SimulationSetup setup;
  Particles p;
  CoastScene() {
    setup.model = contact::compose(contact::Material{}, contact::ModelFlags{}, kR);
    setup.time_step_s = 2e-9;
    setup.gravity_m_s2 = Vec3(0, 0, -9.81);
    setup.box = Box{10 * kR};
    setup.lid_m = 12 * kR;
    p.add(Vec3(2 * kR, 2 * kR, kR - 0.5 * setup.model.floor.jkr.s.critical_overlap_m), Vec3::Zero(), kR, 2500);
  }
  std::uint32_t add_flyer(const Vec3& x, const Vec3& v) {
    p.add(x, v, kR, 2500);
    p.spin_rad_s.back() = Vec3(3e3, -1e3, 2e3);
    return static_cast<std::uint32_t>(p.size() - 1);
  }
};

TEST(Engine, CoastingAFreeSphereIsBitIdenticalToSteppingItAndHoldsTheRest) {
  CoastScene scene;
  const double r = CoastScene::kR;
  const std::uint32_t flyer = scene.add_flyer(Vec3(7 * r, 6 * r, 10 * r), Vec3(0.02, -0.01, 0.1));
  scene::Simulation stepped(scene.setup, scene.p), coasted(scene.setup, scene.p);
  const auto bed_before = coasted.particles().position_m[0];
  const auto bed_velocity_before = coasted.particles().velocity_m_s[0];
  constexpr std::uint64_t kSteps = 100'000;  // 0.2 ms: up to the lid, reflected, and back down
  stepped.run(kSteps);
  ASSERT_EQ(coasted.coast({flyer}, kSteps, 4 * r, 2.5 * r), kSteps);
  ASSERT_TRUE(stepped.ok() && coasted.ok());
  EXPECT_EQ(stepped.lid_reflections(), 1u);
  EXPECT_EQ(coasted.lid_reflections(), 1u);
  EXPECT_EQ(coasted.steps(), kSteps);
  EXPECT_EQ(coasted.coasted_steps(), kSteps);
  EXPECT_EQ(coasted.time_s(), stepped.time_s());
  // The flyer's trajectory is step()'s arithmetic: equal to the last bit.
  EXPECT_EQ(coasted.particles().position_m[flyer], stepped.particles().position_m[flyer]);
  EXPECT_EQ(coasted.particles().velocity_m_s[flyer], stepped.particles().velocity_m_s[flyer]);
  EXPECT_EQ(coasted.particles().spin_rad_s[flyer], stepped.particles().spin_rad_s[flyer]);
  // The rest is held, not stepped.
  EXPECT_EQ(coasted.particles().position_m[0], bed_before);
  EXPECT_EQ(coasted.particles().velocity_m_s[0], bed_velocity_before);
  // Stepping resumes from a consistent state: the next step is a normal one.
  coasted.step();
  EXPECT_TRUE(coasted.ok());
  EXPECT_EQ(coasted.coasted_steps(), kSteps);
}

TEST(Engine, CoastingStopsBeforeContactAndRefusesASphereThatTouches) {
  const double r = CoastScene::kR;
  {  // Falling at 1 m/s: stops in the step that crosses the clear height, still clear of the bed.
    CoastScene scene;
    const std::uint32_t flyer = scene.add_flyer(Vec3(2 * r, 2 * r, 10 * r), Vec3(0, 0, -1.0));
    scene::Simulation sim(scene.setup, scene.p);
    const std::uint64_t taken = sim.coast({flyer}, 1'000'000, 4 * r, 2.5 * r);
    EXPECT_LT(taken, 1'000'000u);
    const double z = sim.particles().position_m[flyer].z();
    EXPECT_LT(z, 4 * r);
    EXPECT_GT(z, 4 * r - 1.01 * scene.setup.time_step_s);  // one step of 1 m/s below it at most
    EXPECT_EQ(sim.bonded_pairs().size(), 0u);
  }
  {  // Two flyers closing at 2 m/s stop within a step's closing of the clear distance.
    CoastScene scene;
    const std::uint32_t a = scene.add_flyer(Vec3(3 * r, 5 * r, 10 * r), Vec3(1.0, 0, 0));
    const std::uint32_t b = scene.add_flyer(Vec3(6 * r, 5 * r, 10 * r), Vec3(-1.0, 0, 0));
    scene::Simulation sim(scene.setup, scene.p);
    sim.coast({a, b}, 1'000'000, 4 * r, 2.5 * r);
    const double d = scene.setup.box.separation(sim.particles().position_m[a], sim.particles().position_m[b]).norm();
    EXPECT_LT(d, 2.5 * r);
    EXPECT_GT(d, 2.5 * r - 2.01 * scene.setup.time_step_s);
  }
  {  // The sphere in floor contact is not in free flight.
    CoastScene scene;
    scene::Simulation sim(scene.setup, scene.p);
    ASSERT_EQ(sim.bonded_floor_contacts(), 1u);
    EXPECT_THROW(sim.coast({0}, 10, 4 * r, 2.5 * r), std::logic_error);
  }
}

TEST(Engine, CoastingABondedPairInFlightMatchesSteppingItAndStopsWhenItsBondBreaks) {
  // Two spheres stuck together on the way up off the bed, spinning about their common centre:
  // coasted with their mutual contact, they follow stepping to round-off while the bed is held.
  const double r = CoastScene::kR;
  CoastScene scene;
  const double neck = 2 * r - 2.0 / 3.0 * kCbrt6 * scene.setup.model.sphere.jkr.s.critical_overlap_m;
  const std::uint32_t a = scene.add_flyer(Vec3(5 * r, 5 * r, 6 * r), Vec3(0.01, 0.0, 0.1));
  const std::uint32_t b = scene.add_flyer(Vec3(5 * r + neck, 5 * r, 6 * r), Vec3(0.01, 0.0, 0.1));
  scene.p.velocity_m_s[a].y() = 0.004;  // a slow tumble of the pair
  scene.p.velocity_m_s[b].y() = -0.004;
  scene.p.spin_rad_s[a] = scene.p.spin_rad_s[b] = Vec3(0, 0, -0.008 / neck);
  scene::Simulation stepped(scene.setup, scene.p), coasted(scene.setup, scene.p);
  ASSERT_EQ(coasted.bonded_pairs().size(), 1u);
  const Vec3 bed_before = coasted.particles().position_m[0];
  constexpr std::uint64_t kSteps = 20'000;
  stepped.run(kSteps);
  ASSERT_EQ(coasted.coast({a, b}, kSteps, 4 * r, 2.5 * r), kSteps);
  ASSERT_TRUE(stepped.ok() && coasted.ok());
  EXPECT_EQ(coasted.coasted_steps(), kSteps);
  EXPECT_EQ(coasted.bonded_pairs().size(), 1u);
  for (std::uint32_t i : {a, b}) {
    EXPECT_LT((coasted.particles().position_m[i] - stepped.particles().position_m[i]).norm(), 1e-12 * r) << i;
    EXPECT_LT((coasted.particles().velocity_m_s[i] - stepped.particles().velocity_m_s[i]).norm(), 1e-9 * 0.1) << i;
  }
  EXPECT_GT(coasted.particles().position_m[a].z(), 6 * r);  // it did fly
  EXPECT_EQ(coasted.particles().position_m[0], bed_before);
  coasted.step();
  EXPECT_TRUE(coasted.ok());

  // Pulled apart at 1 m/s, the bond breaks within a few steps, and the coast stops there.
  CoastScene apart;
  const std::uint32_t c = apart.add_flyer(Vec3(5 * r, 5 * r, 6 * r), Vec3(-0.5, 0, 0));
  const std::uint32_t d = apart.add_flyer(Vec3(5 * r + neck, 5 * r, 6 * r), Vec3(0.5, 0, 0));
  scene::Simulation breaking(apart.setup, apart.p);
  ASSERT_EQ(breaking.bonded_pairs().size(), 1u);
  const std::uint64_t taken = breaking.coast({c, d}, 1'000'000, 4 * r, 2.5 * r);
  EXPECT_LT(taken, 1'000'000u);
  EXPECT_EQ(breaking.bonded_pairs().size(), 0u);
  EXPECT_TRUE(breaking.ok());
}

TEST(Engine, CoastingRefusesAFlyerBondedToASphereThatIsHeld) {
  const double r = CoastScene::kR;
  CoastScene scene;
  const double neck = 2 * r - 2.0 / 3.0 * kCbrt6 * scene.setup.model.sphere.jkr.s.critical_overlap_m;
  const std::uint32_t a = scene.add_flyer(Vec3(5 * r, 5 * r, 6 * r), Vec3::Zero());
  scene.add_flyer(Vec3(5 * r + neck, 5 * r, 6 * r), Vec3::Zero());
  scene::Simulation sim(scene.setup, scene.p);
  ASSERT_EQ(sim.bonded_pairs().size(), 1u);
  EXPECT_THROW(sim.coast({a}, 10, 4 * r, 2.5 * r), std::logic_error);
  EXPECT_EQ(sim.steps(), 0u);
}

}  // namespace
}  // namespace adh::test
