// Full docs/physics.md (5) analysis on lattices with closed-form answers: simple cubic (Voronoi cells
// are cubes, c(s) = 1/max|s_k|) and FCC (rhombic dodecahedra), with the lattice shifted so that
// centres sit on or across the periodic faces x, y = 0 and L.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "analysis/packing.hpp"
#include "tests/unit/analysis/beds.hpp"

namespace adh::analysis {
namespace {

constexpr double kR = 1e-5;
constexpr double kPi = std::numbers::pi;

// Fraction of the sampled directions with 1/max(|sx|,|sy|,|sz|) > c: the SC answer computed
// without Voronoi cells (spacing 2 r_p puts the faces at distance 1 r_p).
double sc_fraction_above(const std::vector<Eigen::Vector3d>& dirs, double c) {
  const auto n = std::count_if(dirs.begin(), dirs.end(), [c](const Eigen::Vector3d& s) {
    return 1.0 / s.cwiseAbs().maxCoeff() > c;
  });
  return static_cast<double>(n) / static_cast<double>(dirs.size());
}

struct Shift {
  double x_radii, y_radii;
};

class AnalysisSimpleCubic : public ::testing::TestWithParam<Shift> {};

TEST_P(AnalysisSimpleCubic, MatchesClosedForms) {
  const auto bed = testing::simple_cubic(6, 24, kR, GetParam().x_radii * kR, GetParam().y_radii * kR);
  const auto r = analyse_packing(bed.view());
  ASSERT_TRUE(r.valid) << r.reason;
  // 24 layers at (2k+1) r: 95 % of centres at or below layer 22 (z = 45 r), slab [5 r, 40 r].
  EXPECT_DOUBLE_EQ(r.bed_height_m, 45 * kR);
  EXPECT_DOUBLE_EQ(r.slab_z_min_m, 5 * kR);
  EXPECT_NEAR(r.slab_z_max_m, 40 * kR, 1e-12 * kR);
  EXPECT_EQ(r.n_in_slab, 36u * 18u);  // layers z = 5 r .. 39 r
  EXPECT_NEAR(r.phi, kPi / 6.0, 1e-9);
  EXPECT_NEAR(r.phi_voronoi, kPi / 6.0, 1e-6);
  // Every slab sphere has its 6 neighbours, across the periodic faces too.
  EXPECT_DOUBLE_EQ(r.z_mean, 6.0);
  EXPECT_DOUBLE_EQ(r.z_mean_no_rattlers, 6.0);
  EXPECT_EQ(r.n_rattlers, 0u);
  ASSERT_EQ(r.z_distribution.size(), 7u);
  EXPECT_EQ(r.z_distribution[6], r.n_in_slab);
  EXPECT_DOUBLE_EQ(r.z_fraction[6], 1.0);

  const auto& cdf = r.voronoi_cdf;
  const auto dirs = fibonacci_directions(AnalysisOptions{}.directions_per_sphere);
  ASSERT_EQ(cdf.c.size(), 61u);
  ASSERT_EQ(cdf.p.size(), cdf.c.size());
  EXPECT_DOUBLE_EQ(cdf.c.front(), 1.0);
  EXPECT_DOUBLE_EQ(cdf.p.front(), 1.0);  // P(1) = 1: no boundary is nearer than a contact
  for (std::size_t k = 1; k < cdf.p.size(); ++k) EXPECT_LE(cdf.p[k], cdf.p[k - 1]) << "P(c) must not increase";
  // Every sphere sees the same cube, so P(c) is exactly the direction fraction, at every grid point.
  for (std::size_t k = 0; k < cdf.c.size(); ++k)
    EXPECT_NEAR(cdf.p[k], sc_fraction_above(dirs, cdf.c[k]), 1e-12) << "c = " << cdf.c[k];
  // The cube's farthest boundary is its corner at sqrt(3): nothing beyond it, and something near it.
  EXPECT_GT(cdf.p[14], 0.0);                          // c = 1.70
  EXPECT_DOUBLE_EQ(cdf.p[15], 0.0);                   // c = 1.75
  EXPECT_NEAR(cdf.p[4], sc_fraction_above(dirs, 1.2), 1e-12);
}

// x = 0.4 r and x = L - 1.6 r touch across the face; 1e-9 r on either side of x = 0 puts a
// column at x ~ 0 or x ~ L; 0.37 r is a generic offset.
INSTANTIATE_TEST_SUITE_P(Shifts, AnalysisSimpleCubic,
                         ::testing::Values(Shift{0.0, 0.0}, Shift{-0.6, 0.0}, Shift{-1.0 + 1e-9, -1.0 + 1e-9},
                                           Shift{-1.0 - 1e-9, -1.0 - 1e-9}, Shift{0.37, -0.81}));

TEST(AnalysisSimpleCubicWrap, CrossFacePairIsAContactAndANeighbour) {
  const auto bed = testing::simple_cubic(6, 24, kR, -0.6 * kR, 0.0);
  // A centre at x = 0.4 r and its partner at x = L - 1.6 r: 2 r apart through the periodic face.
  const auto it = std::find_if(bed.contacts.begin(), bed.contacts.end(), [&](const auto& c) {
    const double xa = bed.position_m[c[0]].x(), xb = bed.position_m[c[1]].x();
    return std::abs(std::abs(xa - xb) - (bed.box_side_m - 2.0 * kR)) < 1e-6 * kR;
  });
  ASSERT_NE(it, bed.contacts.end()) << "the test bed should hold a cross-face contact";
  const auto r = analyse_packing(bed.view());
  ASSERT_TRUE(r.valid) << r.reason;
  EXPECT_NEAR(r.phi_voronoi, kPi / 6.0, 1e-6);  // a missed image would open the cell
  EXPECT_DOUBLE_EQ(r.voronoi_cdf.p[15], 0.0);    // ... and push c(s) past sqrt(3)
}

TEST(AnalysisFcc, VoronoiCellsAreRhombicDodecahedraAndZIs12) {
  const auto bed = testing::fcc(4, 30, kR);
  const auto r = analyse_packing(bed.view());
  ASSERT_TRUE(r.valid) << r.reason;
  EXPECT_NEAR(r.phi_voronoi, kPi / (3.0 * std::sqrt(2.0)), 1e-6);
  EXPECT_DOUBLE_EQ(r.z_mean, 12.0);
  EXPECT_EQ(r.z_distribution.size(), 13u);
  EXPECT_DOUBLE_EQ(r.voronoi_cdf.p.front(), 1.0);
  // Rhombic dodecahedron of a touching FCC: faces at 1 r_p normal to the 12 directions
  // (+-1, +-1, 0)/sqrt 2 and permutations, so c(s) = 1/max_k n_k.s; its farthest vertex is at sqrt 2.
  const auto dirs = fibonacci_directions(AnalysisOptions{}.directions_per_sphere);
  auto fcc_fraction_above = [&](double c) {
    const auto n = std::count_if(dirs.begin(), dirs.end(), [c](const Eigen::Vector3d& s) {
      const Eigen::Vector3d a = s.cwiseAbs();
      const double best = std::max({a.x() + a.y(), a.y() + a.z(), a.x() + a.z()}) / std::sqrt(2.0);
      return 1.0 / best > c;
    });
    return static_cast<double>(n) / static_cast<double>(dirs.size());
  };
  const auto& cdf = r.voronoi_cdf;
  for (std::size_t k = 0; k < cdf.c.size(); ++k) {
    EXPECT_NEAR(cdf.p[k], fcc_fraction_above(cdf.c[k]), 1e-12) << "c = " << cdf.c[k];
    if (cdf.c[k] > std::sqrt(2.0)) {
      EXPECT_DOUBLE_EQ(cdf.p[k], 0.0) << cdf.c[k];
    }
    if (k > 0) {
      EXPECT_LE(cdf.p[k], cdf.p[k - 1]);
    }
  }
  EXPECT_GT(cdf.p[4], 0.0);  // c = 1.20: directions towards the 3-fold vertices (sqrt 6 / 2)
  // The slab planes of this bed are not a whole number of layers apart, so phi carries a
  // finite-slab error; bounded by one layer's deviation over the slab height.
  EXPECT_NEAR(r.phi, kPi / (3.0 * std::sqrt(2.0)), 0.01);
}

}  // namespace
}  // namespace adh::analysis
