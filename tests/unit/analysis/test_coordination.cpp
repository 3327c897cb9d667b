// Coordination of docs/physics.md (5): Z over slab spheres, rattlers (< 2 contacts) and P(z), and the
// contact-list contract (i < j, in range, each once) enforced rather than miscounted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "analysis/coordination.hpp"
#include "analysis/packing.hpp"
#include "tests/unit/analysis/beds.hpp"

namespace adh::analysis {
namespace {

constexpr double kR = 1e-5;

using Contacts = std::vector<std::array<std::uint32_t, 2>>;

std::uint32_t index_of(const testing::Bed& bed, double x, double y, double z) {
  const auto it = std::find_if(bed.position_m.begin(), bed.position_m.end(), [&](const auto& p) {
    return (p - Eigen::Vector3d(x, y, z)).norm() < 1e-3 * kR;
  });
  return static_cast<std::uint32_t>(it - bed.position_m.begin());
}

TEST(AnalysisCoordination, RattlersAreCountedButLeftOutOfTheirMean) {
  auto bed = testing::simple_cubic(6, 24, kR);
  // Sphere a loses all 6 contacts, sphere b keeps 1 of its 6; both deep in the slab, far apart,
  // so each of their 11 lost partners (all in the slab) drops to 5.
  const auto a = index_of(bed, 5 * kR, 5 * kR, 21 * kR);
  const auto b = index_of(bed, 1 * kR, 9 * kR, 31 * kR);
  bool b_kept_one = false;
  Contacts kept;
  for (const auto& c : bed.contacts) {
    const bool touches_a = c[0] == a || c[1] == a;
    const bool touches_b = c[0] == b || c[1] == b;
    if (touches_a) continue;
    if (touches_b && b_kept_one) continue;
    b_kept_one = b_kept_one || touches_b;
    kept.push_back(c);
  }
  bed.contacts = kept;
  const auto r = analyse_packing(bed.view());
  ASSERT_TRUE(r.valid) << r.reason;
  const double n = static_cast<double>(r.n_in_slab);  // 648
  EXPECT_NEAR(r.z_mean, (6.0 * n - 22.0) / n, 1e-12);
  EXPECT_NEAR(r.z_mean_no_rattlers, (6.0 * n - 23.0) / (n - 2.0), 1e-12);
  EXPECT_EQ(r.n_rattlers, 2u);
  const std::vector<std::uint64_t> expected{1, 1, 0, 0, 0, 11, r.n_in_slab - 13};
  EXPECT_EQ(r.z_distribution, expected);
  double total = 0.0;
  for (const double f : r.z_fraction) total += f;
  EXPECT_NEAR(total, 1.0, 1e-12);
}

TEST(AnalysisCoordination, ContactsWithSpheresOutsideTheSelectionCount) {
  // Three spheres: 0 selected; its partners 1 and 2 are not, yet both contacts count for 0.
  const Contacts contacts{{0, 1}, {0, 2}};
  const auto counts = count_contacts(3, contacts);
  ASSERT_FALSE(counts.problem);
  const std::vector<std::uint8_t> selected{1, 0, 0};
  const auto s = coordination(counts.per_sphere, selected);
  EXPECT_DOUBLE_EQ(s.z_mean, 2.0);
  EXPECT_EQ(s.n_rattlers, 0u);
  EXPECT_EQ(s.n_selected, 1u);
}

TEST(AnalysisCoordination, AllRattlersGiveNaNNotZero) {
  const std::vector<std::uint32_t> per_sphere{1, 0, 1};
  const std::vector<std::uint8_t> selected{1, 1, 1};
  const auto s = coordination(per_sphere, selected);
  EXPECT_NEAR(s.z_mean, 2.0 / 3.0, 1e-15);
  EXPECT_TRUE(std::isnan(s.z_mean_no_rattlers));
  EXPECT_EQ(s.n_rattlers, 3u);
}

TEST(AnalysisCoordination, BrokenContactListsAreRefused) {
  EXPECT_TRUE(count_contacts(3, Contacts{{0, 3}}).problem);   // out of range
  EXPECT_TRUE(count_contacts(3, Contacts{{1, 0}}).problem);   // i > j
  EXPECT_TRUE(count_contacts(3, Contacts{{1, 1}}).problem);   // self contact
  EXPECT_TRUE(count_contacts(3, Contacts{{0, 1}, {1, 2}, {0, 1}}).problem);  // listed twice
  EXPECT_FALSE(count_contacts(3, Contacts{{0, 1}, {1, 2}, {0, 2}}).problem);

  auto bed = testing::simple_cubic(6, 24, kR);
  bed.contacts.push_back(bed.contacts.front());
  const auto r = analyse_packing(bed.view());
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.reason.find("more than once"), std::string::npos) << r.reason;
  EXPECT_TRUE(std::isnan(r.z_mean));
}

TEST(AnalysisView, UnwrappedOrMissingInputIsRefused) {
  auto bed = testing::simple_cubic(6, 24, kR);
  bed.position_m[5].x() = bed.box_side_m;  // x must lie in [0, L)
  EXPECT_FALSE(analyse_packing(bed.view()).valid);
  bed = testing::simple_cubic(6, 24, kR);
  bed.position_m[5].z() = -0.1 * kR;  // below the floor
  EXPECT_FALSE(analyse_packing(bed.view()).valid);
  EXPECT_FALSE(analyse_packing(PackingView{}).valid);
  AnalysisOptions bad_grid;
  bad_grid.c_grid = {1.0, 1.0, 2.0};
  const auto r = analyse_packing(testing::simple_cubic(6, 24, kR).view(), bad_grid);
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.reason.find("c_grid"), std::string::npos);
}

}  // namespace
}  // namespace adh::analysis
