// The collision scene at the extremes of its parameter space (docs/physics.md): every run ends as a result
// with finite numbers or as a clear refusal, never NaN, and an elastic impact never gains energy.
#include <gtest/gtest.h>

#include <cmath>

#include "physics_helpers.hpp"
#include "scene/scenes.hpp"

namespace adh::test {
namespace {

using nlohmann::json;

enum class Outcome { result, refused };

// Runs one spec; a refusal must be a SpecError naming a field, a result must be all finite.
Outcome run_extreme(const json& raw) {
  json spec;
  try {
    spec = api::normalize_job_spec(raw);
    (void)scene::preflight(spec);
  } catch (const api::SpecError& e) {
    EXPECT_FALSE(e.errors().empty());
    EXPECT_FALSE(e.errors().front().message.empty());
    return Outcome::refused;
  }
  const scene::RunOutcome out = scene::run_job(spec, {});
  EXPECT_EQ(out.status, scene::RunStatus::succeeded) << out.error << " " << raw.dump();
  for (const char* key : {"restitution", "max_overlap_m", "max_tensile_force_N", "kinetic_energy_ratio"}) {
    EXPECT_TRUE(out.result[key].is_number() && std::isfinite(out.result[key].get<double>())) << key << " " << raw.dump();
  }
  EXPECT_LE(out.result["max_overlap_m"].get<double>(), 0.25 * spec["particles"]["radius_um"].get<double>() * 1e-6);
  return Outcome::result;
}

json floor_impact(double v) {
  return {{"scene", "collision"}, {"collision", {{"velocity_m_s", v}, {"target", "floor"}}}};
}

TEST(Extremes, ImpactSpeedRadiusAndAdhesionAtTheirEnds) {
  for (double v : {0.01, 50.0}) {
    for (double r : {0.5, 100.0}) {
      for (double w : {0.0, 100.0}) {
        json s = floor_impact(v);
        s["particles"] = {{"radius_um", r}};
        s["material"] = {{"work_of_adhesion_mJ_m2", w}};
        SCOPED_TRACE(s.dump());
        EXPECT_EQ(run_extreme(s), Outcome::result);
      }
    }
  }
}

TEST(Extremes, MaterialAtItsEnds) {
  // Too soft for JKR at full stiffness is refused with the knob named; everything else runs.
  json soft = floor_impact(1.0);
  soft["material"] = {{"youngs_modulus_Pa", 1e6}};
  EXPECT_EQ(run_extreme(soft), Outcome::refused);
  for (const json& material : {json{{"youngs_modulus_Pa", 1e11}}, json{{"friction_coefficient", 0.0}},
                               json{{"friction_coefficient", 1.0}}, json{{"restitution", 0.05}},
                               json{{"restitution", 1.0}}}) {
    json s = floor_impact(1.0);
    s["material"] = material;
    SCOPED_TRACE(s.dump());
    EXPECT_EQ(run_extreme(s), Outcome::result);
  }
}

TEST(Extremes, ElasticImpactNeverGainsEnergy) {
  for (double v : {0.01, 1.0, 50.0}) {
    for (double r : {0.5, 100.0}) {
      json s = floor_impact(v);
      s["particles"] = {{"radius_um", r}};
      s["model"] = kElastic;
      s["material"] = {{"restitution", 1.0}};
      const json res = run_spec(s);
      EXPECT_LE(res["kinetic_energy_ratio"].get<double>(), 1.0 + 1e-3) << s.dump();
      EXPECT_GT(res["kinetic_energy_ratio"].get<double>(), 0.99) << s.dump();
    }
  }
}

}  // namespace
}  // namespace adh::test
