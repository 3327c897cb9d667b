// Unit tests of the equation of state, docs/physics.md (6): checks built into the theory (b ≡ 0,
// pinned ends), an independent quadrature of W̄, convergence of the rule, and input contracts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "eos/eos.hpp"

namespace {

using namespace adh::eos;
constexpr double kSqrt3 = std::numbers::sqrt3;

double swm(double z) { return z / (z + 2.0 * kSqrt3); }  // Song-Wang-Makse closed form

// Adaptive Simpson: deliberately a different rule from the library's Gauss-Legendre.
double simpson(const std::function<double(double)>& f, double a, double b, double fa, double fm,
               double fb, double whole, double tol, int depth) {
  const double m = 0.5 * (a + b), lm = 0.5 * (a + m), rm = 0.5 * (m + b);
  const double flm = f(lm), frm = f(rm);
  const double left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
  const double right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
  if (depth <= 0 || std::abs(left + right - whole) <= 15.0 * tol)
    return left + right + (left + right - whole) / 15.0;
  return simpson(f, a, m, fa, flm, fm, left, tol / 2, depth - 1) +
         simpson(f, m, b, fm, frm, fb, right, tol / 2, depth - 1);
}
double integrate(const std::function<double(double)>& f, double a, double b, double tol) {
  const double fa = f(a), fb = f(b), fm = f(0.5 * (a + b));
  return simpson(f, a, b, fa, fm, fb, (b - a) / 6.0 * (fa + 4.0 * fm + fb), tol, 50);
}

TEST(eos_gap, PinnedEndsAndMatchesC1C2Form) {
  for (double c3 : {0.1, 0.5, 1.0, 3.0, 10.0})
    for (double b : {0.0, 1.47, 3.0}) {
      const AdhesiveBranchParams p{b, c3};
      EXPECT_EQ(gap(6.0, p), 0.0) << "b(6) = 0 must hold exactly, c3=" << c3;
      EXPECT_NEAR(gap(2.0, p), b, 1e-14 * (1 + b)) << "b(2) = b_mlp, c3=" << c3;
      const GapCoefficients k = gap_coefficients(p);
      double prev = gap(2.0, p);
      for (double z = 2.1; z < 6.0; z += 0.1) {
        const double direct = k.c1 + k.c2 * std::exp(-c3 * z);
        EXPECT_NEAR(gap(z, p), direct, 1e-9 * (1 + std::abs(k.c2) * std::exp(-c3 * z)));
        if (b > 0) {
          EXPECT_LT(gap(z, p), prev) << "the gap closes as Z grows";
        }
        prev = gap(z, p);
      }
    }
}

TEST(eos_solver, ZeroGapReproducesSongWangMakse) {
  // docs/physics.md (6): with b ≡ 0 the self-consistent solution is φ = Z/(Z+2√3) (exact, docs/eos.md).
  double worst = 0;
  for (int i = 0; i < 20; ++i) {
    const double z = 2.0 + 4.0 * i / 19.0;
    const double err = std::abs(solve_at_gap(z, 0.0).phi - swm(z));
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-9) << "z=" << z;
  }
  std::printf("[eos] b=0: max |phi - Z/(Z+2sqrt3)| over 20 Z = %.2e\n", worst);
}

TEST(eos_solver, RcpEndpointForAnyGapLaw) {
  const double rcp = kSqrt3 / (1.0 + kSqrt3);
  for (double c3 : {0.1, 1.0, 10.0})
    for (double b : {0.0, 1.47, 3.0})
      EXPECT_NEAR(adhesive_point(6.0, {b, c3}).phi, rcp, 1e-9) << "b(6)=0 pins RCP";
  EXPECT_NEAR(rcp_phi(), rcp, 1e-15);
}

TEST(eos_solver, MlpEndpointAtDefaultGap) {
  const EosPoint p = adhesive_point(2.0);
  std::printf("[eos] phi(2; b=1.47) = %.9f, wbar = %.6f\n", p.phi, p.wbar);
  EXPECT_NEAR(p.phi, 0.12491, 2e-5);
  EXPECT_DOUBLE_EQ(p.b, 1.47);
}

