// The scenes' preflight: a spec the schema accepts but the engine would refuse is refused before
// it runs, naming the knob to turn.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>

#include "api/job_spec.hpp"
#include "contact/damping.hpp"
#include "scene/scene_params.hpp"
#include "scene/scenes.hpp"

namespace adh::scene {
namespace {

using nlohmann::json;
using api::normalize_job_spec;
using api::SpecError;

TEST(Preflight, TooSoftForJkrIsRefusedBeforeRunning) {
  // E = 1e5 Pa: a0/R ≈ 1.5 at full stiffness, beyond JKR's small-contact assumption.
  const json spec = normalize_job_spec(
      {{"scene", "collision"}, {"collision", {{"velocity_m_s", 1}}}, {"material", {{"youngs_modulus_Pa", 1e5}}}});
  try {
    preflight(spec);
    FAIL() << "expected a refusal";
  } catch (const SpecError& e) {
    EXPECT_EQ(e.errors().front().pointer, "/material/youngs_modulus_Pa");  // full stiffness: the modulus is the knob
    EXPECT_NE(e.errors().front().message.find("0.3"), std::string::npos);
  }
}

// draft's speed rule (docs/physics.md (7.3)): λ is the largest in [1e-2, 1] at which the adaptive
// step's coarsest rung is 12 times the reference preset's step of the same spec. At 1 µm, w = 30,
// Ad 3 full stiffness already gives that; at Ad 50 the rung must be coarsened, and the chosen λ puts
// it at 12 × the reference's step (relative 1e-4) while a 1 % stiffer λ falls short. With a knob set
// by hand the rule is off and λ is the nominal 1e-2, raised by the validity guard (0.043 here).
json deposition_at(double ad, json fidelity) {
  return normalize_job_spec({{"scene", "deposition"},
                             {"particles", {{"count", 1000}, {"radius_um", 1.0}}},
                             {"model", {{"gravity", false}}},
                             {"deposition", {{"adhesion_number", ad}}},
                             {"fidelity", fidelity}});
}

TEST(Preflight, DraftReducesOnlyAsFarAsItsSpeedNeeds) {
  const Preflight easy = preflight(deposition_at(3.0, {{"preset", "draft"}}));
  EXPECT_DOUBLE_EQ(easy.params.fidelity.stiffness_reduction, 1.0);
  EXPECT_EQ(easy.params.fidelity.stiffness_reduction_source, "speed rule");

  const Preflight hard = preflight(deposition_at(50.0, {{"preset", "draft"}}));
  const Preflight ref = preflight(deposition_at(50.0, {{"preset", "reference"}}));
  const double lambda = hard.params.fidelity.stiffness_reduction;
  EXPECT_GT(lambda, 0.05);
  EXPECT_LT(lambda, 0.5);
  EXPECT_EQ(hard.params.fidelity.stiffness_reduction_source, "speed rule");
  const double wanted_s = preset_knobs("draft").rung_over_reference * ref.time_step.dt_s;
  EXPECT_NEAR(hard.time_step.adaptive_max_s / wanted_s, 1.0, 1e-4);
  SceneParams stiffer = hard.params;
  stiffer.fidelity.stiffness_reduction = 1.01 * lambda;
  EXPECT_LT(choose_time_step(stiffer, compose_model(stiffer), hard.impact_speed_m_s).adaptive_max_s, wanted_s);

  const Preflight by_hand = preflight(deposition_at(50.0, {{"preset", "draft"}, {"rest_energy_fraction", 1e-7}}));
  EXPECT_FALSE(by_hand.params.fidelity.knobs_from_preset);
  EXPECT_EQ(by_hand.params.fidelity.stiffness_reduction_source, "validity guard");
  EXPECT_LT(by_hand.params.fidelity.stiffness_reduction, lambda);
}

// The dashpot bound, docs/physics.md (3.4): no step of the fixed rule and no rung of the adaptive
// ladder is above kDashpotStepFraction · m_t / η_T, across the material space a user may give
// (restitution 0.1-0.9, E 1e8-1e10 Pa, 1-50 um, Ad 1-96, every preset). Before the bound, the default
// preset's coarsest rung for the LAMMPS peer's material (5 um, E 1e8 Pa, w 30 mJ/m^2, e 0.3, Ad 96)
// was 5.47e-8 s = 0.98 m_t / η_T, and its bed came out twice as dense as the fixed step's.
json material_at(double restitution, double youngs_Pa, double radius_um, double ad, const char* preset) {
  return normalize_job_spec({{"scene", "deposition"},
                             {"particles", {{"count", 1000}, {"radius_um", radius_um}}},
                             {"material", {{"youngs_modulus_Pa", youngs_Pa}, {"restitution", restitution}}},
                             {"deposition", {{"adhesion_number", ad}}},
                             {"fidelity", {{"preset", preset}}}});
}

TEST(Preflight, NoStepOrRungIsAboveTheDashpotBound) {
  int cases = 0;
  for (double e : {0.1, 0.3, 0.5, 0.9})
    for (double youngs : {1e8, 1e9, 1e10})
      for (double r : {1.0, 5.0, 50.0})
        for (double ad : {1.0, 96.0})
          for (const char* preset : {"draft", "standard", "reference"}) {
            Preflight p;
            try {
              p = preflight(material_at(e, youngs, r, ad, preset));
            } catch (const SpecError&) {
              continue;  // refused (a0/R > 0.3 at the softest E and smallest r): nothing runs
            }
            ++cases;
            const double bound = kDashpotStepFraction * p.time_step.dashpot_time_s * (1.0 + 1e-12);
            ASSERT_TRUE(std::isfinite(bound)) << "damping is on by default";
            EXPECT_LE(p.time_step.dt_s, bound) << "e " << e << " E " << youngs << " r " << r << " Ad " << ad << " " << preset;
            EXPECT_LE(p.time_step.adaptive_max_s, bound) << "e " << e << " E " << youngs << " r " << r << " Ad " << ad << " " << preset;
          }
  EXPECT_GT(cases, 150);
}

TEST(Preflight, TheDefaultPresetsCoarsestRungForTheLammpsPeerHoldsItsDashpot) {
  const Preflight p = preflight(material_at(0.3, 1e8, 5.0, 96.0, "standard"));
  // m_t / η_T of the resting contact, by hand: a0, η_N = α √(2 m* (4/3) E* a0), m_t = (2/7) m*.
  const auto& c = p.model.sphere;
  const double a0 = c.jkr.s.zero_load_radius_m, m_star = c.geometry.mass_kg;
  const double eta = contact::tsuji_alpha(0.3) * std::sqrt(2.0 * m_star * 4.0 / 3.0 * c.geometry.modulus_Pa * a0);
  EXPECT_NEAR(p.time_step.dashpot_time_s / (2.0 / 7.0 * m_star / eta), 1.0, 1e-9);
  EXPECT_NEAR(p.time_step.adaptive_max_s / (kDashpotStepFraction * p.time_step.dashpot_time_s), 1.0, 1e-12);
  EXPECT_LT(p.time_step.adaptive_max_s, 3e-8);  // was 5.47e-8 s, 0.4 of the Rayleigh time
  // The campaign's material (E 1e10 Pa, e 0.5): the bound is far above its steps, which stay as they were.
  const Preflight campaign = preflight(material_at(0.5, 1e10, 5.0, 96.0, "standard"));
  EXPECT_LT(campaign.time_step.adaptive_max_s, 0.6 * kDashpotStepFraction * campaign.time_step.dashpot_time_s);
  EXPECT_EQ(campaign.time_step.limited_by, "neck resolution");
}

TEST(Preflight, AnExplicitStepAboveTheDashpotTimeIsRefused) {
  const Preflight p = preflight(material_at(0.1, 1e8, 5.0, 96.0, "reference"));
  json spec = material_at(0.1, 1e8, 5.0, 96.0, "reference");
  spec["fidelity"]["time_step_s"] = 1.05 * p.time_step.dashpot_time_s;
  try {
    preflight(spec);
    FAIL() << "expected a refusal";
  } catch (const SpecError& e) {
    EXPECT_EQ(e.errors().front().pointer, "/fidelity/time_step_s");
    EXPECT_NE(e.errors().front().message.find("dashpot"), std::string::npos) << e.errors().front().message;
  }
}

// An Ad whose nominal U0 is below the 1 mm/s that velocity_m_s must reach: refused at the field,
// with the largest Ad this material allows (1000 um, w 1 mJ/m^2: Ad 1e6 gives 1.4e-5 m/s, at most Ad 200).
TEST(Preflight, AnAdWhoseSpeedIsBelowAMillimetrePerSecondIsRefused) {
  const json spec = normalize_job_spec({{"scene", "deposition"},
                                        {"particles", {{"radius_um", 1000}}},
                                        {"material", {{"work_of_adhesion_mJ_m2", 1}}},
                                        {"deposition", {{"adhesion_number", 1e6}}}});
  try {
    preflight(spec);
    FAIL() << "expected a refusal";
  } catch (const SpecError& e) {
    EXPECT_EQ(e.errors().front().pointer, "/deposition/adhesion_number");
    EXPECT_NE(e.errors().front().message.find("at most Ad = 200"), std::string::npos) << e.errors().front().message;
  }
}

}  // namespace
}  // namespace adh::scene
