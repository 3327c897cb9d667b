// Depositions at the extremes of the parameter space (issue 7): Ad from 1e-3 to 1e3, r_p from 0.5 to
// 100 µm, U0 from 0.01 to 50 m/s, w from 0 to 100 mJ/m², E from 1e6 to 1e11 Pa, μ from 0 to 1 and e
// from 0.05 to 1, one at a time around a small draft bed. Every run ends settled, or unsettled at its
// simulated-time cap and saying so, or is refused before it starts with the field named; none fails
// in flight (NaN, a sphere through the floor, a runaway overlap). A draft preset never refuses a spec
// that is valid at full stiffness.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <cstdio>
#include <string>

#include "../validation/physics_helpers.hpp"
#include "tests/support/fidelity_study.hpp"
#include "scene/fidelity.hpp"
#include "scene/runner.hpp"
#include "scene/scenes.hpp"

namespace adh::test {
namespace {

using nlohmann::json;

// 20 spheres of 1 µm from a φ0 = 0.2 column in a 5 r_p box: a bed of a few layers in about a second.
json tiny_bed() {
  return {{"scene", "deposition"},
          {"seed", 3},
          {"particles", {{"count", 20}, {"radius_um", 1}}},
          {"deposition", {{"adhesion_number", 10}, {"box_side_radii", 5}, {"insertion", "column"}, {"initial_volume_fraction", 0.2}}},
          {"model", {{"gravity", false}}},
          {"fidelity", {{"preset", "draft"}}}};
}

enum class Outcome { settled, capped, refused };

// Caps the run at a few fall times (bouncy beds at Ad ≪ 1 ring for long), runs it, and checks that
// it ended in one of the three clear ways.
Outcome run_extreme(json raw) {
  json spec;
  json before;
  try {
    spec = api::normalize_job_spec(raw);
    before = scene::dry_run(spec, 1);
  } catch (const api::SpecError& e) {
    EXPECT_FALSE(e.errors().empty());
    EXPECT_FALSE(e.errors().front().pointer.empty()) << e.what();  // the field to change
    return Outcome::refused;
  }
  // No preset may stretch JKR (a gravity warning is the physics of a tall column of large spheres,
  // a Tabor parameter below 1 that of the material itself, physics.md (2.10)).
  for (const auto& w : before["warnings"]) {
    const std::string text = w.get<std::string>();
    EXPECT_TRUE(text.rfind("gravity:", 0) == 0 || text.rfind("Tabor parameter", 0) == 0) << "a draft preset stretched JKR: " << w;
  }
  spec["deposition"]["max_sim_time_s"] = 4.0 * before["estimate"]["sim_time_s"].get<double>();
  const scene::RunOutcome out = scene::run_job(spec, {});
  EXPECT_EQ(out.status, scene::RunStatus::succeeded) << out.error;
  if (out.status != scene::RunStatus::succeeded) return Outcome::capped;
  const json& res = out.result;
  EXPECT_TRUE(std::isfinite(res["kinetic_energy_J"].get<double>()));
  if (res["analysis_valid"].get<bool>()) {
    EXPECT_GT(res["phi"].get<double>(), 0.0);
    EXPECT_LT(res["phi"].get<double>(), 0.7405);  // below FCC
    EXPECT_GE(res["z_mean"].get<double>(), 0.0);
  }
  const std::string what = raw["particles"].dump() + raw["deposition"].dump() + raw.value("material", json::object()).dump();
  std::printf("%s: %s after %.3g steps, phi %s, Z %s\n", what.c_str(),
              res["settled"].get<bool>() ? "settled" : "capped", res["steps"].get<double>(), res["phi"].dump().c_str(),
              res["z_mean"].dump().c_str());
  EXPECT_LE(res["spheres_outside_bed"].get<std::size_t>(), res["particle_count"].get<std::size_t>());
  if (res["settled"].get<bool>()) return Outcome::settled;
  EXPECT_TRUE(res["settled_reason"].is_string());
  return Outcome::capped;
}

// A run stopped by its cap says how many spheres were not yet in the bed, and which field runs it on:
// stopped a few steps after release, not one of the column's spheres has reached the floor.
TEST(DepositionExtremes, ACappedRunCountsTheSpheresNotYetInTheBed) {
  json spec = api::normalize_job_spec(tiny_bed());
  spec["deposition"]["max_sim_time_s"] = 1e-9;
  const scene::RunOutcome out = scene::run_job(spec, {});
  ASSERT_EQ(out.status, scene::RunStatus::succeeded) << out.error;
  const json& res = out.result;
  EXPECT_FALSE(res["settled"].get<bool>());
  EXPECT_EQ(res["spheres_outside_bed"].get<std::size_t>(), 20u);
  const std::string why = res["settled_reason"].get<std::string>();
  EXPECT_NE(why.find("with 20 of 20 spheres not yet in the bed"), std::string::npos) << why;
  EXPECT_NE(why.find("deposition.max_sim_time_s"), std::string::npos) << why;
}

json with(json spec, const char* pointer, double value) {
  spec[json::json_pointer(pointer)] = value;
  return spec;
}

TEST(DepositionExtremes, AdhesionNumberFrom1e3Down1e3Up) {
  for (double ad : {1e-3, 1e3}) {
    SCOPED_TRACE(ad);
    EXPECT_NE(run_extreme(with(tiny_bed(), "/deposition/adhesion_number", ad)), Outcome::refused);
  }
}

TEST(DepositionExtremes, RadiusFromHalfAMicronTo100Microns) {
  EXPECT_NE(run_extreme(with(tiny_bed(), "/particles/radius_um", 0.5)), Outcome::refused);
  json big = with(tiny_bed(), "/particles/radius_um", 100);
  big["model"]["gravity"] = true;  // Fr ~ 1 at this size: gravity matters
  EXPECT_NE(run_extreme(big), Outcome::refused);
}

TEST(DepositionExtremes, ImpactSpeedFrom1cmPerSecondTo50mPerSecond) {
  for (double u0 : {0.01, 50.0}) {
    SCOPED_TRACE(u0);
    json s = tiny_bed();
    s["particles"]["radius_um"] = 5;
    s["deposition"].erase("adhesion_number");
    s["deposition"]["velocity_m_s"] = u0;
    EXPECT_NE(run_extreme(s), Outcome::refused);
  }
}

TEST(DepositionExtremes, WorkOfAdhesionFromZeroTo100) {
  json dry = tiny_bed();  // w = 0: Ad is 0, so the speed is given
  dry["material"]["work_of_adhesion_mJ_m2"] = 0;
  dry["deposition"].erase("adhesion_number");
  dry["deposition"]["velocity_m_s"] = 1.0;
  EXPECT_NE(run_extreme(dry), Outcome::refused);
  EXPECT_NE(run_extreme(with(tiny_bed(), "/material/work_of_adhesion_mJ_m2", 100)), Outcome::refused);
}

TEST(DepositionExtremes, StiffnessFrom1e6To1e11) {
  // 1 MPa is too soft for JKR at full stiffness (a0/R > 0.3): refused, the modulus named.
  const json soft = api::normalize_job_spec(with(tiny_bed(), "/material/youngs_modulus_Pa", 1e6));
  try {
    (void)scene::dry_run(soft, 1);
    ADD_FAILURE() << "a0/R > 0.3 was not refused";
  } catch (const api::SpecError& e) {
    EXPECT_EQ(e.errors().front().pointer, "/material/youngs_modulus_Pa") << e.what();
  }
  EXPECT_NE(run_extreme(with(tiny_bed(), "/material/youngs_modulus_Pa", 1e11)), Outcome::refused);
}

TEST(DepositionExtremes, FrictionAndRestitutionAtTheirEnds) {
  for (const auto& [pointer, value] : {std::pair{"/material/friction_coefficient", 0.0},
                                       std::pair{"/material/friction_coefficient", 1.0},
                                       std::pair{"/material/restitution", 0.05}, std::pair{"/material/restitution", 1.0}}) {
    SCOPED_TRACE(std::string(pointer) + " = " + std::to_string(value));
    EXPECT_NE(run_extreme(with(tiny_bed(), pointer, value)), Outcome::refused);
  }
}

TEST(DepositionExtremes, AnExplicitReductionThatBreaksJkrIsRefusedNamingTheKnob) {
  json s = tiny_bed();
  s["fidelity"] = {{"preset", "draft"}, {"stiffness_reduction", 1e-6}};  // a0/R ≈ 0.84
  try {
    (void)scene::dry_run(api::normalize_job_spec(s), 1);
    ADD_FAILURE() << "not refused";
  } catch (const api::SpecError& e) {
    EXPECT_EQ(e.errors().front().pointer, "/fidelity/stiffness_reduction") << e.what();
  }
}

}  // namespace
}  // namespace adh::test

