// The role list as types: the dispatch table generated from it, the one-choice-per-slot rule,
// and a role added to a kernel by naming it (the kernel knows no role by name).
#include <iomanip>
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>

#include "contact/contact_kernel.hpp"
#include "contact/model.hpp"
#include "contact/role_list.hpp"

namespace adh::contact {
namespace {

// Each entry of a table remembers which roles it was made of: in the low bits, in slot order, a bit
// for each role that is on (the normal slot's bit is set for an adhesive law, JKR or DMT; Hertz and
// "off" leave it clear), and above them which normal law it is (0 Hertz, 1 JKR, 2 DMT).
constexpr bool sets_bit(const char* name) { return !(name[0] == 'o' && name[1] == 'f') && name[0] != 'h'; }
constexpr unsigned law_of(const char* name) { return name[0] == 'j' ? 1u : name[0] == 'd' ? 2u : 0u; }
template <class Normal, class... Roles>
struct MaskOf {
  static constexpr unsigned value = [] {
    unsigned mask = sets_bit(Normal::kName) ? 1u : 0u, bit = 2;
    ((mask |= (sets_bit(Roles::kName) ? bit : 0u), bit <<= 1), ...);
    return mask | law_of(Normal::kName) << 8;
  }();
};

using Table = RoleTable<unsigned, MaskOf, ContactRoles>;

ModelFlags flags_of(unsigned bits, const char* normal) {
  ModelFlags f{bool(bits & 1), bool(bits & 2), bool(bits & 4), bool(bits & 8), bool(bits & 16)};
  f.normal = normal;
  return f;
}

TEST(RoleTable, EveryCombinationOfTheListHasItsOwnEntryMadeOfTheChosenRoles) {
  static_assert(Table::kSize == 48, "3 normal laws x 4 on/off roles");
  std::set<std::size_t> seen;
  for (const char* normal : {"jkr", "dmt"}) {
    for (unsigned bits = 0; bits < 32; ++bits) {
      const ModelFlags f = flags_of(bits, normal);
      seen.insert(Table::index(f));
      const unsigned mask = Table::lookup(f);
      EXPECT_EQ(bool(mask & 1), f.adhesion) << bits;
      EXPECT_EQ(bool(mask & 2), f.damping) << bits;
      EXPECT_EQ(bool(mask & 4), f.sliding) << bits;
      EXPECT_EQ(bool(mask & 8), f.twisting) << bits;
      EXPECT_EQ(bool(mask & 16), f.rolling) << bits;
      EXPECT_EQ(mask >> 8, f.adhesion ? law_of(normal) : 0u) << "without adhesion the law is Hertz whatever `normal` says";
    }
  }
  EXPECT_EQ(seen.size(), 48u) << "every entry is reached and each set of flags picks its own (without adhesion jkr and "
                                 "dmt name the same 16 Hertz entries)";
  EXPECT_EQ(NormalSlot::chosen_index(ModelFlags{}), 1u) << "adhesion on, the default law: JKR";
  ModelFlags dry;
  dry.adhesion = false;
  EXPECT_EQ(NormalSlot::chosen_index(dry), 0u) << "adhesion off: Hertz";
  ModelFlags dmt;
  dmt.normal = "dmt";
  EXPECT_EQ(NormalSlot::chosen_index(dmt), 2u) << "named: DMT";
  EXPECT_EQ(NormalSlot::names(), "hertz, jkr, dmt");
  EXPECT_TRUE(NormalSlot::has_name("dmt"));
  EXPECT_FALSE(NormalSlot::has_name("JKR")) << "names are matched exactly";
}

TEST(RoleTable, ASlotWhereTwoRolesAreChosenIsRefused) {
  // Sliding and Damping are both chosen by the default flags: as two choices of one slot they clash.
  EXPECT_THROW((Choices<roles::Sliding, roles::Damping>::chosen_index(ModelFlags{})), std::logic_error);
  ModelFlags none;
  none.sliding = none.damping = false;
  EXPECT_THROW((Choices<roles::Sliding, roles::Damping>::chosen_index(none)), std::logic_error);
}

// A role the library does not have: a constant force along n, taking the sliding limit so the
// kernel must compute it for it alone.
struct ConstantPush {
  static constexpr const char* kName = "push";
  static constexpr bool kNeedsSlidingLimit = true;
  static constexpr bool kVectorSpring = false;
  static inline double last_limit_N = -1.0;
  static bool chosen(const ModelFlags&) { return true; }
  static Vec3* vector_spring(ContactHistory&) { return nullptr; }
  template <class Pair>
  static void apply(const Pair&, const ContactState& s, PairLoad& load) {
    last_limit_N = s.sliding_limit_N;
    load.force_i += 1e-9 * s.k.normal;
  }
};

TEST(ContactKernel, ARoleNamedInTheKernelIsAppliedAfterTheNormalForceAndGetsTheSlidingLimit) {
  Material mat;
  mat.friction_coefficient = 0.3;
  const ContactModel m = compose(mat, ModelFlags{}, 5e-6);
  const PairKinematics k{Vec3(0, 0, 1), 0.5 * m.sphere.jkr.s.critical_overlap_m, Vec3::Zero(), Vec3::Zero(),
                         Vec3::Zero(), 5e-6, 5e-6};
  ContactRecord h_plain, h_pushed;
  PairLoad plain, pushed;
  ASSERT_TRUE((ContactEvaluator<roles::Jkr, Off<roles::Damping>>::evaluate(m.sphere, h_plain, k, 1e-9, plain)));
  ASSERT_TRUE((ContactEvaluator<roles::Jkr, Off<roles::Damping>, ConstantPush>::evaluate(m.sphere, h_pushed, k, 1e-9,
                                                                                         pushed)));
  // 1e-9 N on a normal force of ~1e-6 N: equal to the round-off of that sum.
  EXPECT_NEAR(pushed.force_i.z() - plain.force_i.z(), 1e-9, 1e-15 * std::abs(plain.force_i.z()) * 1e3)
      << "the new role's force, added once";
  EXPECT_DOUBLE_EQ(pushed.normal_elastic_N, plain.normal_elastic_N);
  EXPECT_NEAR(ConstantPush::last_limit_N, m.sphere.sliding.limit(plain.normal_elastic_N, m.sphere.limit_pull_off_N),
              1e-15) << "the sliding limit computed for a role that asks for it, with sliding itself absent";
  EXPECT_EQ(OnOff<ConstantPush>::names(), "off, push") << "a slot's names are its roles' kName, what a spec may say";
}

TEST(ContactKernel, AnAbsentRoleAddsNothingAndLeavesItsHistoryUntouched) {
  // A contact spinning about its normal, sliding and rolling, for 50 steps with and without
  // twisting: only the torque along n and the twist spring differ.
  const ContactModel m = compose(Material{}, ModelFlags{}, 5e-6);
  using All = ContactEvaluator<roles::Jkr, roles::Damping, roles::Sliding, roles::Twisting, roles::Rolling>;
  using NoTwist = ContactEvaluator<roles::Jkr, roles::Damping, roles::Sliding, Off<roles::Twisting>, roles::Rolling>;
  const PairKinematics k{Vec3(0, 0, 1), 0.3 * m.sphere.jkr.s.critical_overlap_m, Vec3(1e-3, -2e-3, -1e-2),
                         Vec3(1e-6, 2e-6, 0), Vec3(2e2, -1e2, 3e2), 5e-6, 5e-6};
  ContactRecord h1, h2;
  PairLoad all, no_twist;
  for (int step = 0; step < 50; ++step) {
    ASSERT_TRUE(All::evaluate(m.sphere, h1, k, 1e-9, all));
    ASSERT_TRUE(NoTwist::evaluate(m.sphere, h2, k, 1e-9, no_twist));
  }
  // Equal to a few ulps, not to the bit: the compiler fuses multiplies and adds (FMA) in each
  // instantiation as it sees fit, so the same formula may round differently in the two.
  const auto same = [](double a, double b) { return std::abs(a - b) <= 4.0 * 2.2e-16 * std::abs(a); };
  for (int c = 0; c < 3; ++c) {
    EXPECT_TRUE(same(all.force_i[c], no_twist.force_i[c])) << "twisting adds torque along n only: component " << c
                                                           << std::setprecision(17) << " " << all.force_i[c]
                                                           << " against " << no_twist.force_i[c];
  }
  EXPECT_NE(all.torque_i.z(), no_twist.torque_i.z()) << "the spin about n is resisted only with twisting on";
  EXPECT_TRUE(same(all.torque_i.x(), no_twist.torque_i.x())) << all.torque_i.x() << " against " << no_twist.torque_i.x();
  EXPECT_NE(h1.history.twist_rad, 0.0);
  EXPECT_EQ(h2.history.twist_rad, 0.0) << "an absent role leaves its history untouched";
}

}  // namespace
}  // namespace adh::contact
