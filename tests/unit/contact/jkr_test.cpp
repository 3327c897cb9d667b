// JKR law, docs/physics.md (2.1)-(2.3): the key points of the table, the inversion, the energy of a
// make-and-break cycle.
#include <gtest/gtest.h>

#include <cmath>

#include "contact/normal_jkr.hpp"

namespace adh::contact {
namespace {

struct KeyPoint {
  const char* state;
  double A, overlap_ratio, force_ratio;
};

// docs/physics.md (2.2) table, exact values behind the rounded ones printed there.
const KeyPoint kTable[] = {
    {"separation", std::pow(6.0, -2.0 / 3.0), -1.0, -5.0 / 9.0},
    {"maximum tension", std::pow(2.0, -2.0 / 3.0), -std::pow(3.0, -2.0 / 3.0), -1.0},
    {"first touch", std::pow(2.0 / 3.0, 2.0 / 3.0), 0.0, -8.0 / 9.0},
    {"zero load", 1.0, 2.0 / 3.0 * std::cbrt(6.0), 0.0},
};

TEST(Jkr, KeyPointsOfTheTable) {
  for (const auto& p : kTable) {
    SCOPED_TRACE(p.state);
    EXPECT_NEAR(jkr_overlap_ratio(p.A), p.overlap_ratio, 1e-12);
    EXPECT_NEAR(jkr_force_ratio(p.A), p.force_ratio, 1e-12);
    // Separation is a double root of the quartic: the inversion is only √ε-accurate there.
    const double tol = p.overlap_ratio == -1.0 ? 1e-7 : 1e-12;
    EXPECT_NEAR(jkr_contact_ratio(p.overlap_ratio), p.A, tol);
  }
  EXPECT_NEAR(std::pow(6.0, -2.0 / 3.0), 0.30285, 5e-6);
  EXPECT_NEAR(std::pow(2.0, -2.0 / 3.0), 0.62996, 5e-6);
  EXPECT_NEAR(std::pow(2.0 / 3.0, 2.0 / 3.0), 0.76314, 5e-6);
}

TEST(Jkr, InversionRoundTripAndAgreesWithNewton) {
  // δ/δ_C over [-0.999, 1e4], log-spaced on the compressive side.
  double worst_round_trip = 0.0, worst_newton = 0.0;
  for (int k = 0; k <= 4000; ++k) {
    const double x = k < 1000 ? -0.999 + 0.999 * k / 1000.0 : std::pow(10.0, -4.0 + 8.0 * (k - 1000) / 3000.0);
    const double A = jkr_contact_ratio(x);
    worst_round_trip = std::max(worst_round_trip, std::abs(jkr_overlap_ratio(A) - x) / std::max(1.0, std::abs(x)));
    worst_newton = std::max(worst_newton, std::abs(A - jkr_contact_ratio_newton(x)) / A);
  }
  EXPECT_LT(worst_round_trip, 1e-12);
  EXPECT_LT(worst_newton, 1e-12);
  RecordProperty("worst_round_trip", std::to_string(worst_round_trip));
}

TEST(Jkr, WarmStartedRootMatchesTheClosedFormAlongAnImpact) {
  // An impact and rebound through the whole branch: compress to 50 δ_C, pull back to -δ_C.
  double hint = 0.0, worst = 0.0;
  for (int k = 0; k <= 20000; ++k) {
    const double x = k <= 10000 ? 50.0 * k / 10000.0 : 50.0 - 51.0 * (k - 10000) / 10000.0;
    const double warm = jkr_contact_ratio_warm(x, hint);
    worst = std::max(worst, std::abs(warm - jkr_contact_ratio(x)) / jkr_contact_ratio(x));
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(Jkr, WarmStartedRootSurvivesAnyJumpFromAnyHint) {
  // Contacts that jump (a fast impact, a neck near separation, a hint from a long-gone state):
  // every pair of (hint, overlap) on a grid over the branch gives the closed form's root, finite.
  double worst = 0.0;
  for (double from = -1.0; from <= 60.0; from += 0.37) {
    for (double to = -1.0; to <= 60.0; to += 0.29) {
      double hint = std::sqrt(jkr_contact_ratio(from));
      const double warm = jkr_contact_ratio_warm(to, hint);
      ASSERT_TRUE(std::isfinite(warm)) << from << " -> " << to;
      worst = std::max(worst, std::abs(warm - jkr_contact_ratio(to)) / jkr_contact_ratio(to));
    }
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(Jkr, ExtrapolatedStartMatchesTheClosedFormAlongAnOscillatingContact) {
  // The engine's path: hint and trend carried from step to step through a contact that rings
  // (turning points, where the extrapolation overshoots) and is then pulled to separation.
  double hint = 0.0, trend = 0.0, worst = 0.0;
  for (int k = 0; k <= 40000; ++k) {
    const double x = k <= 30000 ? 5.0 + 4.0 * std::sin(k * 1e-3) * std::exp(-k * 5e-5) : 5.0 - 6.0 * (k - 30000) / 10000.0;
    const double s = jkr_sqrt_contact_ratio_warm(x, hint, trend);
    worst = std::max(worst, std::abs(s * s - jkr_contact_ratio(x)) / jkr_contact_ratio(x));
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(Jkr, ExtrapolatedStartSurvivesAnyJumpFromAnyHintAndTrend) {
  // A trend from a long-gone state, as large as the branch, either sign: the root is still the
  // closed form's, finite, and the trend is the change of the root.
  double worst = 0.0;
  for (double from = -1.0; from <= 60.0; from += 0.74) {
    for (double to = -1.0; to <= 60.0; to += 0.58) {
      for (double trend0 : {-3.0, -0.1, -1e-6, 0.0, 1e-6, 0.1, 3.0}) {
        const double before = std::sqrt(jkr_contact_ratio(from));
        double hint = before, trend = trend0;
        const double s = jkr_sqrt_contact_ratio_warm(to, hint, trend);
        ASSERT_TRUE(std::isfinite(s)) << from << " -> " << to << " trend " << trend0;
        ASSERT_EQ(hint, s);
        ASSERT_TRUE(trend == 0.0 || trend == s - before) << from << " -> " << to;
        worst = std::max(worst, std::abs(s * s - jkr_contact_ratio(to)) / jkr_contact_ratio(to));
      }
    }
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(Jkr, StableBranchOnly) {
  // A ≥ 6^(-2/3) everywhere, and A grows with δ.
  double previous = 0.0;
  for (double x = -1.0; x < 50.0; x += 0.01) {
    const double A = jkr_contact_ratio(x);
    EXPECT_GE(A, std::pow(6.0, -2.0 / 3.0) - 1e-7);
    EXPECT_GT(A, previous);
    previous = A;
  }
}

TEST(Jkr, MakeAndBreakCycleLosesTheStatedEnergy) {
  // ∫_{-δ_C}^{0} |F| dδ / (F_C δ_C) ≈ 0.9355, docs/physics.md (2.3); Simpson on 20 000 intervals.
  const int n = 20000;
  double sum = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double x = -1.0 + static_cast<double>(k) / n;
    const double w = (k == 0 || k == n) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    sum += w * std::abs(jkr_force_ratio(jkr_contact_ratio(x)));
  }
  const double loss = sum / (3.0 * n);
  EXPECT_NEAR(loss, 0.9355, 5e-4);
}

TEST(Jkr, ScalesOfEqualSilicaSpheres) {
  // 5 µm spheres, defaults of docs/physics.md (8): F_C = 1.5π w R, a0, δ_C of (2.1).
  PairGeometry g{2.5e-6, 1.0, 1e10 / (2 * (1 - 0.33 * 0.33)), 1.0};
  const JkrScales s = jkr_scales(g, 0.030);
  EXPECT_NEAR(s.pull_off_force_N, 1.5 * M_PI * 0.030 * 2.5e-6, 1e-18);
  EXPECT_NEAR(std::pow(s.zero_load_radius_m, 3), 9 * M_PI * 0.015 * 2.5e-6 * 2.5e-6 / g.modulus_Pa, 1e-30);
  EXPECT_NEAR(s.critical_overlap_m * 2 * std::cbrt(6.0) * 2.5e-6, s.zero_load_radius_m * s.zero_load_radius_m, 1e-24);
  EXPECT_LT(s.zero_load_radius_m / g.radius_m, 0.1);  // JKR validity a0 ≪ R holds for the defaults
}

}  // namespace
}  // namespace adh::contact
