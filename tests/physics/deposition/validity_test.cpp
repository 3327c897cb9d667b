// What a physicist checks first (docs/physics.md (2.10), (5.1)): the contact regime every
// deposition reports (Tabor parameter, a0/R, the sticking speed measured by the collision scene and
// U0 over it) and the flag on a bed too thin or tenuous to measure, predicted by the dry run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "../validation/physics_helpers.hpp"
#include "scene/regime.hpp"
#include "scene/runner.hpp"

namespace adh::test {
namespace {

using nlohmann::json;

json dry(const json& raw) { return scene::dry_run(api::normalize_job_spec(raw), 1); }

json deposition(double radius_um, double w_mJ, double youngs_Pa, json extra_material = json::object()) {
  json material = {{"work_of_adhesion_mJ_m2", w_mJ}, {"youngs_modulus_Pa", youngs_Pa}};
  material.update(extra_material);
  return {{"scene", "deposition"},
          {"particles", {{"count", 1000}, {"radius_um", radius_um}}},
          {"material", material},
          {"deposition", {{"adhesion_number", 10}}}};
}

bool has_warning(const json& d, const std::string& text) {
  for (const auto& w : d["warnings"])
    if (w.get<std::string>().find(text) != std::string::npos) return true;
  return false;
}

// μ_T = (R w² / (E*² z0³))^(1/3), R = r_p / 2, E* = E / (2 (1 - ν²)): at the default E 1e10 Pa a 1 µm
// sphere at w 30 mJ/m² is at 0.61 (the paper says its spheres are above 1), at 5 µm and E 1e8 Pa
// at 15; z0 enters as z0^-1.
TEST(ContactRegime, TaborParameterIsReportedAndBelowOneIsAWarning) {
  const json stiff = dry(deposition(1.0, 30.0, 1e10));
  const double R = 0.5e-6, w = 0.03, e_star = 1e10 / (2 * (1 - 0.33 * 0.33)), z0 = 0.4e-9;
  const double by_hand = std::cbrt(R * w * w / (e_star * e_star * z0 * z0 * z0));
  EXPECT_NEAR(stiff["contact_regime"]["tabor_parameter"].get<double>() / by_hand, 1.0, 1e-12);
  EXPECT_NEAR(by_hand, 0.607, 0.001);
  EXPECT_FALSE(stiff["contact_regime"]["jkr_regime"].get<bool>());
  EXPECT_TRUE(has_warning(stiff, "outside the JKR regime"));
  EXPECT_TRUE(has_warning(stiff, "material.youngs_modulus_Pa"));

  const json soft = dry(deposition(5.0, 30.0, 1e8));
  EXPECT_GT(soft["contact_regime"]["tabor_parameter"].get<double>(), 10.0);
  EXPECT_TRUE(soft["contact_regime"]["jkr_regime"].get<bool>());
  EXPECT_FALSE(has_warning(soft, "JKR regime"));

  const json half_z0 = dry(deposition(1.0, 30.0, 1e10, {{"equilibrium_separation_nm", 0.2}}));
  EXPECT_NEAR(half_z0["contact_regime"]["tabor_parameter"].get<double>() / by_hand, 2.0, 1e-9);
}

// The sticking speed bisected on the collision scene: without damping it is the JKR hysteresis
// alone, v_c = √(2 · 0.9355 F_C δ_C / m*), within the first-order error of the step (2.4 % low at the
// default step, docs/physics-notes.md); damping raises it; a head-on collision 5 % below it sticks
// and 5 % above it rebounds. a0/R and U0 over each speed are reported beside it.
TEST(ContactRegime, StickingSpeedIsMeasuredByTheCollisionScene) {
  json undamped_spec = deposition(5.0, 30.0, 1e10);
  undamped_spec["model"] = {{"damping", false}};
  const json undamped = dry(undamped_spec)["contact_regime"];
  EXPECT_NEAR(undamped["sticking_speed_m_s"].get<double>() / undamped["sticking_speed_undamped_m_s"].get<double>(), 1.0, 0.05);

  const json damped = dry(deposition(5.0, 30.0, 1e10))["contact_regime"];
  const double v_s = damped["sticking_speed_m_s"].get<double>();
  EXPECT_GT(v_s, 1.5 * damped["sticking_speed_undamped_m_s"].get<double>());
  EXPECT_GT(damped["a0_over_R"].get<double>(), 0.01);
  EXPECT_LT(damped["a0_over_R"].get<double>(), 0.1);
  EXPECT_NEAR(damped["impact_over_sticking"].get<double>() * v_s,
              damped["impact_over_sticking_undamped"].get<double>() * damped["sticking_speed_undamped_m_s"].get<double>(), 1e-12);
  for (const auto& [factor, sticks] : {std::pair{0.95, true}, std::pair{1.05, false}}) {
    const json r = run_spec({{"scene", "collision"}, {"material", {{"work_of_adhesion_mJ_m2", 30}}},
                             {"particles", {{"radius_um", 5.0}}}, {"model", {{"gravity", false}}},
                             {"collision", {{"velocity_m_s", factor * v_s}}}});
    EXPECT_EQ(r["stuck"].get<bool>(), sticks) << factor << " v_s = " << factor * v_s << " m/s";
  }
}

// The new user's spec: 100 spheres of 1 µm at Ad 5, gravity off, the default 20 r_p box. Before the
// flag it came back phi 0.0086, Z 1.57 from 7 spheres in the slab and analysis_valid true. The dry
// run says it cannot be measured (even a bed at phi 1/8 would be 8.4 r_p tall, less than the two
// 5 r_p margins); the result is a number with analysis_valid false and the reason. 100 spheres in a
// 5 r_p box (the demo's) are predicted measurable.
TEST(Measurability, ThinTenuousBedIsFlaggedBeforeAndAfterTheRun) {
  const json thin = {{"scene", "deposition"},
                     {"particles", {{"count", 100}, {"radius_um", 1}}},
                     {"deposition", {{"adhesion_number", 5}}},
                     {"model", {{"gravity", false}}}};
  const json predicted = dry(thin)["analysis_predicted"];
  EXPECT_FALSE(predicted["valid"].get<bool>()) << predicted.dump();
  EXPECT_NEAR(predicted["loosest_bed_height_radii"].get<double>(), 100 * 4.0 / 3.0 * M_PI / (0.125 * 400), 1e-9);
  EXPECT_NE(predicted["reason"].get<std::string>().find("deposition.box_side_radii"), std::string::npos);

  const json r = run_spec(thin);
  ASSERT_TRUE(r["phi"].is_number()) << r.dump();
  EXPECT_FALSE(r["analysis_valid"].get<bool>()) << r["phi"] << " from " << r["n_in_slab"] << " spheres";
  EXPECT_FALSE(r["analysis_reason"].get<std::string>().empty());

  json demo = thin;
  demo["deposition"]["box_side_radii"] = 5;
  EXPECT_TRUE(dry(demo)["analysis_predicted"]["valid"].get<bool>());
}

// The presets' φ bound was measured on slabs of 65-800 spheres; on 400-sphere beds (slabs of 40-82)
// `standard` and `reference` of one seed differed by 0.022 and 0.031 under a stated 0.02 (docs/
// fidelity.md, the presets against bed size). A result's φ bound is therefore never below the seed
// scatter its slab's count predicts (c φ / √n, c = 1 below φ 0.4): a loose bed of the README demo's
// size (100 spheres, 5 r_p box, Ad 30: φ ≈ 0.25, ~85 in the slab) states that scatter, about 0.03,
// and says why.
TEST(Measurability, ThePhiBoundIsNeverBelowTheSlabsCountScatter) {
  const json demo = {{"scene", "deposition"},
                     {"particles", {{"count", 100}, {"radius_um", 1}}},
                     {"deposition", {{"adhesion_number", 30}, {"box_side_radii", 5}}},
                     {"model", {{"gravity", false}}},
                     {"fidelity", {{"preset", "draft"}}}};
  const json r = run_spec(demo);
  ASSERT_TRUE(r["analysis_valid"].get<bool>()) << r["analysis_reason"];
  const double count_scatter = r["phi_count_error"], bound = r["phi_fidelity_bound"];
  EXPECT_DOUBLE_EQ(bound, std::max(0.02, count_scatter));  // draft's measured bound is 0.02
  EXPECT_GT(count_scatter, 0.02) << "the demo's slab of " << r["n_in_slab"] << " spheres";
  EXPECT_DOUBLE_EQ(r["uncertainty"]["fidelity"]["phi"].get<double>(), bound);
  EXPECT_NE(r["uncertainty"]["fidelity"]["basis"].get<std::string>().find("widened"), std::string::npos);
}

}  // namespace
}  // namespace adh::test
