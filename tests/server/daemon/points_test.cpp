// GET /v1/points against a real `adhpackd` on a ledger written through the store's own import
// path before it starts: the stored depositions grouped by (r_p, w, Ad) as a sweep groups its
// replicas (mean, standard error over two or more, the largest fidelity bound among those that
// have one, both in quadrature as the plots' error bar), one column per field and a point's
// values at one index, sorted by r_p, w and Ad; the results filters; runs without φ or Z counted
// as left out, other scenes not read; 400 problem+json naming the parameter and its range.
#include "tests/server/daemon/daemon_fixture.hpp"

#include "server/store/ledger.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <cmath>
#include <optional>
#include <string>

namespace adh::test {
namespace {
using nlohmann::json;
namespace fs = std::filesystem;

struct StoredRun {
  double radius_um, w, ad;
  std::optional<double> phi, z, phi_bound, z_bound;
  std::string preset = "draft";
  bool settled = true;
  std::string scene = "deposition";
};

store::ImportedRun imported(const StoredRun& r, int n) {
  json spec = {{"scene", r.scene}, {"seed", n}, {"fidelity", {{"preset", r.preset}}}};
  if (r.scene == "deposition")
    spec.update({{"particles", {{"radius_um", r.radius_um}}}, {"material", {{"work_of_adhesion_mJ_m2", r.w}}},
                 {"deposition", {{"adhesion_number", r.ad}}}});
  json result = {{"ad", r.ad}, {"settled", r.settled}};
  if (r.phi) result["phi"] = *r.phi;
  if (r.z) result["z_mean"] = *r.z;
  // A run whose knobs were set by hand has no bound: null, as the runner writes it.
  result["phi_fidelity_bound"] = r.phi_bound ? json(*r.phi_bound) : json(nullptr);
  result["z_fidelity_bound"] = r.z_bound ? json(*r.z_bound) : json(nullptr);
  store::ImportedRun run;
  run.job = {spec, "points-test-" + std::to_string(n), n, "points-test", r.scene};
  run.result = result;
  run.created_at = run.finished_at = 1.8e9 + n;
  run.origin = {{"host", "points-test"}, {"job_id", n}};
  return run;
}

class PointsTest : public DaemonFixture {
 protected:
  Daemon& start_with(const std::vector<StoredRun>& runs) {
    spdlog::set_level(spdlog::level::warn);  // the new ledger's migrations, one line each
    fs::create_directories(dir_ / "data" / "snapshots");
    {
      store::Store s(dir_ / "data" / "adhpack.sqlite");
      std::vector<store::ImportedRun> rows;
      for (std::size_t i = 0; i < runs.size(); ++i) rows.push_back(imported(runs[i], static_cast<int>(i) + 1));
      s.import_runs(rows, dir_ / "data" / "snapshots");
    }
    return start_on(dir_ / "data", 1);
  }
};

// The ledger of the tests below (job ids in this order, from 1).
const std::vector<StoredRun> kRuns = {
    {5, 30, 10, 0.50, 4.0, 0.035, 0.2},                   // 1-3: three replicas,
    {5, 30, 10, 0.52, 4.2, 0.035, 0.2, "draft", false},   //   one not settled
    {5, 30, 10, 0.54, 4.4, 0.035, 0.2},                   //
    {5, 30, 1, 0.60, 5.0, 0.035, 0.2, "reference"},       // 4: one replica, its bound alone
    {1, 30, 10, 0.40, 3.0, std::nullopt, std::nullopt},   // 5: knobs by hand, one run: no error
    {1, 30, 100, 0.30, 2.5, 0.02, 0.1},                   // 6-7: two replicas, one without a bound:
    {1, 30, 100, 0.34, 2.7, std::nullopt, std::nullopt},  //   the bound of the other
    {1, 30, 3, std::nullopt, std::nullopt, 0.02, 0.1},    // 8: no φ or Z (the bed not measured)
    {0, 0, 0, std::nullopt, std::nullopt, {}, {}, "draft", true, "collision"},  // 9: not a deposition
};

TEST_F(PointsTest, GroupsTheReplicasOfEachPointInColumnsSortedByRadiusWAndAd) {
  auto& d = start_with(kRuns);
  const auto r = d.get("/v1/points");
  ASSERT_EQ(r.status, 200) << r.body;
  const json a = json::parse(r.body);
  EXPECT_EQ(a["count"], 4);
  EXPECT_EQ(a["runs"], 7);
  EXPECT_EQ(a["left_out"], 1) << "the deposition without φ and Z";
  EXPECT_EQ(a["truncated"], false);
  const json& p = a["points"];
  for (const auto& [name, column] : p.items()) EXPECT_EQ(column.size(), 4u) << name;
  EXPECT_EQ(p["radius_um"], json({1, 1, 5, 5}));
  EXPECT_EQ(p["ad"], json({10, 100, 1, 10}));
  EXPECT_EQ(p["work_of_adhesion_mJ_m2"], json({30, 30, 30, 30}));
  EXPECT_EQ(p["job_ids"], json({{5}, {6, 7}, {4}, {1, 2, 3}}));
  EXPECT_EQ(p["replicas"], json({1, 2, 1, 3}));
  EXPECT_EQ(p["unsettled"], json({0, 0, 0, 1}));

  // (5 µm, w 30, Ad 10): three replicas, sample sd 0.02 of φ and 0.2 of Z.
  EXPECT_NEAR(p["phi"][3].get<double>(), 0.52, 1e-12);
  EXPECT_NEAR(p["phi_statistical_error"][3].get<double>(), 0.02 / std::sqrt(3.0), 1e-12);
  EXPECT_EQ(p["phi_fidelity_bound"][3], 0.035);
  EXPECT_NEAR(p["phi_error"][3].get<double>(), std::hypot(0.02 / std::sqrt(3.0), 0.035), 1e-12);
  EXPECT_NEAR(p["z_mean"][3].get<double>(), 4.2, 1e-12);
  EXPECT_NEAR(p["z_statistical_error"][3].get<double>(), 0.2 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(p["z_error"][3].get<double>(), std::hypot(0.2 / std::sqrt(3.0), 0.2), 1e-12);
  // One replica: no statistical error; the bound is the error bar.
  EXPECT_TRUE(p["phi_statistical_error"][2].is_null());
  EXPECT_EQ(p["phi_error"][2], 0.035);
  // One replica with its knobs set by hand: neither, and no error claimed.
  EXPECT_TRUE(p["phi_fidelity_bound"][0].is_null());
  EXPECT_EQ(p["phi_error"][0], 0.0);
  // Two replicas, one with a bound: the largest bound among those that have one.
  EXPECT_EQ(p["phi_fidelity_bound"][1], 0.02);
  EXPECT_NEAR(p["phi"][1].get<double>(), 0.32, 1e-12);
  EXPECT_NEAR(p["phi_error"][1].get<double>(), std::hypot(std::sqrt(0.0008) / std::sqrt(2.0), 0.02), 1e-12);
}

TEST_F(PointsTest, TakesTheFiltersOfTheResultsListing) {
  auto& d = start_with(kRuns);
  json a = d.get_json("/v1/points?radius_um=1");
  EXPECT_EQ(a["points"]["job_ids"], json({{5}, {6, 7}}));
  a = d.get_json("/v1/points?ad_min=5&ad_max=50");
  EXPECT_EQ(a["points"]["job_ids"], json({{5}, {1, 2, 3}}));
  a = d.get_json("/v1/points?fidelity=reference");
  EXPECT_EQ(a["points"]["job_ids"], json({{4}}));
  a = d.get_json("/v1/points?radius_um=2");
  EXPECT_EQ(a["count"], 0);
  EXPECT_EQ(a["points"]["ad"], json::array());
}

TEST_F(PointsTest, ABadQueryIs400ProblemJsonNamingTheParameterAndItsRange) {
  auto& d = start_with({});
  auto r = d.get("/v1/points?radius_um=0");
  ASSERT_EQ(r.status, 400) << r.body;
  EXPECT_EQ(r.header("content-type"), "application/problem+json");
  json p = json::parse(r.body);
  EXPECT_EQ(p["type"], "https://adhpack.dev/problems/invalid-query");
  ASSERT_EQ(p["errors"].size(), 1u);
  EXPECT_EQ(p["errors"][0]["pointer"], "/query/radius_um");
  EXPECT_NE(p["errors"][0]["message"].get<std::string>().find("allowed: (0, 1000]"), std::string::npos) << r.body;

  r = d.get("/v1/points?ad_min=5&ad_max=1");
  ASSERT_EQ(r.status, 400) << r.body;
  EXPECT_EQ(json::parse(r.body)["errors"][0]["pointer"], "/query/ad_min");

  r = d.get("/v1/points?scene=collision");  // the points are depositions: no scene to choose
  ASSERT_EQ(r.status, 400) << r.body;
  p = json::parse(r.body);
  EXPECT_EQ(p["errors"][0]["pointer"], "/query/scene");
  EXPECT_NE(p["errors"][0]["message"].get<std::string>().find("allowed here: ad_max, ad_min"), std::string::npos) << r.body;

  EXPECT_EQ(d.post("/v1/points", json::object()).status, 405);
  EXPECT_EQ(d.get_json("/v1/points")["count"], 0) << "an empty ledger has no points, and says so with 200";
}

}  // namespace
}  // namespace adh::test
