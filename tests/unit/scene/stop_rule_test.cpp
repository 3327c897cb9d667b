// When the stop rule by structure may watch a bed (docs/physics.md (4.5)): every sphere in the bed,
// or at most a few flyers, all above the bed's top; and the simulated-time cap a bed gets.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "api/job_spec.hpp"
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

}  // namespace
}  // namespace adh::scene
