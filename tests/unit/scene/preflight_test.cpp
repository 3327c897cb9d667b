// The scenes' preflight: a spec the schema accepts but the engine would refuse is refused before
// it runs, naming the knob to turn.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "api/job_spec.hpp"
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

}  // namespace
}  // namespace adh::scene
