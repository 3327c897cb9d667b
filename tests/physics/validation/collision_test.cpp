// Collision scene against docs/physics.md (2.2)-(2.4) and (3): Hertz energy and contact time, Tsuji
// damping, JKR sticking threshold, time-step convergence.
#include <gtest/gtest.h>

#include <cmath>

#include "physics_helpers.hpp"

namespace adh::test {
namespace {

using nlohmann::json;

// Hertz contact time of two equal spheres: t_c = 2.868 (m*² / (R E² v))^(1/5) (Johnson).
double hertz_contact_time(double r, double rho, double E, double nu, double v) {
  const double m = rho * 4.0 / 3.0 * M_PI * r * r * r;
  const double m_eff = m / 2, R = r / 2, E_eff = E / (2 * (1 - nu * nu));
  return 2.868 * std::pow(m_eff * m_eff / (R * E_eff * E_eff * v), 0.2);
}

TEST(Collision, ElasticHertzConservesEnergyAndMatchesContactTime) {
  // Velocity Verlet's energy error goes as Δt²; at the default t_H/20 it is 2.4e-4 at 10 m/s,
  // so the 1e-4 check runs at half the default step.
  for (double v : {0.1, 1.0, 10.0}) {
    SCOPED_TRACE(v);
    json spec = collision_spec(v, kElastic);
    spec["fidelity"] = {{"time_step_factor", 0.5}};
    const json res = run_spec(spec);
    EXPECT_FALSE(res["stuck"].get<bool>());
    EXPECT_NEAR(res["kinetic_energy_ratio"].get<double>(), 1.0, 1e-4);
    EXPECT_NEAR(res["restitution"].get<double>(), 1.0, 1e-4);
    const double tc = hertz_contact_time(5e-6, 2500, 1e10, 0.33, v);
    EXPECT_NEAR(res["contact_time_s"].get<double>() / tc, 1.0, 0.02);
  }
}

TEST(Collision, TsujiDampingGivesTheRequestedRestitution) {
  json model = kElastic;
  model["damping"] = true;
  double previous = 2.0;
  for (double e : {0.9, 0.7, 0.5, 0.3, 0.1}) {
    SCOPED_TRACE(e);
    const json res = run_spec(collision_spec(1.0, model, {{"restitution", e}}));
    const double measured = res["restitution"];
    EXPECT_LT(measured, previous);  // monotone in the requested e
    previous = measured;
    if (e == 0.5) {
      EXPECT_NEAR(measured / e, 1.0, 0.05);
    }
  }
}

// Marshall's literal dashpot α(e) √(m* k_N) damps by 1/√2 of the calibrated one: integrating the
// Hertz impact with it gives e 0.617 for a requested 0.5 (docs/physics-notes.md, "Tsuji damping
// needs √(2 m* k_N)"), and the result says which form ran.
TEST(Collision, MarshallDampingFormRebounds0617ForARequested05) {
  json model = kElastic;
  model["damping"] = true;
  model["damping_form"] = "marshall";
  const json res = run_spec(collision_spec(1.0, model, {{"restitution", 0.5}}));
  EXPECT_NEAR(res["restitution"].get<double>(), 0.617, 0.01);
  EXPECT_EQ(res["model"]["damping_form"], "marshall");
  model["damping_form"] = "calibrated";
  const json calibrated = run_spec(collision_spec(1.0, model, {{"restitution", 0.5}}));
  EXPECT_NEAR(calibrated["restitution"].get<double>(), 0.5, 0.025);
  EXPECT_EQ(calibrated["model"]["damping_form"], "calibrated");
}

TEST(Collision, FloorImpactWithDampingMatchesToo) {
  json model = kElastic;
  model["damping"] = true;
  json spec = collision_spec(1.0, model);
  spec["collision"]["target"] = "floor";
  const json res = run_spec(spec);
  EXPECT_NEAR(res["restitution"].get<double>() / 0.5, 1.0, 0.05);
}

// Without damping the only loss is the JKR hysteresis ≈ 0.9355 F_C δ_C (2.3), so a pair sticks
// below v_c = √(2 · 0.9355 F_C δ_C / m*) and rebounds with e = √(1 - (v_c/v)²) above it.
TEST(Collision, AdhesiveStickingThresholdMatchesTheHysteresisEnergy) {
  json model = kElastic;
  model["adhesion"] = true;
  const json probe = run_spec(collision_spec(1.0, model));
  const double F_C = probe["model"]["pull_off_force_N"], delta_C = probe["model"]["critical_overlap_m"];
  const double m_eff = 2500 * 4.0 / 3.0 * M_PI * std::pow(5e-6, 3) / 2;
  const double v_c = std::sqrt(2 * 0.9355 * F_C * delta_C / m_eff);

  EXPECT_TRUE(run_spec(collision_spec(0.5 * v_c, model))["stuck"].get<bool>());
  const json fast = run_spec(collision_spec(3 * v_c, model));
  EXPECT_FALSE(fast["stuck"].get<bool>());
  EXPECT_NEAR(fast["restitution"].get<double>(), std::sqrt(1 - 1.0 / 9.0), 0.01);
  EXPECT_NEAR(fast["max_tensile_force_N"].get<double>() / F_C, 1.0, 0.01);  // passes maximum tension

  // Bisection on the threshold at two time steps: the break at -δ_C is caught one step late,
  // which drops up to F(-δ_C) U0 Δt of the hysteresis loss, a first-order error in Δt.
  auto threshold = [&](double factor) {
    double lo = 0.5 * v_c, hi = 3 * v_c;
    for (int k = 0; k < 14; ++k) {
      const double mid = 0.5 * (lo + hi);
      json spec = collision_spec(mid, model);
      spec["fidelity"] = {{"time_step_factor", factor}};
      (run_spec(spec)["stuck"].get<bool>() ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  const double coarse = threshold(1.0), fine = threshold(0.25);
  std::printf("sticking threshold (5 um silica, no damping): %.5g m/s at the default step, %.5g m/s at a quarter, "
              "hysteresis theory %.5g m/s\n", coarse, fine, v_c);
  EXPECT_NEAR(coarse / v_c, 1.0, 0.04);
  EXPECT_NEAR(fine / v_c, 1.0, 0.01);
  EXPECT_LT(std::abs(fine - v_c), std::abs(coarse - v_c));  // converges with Δt
}

TEST(Collision, WithDampingAndAdhesionSlowSticksFastRebounds) {
  const json all = {{"gravity", false}};
  EXPECT_TRUE(run_spec(collision_spec(0.01, all))["stuck"].get<bool>());
  const json fast = run_spec(collision_spec(5.0, all));
  EXPECT_FALSE(fast["stuck"].get<bool>());
  EXPECT_GT(fast["restitution"].get<double>(), 0.3);
}

TEST(Collision, HalvingTheTimeStepChangesRestitutionByLessThanOnePercent) {
  json model = kElastic;
  model["damping"] = true;
  model["adhesion"] = true;
  for (double v : {0.3, 2.0}) {
    json spec = collision_spec(v, model);
    const double e1 = run_spec(spec)["restitution"];
    spec["fidelity"] = {{"time_step_factor", 0.5}};
    const double e2 = run_spec(spec)["restitution"];
    ASSERT_GT(e1, 0.0);
    EXPECT_LT(std::abs(e1 - e2) / e2, 0.01) << "v = " << v << ": e(dt) = " << e1 << ", e(dt/2) = " << e2;
  }
}

}  // namespace
}  // namespace adh::test