TEST(eos_solver, CalibratedGapGivesExactlyOneEighth) {
  const MlpCalibration cal = calibrate_b_mlp(0.125);
  std::printf("[eos] b_mlp for phi(2)=1/8: %.10f (phi %.3e off)\n", cal.b_mlp,
              cal.phi_at_z2 - 0.125);
  EXPECT_NEAR(cal.phi_at_z2, 0.125, 1e-9);
  for (double c3 : {0.1, 1.0, 10.0})  // φ(2) depends on b(2) only
    EXPECT_NEAR(adhesive_point(2.0, {cal.b_mlp, c3}).phi, 0.125, 1e-9);
  EXPECT_THROW(calibrate_b_mlp(0.5), std::invalid_argument) << "above φ(2; b=0) = 0.366";
  EXPECT_THROW(calibrate_b_mlp(0.01), std::invalid_argument) << "below φ(2; b=3)";
}

TEST(eos_solver, StrictlyIncreasingInZ) {
  for (double c3 : {0.1, 1.0, 10.0})
    for (double b : {0.0, 1.47, 3.0}) {
      const EosCurve c = adhesive_curve({b, c3}, 200);
      ASSERT_EQ(c.points.size(), 200u);
      EXPECT_EQ(c.points.front().z, 2.0);
      EXPECT_EQ(c.points.back().z, 6.0);
      for (std::size_t i = 1; i < c.points.size(); ++i)
        EXPECT_GT(c.points[i].phi, c.points[i - 1].phi) << "c3=" << c3 << " b=" << b << " i=" << i;
    }
}

TEST(eos_solver, GapLoosensThePacking) {
  for (double z : {2.0, 3.0, 4.5, 6.0}) {
    double prev = 1.0;
    for (double b = 0.0; b <= 3.0; b += 0.25) {
      const double phi = solve_at_gap(z, b).phi;
      EXPECT_LT(phi, prev) << "z=" << z << " b=" << b;
      prev = phi;
    }
  }
}

TEST(eos_solver, QuadratureConvergedAgainstRefinedRule) {
  const QuadratureOptions fine{48, 64, 100};
  double worst = 0;
  for (double z : {2.0, 2.0 + 1e-12, 3.0, 4.0, 5.0, 6.0 - 1e-12, 6.0})
    for (double b : {0.0, 1e-9, 0.3, 1.47, 3.0}) {
      const double d = std::abs(solve_at_gap(z, b).phi - solve_at_gap(z, b, fine).phi);
      worst = std::max(worst, d);
      EXPECT_LT(d, 1e-12) << "z=" << z << " b=" << b;
    }
  std::printf("[eos] default rule (16 nodes x 4 panels) vs (48 x 64): max |dphi| = %.2e\n", worst);
}

TEST(eos_solver, IndependentQuadratureReproducesWbar) {
  // W̄ = V0 + 4π ∫_1^∞ c² P(c) dc must hold at the solved state (docs/physics.md (6)).
  double worst = 0;
  for (double z : {2.0, 3.3, 6.0})
    for (double b : {0.0, 1.47, 3.0}) {
      const EosPoint s = solve_at_gap(z, b);
      auto f = [&](double c) { return c * c * boundary_cdf(c, s); };
      const double kink = 1.0 + b / 2.0;
      double cmax = kink;
      while (boundary_cdf(cmax, s) > 1e-30) cmax += 0.5;
      double integral = integrate(f, kink, cmax, 1e-13);
      if (b > 0) integral += integrate(f, 1.0, kink, 1e-13);
      const double rel = std::abs(kV0 + 4.0 * std::numbers::pi * integral - s.wbar) / s.wbar;
      worst = std::max(worst, rel);
      EXPECT_LT(rel, 1e-9) << "z=" << z << " b=" << b;
    }
  std::printf("[eos] adaptive Simpson W-bar vs solver: max relative difference %.2e\n", worst);
}

TEST(eos_cdf, OneAtContactDecreasingToZero) {
  for (double z : {2.0, 4.0, 6.0}) {
    const TheoryCdf t = theory_cdf(z, {0.5, 1.0});
    EXPECT_EQ(t.points[0].p, 1.0) << "no boundary is nearer than the surface";
    EXPECT_NEAR(t.points[1].p, 1.0, 1e-15);
    const EosPoint s = adhesive_point(z);
    double prev = 1.0;
    for (double c = 1.01; c <= 10.0; c += 0.01) {
      const double p = boundary_cdf(c, s);
      if (prev > 1e-290) {  // strictly, until the tail underflows to 0
        EXPECT_LT(p, prev) << "z=" << z << " c=" << c;
      } else {
        EXPECT_LE(p, prev);
      }
      EXPECT_GE(p, 0.0);
      prev = p;
    }
    EXPECT_LT(boundary_cdf(20.0, s), 1e-12);
    EXPECT_EQ(t.phi, s.phi);
  }
}

