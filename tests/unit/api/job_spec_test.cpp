// The job-spec boundary: every bad field is named with its allowed range, defaults fill the
// canonical form, and the hash is insensitive to how a spec was written.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "api/job_spec.hpp"

namespace adh::api {
namespace {

using nlohmann::json;

std::vector<FieldError> errors_of(const json& raw) {
  try {
    normalize_job_spec(raw);
  } catch (const SpecError& e) {
    return e.errors();
  }
  return {};
}

bool names(const std::vector<FieldError>& errors, const std::string& pointer, const std::string& word) {
  for (const auto& e : errors) {
    if (e.pointer == pointer && e.message.find(word) != std::string::npos) return true;
  }
  return false;
}

// The inlet is the default; its flux is given once (a rate or the stream's solid fraction, the
// default fraction when neither), and each protocol refuses the other's fields by name.
TEST(JobSpec, InsertionProtocolsKeepTheirOwnFields) {
  const json base = {{"scene", "deposition"}, {"deposition", {{"adhesion_number", 10}}}};
  const json spec = normalize_job_spec(base);
  EXPECT_EQ(spec["deposition"]["insertion"], "inlet");
  EXPECT_EQ(spec["deposition"]["inlet_volume_fraction"], kDefaultInletVolumeFraction);
  EXPECT_EQ(spec["deposition"]["inlet_height_radii"], 10.0);
  EXPECT_FALSE(spec["deposition"].contains("initial_volume_fraction"));

  json rate = base;
  rate["deposition"]["arrival_rate_per_s"] = 1e5;
  EXPECT_FALSE(normalize_job_spec(rate)["deposition"].contains("inlet_volume_fraction"));
  rate["deposition"]["inlet_volume_fraction"] = 0.01;
  EXPECT_TRUE(names(errors_of(rate), "/deposition", "not both"));

  json phi0 = base;
  phi0["deposition"]["initial_volume_fraction"] = 0.05;
  EXPECT_TRUE(names(errors_of(phi0), "/deposition/initial_volume_fraction", "column"));

  json column = base;
  column["deposition"]["insertion"] = "column";
  const json col = normalize_job_spec(column);
  EXPECT_EQ(col["deposition"]["initial_volume_fraction"], 0.05);
  EXPECT_FALSE(col["deposition"].contains("inlet_height_radii"));
  column["deposition"]["inlet_height_radii"] = 20;
  EXPECT_TRUE(names(errors_of(column), "/deposition/inlet_height_radii", "inlet"));

  json low = base;
  low["deposition"]["inlet_height_radii"] = 2;
  EXPECT_TRUE(names(errors_of(low), "/deposition/inlet_height_radii", "[4, 1000]"));
}

TEST(JobSpec, OutOfRangeNamesTheFieldAndTheRange) {
  const auto errors = errors_of({{"scene", "collision"}, {"collision", {{"velocity_m_s", 1}}}, {"particles", {{"radius_um", 5000}}}});
  EXPECT_TRUE(names(errors, "/particles/radius_um", "1000")) << errors.size();
}

// 1e-300 where a positive number is asked for was accepted and estimated at 1e291-1e299 s (one such
// collision ran 178 M steps holding its worker): each field has a physical lower bound, named with it.
TEST(JobSpec, AbsurdlySmallPositiveValuesAreRefusedWithTheirLowerBound) {
  const json deposition = {{"scene", "deposition"}, {"deposition", {{"adhesion_number", 10}}}};
  struct Case { json raw; const char* pointer; const char* bound; };
  const Case cases[] = {
      {{{"scene", "collision"}, {"collision", {{"velocity_m_s", 1e-300}}}}, "/collision/velocity_m_s", "0.001"},
      {{{"scene", "deposition"}, {"deposition", {{"velocity_m_s", 1e-300}}}}, "/deposition/velocity_m_s", "0.001"},
      {{{"scene", "deposition"}, {"deposition", {{"adhesion_number", 10}, {"arrival_rate_per_s", 1e-300}}}},
       "/deposition/arrival_rate_per_s", "1"},
      {{{"scene", "collision"}, {"collision", {{"velocity_m_s", 1}}}, {"fidelity", {{"time_step_s", 1e-300}}}},
       "/fidelity/time_step_s", "1e-13"},
      {{{"scene", "collision"}, {"collision", {{"velocity_m_s", 1}}}, {"fidelity", {{"time_step_factor", 1e-300}}}},
       "/fidelity/time_step_factor", "0.01"},
      {{{"scene", "deposition"}, {"deposition", {{"adhesion_number", 10}}},
        {"fidelity", {{"adaptive_time_step", true}, {"adaptive_crossing_fraction", 1e-300}}}},
       "/fidelity/adaptive_crossing_fraction", "0.001"},
  };
  for (const auto& c : cases) EXPECT_TRUE(names(errors_of(c.raw), c.pointer, c.bound)) << c.raw.dump();
  EXPECT_TRUE(errors_of(deposition).empty());
}

TEST(JobSpec, UnknownFieldIsPointedAt) {
  const auto errors = errors_of({{"scene", "collision"}, {"collision", {{"velocity_m_s", 1}}}, {"material", {{"bogus", 1}}}});
  EXPECT_TRUE(names(errors, "/material/bogus", "unknown field"));
  EXPECT_TRUE(names(errors, "/material/bogus", "youngs_modulus_Pa"));
}

TEST(JobSpec, WrongTypeAndMissingSectionAreErrors) {
  EXPECT_FALSE(errors_of({{"scene", "collision"}, {"collision", {{"velocity_m_s", "fast"}}}}).empty());
  EXPECT_TRUE(names(errors_of({{"scene", "collision"}}), "/collision", "velocity_m_s"));
  EXPECT_TRUE(names(errors_of({{"scene", "deposition"}}), "/deposition", "exactly one"));
  EXPECT_TRUE(names(errors_of({{"scene", "pull_off"}, {"collision", {{"velocity_m_s", 1}}}}), "/collision", "applies to"));
}

TEST(JobSpec, DefaultsFillTheCanonicalFormAndTheHashIgnoresSpelling) {
  const json a = normalize_job_spec({{"scene", "collision"}, {"collision", {{"velocity_m_s", 1}}}});
  const json b = normalize_job_spec(
      {{"scene", "collision"}, {"collision", {{"velocity_m_s", 1.0}, {"target", "sphere"}}}, {"particles", {{"radius_um", 5.0}}},
       {"label", "free text"}});
  EXPECT_EQ(a["material"]["youngs_modulus_Pa"], 1e10);
  EXPECT_EQ(a["fidelity"]["preset"], "reference");
  EXPECT_EQ(spec_hash(a, "v"), spec_hash(b, "v"));
  EXPECT_NE(spec_hash(a, "v"), spec_hash(a, "w"));  // the code version is part of the identity
}

}  // namespace
}  // namespace adh::api
