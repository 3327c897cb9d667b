// The dry run's cost estimate against the paper-scale campaign's own runs (docs/data/reproduction/
// campaign.jsonl: 1000 spheres, 1-50 µm, Ad 0.01-96, each with its spec and measured result). Every
// settled run is estimated as it ran (the time-step factor and stiffness reduction it used set by
// hand, so a run of an older preset table is estimated at its own knobs). The estimate is a planning
// figure: per nominal Ad the median of measured / estimated steps must lie within a factor 2, and
// no single run beyond a factor 5 (docs/fidelity.md "Cost estimate" has the table;
// tests/bench/reproduction/estimate_check.py prints it and refits the constants).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "api/job_spec.hpp"
#include "scene/runner.hpp"

namespace adh::test {
namespace {

using nlohmann::json;

json as_run(json spec, const json& result) {
  const json& used = result["model"]["fidelity"];
  for (const char* knob : {"time_step_factor", "stiffness_reduction"}) {
    if (used.contains(knob) && !spec["fidelity"].contains(knob)) spec["fidelity"][knob] = used[knob];
  }
  return spec;
}

double median(std::vector<double> xs) {
  std::sort(xs.begin(), xs.end());
  const std::size_t n = xs.size();
  return n % 2 ? xs[n / 2] : 0.5 * (xs[n / 2 - 1] + xs[n / 2]);
}

TEST(CostEstimate, FollowsTheCampaignsRunsWithinAFactorTwoAtEveryAd) {
  std::ifstream in(std::string(ADH_SOURCE_DIR) + "/docs/data/reproduction/campaign.jsonl");
  ASSERT_TRUE(in) << "docs/data/reproduction/campaign.jsonl";
  std::map<double, std::vector<double>> ratio_by_ad;  // measured / estimated steps
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const json rec = json::parse(line);
    const json& result = rec["result"];
    if (!result.value("settled", false) || !result.contains("ad") || result["ad"].is_null()) continue;
    const json spec = api::normalize_job_spec(as_run(rec["spec"], result));
    const double estimated = scene::dry_run(spec, 1)["estimate"]["steps"].get<double>();
    const double ratio = result["steps"].get<double>() / estimated;
    EXPECT_GT(ratio, 0.2) << "job " << rec["job_id"] << " at Ad " << result["ad"];
    EXPECT_LT(ratio, 5.0) << "job " << rec["job_id"] << " at Ad " << result["ad"];
    ratio_by_ad[std::round(result["ad"].get<double>() * 1e4) / 1e4].push_back(ratio);
  }
  ASSERT_GE(ratio_by_ad.size(), 9u) << "the campaign's Ad from 0.01 to 96";
  for (const auto& [ad, ratios] : ratio_by_ad) {
    const double m = median(ratios);
    EXPECT_GT(m, 0.5) << "Ad " << ad << ", " << ratios.size() << " runs";
    EXPECT_LT(m, 2.0) << "Ad " << ad << ", " << ratios.size() << " runs";
  }
}

}  // namespace
}  // namespace adh::test