template <class F>
void expect_invalid(F&& f, const std::string& field) {
  try {
    f();
    ADD_FAILURE() << "expected std::invalid_argument naming " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(eos_validation, BadInputIsAClearError) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double z : {1.999, 6.001, nan, inf, -inf}) expect_invalid([&] { adhesive_point(z); }, "z");
  for (double c3 : {0.0, -1.0, 10.5, nan, inf})
    expect_invalid([&] { adhesive_point(3.0, {1.47, c3}); }, "c3");
  for (double b : {-0.1, 3.1, nan}) expect_invalid([&] { adhesive_point(3.0, {b, 1.0}); }, "b_mlp");
  expect_invalid([&] { solve_at_gap(3.0, -1e-3); }, "b");
  expect_invalid([&] { theory_cdf(3.0, {1.0, nan}); }, "c");
  expect_invalid([&] { adhesive_curve({}, 1); }, "n_points");
  expect_invalid([&] { solve_at_gap(3.0, 0.0, {2, 4, 50}); }, "order");
  expect_invalid([&] { frictional_phi(3.9); }, "z");
  try {
    adhesive_point(3.0, {1.47, -1.0});
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "c3 must be in (0, 10], got -1");
  }
}

TEST(eos_extremes, FiniteAndOrderedAcrossParameterRange) {
  for (double c3 : {0.1, 0.3, 1.0, 3.0, 10.0})
    for (double b : {0.0, 0.5, 1.47, 3.0})
      for (double z : {2.0, 2.0 + 1e-12, 2.001, 2.5, 4.0, 5.999, 6.0 - 1e-12, 6.0}) {
        const EosPoint p = adhesive_point(z, {b, c3});
        EXPECT_TRUE(std::isfinite(p.phi) && std::isfinite(p.wbar) && std::isfinite(p.b));
        EXPECT_GT(p.phi, 0.0);
        EXPECT_LE(p.phi, rcp_phi() + 1e-12);
        EXPECT_NEAR(p.phi, kV0 / p.wbar, 1e-15);
      }
}

TEST(eos_extremes, ContinuousAtTheEndsAndAtZeroGap) {
  for (double b : {0.0, 1.47, 3.0}) {
    EXPECT_NEAR(adhesive_point(2.0 + 1e-9, {b, 1.0}).phi, adhesive_point(2.0, {b, 1.0}).phi, 1e-8);
    EXPECT_NEAR(adhesive_point(6.0 - 1e-9, {b, 1.0}).phi, adhesive_point(6.0, {b, 1.0}).phi, 1e-8);
  }
  for (double z : {2.0, 4.0, 6.0})  // the kink integral must not jump as b → 0
    EXPECT_NEAR(solve_at_gap(z, 1e-12).phi, solve_at_gap(z, 0.0).phi, 1e-11);
}

TEST(eos_phase_diagram, BranchesMeetAtTheQuotedPoints) {
  const PhaseDiagram d = phase_diagram();
  ASSERT_EQ(d.adhesive.size(), 200u);
  ASSERT_EQ(d.frictional.size(), 51u);
  EXPECT_NEAR(d.adhesive.back().phi, d.frictional.back().phi, 1e-9) << "both reach RCP at Z=6";
  EXPECT_NEAR(d.rcp.phi, 0.634, 5e-4) << "docs/physics.md (6) RCP line";
  EXPECT_NEAR(d.rlp.phi, 0.536, 5e-4) << "docs/physics.md (6) RLP point";
  EXPECT_EQ(d.rlp.z, 4.0);
  EXPECT_EQ(d.mlp.z, 2.0);
  EXPECT_EQ(d.mlp.phi, 0.125);
  EXPECT_EQ(d.frictional.front().z, 4.0);
  EXPECT_EQ(d.rcp_line.size(), 2u);
  for (const auto& p : d.frictional) EXPECT_NEAR(p.phi, swm(p.z), 1e-15);
  for (std::size_t i = 0; i < d.adhesive.size(); ++i)  // adhesion only ever loosens
    if (d.adhesive[i].z >= 4.0) {
      EXPECT_LE(d.adhesive[i].phi, swm(d.adhesive[i].z) + 1e-12);
    }
}

}  // namespace