namespace adh::test {
namespace {

// The preset's measured bound travels with the result (docs/fidelity.md); a knob set by hand to
// another value than the preset's voids it (a reduction set by hand always does).
TEST(DepositionUncertainty, PresetBoundAppliesOnlyToThePresetsOwnKnobs) {
  json spec = tiny_bed();
  spec["deposition"]["max_sim_time_s"] = 1e-7;  // a few hundred steps: only the result's shape matters
  const json preset = run_spec(spec);
  EXPECT_TRUE(preset["uncertainty"]["fidelity"]["applies"].get<bool>());
  const scene::ErrorBound draft = scene::preset_error_bound("draft");  // tied to the study below
  // φ's bound is the preset's unless the slab's count scatter is larger (a 20-sphere bed: see
  // Measurability.ThePhiBoundIsNeverBelowTheSlabsCountScatter).
  const double count_scatter = preset["phi_count_error"].is_number() ? preset["phi_count_error"].get<double>() : 0.0;
  EXPECT_DOUBLE_EQ(preset["uncertainty"]["fidelity"]["phi"].get<double>(), std::max(draft.phi, count_scatter));
  EXPECT_DOUBLE_EQ(preset["uncertainty"]["fidelity"]["z_mean"].get<double>(), draft.z_mean);
  EXPECT_TRUE(preset["uncertainty"]["statistical"]["phi"].is_null());  // one run, no replicas
  EXPECT_EQ(preset["model"]["fidelity"]["particle_count"], 20);        // every knob recorded
  // A knob written out at the preset's own value is still the preset's; another value is not.
  const scene::PresetKnobs knobs = scene::preset_knobs("draft");
  json same = spec;
  same["fidelity"]["time_step_factor"] = knobs.time_step_factor;
  same["fidelity"]["rest_energy_fraction"] = knobs.rest_energy_fraction;
  same["fidelity"]["adaptive_time_step"] = knobs.adaptive_time_step;
  EXPECT_TRUE(scene::preflight(api::normalize_job_spec(same)).params.fidelity.knobs_from_preset);
  for (const auto& [knob, other] : {std::pair<const char*, json>{"time_step_factor", 0.5 * knobs.time_step_factor},
                                    {"rest_energy_fraction", 10.0 * knobs.rest_energy_fraction},
                                    {"adaptive_time_step", !knobs.adaptive_time_step}}) {
    json changed = same;
    changed["fidelity"][knob] = other;
    EXPECT_FALSE(scene::preflight(api::normalize_job_spec(changed)).params.fidelity.knobs_from_preset) << knob;
  }
  spec["fidelity"]["stiffness_reduction"] = 0.1;
  const json by_hand = run_spec(spec);
  EXPECT_FALSE(by_hand["uncertainty"]["fidelity"]["applies"].get<bool>());
  EXPECT_TRUE(by_hand["uncertainty"]["fidelity"]["phi"].is_null());
  EXPECT_TRUE(by_hand["phi_fidelity_bound"].is_null());
  EXPECT_EQ(by_hand["model"]["fidelity"]["stiffness_reduction_source"], "spec");
}

// The presets' error bounds are the fidelity study's largest |Δφ| and |ΔZ| against the
// full-stiffness, half-step reference on the same beds, rounded up (docs/fidelity.md): recomputed
// from the study's own runs (docs/data/fidelity/study.jsonl), so a bound in the code or in the
// documentation's table that drifts from its data, or data that outgrow their bound, fail.
TEST(DepositionUncertainty, PresetBoundsAreTheStudysLargestDifferencesRoundedUp) {
  const auto study = study_bounds(ADH_SOURCE_DIR);
  const auto documented = documented_bounds(ADH_SOURCE_DIR);
  for (const char* preset : {"draft", "standard", "reference"}) {
    SCOPED_TRACE(preset);
    ASSERT_TRUE(study.count(preset));
    const StudyBound& s = study.at(preset);
    EXPECT_EQ(s.pairs + s.unsettled, 12);  // every bed of the study
    EXPECT_LE(s.unsettled, 1);
    const scene::ErrorBound b = scene::preset_error_bound(preset);
    EXPECT_NEAR(b.phi, s.phi, 1e-12);
    EXPECT_NEAR(b.z_mean, s.z_mean, 1e-12);
    ASSERT_TRUE(documented.count(preset)) << "docs/fidelity.md's presets table has no row for it";
    EXPECT_NEAR(documented.at(preset).phi, s.phi, 1e-12);
    EXPECT_NEAR(documented.at(preset).z_mean, s.z_mean, 1e-12);
  }
}

}  // namespace
}  // namespace adh::test
