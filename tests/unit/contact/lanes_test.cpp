// The force loop evaluates contacts four at a time (core/lanes.hpp) with the same formula source
// as one contact: these tests hold the two to each other on random contacts in every regime the
// laws have (sticking and slipping springs, springs at rest, a warm JKR root, a cold
// one and one below the iteration's floor, contacts in tension and in compression).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "contact/contact_kernel.hpp"
#include "contact/model.hpp"
#include "contact/normal_jkr.hpp"
#include "contact/role_list.hpp"
#include "core/lanes.hpp"

namespace adh::contact {
namespace {

struct Case {
  PairKinematics kin;
  ContactHistory history;
};

// Agreement to 1e-12 of the quantity's own size: the two evaluations round differently (the
// compiler fuses multiplies and adds as it sees fit in each), never by more than a few ulps per
// operation on a chain of a few dozen.
constexpr double kRelative = 1e-12;

::testing::AssertionResult close(double lane, double one, double scale, const char* what) {
  if (std::abs(lane - one) <= kRelative * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << what << ": four at a time " << lane << ", one at a time " << one
                                       << " (scale " << scale << ")";
}
::testing::AssertionResult close(const Vec3& lane, const Vec3& one, const char* what) {
  const double scale = std::max(one.norm(), 1e-300);
  for (int c = 0; c < 3; ++c) {
    if (!close(lane[c], one[c], scale, what)) return close(lane[c], one[c], scale, what) << " component " << c;
  }
  return ::testing::AssertionSuccess();
}

class Contacts {
 public:
  explicit Contacts(const PairCoefficients& c, std::uint64_t seed) : c_(c), rng_(seed) {}

  // A contact that exists: overlap from near breaking (-δ_C) to 4 δ_C, spinning and sliding;
  // springs of sticking size (`slipping` false) or far beyond the limits (true).
  Case draw(bool slipping) {
    const double delta_c = c_.jkr.s.critical_overlap_m, r = c_.geometry.radius_m * 2.0;  // R* = r/2
    Case k;
    k.kin.normal = unit();
    k.kin.overlap_m = delta_c * uniform(-0.98, 4.0);
    k.kin.velocity_m_s = vector(1.0);
    k.kin.spin_rel_rad_s = vector(1.0 / r);
    k.kin.lever_i_m = k.kin.lever_j_m = r - 0.5 * k.kin.overlap_m;
    k.kin.spin_lever_m_s = k.kin.lever_i_m * vector(1.0 / r);
    const double size = slipping ? 1e-2 * r : 1e-9 * r;
    k.history.sliding_m = pick(0.2) ? Vec3::Zero() : vector(size);
    // (Never along n: such a spring has no direction in the plane to keep, and where the carry
    // turns it is round-off in either evaluation.)
    k.history.rolling_m = pick(0.2) ? Vec3::Zero() : vector(size);
    k.history.twist_rad = pick(0.2) ? 0.0 : uniform(-1.0, 1.0) * (slipping ? 1.0 : 1e-9);
    // The JKR root: warm (last step's root at a nearby overlap, with or without a trend), cold,
    // or below the iteration's floor.
    const double u = uniform(0.0, 1.0);
    const double ratio = k.kin.overlap_m / delta_c;
    if (u < 0.6) {
      k.history.jkr_root = std::sqrt(jkr_contact_ratio(ratio * (1.0 + 1e-3 * uniform(-1.0, 1.0))));
      k.history.jkr_root_trend = pick(0.5) ? 0.0 : 1e-4 * uniform(-1.0, 1.0);
    } else if (u < 0.8) {
      k.history.jkr_root = 0.0;
    } else {
      k.history.jkr_root = 0.58;
    }
    return k;
  }

 private:
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  bool pick(double p) { return uniform(0.0, 1.0) < p; }
  Vec3 vector(double size) { return size * Vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)); }
  Vec3 unit() {
    Vec3 v;
    do v = vector(1.0);
    while (v.squaredNorm() < 1e-2 || v.squaredNorm() > 1.0);
    return v.normalized();
  }
  PairCoefficients c_;
  std::mt19937_64 rng_;
};

LaneVec3 pack(const std::array<Case, kLanes>& cases, Vec3 (*get)(const Case&)) {
  LaneVec3 v;
  for (std::size_t l = 0; l < kLanes; ++l) {
    const Vec3 x = get(cases[l]);
    v.x[l] = x.x(), v.y[l] = x.y(), v.z[l] = x.z();
  }
  return v;
}
Lanes pack(const std::array<Case, kLanes>& cases, double (*get)(const Case&)) {
  Lanes v;
  for (std::size_t l = 0; l < kLanes; ++l) v[l] = get(cases[l]);
  return v;
}
Vec3 lane(const LaneVec3& v, std::size_t l) { return Vec3(v.x[l], v.y[l], v.z[l]); }

// Each of `batches` × 4 random contacts evaluated alone and in fours: load and history agree.
template <class Eval>
void expect_four_at_a_time_as_one(const PairCoefficients& c, bool slipping, int batches) {
  Contacts contacts(c, slipping ? 2 : 1);
  const double dt = 1e-9;
  for (int b = 0; b < batches; ++b) {
    std::array<Case, kLanes> cases;
    for (auto& k : cases) k = contacts.draw(slipping);
    const PairKinematicsOf<LaneVec3> kin{pack(cases, [](const Case& k) { return k.kin.normal; }),
                                         pack(cases, [](const Case& k) { return k.kin.overlap_m; }),
                                         pack(cases, [](const Case& k) { return k.kin.velocity_m_s; }),
                                         pack(cases, [](const Case& k) { return k.kin.spin_lever_m_s; }),
                                         pack(cases, [](const Case& k) { return k.kin.spin_rel_rad_s; }),
                                         pack(cases, [](const Case& k) { return k.kin.lever_i_m; }),
                                         pack(cases, [](const Case& k) { return k.kin.lever_j_m; })};
    LaneHistory h{pack(cases, [](const Case& k) { return k.history.sliding_m; }),
                  pack(cases, [](const Case& k) { return k.history.rolling_m; }),
                  pack(cases, [](const Case& k) { return k.history.twist_rad; }),
                  pack(cases, [](const Case& k) { return k.history.jkr_root; }),
                  pack(cases, [](const Case& k) { return k.history.jkr_root_trend; })};
    const NormalEvalOf<Lanes> ne = Eval::normal(c, h, kin.overlap_m);
    Eval::carry_springs(h, kin.normal);
    PairLoadOf<LaneVec3> load;
    Eval::apply(c, h, kin, ne, dt, load);
    for (std::size_t l = 0; l < kLanes; ++l) {
      ContactHistory one_h = cases[l].history;
      const NormalEval one_ne = Eval::normal(c, one_h, cases[l].kin.overlap_m);
      Eval::carry_springs(one_h, cases[l].kin.normal);
      PairLoad one;
      Eval::apply(c, one_h, cases[l].kin, one_ne, dt, one);
      SCOPED_TRACE(::testing::Message() << "batch " << b << " lane " << l << " overlap/δ_C "
                                        << cases[l].kin.overlap_m / c.jkr.s.critical_overlap_m << " root hint "
                                        << cases[l].history.jkr_root);
      const double force_scale = std::max(std::abs(one_ne.force_N), c.limit_pull_off_N);
      EXPECT_TRUE(close(ne.force_N[l], one_ne.force_N, force_scale, "F_ne"));
      EXPECT_TRUE(close(ne.contact_radius_m[l], one_ne.contact_radius_m, one_ne.contact_radius_m, "a"));
      EXPECT_TRUE(close(lane(load.force_i, l), one.force_i, "force on i"));
      EXPECT_TRUE(close(lane(load.torque_i, l), one.torque_i, "torque on i"));
      EXPECT_TRUE(close(lane(load.torque_j, l), one.torque_j, "torque on j"));
      EXPECT_TRUE(close(lane(h.sliding_m, l), one_h.sliding_m, "sliding spring"));
      EXPECT_TRUE(close(lane(h.rolling_m, l), one_h.rolling_m, "rolling spring"));
      EXPECT_TRUE(close(h.twist_rad[l], one_h.twist_rad, std::max(std::abs(one_h.twist_rad), 1e-300), "twist"));
      EXPECT_TRUE(close(h.jkr_root[l], one_h.jkr_root, one_h.jkr_root, "JKR root"));
      EXPECT_TRUE(close(h.jkr_root_trend[l], one_h.jkr_root_trend, one_h.jkr_root, "JKR root trend (the change of the root: its error is the root's)"));
    }
  }
}

using AllRoles = ContactEvaluator<roles::Jkr, roles::Damping, roles::Sliding, roles::Twisting, roles::Rolling>;

TEST(Lanes, FourContactsAtATimeAsOneWhileTheirSpringsStick) {
  const ContactModel m = compose(Material{}, ModelFlags{}, 5e-6);
  expect_four_at_a_time_as_one<AllRoles>(m.sphere, false, 2000);
}

TEST(Lanes, FourContactsAtATimeAsOneWhileTheySlip) {
  const ContactModel m = compose(Material{}, ModelFlags{}, 5e-6);
  expect_four_at_a_time_as_one<AllRoles>(m.sphere, true, 2000);
}

TEST(Lanes, FourContactsAtATimeAsOneUnderReducedStiffnessAndWithRolesOff) {
  StiffnessReduction reduction;
  reduction.lambda = 0.01;
  const ContactModel m = compose(Material{}, ModelFlags{}, 1e-6, reduction);
  expect_four_at_a_time_as_one<AllRoles>(m.sphere, true, 500);
  using OneSpring = ContactEvaluator<roles::Jkr, Off<roles::Damping>, roles::Sliding, Off<roles::Twisting>,
                                     Off<roles::Rolling>>;
  expect_four_at_a_time_as_one<OneSpring>(m.sphere, true, 500);
  expect_four_at_a_time_as_one<OneSpring>(m.sphere, false, 500);
}

TEST(Lanes, FourDmtContactsAtATimeAsOne) {
  ModelFlags dmt;
  dmt.normal = "dmt";
  const ContactModel m = compose(Material{}, dmt, 1e-6);
  using Dmt = ContactEvaluator<roles::Dmt, roles::Damping, roles::Sliding, roles::Twisting, roles::Rolling>;
  expect_four_at_a_time_as_one<Dmt>(m.sphere, false, 500);
  expect_four_at_a_time_as_one<Dmt>(m.sphere, true, 500);
}

TEST(Lanes, TheJkrRootOfFourAsOfOneInEachOfItsBranches) {
  // Overlap ratios from breaking to deep compression; hints warm, off by a few percent (more
  // turns), cold and below the floor.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int cases = 0;
  for (int b = 0; b < 5000; ++b) {
    Lanes ratio, hint, trend;
    std::array<double, kLanes> one_hint{}, one_trend{};
    for (std::size_t l = 0; l < kLanes; ++l) {
      ratio[l] = -0.999 + 10.0 * u(rng) * u(rng);
      const double pick = u(rng);
      one_hint[l] = pick < 0.4   ? std::sqrt(jkr_contact_ratio(ratio[l] * (1.0 + 1e-4 * (u(rng) - 0.5))))
                    : pick < 0.7 ? std::sqrt(jkr_contact_ratio(ratio[l])) * (1.0 + 0.1 * (u(rng) - 0.5))
                    : pick < 0.85 ? 0.0
                                  : 0.59;
      one_trend[l] = u(rng) < 0.5 ? 0.0 : 1e-3 * (u(rng) - 0.5);
      hint[l] = one_hint[l], trend[l] = one_trend[l];
    }
    const Lanes s = jkr_sqrt_contact_ratio_warm(ratio, hint, trend);
    for (std::size_t l = 0; l < kLanes; ++l, ++cases) {
      const double one = jkr_sqrt_contact_ratio_warm(double(ratio[l]), one_hint[l], one_trend[l]);
      const double exact = std::sqrt(jkr_contact_ratio(ratio[l]));
      ASSERT_NEAR(s[l], one, 1e-13) << "ratio " << ratio[l];
      ASSERT_NEAR(s[l], exact, 1e-12) << "ratio " << ratio[l] << ": the root itself";
      ASSERT_EQ(hint[l], s[l]) << "the hint moves to the new root";
      ASSERT_NEAR(trend[l], one_trend[l], 1e-13);
    }
  }
  EXPECT_EQ(cases, 20000);
}

}  // namespace
}  // namespace adh::contact
