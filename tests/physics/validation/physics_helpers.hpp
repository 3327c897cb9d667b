#pragma once
// Helpers shared by the physics tests: build a spec, run it through the same entry point the
// daemon and `adhpackd run` use, and fail loudly when the run did not succeed.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "api/job_spec.hpp"
#include "scene/runner.hpp"

namespace adh::test {

inline nlohmann::json run_spec(const nlohmann::json& raw) {
  const nlohmann::json spec = api::normalize_job_spec(raw);
  const scene::RunOutcome out = scene::run_job(spec, {});
  EXPECT_EQ(out.status, scene::RunStatus::succeeded) << out.error << "\n" << raw.dump();
  return out.result;
}

// A head-on collision of two 5 µm spheres of the default material.
inline nlohmann::json collision_spec(double velocity_m_s, nlohmann::json model, nlohmann::json material = nlohmann::json::object()) {
  return {{"scene", "collision"},
          {"collision", {{"velocity_m_s", velocity_m_s}}},
          {"model", std::move(model)},
          {"material", std::move(material)}};
}

inline const nlohmann::json kElastic = {{"adhesion", false}, {"damping", false}, {"sliding", false},
                                        {"twisting", false}, {"rolling", false}, {"gravity", false}};

}  // namespace adh::test
