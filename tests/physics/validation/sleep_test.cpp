// Sleeping islands (docs/physics.md (3.5)): a bed at rest is put to sleep and not stepped; a
// sleeper never moves; a sphere landing on an island is met by its contact at its first overlap
// and wakes the island; a bed put to sleep and woken by that impact ends as the bed stepped
// throughout does. The bed: four 5 µm spheres on the floor in a square, each touching two, and a
// fifth in the hollow on top (w 15 mJ/m², Ad 10, gravity on), which rings down in a few
// microseconds of simulated time; the engine set up as the deposition sets it, at b = 0.01.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "physics_helpers.hpp"
#include "scene/scenes.hpp"
#include "scene/simulation.hpp"

namespace adh::test {
namespace {

using nlohmann::json;

constexpr double kBound = 0.01;  // sleep_bound b

json bed_spec() {
  return {{"scene", "deposition"},
          {"particles", {{"count", 6}, {"radius_um", 5}}},
          {"material", {{"work_of_adhesion_mJ_m2", 15}}},
          {"deposition", {{"adhesion_number", 10}, {"box_side_radii", 8}}},
          {"fidelity", {{"preset", "standard"}}}};
}

struct Bed {
  scene::Preflight pre;
  double r = 0, rho = 0, u0 = 0;
  scene::SimulationSetup setup;
  Particles particles;
};

// The bed's engine set-up as the deposition makes it (deposition.cpp, sleep_setup), sleeping at
// kBound or off.
Bed make_bed(bool sleeping) {
  Bed b;
  b.pre = scene::preflight(api::normalize_job_spec(bed_spec()));
  b.r = b.pre.params.radius_m;
  b.rho = b.pre.params.material.density_kg_m3;
  b.u0 = b.pre.impact_speed_m_s;
  scene::SimulationSetup& s = b.setup;
  s.model = b.pre.model;
  s.time_step_s = b.pre.time_step.dt_s;
  s.max_time_step_s = b.pre.time_step.adaptive_max_s;
  s.resolution_fraction = b.pre.time_step.resolution_fraction;
  s.gravity_m_s2 = Vec3(0, 0, -9.81);
  s.box = Box{8.0 * b.r};
  if (sleeping) {
    s.sleep.rest_speed_m_s = kBound * b.u0;
    s.sleep.hold_s = 2.0 * b.r / b.u0;
    s.sleep.rest_force_N = kBound * b.pre.model.sphere.jkr.s.pull_off_force_N;
    s.sleep.wake_force_N = s.sleep.rest_force_N;
    s.sleep.island_cell_m = 4.0 * b.r;
  }
  // Touching by 1e-4 of a diameter: each contact forms at the first step and pulls to its neck.
  const double r = b.r, gap = 2.0 * r * (1.0 - 1e-4), c = 3.0 * r;
  for (int k = 0; k < 4; ++k) {
    b.particles.add(Vec3(c + (k % 2 ? 0.5 : -0.5) * gap, c + (k / 2 ? 0.5 : -0.5) * gap, r * (1.0 - 1e-4)), Vec3::Zero(), r, b.rho);
  }
  b.particles.add(Vec3(c, c, r + std::sqrt(gap * gap - 0.5 * gap * gap) * (1.0 - 1e-4)), Vec3::Zero(), r, b.rho);
  return b;
}

constexpr std::size_t kBedSpheres = 5;
constexpr std::size_t kLander = 5;

// Steps until every bed sphere sleeps (at most max_steps); returns whether they all do.
bool step_until_asleep(scene::Simulation& sim, std::uint64_t max_steps) {
  for (std::uint64_t s = 0; s < max_steps && sim.ok(); ++s) {
    sim.step();
    if (sim.sleeper_count() == kBedSpheres) return true;
  }
  return false;
}

// The lander: straight down at U0 / 3 onto the top sphere, a twentieth of a radius above contact
// (at U0 itself the five-sphere pile rebounds off the floor whole, stepped or not).
void add_lander(scene::Simulation& sim, const Bed& b) {
  const Vec3 top = sim.particles().position_m[4];
  sim.add_spheres({top + Vec3(0, 0, 2.05 * b.r)}, Vec3(0, 0, -b.u0 / 3.0), b.r, b.rho);
}

// Contacts as a set of pairs (the floor as -1): Z counts these.
std::set<std::pair<long, long>> contact_set(const scene::Simulation& sim) {
  std::set<std::pair<long, long>> out;
  for (const auto& p : sim.bonded_pairs()) out.insert({p.i, p.j});
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    if (sim.floor_history()[i].bonded) out.insert({-1, static_cast<long>(i)});
  }
  return out;
}

// The volume fraction of the bed's spheres in the box below the top of the highest one.
double bed_volume_fraction(const scene::Simulation& sim, double r, double side) {
  double top = 0.0;
  for (std::size_t i = 0; i < kBedSpheres; ++i) top = std::max(top, sim.particles().position_m[i].z() + r);
  const double volume = static_cast<double>(kBedSpheres) * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  return volume / (side * side * top);
}

TEST(SleepingIslands, ASleepingIslandNeverMoves) {
  Bed b = make_bed(true);
  scene::Simulation sim(b.setup, b.particles);
  ASSERT_TRUE(step_until_asleep(sim, 400'000)) << sim.failure() << " asleep " << sim.sleeper_count();
  const std::vector<Vec3> held = sim.particles().position_m;
  const std::uint64_t skipped_before = sim.sleep_tally().sphere_steps_skipped;
  sim.run(5000);
  ASSERT_TRUE(sim.ok()) << sim.failure();
  ASSERT_EQ(sim.sleeper_count(), kBedSpheres) << "nothing touches the bed: it must stay asleep";
  for (std::size_t i = 0; i < kBedSpheres; ++i) {
    // Bit for bit: a sleeper is not integrated at all.
    EXPECT_EQ(sim.particles().position_m[i], held[i]) << "sphere " << i;
    EXPECT_EQ(sim.particles().velocity_m_s[i], Vec3::Zero()) << "sphere " << i;
  }
  EXPECT_EQ(sim.sleep_tally().sphere_steps_skipped - skipped_before, 5000u * kBedSpheres);
  EXPECT_GE(sim.sleep_tally().islands_slept, 1u);
  EXPECT_EQ(sim.kinetic_energy_J(), 0.0);
}

TEST(SleepingIslands, ALanderIsMetByItsContactAtItsFirstOverlapAndWakesTheIsland) {
  Bed b = make_bed(true);
  scene::Simulation sim(b.setup, b.particles);
  ASSERT_TRUE(step_until_asleep(sim, 400'000)) << sim.failure();
  const std::vector<Vec3> held = sim.particles().position_m;
  add_lander(sim, b);
  const double weight = sim.particles().mass_kg[kLander] * 9.81;
  bool landed = false;
  for (int s = 0; s < 200'000 && sim.ok() && !landed; ++s) {
    sim.step();
    const auto& x = sim.particles().position_m;
    landed = (x[kLander] - x[4]).norm() < 2.0 * b.r;
    if (!landed) {
      // Until the lander overlaps it, the island sleeps where it fell asleep.
      ASSERT_EQ(sim.sleeper_count(), kBedSpheres) << "step " << s;
      for (std::size_t i = 0; i < kBedSpheres; ++i) ASSERT_EQ(x[i], held[i]);
      continue;
    }
    // The step of the first overlap: the contact is made and its load is on the lander, and the
    // island is awake for the next step.
    EXPECT_EQ(contact_set(sim).count({4, static_cast<long>(kLander)}), 1u);
    const Vec3 contact_load = sim.particles().force_N[kLander] - Vec3(0, 0, -weight);
    EXPECT_GT(contact_load.norm(), 10.0 * weight) << "the lander's contact force at its first overlap";
    for (std::size_t i = 0; i < kBedSpheres; ++i) EXPECT_FALSE(sim.asleep(i)) << "sphere " << i;
    EXPECT_GE(sim.sleep_tally().woken_by_contact, 1u);
  }
  ASSERT_TRUE(sim.ok()) << sim.failure();
  EXPECT_TRUE(landed);
}

// The same bed stepped throughout and put to sleep, the same lander at the same moment (it
// rebounds off the five-sphere pile at about a tenth of its speed): after the landing both hold the
// same contacts (so the same Z), every bed sphere is within 1e-3 r_p of the other's place, the
// bed's φ within 1e-4, and the lander leaves at the same speed to within b U0, the speed below
// which the bound b = 0.01 lets a sphere sleep (docs/fidelity.md).
TEST(SleepingIslands, ABedPutToSleepAndWokenByAnImpactEndsAsTheSteppedBed) {
  Bed asleep = make_bed(true), stepped = make_bed(false);
  scene::Simulation a(asleep.setup, asleep.particles), s(stepped.setup, stepped.particles);
  ASSERT_TRUE(step_until_asleep(a, 400'000)) << a.failure();
  while (s.time_s() < a.time_s() && s.ok()) s.step();
  add_lander(a, asleep);
  add_lander(s, stepped);
  const double end_s = a.time_s() + 40.0 * asleep.r / asleep.u0;  // the landing, the rebound, the ring-down
  while (a.time_s() < end_s && a.ok()) a.step();
  while (s.time_s() < a.time_s() && s.ok()) s.step();
  ASSERT_TRUE(a.ok() && s.ok()) << a.failure() << s.failure();
  EXPECT_GE(a.sleep_tally().wake_ups, 1u);
  EXPECT_GE(a.sleep_tally().woken_by_contact, 1u);
  EXPECT_EQ(contact_set(a), contact_set(s));
  double largest_move = 0.0;
  for (std::size_t i = 0; i < kBedSpheres; ++i) {
    largest_move = std::max(largest_move, (a.particles().position_m[i] - s.particles().position_m[i]).norm());
  }
  EXPECT_LT(largest_move, 1e-3 * asleep.r);
  const double side = 8.0 * asleep.r;
  EXPECT_NEAR(bed_volume_fraction(a, asleep.r, side), bed_volume_fraction(s, asleep.r, side), 1e-4);
  EXPECT_NEAR(a.particles().velocity_m_s[kLander].z(), s.particles().velocity_m_s[kLander].z(), kBound * asleep.u0);
}

// The knob at the boundary: its range named, a scene other than a deposition refused, the result's
// record, and sleeping off leaving no trace in it.
TEST(SleepingIslands, TheBoundIsCheckedOnceAndTheResultReportsWhatSleepingSaved) {
  json too_large = bed_spec();
  too_large["fidelity"]["sleep_bound"] = 0.5;
  try {
    api::normalize_job_spec(too_large);
    ADD_FAILURE() << "sleep_bound 0.5 must be refused";
  } catch (const api::SpecError& e) {
    ASSERT_FALSE(e.errors().empty());
    EXPECT_EQ(e.errors().front().pointer, "/fidelity/sleep_bound");
    EXPECT_NE(e.errors().front().message.find("0.1"), std::string::npos) << e.errors().front().message;
  }
  json collision = collision_spec(1.0, kElastic);
  collision["fidelity"] = {{"sleep_bound", 0.01}};
  EXPECT_THROW(scene::preflight(api::normalize_job_spec(collision)), api::SpecError);

  json small = bed_spec();
  small["particles"]["count"] = 20;
  small["deposition"]["box_side_radii"] = 5;
  const json off = run_spec(small);
  EXPECT_FALSE(off.contains("sleeping"));
  small["fidelity"]["sleep_bound"] = kBound;
  const json on = run_spec(small);
  ASSERT_TRUE(on.contains("sleeping"));
  EXPECT_EQ(on["sleeping"]["bound"], kBound);
  EXPECT_GT(on["sleeping"]["islands_slept"].get<double>(), 0);
  EXPECT_GT(on["sleeping"]["sphere_steps_skipped"].get<double>(), 0);
  EXPECT_FALSE(on["fidelity_knobs_from_preset"].get<bool>()) << "a knob set by hand voids the preset's bound";
}

}  // namespace
}  // namespace adh::test
