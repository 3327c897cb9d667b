// When the stop rule by structure may watch a bed (docs/physics.md (4.5)): every sphere in the bed,
// or at most a few flyers, all above the bed's top.
#include <gtest/gtest.h>

#include <vector>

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

}  // namespace
}  // namespace adh::scene
