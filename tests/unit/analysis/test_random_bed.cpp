// A 1e5-sphere random (RSA) bed: the analysis finishes and its estimators agree with each other
// and with the generating density. Timing lives in tests/bench/analysis, never here.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "analysis/packing.hpp"
#include "tests/unit/analysis/beds.hpp"

namespace adh::analysis {
namespace {

TEST(AnalysisRandomBed, HundredThousandSpheresGiveConsistentEstimates) {
  constexpr double kR = 5e-6;
  const auto bed = testing::random_bed(100000, 50.0, 0.30, kR, 20150101);
  const auto r = analyse_packing(bed.view());
  ASSERT_TRUE(r.valid) << r.reason;
  EXPECT_GT(r.n_in_slab, 80000u);
  // RSA is homogeneous away from the floor: the slab and Voronoi estimators measure the same
  // density (their difference is a few 1e-3 from fluctuations at this N) and both sit near 0.30.
  EXPECT_NEAR(r.phi, 0.30, 0.01);
  EXPECT_NEAR(r.phi_voronoi, r.phi, 0.005);
  // No overlaps, so no Voronoi face is nearer than 1 r_p: P(1) = 1; and P never increases.
  EXPECT_DOUBLE_EQ(r.voronoi_cdf.p.front(), 1.0);
  for (std::size_t k = 1; k < r.voronoi_cdf.p.size(); ++k) EXPECT_LE(r.voronoi_cdf.p[k], r.voronoi_cdf.p[k - 1]);
  // P(z) accounts for every slab sphere and reproduces Z.
  const auto counted = std::accumulate(r.z_distribution.begin(), r.z_distribution.end(), std::uint64_t{0});
  EXPECT_EQ(counted, r.n_in_slab);
  double z_sum = 0.0;
  for (std::size_t z = 0; z < r.z_distribution.size(); ++z) z_sum += static_cast<double>(z * r.z_distribution[z]);
  EXPECT_NEAR(r.z_mean, z_sum / static_cast<double>(r.n_in_slab), 1e-12);
}

}  // namespace
}  // namespace adh::analysis
