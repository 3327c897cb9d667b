// The tangential roles and the history projection as formulas, docs/physics.md (2.4)-(2.8).
#include <gtest/gtest.h>

#include <cmath>

#include "contact/damping.hpp"
#include "contact/history.hpp"
#include "contact/model.hpp"
#include "contact/rolling.hpp"
#include "contact/sliding.hpp"
#include "contact/twisting.hpp"

namespace adh::contact {
namespace {

TEST(Damping, TsujiAlphaAtKnownRestitutions) {
  EXPECT_NEAR(tsuji_alpha(0.5), 0.34, 0.01);  // docs/physics.md (8): e = 0.5 gives α ≈ 0.34
  EXPECT_NEAR(tsuji_alpha(1.0), 0.0, 1e-3);   // elastic: no damping
  EXPECT_GT(tsuji_alpha(0.1), tsuji_alpha(0.5));
}

TEST(Sliding, SpringHoldsBelowTheLimitAndCapsAtIt) {
  SlidingRole role{1e9, 0.3};
  const double k = role.stiffness(1e-7), limit = role.limit(0.0, 1e-6);
  EXPECT_NEAR(limit, 0.3 * 2e-6, 1e-18);  // μ |F_ne + 2 F_C| at zero load
  Vec3 xi = Vec3::Zero();
  const Vec3 slip(1e-3, 0, 0);
  const double dt = 1e-9;
  double last = 0.0;
  for (int s = 1; s < 100000; ++s) {
    const Vec3 f = role.force(xi, slip, k, 0.0, limit, dt);
    if (k * s * 1e-3 * dt < limit) {
      EXPECT_NEAR(f.x(), -k * xi.x(), 1e-20);  // elastic: F = -k ξ
      EXPECT_NEAR(xi.x(), s * 1e-3 * dt, 1e-21);
    } else {
      EXPECT_NEAR(f.norm(), limit, 1e-12 * limit);  // slipping at exactly the limit
      EXPECT_NEAR(k * xi.norm(), limit, 1e-9 * limit);  // spring reset to match it
    }
    last = f.norm();
  }
  EXPECT_NEAR(last, limit, 1e-12 * limit);
}

TEST(Twisting, YieldsAtThreePiOverSixteenASlidingLimit) {
  TwistingRole role;
  const double a = 1e-7, kt = 8e9 * a, limit_s = 1e-6;
  double theta = 0.0, m = 0.0;
  for (int s = 0; s < 200000; ++s) m = role.moment(theta, 100.0, kt, 0.0, a, limit_s, 1e-9);
  EXPECT_NEAR(std::abs(m), 3.0 * M_PI * a * limit_s / 16.0, 1e-9 * std::abs(m));
}

TEST(Rolling, YieldsWhenTheSpringReachesThetaCritR) {
  RollingRole role{1e-6, 1e-7, 0.01, 2.5e-6, 0.0};
  const double a = 1e-7;  // zero load: k_R = 4 F_C
  EXPECT_NEAR(role.stiffness(a), 4e-6, 1e-18);
  Vec3 xi = Vec3::Zero();
  Vec3 m;
  for (int s = 0; s < 100000; ++s) m = role.moment(xi, Vec3(0, 1e-3, 0), a, 0.0, 1e-9);
  EXPECT_NEAR(m.norm(), 4e-6 * 0.01 * 2.5e-6, 1e-12 * m.norm());
  EXPECT_NEAR(xi.norm(), 0.01 * 2.5e-6, 1e-15);
}

TEST(History, ProjectionKeepsLengthAndRotatesWithTheNormal) {
  // A spring perpendicular to n; n turns by 1e-3 rad per call about z for π/2 in total.
  Vec3 n(1, 0, 0), xi(0, 2e-9, 0);
  const double step = 1e-3;
  const int calls = static_cast<int>(std::round(M_PI / 2 / step));
  for (int k = 1; k <= calls; ++k) {
    n = Vec3(std::cos(k * step), std::sin(k * step), 0.0);
    project_keep_length(xi, n);
  }
  EXPECT_NEAR(xi.norm(), 2e-9, 1e-21);
  EXPECT_NEAR(xi.dot(n), 0.0, 1e-21);
  // It followed the rotation: now along -x (the y axis turned by π/2 about z).
  EXPECT_NEAR(xi.x() / xi.norm(), -1.0, 1e-5);
}

TEST(History, PairProjectionMatchesTwoSingleOnesFromTinyToHugeSprings) {
  // Both springs of a contact projected at once equal two single projections to round-off, for
  // lengths from 1e-170 m (a spring grown from a spin decayed to almost nothing, whose squared
  // lengths' product would underflow) to 1e+100 m, a spring along n and one at rest. Before the
  // range guard the underflow gave NaN in a low-Ad deposition.
  const Vec3 n = Vec3(0.3, -0.4, 0.866).normalized();
  const double lengths[] = {0.0, 1e-170, 1e-160, 1e-40, 1e-12, 2e-9, 1e-3, 1e100};
  for (double la : lengths) {
    for (double lb : lengths) {
      Vec3 a = la * Vec3(1.0, 0.2, -0.1), b = lb * Vec3(-0.3, 1.0, 0.4);
      if (la == 1e-3) a = la * n;  // along n: nothing left to project
      Vec3 a1 = a, b1 = b;
      project_keep_length(a, b, n);
      project_keep_length(a1, n);
      project_keep_length(b1, n);
      ASSERT_TRUE(a.allFinite() && b.allFinite()) << la << " " << lb;
      EXPECT_LE((a - a1).norm(), 1e-14 * a1.norm()) << la << " " << lb;
      EXPECT_LE((b - b1).norm(), 1e-14 * b1.norm()) << la << " " << lb;
    }
  }
}

// w = 0: adhesion requested is Hertz (no pull-off, no neck stretch) and rolling resistance, whose
// stiffness 4 F_C (a/a0)^1.5 vanishes, is dropped; each rule says so in the notes. With adhesion
// both stay and nothing is noted.
TEST(Compose, CrossRoleRules) {
  Material mat;
  const ContactModel adhesive = compose(mat, ModelFlags{}, 5e-6);
  EXPECT_TRUE(adhesive.flags.adhesion && adhesive.flags.rolling);
  EXPECT_TRUE(adhesive.notes.empty()) << adhesive.notes;
  EXPECT_GT(adhesive.sphere.max_neck_stretch_m(true), 0.0);
  mat.work_of_adhesion_J_m2 = 0.0;
  const ContactModel m = compose(mat, ModelFlags{}, 5e-6);
  EXPECT_FALSE(m.flags.adhesion);
  EXPECT_FALSE(m.flags.rolling);
  EXPECT_TRUE(m.flags.sliding && m.flags.twisting && m.flags.damping) << "the other roles stay";
  EXPECT_NE(m.notes.find("Hertz"), std::string::npos) << m.notes;
  EXPECT_NE(m.notes.find("rolling resistance dropped"), std::string::npos) << m.notes;
  EXPECT_EQ(m.sphere.max_neck_stretch_m(m.flags.adhesion), 0.0);
  // Each rule alone, and the notes name only the one that acted: w = 0 without rolling asked is
  // Hertz and nothing else; adhesion switched off with w > 0 drops rolling and keeps w.
  ModelFlags no_rolling;
  no_rolling.rolling = false;
  const ContactModel hertz = compose(mat, no_rolling, 5e-6);
  EXPECT_FALSE(hertz.flags.adhesion);
  EXPECT_NE(hertz.notes.find("Hertz"), std::string::npos) << hertz.notes;
  EXPECT_EQ(hertz.notes.find("rolling"), std::string::npos) << hertz.notes;
  mat.work_of_adhesion_J_m2 = 0.030;
  ModelFlags no_adhesion;
  no_adhesion.adhesion = false;
  const ContactModel dry = compose(mat, no_adhesion, 5e-6);
  EXPECT_FALSE(dry.flags.adhesion);
  EXPECT_FALSE(dry.flags.rolling);
  EXPECT_TRUE(dry.flags.sliding && dry.flags.twisting && dry.flags.damping);
  EXPECT_NE(dry.notes.find("rolling resistance dropped"), std::string::npos) << dry.notes;
  EXPECT_EQ(dry.notes.find("Hertz"), std::string::npos) << dry.notes;
  mat.restitution = 1.5;
  EXPECT_THROW(compose(mat, ModelFlags{}, 5e-6), std::invalid_argument);
}

TEST(Compose, ReducedStiffnessKeepsOriginalLimits) {
  Material mat;
  const ContactModel full = compose(mat, ModelFlags{}, 5e-6);
  const ContactModel reduced = compose(mat, ModelFlags{}, 5e-6, StiffnessReduction{1e-2});
  EXPECT_DOUBLE_EQ(reduced.sphere.limit_pull_off_N, full.sphere.limit_pull_off_N);
  EXPECT_NEAR(reduced.sphere.jkr.s.pull_off_force_N / full.sphere.jkr.s.pull_off_force_N, std::pow(1e-2, 0.4), 1e-12);
  EXPECT_NEAR(reduced.sphere.geometry.modulus_Pa / full.sphere.geometry.modulus_Pa, 1e-2, 1e-12);
}

// The twisting limit under reduction takes the original contact radius: at the zero-load state of
// the reduced contact (a = a0_r) the limit must be 3π a0 F_s / 16 with the full-stiffness a0, not
// the reduced a0_r = a0 λ^(-1/5) (×1.88 at λ = 0.043). Both pairs and the floor; relative 1e-12.
TEST(Compose, ReducedTwistingLimitUsesTheOriginalContactRadius) {
  Material mat;
  const double lambda = 0.043;
  const ContactModel full = compose(mat, ModelFlags{}, 1e-6);
  const ContactModel reduced = compose(mat, ModelFlags{}, 1e-6, StiffnessReduction{lambda});
  for (auto [f, r] : {std::pair{&full.sphere, &reduced.sphere}, std::pair{&full.floor, &reduced.floor}}) {
    const double a0 = f->jkr.s.zero_load_radius_m, a0_r = r->jkr.s.zero_load_radius_m;
    EXPECT_NEAR(a0_r / a0, std::pow(lambda, -0.2), 1e-12 * std::pow(lambda, -0.2));
    const double limit_s = 1e-6, kt = 1e3;
    double theta = 0.0, m = 0.0;
    for (int s = 0; s < 100; ++s) m = r->twisting.moment(theta, 1e6, kt, 0.0, a0_r, limit_s, 1e-6);
    EXPECT_NEAR(std::abs(m), 3.0 * M_PI * a0 * limit_s / 16.0, 1e-12 * std::abs(m));
    EXPECT_DOUBLE_EQ(f->twisting.limit_radius_scale, 1.0);
  }
  // Hertz (w = 0): the contact radius at the same force, a ∝ E^(-1/3).
  mat.work_of_adhesion_J_m2 = 0.0;
  const ContactModel hertz = compose(mat, ModelFlags{}, 1e-6, StiffnessReduction{lambda});
  EXPECT_NEAR(hertz.sphere.twisting.limit_radius_scale, std::cbrt(lambda), 1e-15);
}

}  // namespace
}  // namespace adh::contact
