// `adhpack predict`, `adhpack suggest`, `adhpack sweep --dry-run` and the prediction in
// `adhpack submit --dry-run`, against a real daemon whose ledger holds the soft campaign's runs
// (imported from the bundle tests/bench/reproduction/campaign_bundle.py writes, as a new lab would).
#include "tests/client/cli/cli_helpers.hpp"

#include <gtest/gtest.h>

namespace adh::cli_test {
namespace {
using nlohmann::json;

constexpr const char* kToken = "predict-cli-token";

const json kSpec = {{"scene", "deposition"},
                    {"particles", {{"count", 1000}, {"radius_um", 5.0}}},
                    {"material", {{"youngs_modulus_Pa", 1e8}, {"work_of_adhesion_mJ_m2", 30.0}}},
                    {"deposition", {{"adhesion_number", 10.0}}}};

class PredictCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(temp_dir("PredictCliTest"));
    const fs::path bundle = *dir_ / "campaign";
    const auto made = run("/usr/bin/env", {"python3", ADH_SOURCE_DIR "/tests/bench/reproduction/campaign_bundle.py", bundle.string(), "--sets", "soft"});
    ASSERT_EQ(made.code, 0) << made.err;
    const auto imported = run(ADHPACKD_PATH, {"import", bundle.string(), "--data", (*dir_ / "d" / "store").string()});
    ASSERT_EQ(imported.code, 0) << imported.err;
    daemon_ = new Daemon(*dir_ / "d", kToken);
    daemon_->start(1);
  }
  static void TearDownTestSuite() {
    delete daemon_;
    remove_unless_kept(*dir_, false);
    delete dir_;
  }
  RunResult cli(std::vector<std::string> args) {
    args.insert(args.begin(), {"--url", daemon_->url()});
    return adhpack_in(*dir_, args, {{"ADHPACK_TOKEN", kToken}});
  }
  static std::string write(const std::string& name, const json& j) { return write_json(*dir_, name, j); }
  static inline fs::path* dir_ = nullptr;
  static inline Daemon* daemon_ = nullptr;
};

TEST_F(PredictCliTest, PredictPrintsTheIntervalsTheCoordinatesAndTheNearestRuns) {
  auto r = cli({"predict", write("spec.json", kSpec)});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* says : {"phi  0.", "95 %:", "Ad 9.", "a0/R 0.14", "inside the map", "nearest stored runs"})
    EXPECT_NE(r.out.find(says), std::string::npos) << says << "\n" << r.out;
  const auto j = cli({"--json", "predict", write("spec.json", kSpec)});
  ASSERT_EQ(j.code, 0) << j.err;
  const json p = json::parse(j.out);
  EXPECT_GT(p["phi"]["mean"].get<double>(), 0.2);
  EXPECT_LT(p["phi"]["mean"].get<double>(), 0.4);
  // A spec that fails validation: the daemon's field and range, exit non-zero.
  json bad = kSpec;
  bad["particles"]["radius_um"] = -2;
  const auto b = cli({"predict", write("bad.json", bad)});
  EXPECT_NE(b.code, 0);
  EXPECT_NE(b.err.find("/particles/radius_um"), std::string::npos) << b.err;
}

TEST_F(PredictCliTest, SubmitAndSweepDryRunsShowThePredictionAndQueueNothing) {
  auto r = cli({"submit", write("spec.json", kSpec), "--dry-run"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("expected phi 0."), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("the run would take"), std::string::npos) << r.err;
  const json sweep = {{"base", kSpec}, {"axes", {{"adhesion_number", {3.0, 30.0}}, {"replicas", 2}}}};
  r = cli({"sweep", write("sweep.json", sweep), "--dry-run"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("EXPECTED_PHI"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("4 jobs, expected"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nothing was queued"), std::string::npos) << r.err;
  const auto listed = cli({"--json", "list"});
  ASSERT_EQ(listed.code, 0) << listed.err;
  for (const auto& job : json::parse(listed.out)) EXPECT_NE(job.value("state", ""), "queued") << "a dry run queued " << job.dump();
}

TEST_F(PredictCliTest, SuggestPrintsPointsAndSubmitsThemAsOneSweep) {
  auto r = cli({"suggest", "--n", "2", "--radius-um", "5", "--ad-min", "1", "--ad-max", "100", "--replicas", "1"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("YOUNGS_MODULUS_PA"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("--submit"), std::string::npos) << r.err;
  r = cli({"suggest", "--n", "2", "--radius-um", "5", "--ad-min", "1", "--ad-max", "100", "--replicas", "1", "--submit"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("submitted sweep"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("of 2 jobs"), std::string::npos) << r.out;
  for (const auto& job : json::parse(cli({"--json", "list"}).out))
    if (job.value("state", "") == "queued" || job.value("state", "") == "running") cli({"cancel", std::to_string(job["id"].get<int>())});
  r = cli({"suggest", "--ad-min", "10", "--ad-max", "1"});
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("ad_min"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace adh::cli_test
