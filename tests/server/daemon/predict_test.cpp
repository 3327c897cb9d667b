// What the lab's stored results predict, against a real `adhpackd` on a loopback port and a real
// SQLite ledger that the campaign's own bundle (tests/bench/reproduction/campaign_bundle.py) was
// imported into: POST /v1/predict, the prediction in a dry run, GET /v1/suggest and the sweep it
// answers with, and the refusals (too few results, a spec that fails validation, a scene without a
// packing, a bad box).
#include "tests/server/daemon/daemon_fixture.hpp"

#include "bundle/bundle.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>

namespace adh::test {
namespace {
using nlohmann::json;
namespace fs = std::filesystem;

// The soft campaign's cell held out of the imported map: 5 um, w 30, E 1e8 Pa, Ad 10, both seeds.
json held_out_spec() {
  return {{"scene", "deposition"},
          {"particles", {{"count", 1000}, {"radius_um", 5.0}}},
          {"material", {{"youngs_modulus_Pa", 1e8}, {"work_of_adhesion_mJ_m2", 30.0}}},
          {"deposition", {{"adhesion_number", 10.0}}}};
}
bool is_held_out(const json& record) {
  const json& s = record["spec"];
  return s["particles"]["radius_um"] == 5.0 && s["material"]["youngs_modulus_Pa"] == 1e8 &&
         s["material"]["work_of_adhesion_mJ_m2"] == 30.0 && s["deposition"].value("adhesion_number", 0.0) == 10.0;
}

class PredictTest : public DaemonFixture {
 protected:
  // The soft set as the campaign script ships it, split into the map and the held-out cell.
  void make_bundles() {
    const fs::path all = dir_ / "soft-bundle";
    const auto made = run("/usr/bin/env", {"python3", ADH_SOURCE_DIR "/tests/bench/reproduction/campaign_bundle.py", all.string(), "--sets", "soft"});
    ASSERT_EQ(made.code, 0) << made.err;
    const bundle::Bundle b = bundle::read_bundle(all);
    std::vector<json> map, held;
    for (const auto& r : b.records) (is_held_out(r) ? held : map).push_back(r);
    ASSERT_EQ(held.size(), 2u) << "the soft set has the held-out cell at two seeds";
    held_out_ = held;
    bundle::write_bundle(dir_ / "map-bundle", {"predict_test", "soft set less one cell"}, map, {});
    bundle::write_bundle(dir_ / "held-bundle", {"predict_test", "the held-out cell"}, held, {});
  }
  Daemon& start_with_map() {
    make_bundles();
    const auto imported = run(ADHPACKD_PATH, {"import", (dir_ / "map-bundle").string(), "--data", (dir_ / "data").string()});
    EXPECT_EQ(imported.code, 0) << imported.err;
    return start_on(dir_ / "data", 1);
  }
  std::vector<json> held_out_;
};

TEST_F(PredictTest, AnEmptyLedgerSaysHowManyResultsItNeedsAndBadSpecsGetTheSubmitAnswer) {
  auto& d = start_on(dir_ / "data", 1);
  auto r = d.post("/v1/predict", held_out_spec());
  ASSERT_EQ(r.status, 409) << r.body;
  json p = json::parse(r.body);
  EXPECT_EQ(p["type"], "https://adhpack.dev/problems/too-few-results");
  EXPECT_EQ(p["runs"], 0);
  EXPECT_EQ(p["needed"], 8);
  EXPECT_NE(p["detail"].get<std::string>().find("needs 8"), std::string::npos) << p.dump();
  // A spec that fails validation: the same 422 and pointer as a submission of it.
  json bad = held_out_spec();
  bad["particles"]["radius_um"] = -1;
  const auto predicted = d.post("/v1/predict", bad), submitted = d.post("/v1/jobs", bad);
  EXPECT_EQ(predicted.status, 422);
  EXPECT_EQ(json::parse(predicted.body)["errors"], json::parse(submitted.body)["errors"]) << predicted.body;
  // A collision forms no packing: no place on the map.
  r = d.post("/v1/predict", {{"scene", "collision"}, {"collision", {{"velocity_m_s", 1.0}}}});
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_EQ(json::parse(r.body)["type"], "https://adhpack.dev/problems/not-on-the-map");
  EXPECT_EQ(d.get("/v1/predict").status, 405);
  // The map of an empty ledger: the same refusal, naming no group.
  r = d.get("/v1/material-map");
  ASSERT_EQ(r.status, 409) << r.body;
  EXPECT_NE(json::parse(r.body)["detail"].get<std::string>().find("no settled, valid deposition run"), std::string::npos) << r.body;
  // The dry run says why there is no prediction instead of making one up.
  r = d.post("/v1/jobs?dry_run=true", held_out_spec());
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(json::parse(r.body)["prediction"]["available"], false);
  EXPECT_NE(json::parse(r.body)["prediction"]["reason"].get<std::string>().find("needs 8"), std::string::npos);
}

// The map, without the held-out cell, predicts its two runs: both inside the 95 % interval; the
// dry run carries the same figures; importing the cell refits the map on one more replicate set.
TEST_F(PredictTest, TheImportedCampaignPredictsAHeldOutCellWithinItsInterval) {
  auto& d = start_with_map();
  auto r = d.post("/v1/predict", held_out_spec());
  ASSERT_EQ(r.status, 200) << r.body;
  const json p = json::parse(r.body);
  EXPECT_TRUE(p["inside_map"].get<bool>()) << p["outside_reasons"].dump();
  EXPECT_NEAR(p["coordinates"]["ad_nominal"].get<double>(), 10.0, 1e-9);
  EXPECT_LT(p["coordinates"]["ad"].get<double>(), 10.0) << "gravity speeds the impact: the effective Ad is lower";
  for (const auto& run : held_out_) {
    const double phi = run["result"]["phi"].get<double>(), z = run["result"]["z_mean"].get<double>();
    EXPECT_GE(phi, p["phi"]["interval_95"][0].get<double>()) << p["phi"].dump();
    EXPECT_LE(phi, p["phi"]["interval_95"][1].get<double>()) << p["phi"].dump();
    EXPECT_GE(z, p["z_mean"]["interval_95"][0].get<double>()) << p["z_mean"].dump();
    EXPECT_LE(z, p["z_mean"]["interval_95"][1].get<double>()) << p["z_mean"].dump();
  }
  // The interval is no wider than a few seed scatters: it says something.
  const double scatter = p["map"]["seed_scatter"]["phi_sd"].get<double>();
  EXPECT_GT(scatter, 0.0);
  EXPECT_LT(p["phi"]["sd"].get<double>(), 3.0 * scatter) << p["map"].dump();
  EXPECT_EQ(p["nearest"].size(), 5u);
  // An imported run came without its snapshot: its job links to its result and Voronoi data, not
  // to a snapshot or packing that would answer 404.
  const json job = d.get_json("/v1/jobs/" + std::to_string(p["nearest"][0]["job_id"].get<std::int64_t>()));
  EXPECT_TRUE(job["links"].contains("result")) << job["links"].dump();
  EXPECT_TRUE(job["links"].contains("voronoi")) << job["links"].dump();
  EXPECT_FALSE(job["links"].contains("snapshot")) << job["links"].dump();
  EXPECT_FALSE(job["links"].contains("packing")) << job["links"].dump();
  const auto runs_before = p["map"]["runs"].get<int>();

  r = d.post("/v1/jobs?dry_run=true", held_out_spec());
  ASSERT_EQ(r.status, 200) << r.body;
  const json brief = json::parse(r.body)["prediction"];
  EXPECT_EQ(brief["available"], true) << brief.dump();
  EXPECT_DOUBLE_EQ(brief["phi"]["mean"].get<double>(), p["phi"]["mean"].get<double>());
  EXPECT_NE(brief["summary"].get<std::string>().find("expected phi"), std::string::npos);

  // The dashboard's map: the same group's runs, and its surface on a lattice over their range.
  const json map = d.get_json("/v1/material-map?points=5");
  EXPECT_EQ(map["group"], p["map"]["group"]);
  EXPECT_EQ(map["runs"].size(), static_cast<std::size_t>(runs_before));
  ASSERT_EQ(map["surface"]["phi_mean"].size(), 5u);
  ASSERT_EQ(map["surface"]["phi_mean"][0].size(), 5u);
  for (const auto& row : map["surface"]["phi_mean"])
    for (const auto& v : row) EXPECT_TRUE(v.get<double>() > 0.0 && v.get<double>() < 0.74) << v;
  EXPECT_EQ(d.get("/v1/material-map?group=no%20such%20group").status, 409);
  EXPECT_EQ(d.get("/v1/material-map?points=1").status, 400);

  const auto wire = bundle::to_wire(bundle::read_bundle(dir_ / "held-bundle"));
  r = http_request(d.port(), "POST", "/v1/import", wire.dump(), {});
  ASSERT_EQ(r.status, 200) << r.body.substr(0, 300);
  r = d.post("/v1/predict", held_out_spec());
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(json::parse(r.body)["map"]["runs"].get<int>(), runs_before + 2) << "the map refits when results land";
  EXPECT_GT(json::parse(r.body)["map"]["results_generation"].get<std::uint64_t>(), p["map"]["results_generation"].get<std::uint64_t>());
}

// Outside the stored range the answer says so, with the range.
TEST_F(PredictTest, ASpecBeyondTheStoredRangeIsPredictedAsOutsideTheMap) {
  auto& d = start_with_map();
  json far = held_out_spec();
  far["deposition"]["adhesion_number"] = 3000.0;  // the soft set's Ad ends at 96
  far["model"] = {{"gravity", false}};
  far["material"]["youngs_modulus_Pa"] = 1e8;
  auto r = d.post("/v1/predict", far);
  // Without gravity the bed is another map group, with no runs: 409 naming it.
  ASSERT_EQ(r.status, 409) << r.body;
  EXPECT_NE(json::parse(r.body)["group"].get<std::string>().find("off: gravity"), std::string::npos);
  far.erase("model");
  far["particles"]["radius_um"] = 1.0;  // 1 um at Ad 3000: U0 4.5 cm/s, gravity still below 3 %
  far["deposition"]["adhesion_number"] = 3000.0;
  r = d.post("/v1/predict", far);
  ASSERT_EQ(r.status, 200) << r.body;
  json p = json::parse(r.body);
  EXPECT_FALSE(p["inside_map"].get<bool>());
  EXPECT_NE(p["outside_reasons"].dump().find("log10 Ad"), std::string::npos) << p["outside_reasons"].dump();
  EXPECT_GT(p["phi"]["latent_sd"].get<double>(), 2.0 * json::parse(d.post("/v1/predict", held_out_spec()).body)["phi"]["latent_sd"].get<double>())
      << "beyond the runs the map knows less";
  // 50 um at Ad 3000 lands 15 times faster than U0: its effective Ad (~12) is on the map, but
  // its nominal Ad is not the Ad of impact and the answer says so.
  far["particles"]["radius_um"] = 50.0;
  r = d.post("/v1/predict", far);
  ASSERT_EQ(r.status, 200) << r.body;
  p = json::parse(r.body);
  EXPECT_FALSE(p["inside_map"].get<bool>());
  EXPECT_NE(p["outside_reasons"].dump().find("gravity"), std::string::npos) << p["outside_reasons"].dump();
  EXPECT_LT(p["coordinates"]["ad"].get<double>(), 0.01 * p["coordinates"]["ad_nominal"].get<double>());
}

// The suggestions are specs the daemon accepts as one sweep, at the points where the map knows least.
TEST_F(PredictTest, SuggestAnswersWithASweepTheDaemonQueuesAsIs) {
  auto& d = start_with_map();
  auto r = d.get("/v1/suggest?n=3&radius_um=5&ad_min=1&ad_max=300&replicas=1");
  ASSERT_EQ(r.status, 200) << r.body;
  const json s = json::parse(r.body);
  ASSERT_EQ(s["points"].size(), 3u) << s.dump();
  // The first run it asks for is where the map knows far less than at a densely run cell.
  const double dense_sd = json::parse(d.post("/v1/predict", held_out_spec()).body)["phi"]["latent_sd"].get<double>();
  EXPECT_GT(s["points"][0]["predicted"]["phi"]["latent_sd"].get<double>(), 2.0 * dense_sd) << s["points"].dump();
  EXPECT_GT(s["points"][0]["variance_reduction"].get<double>(), s["points"][2]["variance_reduction"].get<double>());
  for (const auto& p : s["points"]) {
    EXPECT_GE(p["adhesion_number"].get<double>(), 1.0 - 1e-9);
    EXPECT_LE(p["adhesion_number"].get<double>(), 300.0 + 1e-6);
  }
  r = d.post("/v1/sweeps", s["sweep"]);
  ASSERT_EQ(r.status, 202) << r.body;
  const json sweep = json::parse(r.body);
  ASSERT_EQ(sweep["jobs"].size(), 3u) << sweep.dump();
  for (std::size_t i = 0; i < 3; ++i) {
    const json job = d.get_json("/v1/jobs/" + std::to_string(sweep["jobs"][i]["id"].get<std::int64_t>()));
    EXPECT_DOUBLE_EQ(job["spec"]["material"]["youngs_modulus_Pa"].get<double>(), s["points"][i]["youngs_modulus_Pa"].get<double>());
    EXPECT_DOUBLE_EQ(job["spec"]["deposition"]["adhesion_number"].get<double>(), s["points"][i]["adhesion_number"].get<double>());
  }
  for (const auto& j : sweep["jobs"]) d.del("/v1/jobs/" + std::to_string(j["id"].get<std::int64_t>()));
  // A box the wrong way round, a count out of range, and points beside axes: each named.
  r = d.get("/v1/suggest?ad_min=10&ad_max=1");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.body.find("/query/ad_min"), std::string::npos) << r.body;
  r = d.get("/v1/suggest?n=0");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.body.find("/query/n"), std::string::npos) << r.body;
  json both = s["sweep"];
  both["axes"]["adhesion_number"] = {1.0, 2.0};
  r = d.post("/v1/sweeps", both);
  EXPECT_EQ(r.status, 422);
  EXPECT_NE(r.body.find("/points"), std::string::npos) << r.body;
}

}  // namespace
}  // namespace adh::test
