// Unit tests of the c3 fit and the MLP check against synthetic data with known truth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>

#include "eos/eos.hpp"

namespace {

using namespace adh::eos;

// n points on the theory curve for c3, Z evenly in [2.3, 5.7], with Gaussian noise of sigma in φ.
std::vector<DataPoint> synthetic(double c3, int n, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<DataPoint> pts;
  for (int i = 0; i < n; ++i) {
    const double z = 2.3 + 3.4 * i / (n - 1);
    const double phi = adhesive_point(z, {1.47, c3}).phi + (sigma > 0 ? noise(rng) : 0.0);
    pts.push_back({z, phi, 2.0 + i});
  }
  return pts;
}

bool any_contains(const std::vector<std::string>& v, const std::string& s) {
  for (const auto& x : v)
    if (x.find(s) != std::string::npos) return true;
  return false;
}

TEST(eos_fit, RecoversC3FromExactPoints) {
  for (double truth : {0.7, 1.4}) {
    const C3Fit f = fit_c3(synthetic(truth, 12, 0.0, 1));
    std::printf("[eos] noise-free c3=%.1f: fit %.9f, rms %.1e\n", truth, f.c3, f.residual_rms);
    EXPECT_NEAR(f.c3, truth, 1e-6);
    EXPECT_LT(f.residual_rms, 1e-10);
    EXPECT_FALSE(f.at_bound);
    ASSERT_TRUE(f.c3_stderr.has_value());
    EXPECT_LT(*f.c3_stderr, 1e-6);
  }
}

TEST(eos_fit, RecoversC3FromNoisyPointsWithinItsError) {
  const double sigma = 0.003;
  for (double truth : {0.7, 1.4})
    for (unsigned seed : {11u, 12u, 13u}) {
      const C3Fit f = fit_c3(synthetic(truth, 30, sigma, seed));
      ASSERT_TRUE(f.c3_stderr.has_value());
      std::printf("[eos] noisy (sigma %.3f) c3=%.1f seed %u: fit %.4f +/- %.4f, rms %.4f\n", sigma,
                  truth, seed, f.c3, *f.c3_stderr, f.residual_rms);
      EXPECT_LT(std::abs(f.c3 - truth), 3.5 * *f.c3_stderr);
      EXPECT_LT(*f.c3_stderr, 0.2 * truth) << "the data must constrain c3";
      EXPECT_GT(f.residual_rms, 0.6 * sigma);
      EXPECT_LT(f.residual_rms, 1.4 * sigma);
    }
}

TEST(eos_fit, TellsTheTwoGapLawsApart) {
  const C3Fit f = fit_c3(synthetic(0.7, 30, 0.003, 5));
  EXPECT_GT(std::abs(f.c3 - 1.4), 5.0 * *f.c3_stderr);
}

TEST(eos_fit, PhiAtZ2IsPinnedByBmlp) {
  const double pinned = adhesive_point(2.0).phi;
  for (double truth : {0.7, 1.4}) EXPECT_NEAR(fit_c3(synthetic(truth, 8, 0.0, 1)).phi_at_z2, pinned, 1e-12);
}

TEST(eos_fit, DegenerateInputIsAClearError) {
  EXPECT_THROW(fit_c3({}), std::invalid_argument);
  EXPECT_THROW(fit_c3({{2.0, 0.125, 5}, {6.0, 0.63, 0}}), std::invalid_argument) << "ends carry no c3";
  EXPECT_THROW(fit_c3({{1.5, 0.1, 5}}), std::invalid_argument);
  EXPECT_THROW(fit_c3({{3.0, NAN, 5}}), std::invalid_argument);
  const C3Fit one = fit_c3({{3.0, adhesive_point(3.0).phi, 5}});
  EXPECT_FALSE(one.c3_stderr.has_value()) << "one point: no degrees of freedom left";
  EXPECT_NEAR(one.c3, 1.0, 1e-6);
}

TEST(eos_mlp, FewPointsSaySo) {
  const std::vector<DataPoint> data{{5.5, 0.60, 0.1}, {3.0, 0.20, 5.0}, {2.6, 0.17, 20.0}};
  const MlpCheck m = check_mlp(data);
  for (const auto& v : m.verdicts) std::printf("[eos] %s\n", v.c_str());
  EXPECT_EQ(m.n_points, 3);
  EXPECT_EQ(m.n_adhesive, 2);
  EXPECT_FALSE(m.fit.has_value());
  EXPECT_FALSE(m.extrapolation.has_value());
  EXPECT_FALSE(m.established_c3_consistent || m.established_c3_differs || m.established_extrapolation_contains_mlp ||
               m.established_extrapolation_excludes_mlp || m.established_reaches_mlp);
  EXPECT_TRUE(any_contains(m.verdicts, "not fitted"));
  EXPECT_TRUE(any_contains(m.verdicts, "not extrapolated"));
  ASSERT_TRUE(m.nearest.has_value());
  EXPECT_EQ(m.nearest->index, 2);
}

TEST(eos_mlp, TheoryVerdictFollowsTheGap) {
  const MlpCheck m = check_mlp({});
  EXPECT_TRUE(m.established_theory_mlp) << "phi(2; 1.47) is within 1e-4 of 1/8";
  EXPECT_NEAR(m.theory_minus_target, m.theory_phi_at_z2 - 0.125, 1e-15);
  EXPECT_NEAR(adhesive_point(2.0, {m.b_mlp_exact, 1.0}).phi, 0.125, 1e-9);
  MlpCheckOptions o;
  o.theory.b_mlp = 1.3;
  EXPECT_FALSE(check_mlp({}, o).established_theory_mlp);
  EXPECT_TRUE(any_contains(check_mlp({}).verdicts, "no runs"));
}

// A synthetic Ad sweep on the c3 = 1 curve: Z falls from 4 toward 2.25 as Ad grows
// (exact points: this tests the verdict logic; noise is tested in ConsistencyVerdictIsCalibrated).
std::vector<DataPoint> sweep(bool toward) {
  std::vector<DataPoint> d;
  const int n = 10;
  for (int i = 0; i < n; ++i) {
    const double ad = 1.5 * std::pow(64.0, double(i) / (n - 1));
    const double z = toward ? 4.0 - 1.75 * i / (n - 1) : 2.25 + 1.75 * i / (n - 1);
    d.push_back({z, adhesive_point(z).phi, ad});
  }
  d.push_back({5.8, 0.62, 0.01});  // a non-adhesive run: must not enter fit or extrapolation
  return d;
}

TEST(eos_mlp, DataHeadingTowardMlp) {
  const MlpCheck m = check_mlp(sweep(true));
  for (const auto& v : m.verdicts) std::printf("[eos] %s\n", v.c_str());
  EXPECT_EQ(m.n_adhesive, 10);
  ASSERT_TRUE(m.fit.has_value());
  ASSERT_TRUE(m.extrapolation.has_value());
  // Exact points of the b(2) = 1.47 curve: the band is φ(2; 1.47) = 0.12491 itself, within the
  // 1e-4 tolerance of 1/8, and the best b(2) is recovered to 1e-4.
  EXPECT_NEAR(m.extrapolation->b_mlp, 1.47, 1e-4);
  EXPECT_TRUE(m.extrapolation->bounded);
  EXPECT_TRUE(m.established_extrapolation_contains_mlp);
  EXPECT_FALSE(m.established_extrapolation_excludes_mlp);
  EXPECT_TRUE(m.established_c3_consistent) << "data were made with c3 = 1";
  EXPECT_FALSE(m.established_c3_differs);
  EXPECT_FALSE(m.established_reaches_mlp) << "Z = 2.25 stops short of MLP";
  ASSERT_TRUE(m.nearest.has_value());
  EXPECT_EQ(m.nearest->index, 9) << "the largest Ad run";
}

// The statement can fail: data of a looser branch (b(2) = 1.0, so φ(2) ≈ 0.17) with σ = 0.003
// noise extrapolate to a band that excludes 1/8; the same data between Z = 4.5 and 5.5 leave a band
// wider than 0.05 that holds 1/8 and establish nothing either way.
TEST(eos_mlp, ExtrapolationExcludesMlpForALooserBranchAndSaysSoWhenUnconstrained) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.003);
  std::vector<DataPoint> loose, far;
  for (int i = 0; i < 12; ++i) {
    const double z = 2.2 + 2.0 * i / 11.0, zf = 4.5 + 1.0 * i / 11.0;
    loose.push_back({z, adhesive_point(z, {1.0, 1.0}).phi + noise(rng), 10.0});
    far.push_back({zf, adhesive_point(zf, {1.0, 1.0}).phi + noise(rng), 10.0});
  }
  const MlpCheck m = check_mlp(loose);
  ASSERT_TRUE(m.extrapolation.has_value());
  std::printf("[eos] %s\n", m.verdicts.back().c_str());
  EXPECT_GT(m.extrapolation->phi_low, 0.125);
  EXPECT_TRUE(m.established_extrapolation_excludes_mlp);
  EXPECT_FALSE(m.established_extrapolation_contains_mlp);
  EXPECT_NEAR(m.extrapolation->b_mlp, 1.0, 0.15);
  const MlpCheck f = check_mlp(far);
  ASSERT_TRUE(f.extrapolation.has_value());
  std::printf("[eos] %s\n", f.verdicts.back().c_str());
  EXPECT_FALSE(f.established_extrapolation_contains_mlp);
  EXPECT_GT(f.extrapolation->phi_high - f.extrapolation->phi_low, 0.05) << "Z >= 4.5 barely constrains phi(2)";
  EXPECT_FALSE(f.established_extrapolation_excludes_mlp);
}

