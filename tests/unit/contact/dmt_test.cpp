// The DMT normal force, docs/physics.md (2.11): its landmarks against the closed forms, its contact
// rule, and what composing a model with it derives (the pull-off and a0 the other roles take).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "contact/model.hpp"
#include "contact/role_list.hpp"
#include "core/units.hpp"

namespace adh::contact {
namespace {

constexpr double kRadius = 1e-6;

ContactModel dmt_model(const Material& mat = {}, double lambda = 1.0) {
  ModelFlags f;
  f.normal = "dmt";
  return compose(mat, f, kRadius, {lambda});
}

// At the rest overlap the Hertz force balances the pull; touching (δ → 0⁺) the force is −2π w R; deep in
// contact it is Hertz's less that constant; a = √(R δ) throughout. Tolerance: round-off (1e-12 relative).
TEST(Dmt, ForceLawLandmarksAgainstTheClosedForms) {
  const Material mat;
  const PairCoefficients& c = dmt_model(mat).sphere;
  const double R = c.geometry.radius_m, E = c.geometry.modulus_Pa, w = mat.work_of_adhesion_J_m2;
  EXPECT_NEAR(c.dmt.pull_off_force_N, 2.0 * kPi * w * R, 1e-12 * c.dmt.pull_off_force_N);
  const double a0 = std::cbrt(1.5 * kPi * w * R * R / E);
  EXPECT_NEAR(c.dmt.zero_load_radius_m, a0, 1e-12 * a0);
  EXPECT_NEAR(c.dmt.zero_load_radius_m, c.jkr.s.zero_load_radius_m / std::cbrt(3.0), 1e-12 * a0) << "JKR's a0 over 3^(1/3)";
  const double d0 = a0 * a0 / R;
  EXPECT_NEAR(c.dmt.evaluate(d0).force_N, 0.0, 1e-12 * c.dmt.pull_off_force_N) << "zero load at the rest overlap";
  EXPECT_NEAR(c.dmt.evaluate(d0).contact_radius_m, a0, 1e-12 * a0);
  EXPECT_NEAR(c.dmt.evaluate(1e-12 * d0).force_N, -c.dmt.pull_off_force_N, 1e-12 * c.dmt.pull_off_force_N);
  const double deep = 10.0 * d0;
  EXPECT_NEAR(c.dmt.evaluate(deep).force_N, c.hertz.evaluate(deep).force_N - c.dmt.pull_off_force_N,
              1e-12 * c.hertz.evaluate(deep).force_N);
  EXPECT_NEAR(c.dmt.evaluate(deep).sqrt_contact_radius, std::sqrt(std::sqrt(R * deep)), 1e-12);
}

// No neck: a DMT contact is made past touching and let go at touching, the same overlap.
TEST(Dmt, ContactIsMadeAndBrokenAtTouching) {
  const PairCoefficients& c = dmt_model().sphere;
  EXPECT_FALSE(roles::Dmt::makes_contact(c, 0.0));
  EXPECT_TRUE(roles::Dmt::makes_contact(c, 1e-15));
  EXPECT_TRUE(roles::Dmt::breaks_contact(c, 0.0));
  EXPECT_FALSE(roles::Dmt::breaks_contact(c, 1e-15));
  EXPECT_EQ(c.max_neck_stretch_m(true), 0.0);
  EXPECT_GT(dmt_model().sphere.adhesive.rest_overlap_m, 0.0);
}

// Composing with "dmt": the adhesive scales, the sliding limit's and rolling's F_C and a0 are DMT's; the
// floor pair has its own (R = r_p); JKR stays the default and its scales are unchanged.
TEST(Dmt, ComposeGivesTheOtherRolesDmtsPullOffAndRadius) {
  const Material mat;
  const ContactModel m = dmt_model(mat);
  EXPECT_TRUE(m.flags.adhesion);
  EXPECT_EQ(m.flags.normal, "dmt");
  for (const PairCoefficients* c : {&m.sphere, &m.floor}) {
    EXPECT_DOUBLE_EQ(c->adhesive.pull_off_force_N, 2.0 * kPi * mat.work_of_adhesion_J_m2 * c->geometry.radius_m);
    EXPECT_DOUBLE_EQ(c->limit_pull_off_N, c->adhesive.pull_off_force_N);
    EXPECT_DOUBLE_EQ(c->rolling.zero_load_radius_m, c->dmt.zero_load_radius_m);
    EXPECT_DOUBLE_EQ(c->adhesive.zero_load_radius_m, c->dmt.zero_load_radius_m);
  }
  const ContactModel jkr = compose(mat, ModelFlags{}, kRadius);
  EXPECT_EQ(jkr.flags.normal, "jkr");
  EXPECT_DOUBLE_EQ(jkr.sphere.adhesive.pull_off_force_N, jkr.sphere.jkr.s.pull_off_force_N);
  EXPECT_DOUBLE_EQ(jkr.sphere.adhesive.neck_stretch_m, jkr.sphere.jkr.s.critical_overlap_m);
  EXPECT_DOUBLE_EQ(jkr.sphere.limit_pull_off_N, 1.5 * kPi * mat.work_of_adhesion_J_m2 * jkr.sphere.geometry.radius_m);
}

// A name outside the slot is refused with the slot's names; a reduced stiffness is refused for DMT; adhesion
// off is Hertz whatever `normal` says, and "hertz" turns adhesion off.
TEST(Dmt, NamesAndRulesOfTheNormalSlot) {
  ModelFlags f;
  f.normal = "maugis";
  try {
    compose(Material{}, f, kRadius);
    FAIL() << "an unknown law was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hertz, jkr, dmt"), std::string::npos) << e.what();
  }
  try {
    dmt_model(Material{}, 0.1);
    FAIL() << "a stiffness reduction was accepted with DMT";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("stiffness_reduction"), std::string::npos) << e.what();
  }
  ModelFlags off;
  off.adhesion = false;
  off.normal = "dmt";
  EXPECT_EQ(compose(Material{}, off, kRadius).flags.normal, "hertz");
  ModelFlags hertz;
  hertz.normal = "hertz";
  EXPECT_FALSE(compose(Material{}, hertz, kRadius).flags.adhesion);
}

}  // namespace
}  // namespace adh::contact
