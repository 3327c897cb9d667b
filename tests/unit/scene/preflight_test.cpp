// The scenes' preflight: a spec the schema accepts but the engine would refuse is refused before
// it runs, naming the knob to turn.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "api/job_spec.hpp"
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

}  // namespace
}  // namespace adh::scene