TEST(eos_mlp, ConsistencyVerdictIsCalibrated) {
  // Data made with the paper's c3 = 1: a 1.96-sigma test should cry "differs" ~5 % of the time.
  // The extrapolation is not what this measures and costs ~80 c3 fits per trial, so it is off.
  const int trials = 40;
  int differs = 0, consistent = 0;
  MlpCheckOptions o;
  o.extrapolate = false;
  for (int s = 0; s < trials; ++s) {
    const MlpCheck m = check_mlp(synthetic(1.0, 10, 0.003, 100 + s), o);
    differs += m.established_c3_differs;
    consistent += m.established_c3_consistent;
  }
  std::printf("[eos] c3=1 noisy data, %d trials: %d 'differs', %d 'consistent'\n", trials, differs,
              consistent);
  EXPECT_LE(differs, 6) << "false-alarm rate far above 5 %";
  EXPECT_EQ(differs + consistent, trials);
}

TEST(eos_mlp, DifferentGapLawIsFlagged) {
  std::vector<DataPoint> d = synthetic(2.5, 12, 0.002, 3);
  const MlpCheck m = check_mlp(d);
  ASSERT_TRUE(m.fit.has_value());
  EXPECT_TRUE(m.established_c3_differs);
  EXPECT_FALSE(m.established_c3_consistent);
}

}  // namespace
