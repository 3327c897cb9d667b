// Exact slab estimator of docs/physics.md (5): cap volumes, lattice fractions wherever the planes cut,
// the 95 % bed top, and the refusal of an empty or inverted slab.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <numbers>

#include "analysis/slab.hpp"
#include "tests/unit/analysis/beds.hpp"

namespace adh::analysis {
namespace {

constexpr double kR = 1e-5;  // 10 um spheres: metres exercise the unit scaling
constexpr double kPi = std::numbers::pi;

double cap_m3(double h, double r) { return kPi * h * h * (3.0 * r - h) / 3.0; }  // textbook cap of height h

TEST(AnalysisSlab, SphereVolumeBetweenPlanesMatchesCapFormulae) {
  const double z = 3.0 * kR;
  const double v0 = 4.0 / 3.0 * kPi * kR * kR * kR;
  EXPECT_NEAR(sphere_volume_between_m3(z, kR, 0.0, 10 * kR), v0, 1e-12 * v0);          // whole sphere
  EXPECT_EQ(sphere_volume_between_m3(z, kR, 5 * kR, 6 * kR), 0.0);                      // disjoint
  EXPECT_NEAR(sphere_volume_between_m3(z, kR, z, 10 * kR), v0 / 2.0, 1e-12 * v0);       // hemisphere
  for (const double h : {0.01, 0.3, 0.77, 1.5, 1.99}) {                                 // caps from below/above
    EXPECT_NEAR(sphere_volume_between_m3(z, kR, z + kR - h * kR, 10 * kR), cap_m3(h * kR, kR), 1e-12 * v0);
    EXPECT_NEAR(sphere_volume_between_m3(z, kR, 0.0, z - kR + h * kR), cap_m3(h * kR, kR), 1e-12 * v0);
  }
  // A band is the sphere minus two caps.
  EXPECT_NEAR(sphere_volume_between_m3(z, kR, z - 0.4 * kR, z + 0.7 * kR),
              v0 - cap_m3(0.6 * kR, kR) - cap_m3(0.3 * kR, kR), 1e-12 * v0);
}

// Simple cubic of touching spheres: phi = pi/6 for any slab a whole number of periods (2r) tall,
// wherever its planes cut the spheres; only exact caps make that hold to 1e-9.
TEST(AnalysisSlab, SimpleCubicFractionIsExactWhereverThePlanesCut) {
  const auto bed = testing::simple_cubic(6, 24, kR);
  for (const double offset : {5.0, 5.123, 5.5, 6.0, 6.77, 7.999}) {
    const Slab slab{offset * kR, (offset + 2.0 * 15) * kR};
    EXPECT_NEAR(slab_volume_fraction(bed.position_m, kR, bed.box_side_m, slab), kPi / 6.0, 1e-9) << offset;
  }
}

// A period-multiple slab would forgive wrong caps (any profile with the right volume per sphere
// averages out), so also cut at arbitrary heights and compare with Simpson's rule on the layer
// disc areas, exact for these piecewise quadratics once every sphere edge is a breakpoint.
TEST(AnalysisSlab, SimpleCubicFractionMatchesQuadratureAtArbitraryPlanes) {
  const int n_xy = 6, n_z = 24;
  const auto bed = testing::simple_cubic(n_xy, n_z, kR);
  auto solid_area_fraction = [&](double t) {  // layer k spans [2k r, (2k + 2) r]
    const int k = std::clamp(static_cast<int>(std::floor(t / (2.0 * kR))), 0, n_z - 1);
    const double dz = t - (2 * k + 1) * kR;
    return n_xy * n_xy * kPi * std::max(0.0, kR * kR - dz * dz) / (bed.box_side_m * bed.box_side_m);
  };
  auto simpson = [&](double a, double b) {
    return (b - a) / 6.0 * (solid_area_fraction(a) + 4.0 * solid_area_fraction(0.5 * (a + b)) + solid_area_fraction(b));
  };
  for (const auto& [lo, hi] : {std::pair{5.3, 40.9}, std::pair{6.0, 6.5}, std::pair{7.1, 30.0}, std::pair{5.0, 40.0}}) {
    double integral = 0.0;
    double a = lo * kR;
    for (int m = static_cast<int>(std::floor(lo)) + 1; m <= static_cast<int>(std::ceil(hi)); ++m) {
      const double b = std::min(m * kR, hi * kR);
      if (b > a) integral += simpson(a, b);
      a = b;
    }
    const double expected = integral / ((hi - lo) * kR);
    EXPECT_NEAR(slab_volume_fraction(bed.position_m, kR, bed.box_side_m, {lo * kR, hi * kR}), expected, 1e-9)
        << lo << " .. " << hi;
  }
}

// FCC (001) layers repeat every a/2 = sqrt(2) r: phi = pi/(3 sqrt 2) for any whole number of them.
TEST(AnalysisSlab, FccFractionIsExactWhereverThePlanesCut) {
  const auto bed = testing::fcc(4, 30, kR);
  const double period = std::sqrt(2.0) * kR;
  for (const double offset : {5.0, 5.31, 6.02, 7.7}) {
    const Slab slab{offset * kR, offset * kR + 20 * period};
    EXPECT_NEAR(slab_volume_fraction(bed.position_m, kR, bed.box_side_m, slab), kPi / (3.0 * std::sqrt(2.0)), 1e-9)
        << offset;
  }
}

TEST(AnalysisSlab, BedTopIsTheHeightBelowWhich95PercentOfCentresLie) {
  std::vector<Eigen::Vector3d> p;
  for (int i = 1; i <= 100; ++i) p.emplace_back(0.0, 0.0, i * kR);  // heights r, 2r, ..., 100 r, shuffled order
  std::swap(p[3], p[97]);
  std::swap(p[10], p[60]);
  EXPECT_DOUBLE_EQ(bed_top_m(p, 0.95), 95 * kR);  // 95 of 100 centres lie at or below 95 r
  EXPECT_DOUBLE_EQ(bed_top_m(p, 1.0), 100 * kR);
  p.resize(99);  // drops the 100 r centre; ceil(0.95 * 99) = 95: the 95th smallest height
  EXPECT_DOUBLE_EQ(bed_top_m(p, 0.95), 95 * kR);
}

TEST(AnalysisSlab, EmptyOrInvertedSlabIsAProblemNotANumber) {
  EXPECT_TRUE(slab_problem({5 * kR, 4 * kR}, 10).has_value());
  EXPECT_TRUE(slab_problem({5 * kR, 5 * kR}, 10).has_value());
  EXPECT_TRUE(slab_problem({5 * kR, 9 * kR}, 0).has_value());
  EXPECT_FALSE(slab_problem({5 * kR, 9 * kR}, 1).has_value());

  // A bed three layers deep has top 5 r, so the slab would be [5 r, 0]: analyse_packing refuses it.
  const auto thin = testing::simple_cubic(6, 3, kR);
  const auto r = analyse_packing(thin.view());
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.reason.find("slab"), std::string::npos) << r.reason;
  EXPECT_TRUE(std::isnan(r.phi));
  EXPECT_TRUE(std::isnan(r.phi_voronoi));
  EXPECT_TRUE(std::isnan(r.z_mean));
  EXPECT_DOUBLE_EQ(r.bed_height_m, 5 * kR);  // still reported: it says why the slab is empty
  EXPECT_GT(r.slab_z_min_m, r.slab_z_max_m);
}

}  // namespace
}  // namespace adh::analysis
