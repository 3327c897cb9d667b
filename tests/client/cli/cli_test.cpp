// The built `adhpack` against a real `adhpackd serve` on loopback: submit/wait/results/cancel
// flows, exit codes (3 job cancelled, 4 auth, 5 not found, 2 usage, 1 error), the SVG plots
// parsed back, plain progress lines when stderr is not a terminal, and refusals of an
// unreachable server, a silent one and a malformed reply; and what a new user meets in the first
// hour (issue 16): list order, sweep point order, the Ad plot's count and series, a queued wait, a
// long dry run, a bed without φ, config and token-file warnings, a server that is not adhpackd.
#include "tests/client/cli/cli_helpers.hpp"

#include "common/scene/fidelity.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <regex>
#include <set>
#include <sstream>

namespace adh::cli_test {
namespace {
using nlohmann::json;

const json kCollision = {{"scene", "collision"}, {"collision", {{"velocity_m_s", 1.0}}}};
const json kLong = {{"scene", "pull_off"}, {"seed", 7}, {"pull_off", {{"pull_steps", 10000000}}}};
// Settles in a few seconds with a bed ~20 r_p tall, so φ and Z are measured (a sweep point needs them).
json measured_deposition(double ad) {
  return {{"scene", "deposition"},
          {"seed", 1},
          {"particles", {{"count", 60}, {"radius_um", 5}}},
          {"deposition", {{"adhesion_number", ad}, {"box_side_radii", 5}, {"insertion", "column"}, {"initial_volume_fraction", 0.2}}},
          {"fidelity", {{"preset", "draft"}}}};
}
json deposition(double ad) {
  return {{"scene", "deposition"},
          {"seed", 1},
          {"particles", {{"count", 60}, {"radius_um", 5}}},
          {"deposition", {{"adhesion_number", ad}, {"box_side_radii", 8}, {"insertion", "column"}, {"initial_volume_fraction", 0.1}, {"max_sim_time_s", 3e-4}}},
          {"fidelity", {{"preset", "draft"}}}};
}

std::string cell_id(const json& job) { return std::to_string(job.at("id").get<std::int64_t>()); }

class CliTest : public ::testing::Test {
 protected:
  static constexpr const char* kToken = "s3cret-token";
  static void SetUpTestSuite() {
    dir_ = new fs::path(temp_dir("suite"));
    daemon_ = new Daemon(*dir_ / "daemon", kToken);
    daemon_->start(2);
  }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
    std::error_code ec;
    fs::remove_all(*dir_, ec);
    delete dir_;
  }
  void SetUp() override { fs::create_directories(*dir_ / "xdg"); }

  // adhpack with --url and the token from the environment; an empty XDG config directory.
  RunResult cli(std::vector<std::string> args, std::map<std::string, std::string> env = {}, bool token = true) {
    args.insert(args.begin(), {"--url", daemon_->url()});
    if (token && !env.count("ADHPACK_TOKEN")) env["ADHPACK_TOKEN"] = kToken;
    return adhpack_in(*dir_, args, env);
  }
  // adhpack on a terminal of its own (cli_helpers.hpp), with --url and the token, `input` typed.
  RunResult tty(std::vector<std::string> args, const std::string& input = "", int timeout_s = 120) {
    args.insert(args.begin(), {"--url", daemon_->url()});
    return adhpack_on_a_terminal(*dir_, args, {{"ADHPACK_TOKEN", kToken}}, input, timeout_s);
  }
  // The jobs the daemon holds with exactly this spec (its seed names it).
  std::size_t jobs_with_seed(std::int64_t seed) {
    std::size_t n = 0;
    for (const auto& j : json::parse(cli({"--json", "list", "--limit", "10000"}).out)) n += j.value("seed", std::int64_t{-1}) == seed;
    return n;
  }
  static std::string write(const std::string& name, const json& j) { return write_json(*dir_, name, j); }
  static std::string read(const fs::path& p) { return slurp(p); }
  std::int64_t submit(const json& spec, const std::string& name) {
    auto r = cli({"--json", "submit", write(name, spec)});
    EXPECT_EQ(r.code, 0) << r.err;
    return json::parse(r.out).at("id").get<std::int64_t>();
  }
  // Two small capped depositions (a sweep over Ad), so results and plots have data.
  void ensure_depositions() {
    json sweep = {{"label", "cli test"}, {"base", deposition(5.0)}, {"axes", {{"adhesion_number", {5.0, 20.0}}}}};
    auto r = cli({"sweep", write("sweep.json", sweep), "--wait"});
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    EXPECT_NE(r.err.find("per point, over its replicas"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("FIDELITY_BOUND"), std::string::npos) << r.out;  // the points table, one row per Ad
  }
  static inline fs::path* dir_ = nullptr;
  static inline Daemon* daemon_ = nullptr;
};

TEST_F(CliTest, HealthReportsReady) {
  auto r = cli({"health"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("ready:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("true"), std::string::npos) << r.out;
  auto j = cli({"health", "--json"});
  ASSERT_EQ(j.code, 0);
  EXPECT_TRUE(json::parse(j.out).at("ready").get<bool>());
}

TEST_F(CliTest, SubmitWaitReturnsTheResult) {
  auto r = cli({"--json", "submit", write("collision.json", kCollision), "--wait"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json res = json::parse(r.out);
  EXPECT_EQ(res.at("scene"), "collision");
  EXPECT_GT(res.at("job_id").get<std::int64_t>(), 0);
  ASSERT_TRUE(res.at("result").is_object());
  EXPECT_TRUE(res["result"].contains("restitution")) << res.dump();
  // The table form prints the result's scalars, data on stdout only.
  auto t = cli({"submit", write("collision.json", kCollision), "--wait"});
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("restitution:"), std::string::npos) << t.out;
  EXPECT_EQ(t.err.find("restitution"), std::string::npos);
}

// submit --help's own example handed a sweep file to submit, which failed with a schema error and no
// hint; a sweep with `replicas` beside `axes` said only that the key is not allowed.
TEST_F(CliTest, ASweepFileGivenToSubmitAndAMisplacedAxisSayWhereTheyBelong) {
  const std::string sweep_file = write("sweep.json", json{{"base", kCollision}, {"axes", {{"replicas", 2}}}});
  auto r = cli({"submit", sweep_file, "--dry-run"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("is a sweep"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("adhpack sweep " + sweep_file), std::string::npos) << r.err;
  auto misplaced = cli({"sweep", write("misplaced.json", json{{"base", kCollision}, {"replicas", 2}})});
  EXPECT_NE(misplaced.code, 0);
  EXPECT_NE((misplaced.err + misplaced.out).find("belongs under \"axes\""), std::string::npos) << misplaced.err << misplaced.out;
}

// `results --mine` without a token listed every anonymous run without a word; now it says who
// "mine" would be and refuses, pointing at --token and --by.
TEST_F(CliTest, MineWithoutATokenIsRefusedWithWhatToDo) {
  auto r = cli({"results", "--mine"}, {}, false);  // no token
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.err.find("--mine needs a token"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--by anonymous"), std::string::npos) << r.err;
  EXPECT_EQ(cli({"results", "--by", "anonymous"}, {}, false).code, 0);
  EXPECT_EQ(cli({"results", "--mine"}).code, 0);  // with the token: that token's runs
}

// No command showed a finished sweep's per-point means and errors (rerunning `sweep --wait` made a
// new sweep): `adhpack sweep show ID` prints them, as a table, CSV or JSON; one replica says n = 1.
TEST_F(CliTest, SweepShowPrintsAStoredSweepsPoints) {
  json base = adh::test::small_deposition(41);
  base["deposition"].erase("adhesion_number");
  const json sweep = {{"base", base}, {"axes", {{"adhesion_number", {5, 50}}, {"replicas", 1}}}};
  auto made = cli({"--json", "sweep", write("show-sweep.json", sweep), "--wait"});
  ASSERT_EQ(made.code, 0) << made.err;
  const std::string id = std::to_string(json::parse(made.out)["id"].get<std::int64_t>());
  auto shown = cli({"--json", "sweep", "show", id});
  ASSERT_EQ(shown.code, 0) << shown.err;
  const json points = json::parse(shown.out)["points"];
  ASSERT_GE(points.size(), 1u) << shown.out;  // a 20-sphere bed without a slab has no phi: no point
  EXPECT_TRUE(points[0]["phi"]["mean"].is_number()) << points.dump();
  EXPECT_EQ(points[0]["replicas"], 1);
  auto table = cli({"sweep", "show", id});
  EXPECT_EQ(table.code, 0) << table.err;
  EXPECT_NE(table.out.find("n = 1"), std::string::npos) << table.out;
  auto missing = cli({"sweep", "show", "999999"});
  EXPECT_NE(missing.code, 0);
  auto neither = cli({"sweep"});
  EXPECT_EQ(neither.code, 2);
  EXPECT_NE(neither.err.find("sweep show ID"), std::string::npos) << neither.err;
}

TEST_F(CliTest, DryRunPrintsTheEstimateAndQueuesNothing) {
  auto jobs_now = [&] {
    auto listed = cli({"--json", "list"});
    EXPECT_EQ(listed.code, 0) << listed.err;
    return json::parse(listed.out).size();
  };
  const auto before = jobs_now();
  json spec = kCollision;
  spec["collision"]["velocity_m_s"] = 0.77;  // a spec no other test submits
  auto r = cli({"--json", "submit", write("dry.json", spec), "--dry-run"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json e = json::parse(r.out);
  EXPECT_TRUE(e.at("dry_run").get<bool>());
  EXPECT_GT(e.at("estimate").at("steps").get<double>(), 10.0);
  auto t = cli({"submit", write("dry.json", spec), "--dry-run"});
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("expected_wall_time_s:"), std::string::npos) << t.out;
  EXPECT_NE(t.err.find("nothing was queued"), std::string::npos) << t.err;
  EXPECT_EQ(t.err.find("days of wall time"), std::string::npos) << "no long-run warning for a short run: " << t.err;
  EXPECT_EQ(jobs_now(), before);
}

TEST_F(CliTest, InvalidSpecShowsTheBadField) {
  auto r = cli({"submit", write("bad.json", {{"scene", "collision"}, {"collision", {{"velocity_m_s", -1.0}}}})});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("Invalid job spec"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/collision/velocity_m_s"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  std::ofstream(*dir_ / "notjson.json") << "{nope";
  auto n = cli({"submit", (*dir_ / "notjson.json").string()});
  EXPECT_EQ(n.code, 1);
  EXPECT_NE(n.err.find("not valid JSON"), std::string::npos) << n.err;
}

TEST_F(CliTest, WaitPrintsPlainProgressLinesWhenStderrIsNotATerminal) {
  json spec = deposition(3.0);  // a few seconds, not under one (draft steps adaptively): the wait must see it run
  spec["fidelity"]["adaptive_time_step"] = false;
  spec["deposition"]["max_sim_time_s"] = 1.5e-3;
  const auto id = submit(spec, "dep3.json");
  auto r = cli({"wait", std::to_string(id)});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string p = "job " + std::to_string(id) + ": ";
  EXPECT_NE(r.err.find(p + "succeeded"), std::string::npos) << r.err;
  EXPECT_TRUE(std::regex_search(r.err, std::regex(p + "running, +[0-9]+% deposited, t_sim [^ ]+ s, ETA"))) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << "no terminal redraws when stderr is a pipe";
  EXPECT_NE(r.out.find("succeeded"), std::string::npos) << r.out;  // the summary table
}

TEST_F(CliTest, ResultsAsJsonAndCsv) {
  ensure_depositions();
  auto j = cli({"--json", "results", "--scene", "deposition"});
  ASSERT_EQ(j.code, 0) << j.err;
  const json items = json::parse(j.out);
  ASSERT_TRUE(items.is_array());
  std::set<double> ads;
  for (const auto& it : items) {
    EXPECT_EQ(it.at("scene"), "deposition");
    ads.insert(it.at("ad").get<double>());
  }
  EXPECT_GE(ads.size(), 2u);
  auto c = cli({"--csv", "results", "--scene", "deposition"});
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_EQ(c.out.rfind("job_id,scene,ad,", 0), 0u) << c.out;
  EXPECT_GE(std::count(c.out.begin(), c.out.end(), '\n'), 3);
  auto f = cli({"--json", "results", "--scene", "deposition", "--ad-min", "10"});
  ASSERT_EQ(f.code, 0) << f.err;
  for (const auto& it : json::parse(f.out)) EXPECT_GE(it.at("ad").get<double>(), 10.0);
  auto t = cli({"results"});
  ASSERT_EQ(t.code, 0);
  EXPECT_EQ(t.out.rfind("JOB", 0), 0u) << t.out;
  auto bad = cli({"results", "--ad-min", "5", "--ad-max", "1"});
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("/query/ad_min"), std::string::npos) << bad.err;
}

TEST_F(CliTest, EosMlpAndPhaseDiagram) {
  auto e = cli({"--json", "eos", "--points", "5"});
  ASSERT_EQ(e.code, 0) << e.err;
  const json ej = json::parse(e.out);
  EXPECT_EQ(ej.at("points").size(), 5u);
  EXPECT_TRUE(ej.at("stored").is_array());
  auto et = cli({"eos", "--points", "5"});
  ASSERT_EQ(et.code, 0);
  EXPECT_NE(et.out.find("stored deposition runs"), std::string::npos) << et.out;
  // A summary a person reads (it dumped ~40 internal keys, "extrapolation:" blank); the keys under --json.
  auto m = cli({"mlp"});
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_NE(m.out.find("The maximal loose packing check:"), std::string::npos) << m.out;
  EXPECT_NE(m.out.find("in one line   the stored runs"), std::string::npos) << m.out;
  EXPECT_EQ(m.out.find("extrapolation:"), std::string::npos) << m.out;
  auto mj = cli({"--json", "mlp"});
  ASSERT_EQ(mj.code, 0) << mj.err;
  EXPECT_TRUE(json::parse(mj.out).contains("phi_mlp"));
  auto p = cli({"--csv", "phase-diagram"});
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_EQ(p.out.rfind("series,z,phi", 0), 0u) << p.out;
  EXPECT_NE(p.out.find("\nmlp,"), std::string::npos);
}

std::map<std::string, std::size_t> series_of(const XmlElement& root) {
  std::map<std::string, std::size_t> s;  // id -> number of <circle>/<polyline> in it
  root.visit([&](const XmlElement& e) {
    if (e.name == "g" && e.attrs.count("id") && e.attrs.at("id").rfind("series-", 0) == 0) {
      std::size_t n = 0;
      for (const auto& c : e.children) n += (c.name == "circle" || c.name == "polyline");
      s[e.attrs.at("id")] = n;
    }
  });
  return s;
}

TEST_F(CliTest, PlotsWriteValidSvgWithTheExpectedSeries) {
  ensure_depositions();
  const auto ad = *dir_ / "ad.svg", eos = *dir_ / "eos.svg", phase = *dir_ / "phase.svg";
  for (auto [kind, path] : {std::pair{"ad", ad}, {"eos", eos}, {"phase", phase}}) {
    auto r = cli({"plot", kind, "-o", path.string()});
    ASSERT_EQ(r.code, 0) << kind << ": " << r.err;
    EXPECT_TRUE(r.out.empty());
  }
  XmlElement a;
  ASSERT_NO_THROW(a = XmlReader(read(ad)).parse());
  EXPECT_EQ(a.name, "svg");
  EXPECT_EQ(a.attrs["xmlns"], "http://www.w3.org/2000/svg");
  auto s = series_of(a);
  ASSERT_TRUE(s.count("series-phi-r5") && s.count("series-z-r5")) << read(ad);  // one series per radius
  // One marker per Ad value with a measured Z (capped runs may report none), a polyline through >= 2.
  auto res = json::parse(cli({"--json", "results", "--scene", "deposition"}).out);
  std::set<double> ads_with_z;
  for (const auto& it : res)
    if (it["z_mean"].is_number() && it["radius_um"] == 5.0) ads_with_z.insert(it["ad"].get<double>());
  const std::size_t nz = ads_with_z.size();
  EXPECT_EQ(s["series-z-r5"], nz + (nz >= 2 ? 1 : 0)) << read(ad);
  bool has_label = false;
  a.visit([&](const XmlElement& e) { has_label |= e.name == "text" && e.text.find("adhesion number Ad") != std::string::npos; });
  EXPECT_TRUE(has_label);

  XmlElement e;
  ASSERT_NO_THROW(e = XmlReader(read(eos)).parse());
  s = series_of(e);
  for (const char* id : {"series-eos-adhesive", "series-eos-frictional", "series-stored", "series-mlp"}) EXPECT_TRUE(s.count(id)) << id;
  EXPECT_EQ(s["series-eos-adhesive"], 1u);  // one polyline
  EXPECT_EQ(s["series-mlp"], 1u);           // one circle

  XmlElement p;
  ASSERT_NO_THROW(p = XmlReader(read(phase)).parse());
  s = series_of(p);
  for (const char* id : {"series-branch-adhesive", "series-branch-frictional", "series-rlp", "series-rcp", "series-mlp", "series-stored"})
    EXPECT_TRUE(s.count(id)) << id;

  auto bad = cli({"plot", "pie", "-o", (*dir_ / "x.svg").string()});
  EXPECT_EQ(bad.code, 2);
}

TEST_F(CliTest, CancelThenWaitExitsThree) {
  const auto id = submit(kLong, "long.json");
  auto c = cli({"cancel", std::to_string(id)});
  ASSERT_EQ(c.code, 0) << c.err;
  auto w = cli({"wait", std::to_string(id), "--wait-timeout", "60"});
  EXPECT_EQ(w.code, 3) << w.err;
  EXPECT_NE(w.err.find("cancelled"), std::string::npos) << w.err;
  auto s = cli({"--json", "status", std::to_string(id)});
  ASSERT_EQ(s.code, 0);
  EXPECT_EQ(json::parse(s.out).at("state"), "cancelled");
  auto again = cli({"cancel", std::to_string(id)});
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.err.find("already finished"), std::string::npos) << again.err;
}

TEST_F(CliTest, NotFoundExitsFive) {
  for (auto args : std::vector<std::vector<std::string>>{{"status", "999999"}, {"cancel", "999999"}, {"wait", "999999"},
                                                         {"download", "999999", "-o", (*dir_ / "x.h5").string()}}) {
    auto r = cli(args);
    EXPECT_EQ(r.code, 5) << args[0] << ": " << r.err;
    EXPECT_NE(r.err.find("Not found"), std::string::npos) << r.err;
  }
}

TEST_F(CliTest, WrongOrMissingTokenExitsFour) {
  auto r = cli({"--token", "wrong", "submit", write("c.json", kCollision)});
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("Unauthorized"), std::string::npos) << r.err;
  auto none = cli({"cancel", "1"}, {}, /*token=*/false);
  EXPECT_EQ(none.code, 4) << none.err;
  // Reads need no token.
  EXPECT_EQ(cli({"list"}, {}, false).code, 0);
}

TEST_F(CliTest, UrlAndTokenFromEnvironmentAndConfigFile) {
  // ADHPACK_URL when no --url.
  auto r = run(ADHPACK_PATH, {"health"}, {{"ADHPACK_URL", daemon_->url()}, {"XDG_CONFIG_HOME", (*dir_ / "xdg").string()}});
  EXPECT_EQ(r.code, 0) << r.err;
  // The config file under $XDG_CONFIG_HOME/adhpack/.
  const auto xdg = *dir_ / "xdg-config";
  fs::create_directories(xdg / "adhpack");
  std::ofstream(xdg / "adhpack" / "config.json") << json{{"url", daemon_->url()}, {"token", kToken}}.dump();
  auto c = run(ADHPACK_PATH, {"--json", "submit", write("c2.json", kCollision)}, {{"XDG_CONFIG_HOME", xdg.string()}});
  EXPECT_EQ(c.code, 0) << c.err;
  // --url beats the environment.
  auto f = run(ADHPACK_PATH, {"--url", daemon_->url(), "health"}, {{"ADHPACK_URL", "http://127.0.0.1:1"}});
  EXPECT_EQ(f.code, 0) << f.err;
}

TEST_F(CliTest, ListFiltersByState) {
  // Waited for: a job still queued or running when `list --state succeeded` asks would not be listed.
  ASSERT_EQ(cli({"submit", write("c3.json", kCollision), "--wait"}).code, 0);
  auto r = cli({"--json", "list", "--state", "succeeded"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json items = json::parse(r.out);
  ASSERT_FALSE(items.empty());
  for (const auto& j : items) EXPECT_EQ(j.at("state"), "succeeded");
  auto c = cli({"--csv", "list"});
  EXPECT_EQ(c.out.rfind("id,state,scene", 0), 0u) << c.out;
}

TEST_F(CliTest, UsageErrorsExitTwoAndHelpShowsAnExample) {
  EXPECT_EQ(run(ADHPACK_PATH, {}).code, 2);
  EXPECT_EQ(cli({"status", "abc"}).code, 2);
  EXPECT_EQ(cli({"frobnicate"}).code, 2);
  EXPECT_EQ(cli({"--json", "--csv", "list"}).code, 2);
  for (const char* sub : {"submit", "sweep", "status", "wait", "list", "results", "eos", "mlp", "phase-diagram", "cancel",
                          "download", "health", "plot"}) {
    auto h = run(ADHPACK_PATH, {sub, "--help"});
    EXPECT_EQ(h.code, 0) << sub;
    EXPECT_NE(h.out.find("Example:"), std::string::npos) << sub << "\n" << h.out;
    EXPECT_NE(h.out.find("adhpack " + std::string(sub)), std::string::npos) << sub;
  }
}

// --- The first hour (issue 16): what a new user meets. ---

TEST_F(CliTest, ListIsOldestFirstAndItsHelpSaysSo) {
  json a = kCollision, b = kCollision;
  a["collision"]["velocity_m_s"] = 0.61;
  b["collision"]["velocity_m_s"] = 0.62;
  const auto first = submit(a, "order-a.json"), second = submit(b, "order-b.json");
  ASSERT_LT(first, second);
  auto r = cli({"--json", "list"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<std::int64_t> ids;
  for (const auto& j : json::parse(r.out)) ids.push_back(j.at("id").get<std::int64_t>());
  ASSERT_GE(ids.size(), 2u);
  EXPECT_TRUE(std::is_sorted(ids.begin(), ids.end())) << r.out;
  auto h = run(ADHPACK_PATH, {"list", "--help"});
  EXPECT_NE(h.out.find("oldest first"), std::string::npos) << h.out;
  EXPECT_EQ(h.out.find("newest first"), std::string::npos) << h.out;
}

TEST_F(CliTest, SweepPointsAreInNumericOrder) {
  // Ad 1, 20, 5, 50 sort as text as 1, 20, 5, 50; numerically 1, 5, 20, 50.
  json sweep = {{"base", measured_deposition(5.0)}, {"axes", {{"adhesion_number", {1.0, 20.0, 5.0, 50.0}}}}};
  auto r = cli({"--json", "sweep", write("order-sweep.json", sweep), "--wait"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json reply = json::parse(r.out);
  std::vector<double> ads;
  for (const auto& p : reply.at("points")) ads.push_back(p.at("ad").get<double>());
  ASSERT_EQ(ads.size(), 4u) << r.out;  // every point has a measured φ
  EXPECT_TRUE(std::is_sorted(ads.begin(), ads.end())) << r.out;
  // The table too: the AD column top to bottom.
  auto t = cli({"sweep", write("order-sweep.json", sweep), "--wait"});
  ASSERT_EQ(t.code, 0) << t.err;
  const auto at = t.out.find("FIDELITY_BOUND");
  ASSERT_NE(at, std::string::npos) << t.out;
  std::istringstream rows(t.out.substr(t.out.find('\n', at) + 1));
  std::vector<double> table_ads;
  for (std::string line; std::getline(rows, line);)
    if (!line.empty()) table_ads.push_back(std::stod(line));
  EXPECT_EQ(table_ads, ads) << t.out;
}

TEST_F(CliTest, AdPlotTitleCountsTheRunsDrawnWithOneSeriesPerRadius) {
  ensure_depositions();
  json sweep = {{"base", deposition(5.0)}, {"axes", {{"radius_um", {2.5}}, {"adhesion_number", {5.0, 20.0}}}}};
  ASSERT_EQ(cli({"sweep", write("radius-sweep.json", sweep), "--wait"}).code, 0);
  // A run without φ or Z (a collision has neither; a deposition may lack both) is not drawn.
  const auto path = *dir_ / "ad-radii.svg";
  auto r = cli({"plot", "ad", "-o", path.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  XmlElement doc = XmlReader(read(path)).parse();
  const auto s = series_of(doc);
  EXPECT_TRUE(s.count("series-phi-r5") && s.count("series-phi-r2p5")) << read(path);
  EXPECT_TRUE(s.count("series-z-r5") && s.count("series-z-r2p5")) << read(path);
  std::size_t drawn = 0;
  for (const auto& it : json::parse(cli({"--json", "results", "--scene", "deposition"}).out))
    drawn += it["ad"].is_number() && (it["phi"].is_number() || it["z_mean"].is_number());
  std::string title;
  doc.visit([&](const XmlElement& e) {
    if (e.name == "text" && e.text.find("stored deposition run") != std::string::npos) title = e.text;
  });
  EXPECT_NE(title.find("of " + std::to_string(drawn) + " stored deposition run"), std::string::npos) << title;
  EXPECT_NE(title.find("2 radii"), std::string::npos) << title;
}

// Runs of two presets at one radius are two curves, never averaged into one point: each series names
// its fidelity, and the title counts them.
TEST_F(CliTest, AdPlotDrawsOneSeriesPerRadiusAndFidelity) {
  for (const char* preset : {"draft", "standard"}) {  // 100 spheres in a 5 r_p box: a bed tall enough to measure
    json spec = {{"scene", "deposition"}, {"seed", 1}, {"particles", {{"count", 100}, {"radius_um", 1}}},
                 {"deposition", {{"adhesion_number", 3.0}, {"box_side_radii", 5}, {"insertion", "column"}, {"initial_volume_fraction", 0.1}}},
                 {"model", {{"gravity", false}}}, {"fidelity", {{"preset", preset}}}};
    auto r = cli({"submit", write(std::string(preset) + "-ad3.json", spec), "--wait"});
    ASSERT_EQ(r.code, 0) << r.err;
  }
  const auto path = *dir_ / "ad-fidelities.svg";
  ASSERT_EQ(cli({"plot", "ad", "-o", path.string()}).code, 0);
  XmlElement doc = XmlReader(read(path)).parse();
  const auto s = series_of(doc);
  for (const char* preset : {"draft", "standard"}) {
    const std::string id = std::string("series-phi-r1-") + preset + "-" + adh::scene::kPresetRevision;  // the preset and its table's revision
    ASSERT_TRUE(s.count(id)) << read(path);
    EXPECT_EQ(s.at(id), 1u) << "one run, one marker";
  }
  EXPECT_FALSE(s.count("series-phi-r1")) << "no series mixes the two";
  std::string title;
  doc.visit([&](const XmlElement& e) {
    if (e.name == "text" && e.text.find("stored deposition run") != std::string::npos) title = e.text;
  });
  EXPECT_NE(title.find("2 fidelities"), std::string::npos) << title;
}

TEST_F(CliTest, WaitOnAQueuedJobShowsItsPlaceAndKeepsReporting) {
  // Both workers busy and one job queued ahead: the waited job is second in the queue.
  std::vector<std::int64_t> ids;
  for (int seed : {101, 102, 103, 104}) {  // depositions of many minutes each (the fixed-step reference), cancelled at the end
    json spec = {{"scene", "deposition"}, {"seed", seed}, {"particles", {{"count", 1000}}},
                 {"deposition", {{"adhesion_number", 10.0}}}, {"fidelity", {{"preset", "reference"}}}};
    ids.push_back(submit(spec, "queued-" + std::to_string(seed) + ".json"));
  }
  // 13 s into the wait the job ahead is cancelled: the waited job moves up and the wait says so.
  std::thread mover([&] {
    std::this_thread::sleep_for(std::chrono::seconds(13));
    cli({"cancel", std::to_string(ids[2])});
  });
  auto w = cli({"wait", std::to_string(ids.back()), "--wait-timeout", "16"});
  mover.join();
  for (auto id : ids) cli({"cancel", std::to_string(id)});
  EXPECT_EQ(w.code, 1) << w.err;  // gave up waiting
  const std::string line = "job " + std::to_string(ids.back()) + ": queued, 1 queued ahead of it, waited ";
  std::size_t lines = 0;
  for (auto at = w.err.find(line); at != std::string::npos; at = w.err.find(line, at + 1)) ++lines;
  EXPECT_GE(lines, 2u) << "the position and then a heartbeat every 10 s:\n" << w.err;
  const auto moved = w.err.find("job " + std::to_string(ids.back()) + ": queued, next for a worker, waited ");
  ASSERT_NE(moved, std::string::npos) << "the new position once the job ahead left the queue:\n" << w.err;
  EXPECT_GT(moved, w.err.rfind(line)) << w.err;
  // The daemon's forecast of the queued job (from the estimates of the jobs ahead) is shown too.
  EXPECT_NE(w.err.find("waited 0s; starts in "), std::string::npos) << w.err;
}

TEST_F(CliTest, LabelsAreKeptAndFilterListAndResults) {
  const auto id = submit(kCollision, "labelled.json");  // no label: kCollision ran before, or runs now
  auto labelled = cli({"--json", "submit", write("lab-label.json", json{{"scene", "collision"}, {"seed", 77},
                                                                          {"collision", {{"velocity_m_s", 1.0}}}}),
                       "--label", "batch 7", "--wait"});
  ASSERT_EQ(labelled.code, 0) << labelled.err;
  const auto lid = json::parse(labelled.out).at("job_id").get<std::int64_t>();
  EXPECT_NE(lid, id);
  EXPECT_EQ(json::parse(labelled.out).at("label"), "batch 7");
  auto list = cli({"--json", "list", "--label", "batch 7"});
  ASSERT_EQ(list.code, 0) << list.err;
  const json items = json::parse(list.out);
  ASSERT_EQ(items.size(), 1u) << list.out;
  EXPECT_EQ(items[0]["id"], lid);
  auto table = cli({"list", "--label", "batch 7"});
  EXPECT_NE(table.out.find("batch 7"), std::string::npos) << table.out;
  auto res = cli({"--json", "results", "--label", "batch 7"});
  ASSERT_EQ(res.code, 0) << res.err;
  ASSERT_EQ(json::parse(res.out).size(), 1u) << res.out;
  EXPECT_EQ(json::parse(res.out)[0]["job_id"], lid);
}

TEST_F(CliTest, DryRunOfDaysWarns) {
  const json huge = {{"scene", "deposition"},
                     {"particles", {{"count", 200000}}},
                     {"deposition", {{"adhesion_number", 10.0}}},
                     {"fidelity", {{"preset", "reference"}}}};
  auto j = cli({"--json", "submit", write("huge.json", huge), "--dry-run"});
  ASSERT_EQ(j.code, 0) << j.err;
  const double wall = json::parse(j.out).at("estimate").at("wall_time_s").get<double>();
  ASSERT_GT(wall, 4 * 86400.0) << "the spec must be one of days for this test";
  EXPECT_NE(j.err.find("days of wall time"), std::string::npos) << j.err;
  auto t = cli({"submit", write("huge.json", huge), "--dry-run"});
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.err.find("warning: this run is expected to take"), std::string::npos) << t.err;
}

TEST_F(CliTest, ResultsTableSaysWhyABedHasNoPhi) {
  // Ten spheres make a bed far thinner than the slab's 5 r_p margins: no φ, no Z, and the reason.
  json thin = deposition(5.0);
  thin["particles"]["count"] = 10;
  auto r = cli({"--json", "submit", write("thin.json", thin), "--wait"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json res = json::parse(r.out);
  ASSERT_FALSE(res.at("result").at("analysis_valid").get<bool>()) << res.dump();
  const std::string reason = res["result"]["analysis_reason"].get<std::string>();
  ASSERT_FALSE(reason.empty());
  auto t = cli({"results", "--scene", "deposition"});
  ASSERT_EQ(t.code, 0) << t.err;
  const std::string id = std::to_string(res.at("job_id").get<std::int64_t>());
  std::istringstream rows(t.out);
  std::string row;
  for (std::string line; std::getline(rows, line);) {
    const auto b = line.find_first_not_of(' ');
    if (b != std::string::npos && line.compare(b, id.size() + 1, id + " ") == 0) row = line;
  }
  ASSERT_FALSE(row.empty()) << t.out;
  // The note is cut to fit a terminal (with an ellipsis), and whole under --wide.
  EXPECT_NE(row.find("no phi/Z: " + reason.substr(0, 12)), std::string::npos) << row;
  EXPECT_NE(row.find("\u2026"), std::string::npos) << row;
  auto wide = cli({"results", "--scene", "deposition", "--wide"});
  ASSERT_EQ(wide.code, 0) << wide.err;
  EXPECT_NE(wide.out.find("no phi/Z: " + reason), std::string::npos) << wide.out;
  // And the jobs table of `wait` (and `sweep --wait`).
  auto w = cli({"wait", id});
  ASSERT_EQ(w.code, 0) << w.err;
  EXPECT_NE(w.out.find("no phi/Z: " + reason.substr(0, 30)), std::string::npos) << w.out;
}

TEST_F(CliTest, ConfigFileWithAMisspeltKeyIsRefusedAndAnOpenTokenWarns) {
  const auto xdg = *dir_ / "xdg-warn";
  fs::create_directories(xdg / "adhpack");
  const auto cfg = xdg / "adhpack" / "config.json";
  std::ofstream(cfg) << json{{"url", daemon_->url()}, {"tokne", kToken}}.dump();
  fs::permissions(cfg, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
  // Refused (a usage error), naming the key and the keys a config file may hold: ignored, the
  // misspelt token would send every write without one.
  auto r = run(ADHPACK_PATH, {"health"}, {{"XDG_CONFIG_HOME", xdg.string()}});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("unknown key 'tokne' (did you mean 'token'?)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("the keys a config file may hold: url, token"), std::string::npos) << r.err;
  // A token in a file every user can read.
  std::ofstream(cfg, std::ios::trunc) << json{{"url", daemon_->url()}, {"token", kToken}}.dump();
  fs::permissions(cfg, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read | fs::perms::others_read,
                  fs::perm_options::replace);
  auto open = run(ADHPACK_PATH, {"health"}, {{"XDG_CONFIG_HOME", xdg.string()}});
  EXPECT_EQ(open.code, 0) << open.err;
  EXPECT_NE(open.err.find("readable by all users"), std::string::npos) << open.err;
  EXPECT_NE(open.err.find("chmod 600"), std::string::npos) << open.err;
  // Private: silent.
  fs::permissions(cfg, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
  auto priv = run(ADHPACK_PATH, {"health"}, {{"XDG_CONFIG_HOME", xdg.string()}});
  EXPECT_EQ(priv.code, 0) << priv.err;
  EXPECT_EQ(priv.err.find("warning"), std::string::npos) << priv.err;
}

// --- Issue 36: confirmation above a threshold, progress bars, plot filters and error bars. ---

// A deposition the dry run expects to take hours (20 000 spheres, the standard preset: ~7 h on the
// project's machine); it is cancelled wherever a test lets it through.
json hours_long(int seed) {
  return {{"scene", "deposition"}, {"seed", seed}, {"particles", {{"count", 20000}}},
          {"fidelity", {{"preset", "standard"}}}, {"deposition", {{"adhesion_number", 10.0}}}};
}

TEST_F(CliTest, ASubmissionAboveAnHourAsksOnATerminalAndIsRefusedWithoutOne) {
  const json big = hours_long(3601);
  const auto dry = cli({"--json", "submit", write("hours.json", big), "--dry-run"});
  ASSERT_EQ(dry.code, 0) << dry.err;
  ASSERT_GT(json::parse(dry.out)["estimate"]["wall_time_s"].get<double>(), 2 * 3600.0) << "the spec must be one of hours";
  // Not on a terminal: refused, naming --yes and the estimate in hours; nothing queued.
  auto refused = cli({"submit", write("hours.json", big)});
  EXPECT_EQ(refused.code, 2) << refused.err;
  EXPECT_NE(refused.err.find("not submitted: this job is expected to take "), std::string::npos) << refused.err;
  EXPECT_TRUE(std::regex_search(refused.err, std::regex("take [0-9]+ h [0-9]{2} min of wall time"))) << refused.err;
  EXPECT_NE(refused.err.find("add --yes to submit it anyway"), std::string::npos) << refused.err;
  EXPECT_EQ(jobs_with_seed(3601), 0u);
  // On a terminal: the question, with the estimate; no (or nothing) queues nothing.
  for (const std::string answer : {"n\r", "\r"}) {
    auto no = tty({"submit", write("hours.json", big)}, answer);
    EXPECT_EQ(no.code, 1) << no.out;
    EXPECT_NE(no.out.find("This job is expected to take "), std::string::npos) << no.out;
    EXPECT_NE(no.out.find("above the 1 h 00 min that asks first"), std::string::npos) << no.out;
    EXPECT_NE(no.out.find("Submit it? [y/N]"), std::string::npos) << no.out;
    EXPECT_NE(no.out.find("not submitted: answered no"), std::string::npos) << no.out;
    EXPECT_EQ(jobs_with_seed(3601), 0u) << "answer '" << answer << "' queued the job";
  }
  // Yes queues it.
  auto yes = tty({"submit", write("hours.json", big)}, "y\r");
  EXPECT_EQ(yes.code, 0) << yes.out;
  EXPECT_NE(yes.out.find("submitted job "), std::string::npos) << yes.out;
  EXPECT_EQ(jobs_with_seed(3601), 1u);
  // --yes, and a threshold above the estimate, ask nothing and queue it.
  json other = hours_long(3602);
  auto flagged = cli({"--json", "submit", write("hours-yes.json", other), "--yes"});
  EXPECT_EQ(flagged.code, 0) << flagged.err;
  other["seed"] = 3603;
  auto raised = cli({"--json", "submit", write("hours-raised.json", other), "--confirm-above", "1e7"});
  EXPECT_EQ(raised.code, 0) << raised.err;
  EXPECT_EQ(jobs_with_seed(3602) + jobs_with_seed(3603), 2u);
  for (const auto& j : json::parse(cli({"--json", "list", "--limit", "10000"}).out))
    if (const auto seed = j.value("seed", std::int64_t{0}); seed >= 3601 && seed <= 3603) cli({"cancel", cell_id(j)});
  // A small job is submitted without a word, on a terminal too.
  json small = kCollision;
  small["collision"]["velocity_m_s"] = 0.71;
  auto quick = tty({"submit", write("quick.json", small)});
  EXPECT_EQ(quick.code, 0) << quick.out;
  EXPECT_EQ(quick.out.find("Submit it?"), std::string::npos) << quick.out;
}

TEST_F(CliTest, ASweepAboveAnHourInAllAsksToo) {
  // 3 Ad x 3 replicas of a 2000-sphere deposition (~5 min each): over an hour together, though no job is.
  json base = {{"scene", "deposition"}, {"seed", 3700}, {"particles", {{"count", 2000}}}, {"fidelity", {{"preset", "standard"}}},
               {"deposition", {{"adhesion_number", 10.0}}}};
  const json sweep = {{"base", base}, {"axes", {{"adhesion_number", {1.0, 10.0, 100.0}}, {"replicas", 3}}}};
  auto refused = cli({"sweep", write("sweep-hours.json", sweep)});
  EXPECT_EQ(refused.code, 2) << refused.err;
  EXPECT_NE(refused.err.find("not submitted: this sweep: 9 jobs, expected to take "), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("of run time in all (the longest "), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("--yes"), std::string::npos) << refused.err;
  EXPECT_EQ(jobs_with_seed(3700), 0u);
  auto no = tty({"sweep", write("sweep-hours.json", sweep)}, "n\r");
  EXPECT_EQ(no.code, 1) << no.out;
  EXPECT_NE(no.out.find("This sweep: 9 jobs, expected to take "), std::string::npos) << no.out;
  EXPECT_EQ(jobs_with_seed(3700), 0u);
  auto yes = cli({"--json", "sweep", write("sweep-hours.json", sweep), "--yes"});
  ASSERT_EQ(yes.code, 0) << yes.err;
  for (const auto& j : json::parse(yes.out)["jobs"]) cli({"cancel", cell_id(j)});
  // A bad sweep is still the daemon's to refuse, in its words (no estimate is asked for it).
  auto bad = cli({"sweep", write("sweep-bad.json", json{{"base", base}, {"axes", {{"adhesion_number", "ten"}}}})});
  EXPECT_EQ(bad.code, 1) << bad.err;
  EXPECT_NE(bad.err.find("Invalid sweep"), std::string::npos) << bad.err;
}

// On a terminal, `sweep --wait` draws one bar per running job under a line of what is done,
// redrawn in place, each line narrower than the terminal.
TEST_F(CliTest, WaitOnATerminalDrawsABarPerRunningJob) {
  json base = deposition(3.0);  // a few seconds each
  base["seed"] = 3800;
  base["fidelity"]["adaptive_time_step"] = false;
  base["deposition"]["max_sim_time_s"] = 1.5e-3;
  const json sweep = {{"base", base}, {"axes", {{"adhesion_number", {3.0, 4.0}}}}};
  auto r = tty({"sweep", write("bars.json", sweep), "--wait"}, "", 150);
  ASSERT_EQ(r.code, 0) << r.out;
  const auto ids = [&] {
    std::vector<std::string> v;
    for (const auto& j : json::parse(cli({"--json", "list", "--limit", "10000"}).out))
      if (j.value("seed", 0) == 3800) v.push_back(cell_id(j));
    return v;
  }();
  ASSERT_EQ(ids.size(), 2u);
  for (const auto& id : ids) {
    EXPECT_TRUE(std::regex_search(r.out, std::regex("job " + id + " running \\[#*-*\\] +[0-9]+%  ETA "))) << r.out;
    EXPECT_NE(r.out.find("job " + id + ": succeeded"), std::string::npos) << r.out;
  }
  EXPECT_NE(r.out.find("/2 done, "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\r\033["), std::string::npos) << "redrawn in place: " << r.out;
  EXPECT_NE(r.out.find("\033[J"), std::string::npos) << r.out;
  // Both bars in one frame: the two workers ran the two jobs at once.
  const std::regex frame("\\r\\n?job " + ids[0] + " running \\[[^\\r]*\\r\\njob " + ids[1] + " running \\[");
  EXPECT_TRUE(std::regex_search(r.out, frame)) << r.out;
  std::istringstream lines(r.out);
  std::size_t live = 0;
  for (std::string line; std::getline(lines, line, '\r');) {
    if (line.find("running [") == std::string::npos && line.find(" done, ") == std::string::npos) continue;  // not the live block
    const auto esc = line.find("\033[J");
    const std::string shown = esc == std::string::npos ? line : line.substr(esc + 3);
    EXPECT_LT(shown.size() - (shown.rfind('\n', 0) == 0 ? 1 : 0), 100u) << "a line as wide as the terminal: " << shown;
    ++live;
  }
  EXPECT_GT(live, 2u);
}

std::vector<const XmlElement*> elements(const XmlElement& root, const std::string& name, const std::string& cls = "") {
  std::vector<const XmlElement*> out;
  root.visit([&](const XmlElement& e) {
    if (e.name == name && (cls.empty() || (e.attrs.count("class") && e.attrs.at("class") == cls))) out.push_back(&e);
  });
  return out;
}

TEST_F(CliTest, PlotAdTakesTheResultFiltersAndDrawsStandardErrors) {
  // Two Ad values with two replicas each (a sweep), and a third Ad once, all under one label.
  const std::string label = "plot filters";
  json base = measured_deposition(2.0);
  base["seed"] = 3900;
  const json sweep = {{"label", label}, {"base", base}, {"axes", {{"adhesion_number", {2.0, 20.0}}, {"replicas", 2}}}};
  auto made = cli({"--json", "sweep", write("plot-sweep.json", sweep), "--wait"});
  ASSERT_EQ(made.code, 0) << made.err;
  const std::string sweep_id = std::to_string(json::parse(made.out)["id"].get<std::int64_t>());
  json single = measured_deposition(60.0);
  single["seed"] = 3900;
  ASSERT_EQ(cli({"submit", write("plot-single.json", single), "--label", label, "--wait"}).code, 0);

  // results --sweep: the sweep's four runs, as a table, JSON and CSV.
  auto res = cli({"--json", "results", "--sweep", sweep_id});
  ASSERT_EQ(res.code, 0) << res.err;
  const json runs = json::parse(res.out);
  ASSERT_EQ(runs.size(), 4u) << res.out;
  std::map<double, std::vector<double>> phi;  // Ad -> the runs' phi
  for (const auto& r : runs) {
    ASSERT_TRUE(r["phi"].is_number()) << r.dump();
    phi[r["ad"].get<double>()].push_back(r["phi"].get<double>());
  }
  auto csv = cli({"--csv", "results", "--sweep", sweep_id});
  ASSERT_EQ(csv.code, 0) << csv.err;
  EXPECT_EQ(std::count(csv.out.begin(), csv.out.end(), '\n'), 5) << csv.out;  // header + 4

  auto plot = [&](std::vector<std::string> args, const std::string& name) {
    const auto path = *dir_ / name;
    args.insert(args.begin(), {"plot", "ad", "-o", path.string()});
    auto r = cli(args);
    EXPECT_EQ(r.code, 0) << r.err;
    return XmlReader(read(path)).parse();
  };
  auto title_of = [](const XmlElement& doc) {
    std::string t;
    doc.visit([&](const XmlElement& e) {
      if (e.name == "text" && e.attrs.count("class") && e.attrs.at("class") == "plot-title") t = e.text;
    });
    return t;
  };
  // --sweep: its four runs, two points of two replicas, each with a bar of its standard error.
  const XmlElement by_sweep = plot({"--sweep", sweep_id}, "ad-sweep.svg");
  EXPECT_NE(title_of(by_sweep).find("of 4 stored deposition runs (sweep " + sweep_id + ")"), std::string::npos) << title_of(by_sweep);
  const XmlElement* phi_series = nullptr;
  by_sweep.visit([&](const XmlElement& e) {
    if (e.name == "g" && e.attrs.count("id") && e.attrs.at("id") == "series-phi-r5") phi_series = &e;
  });
  ASSERT_NE(phi_series, nullptr) << read(*dir_ / "ad-sweep.svg");
  const auto markers = elements(*phi_series, "circle");
  ASSERT_EQ(markers.size(), 2u);
  for (const auto* m : markers) EXPECT_EQ(m->attrs.at("data-n"), "2");
  const auto bars = elements(*phi_series, "g", "errorbar");
  ASSERT_EQ(bars.size(), 2u) << read(*dir_ / "ad-sweep.svg");
  std::vector<double> want;
  for (const auto& [ad, v] : phi) want.push_back(std::fabs(v[0] - v[1]) / 2);  // sd/sqrt(2) of two = |a - b| / 2
  for (std::size_t i = 0; i < 2; ++i)
    EXPECT_NEAR(std::stod(bars[i]->attrs.at("data-err")), want[i], 1e-3 * want[i] + 1e-12) << "Ad point " << i;
  bool says_what_the_bars_are = false;
  by_sweep.visit([&](const XmlElement& e) { says_what_the_bars_are |= e.text.find("standard error over the runs at one Ad") != std::string::npos; });
  EXPECT_TRUE(says_what_the_bars_are);

  // --label: the sweep's runs and the single one, whose point says n = 1 (open, no bar).
  const XmlElement by_label = plot({"--label", label}, "ad-label.svg");
  // (The XML reader keeps the entities as written.)
  EXPECT_NE(title_of(by_label).find("of 5 stored deposition runs (label &apos;" + label + "&apos;)"), std::string::npos) << title_of(by_label);
  std::size_t singles = 0;
  by_label.visit([&](const XmlElement& e) {
    if (e.name == "circle" && e.attrs.count("data-n") && e.attrs.at("data-n") == "1") {
      ++singles;
      EXPECT_EQ(e.attrs.at("fill"), "#fff");
      ASSERT_FALSE(e.children.empty());
      EXPECT_NE(e.children[0].text.find("n = 1: no standard error"), std::string::npos) << e.children[0].text;
    }
  });
  EXPECT_EQ(singles, 2u) << "phi and Z of Ad 60";
  bool says_n1 = false;
  by_label.visit([&](const XmlElement& e) { says_n1 |= e.text.find("open markers: one run (n = 1), no error bar") != std::string::npos; });
  EXPECT_TRUE(says_n1);
  // --w, --mine, --by: the same selection as `adhpack results`.
  EXPECT_NE(title_of(plot({"--label", label, "--w", "30"}, "ad-w.svg")).find("of 5 stored"), std::string::npos);
  EXPECT_NE(title_of(plot({"--label", label, "--w", "31"}, "ad-w31.svg")).find("of 0 stored"), std::string::npos);
  EXPECT_NE(title_of(plot({"--label", label, "--mine"}, "ad-mine.svg")).find("of 5 stored"), std::string::npos);
  EXPECT_NE(title_of(plot({"--label", label, "--by", "nobody"}, "ad-nobody.svg")).find("of 0 stored"), std::string::npos);
  auto mine_anon = cli({"plot", "ad", "--mine", "-o", (*dir_ / "x.svg").string()}, {}, false);
  EXPECT_EQ(mine_anon.code, 2) << "--mine without a token is refused as in results: " << mine_anon.err;
  auto eos_filtered = cli({"plot", "eos", "--label", label, "-o", (*dir_ / "x.svg").string()});
  EXPECT_EQ(eos_filtered.code, 2) << eos_filtered.err;
  EXPECT_NE(eos_filtered.err.find("`plot ad` only"), std::string::npos) << eos_filtered.err;
}

// The legend sat inside the frame, over the curves (the phase diagram's RCP line ran under it),
// and named the RCP line by its JSON key, rcp_line.
TEST_F(CliTest, PlotLegendsSitUnderTheFrameAndNameTheRcpLine) {
  ensure_depositions();
  for (const char* kind : {"phase", "eos", "ad"}) {
    const auto path = *dir_ / (std::string("legend-") + kind + ".svg");
    ASSERT_EQ(cli({"plot", kind, "-o", path.string()}).code, 0) << kind;
    const XmlElement doc = XmlReader(read(path)).parse();
    double frame_bottom = -1;
    doc.visit([&](const XmlElement& e) {
      if (e.name == "rect" && e.attrs.count("fill") && e.attrs.at("fill") == "none")
        frame_bottom = std::max(frame_bottom, std::stod(e.attrs.at("y")) + std::stod(e.attrs.at("height")));
    });
    ASSERT_GT(frame_bottom, 0) << kind;
    std::vector<std::string> labels;
    for (const auto* g : elements(doc, "g", "legend"))
      for (const auto& c : g->children)
        if (c.name == "text") {
          labels.push_back(c.text);
          EXPECT_GT(std::stod(c.attrs.at("y")), frame_bottom + 40) << kind << ": legend entry '" << c.text << "' inside or on the axes";
        }
    ASSERT_FALSE(labels.empty()) << kind;
    const double height = std::stod(doc.attrs.at("height"));
    EXPECT_LT(std::stod(elements(doc, "g", "legend").back()->children.back().attrs.at("y")), height) << kind << ": legend cut off";
    if (std::string(kind) == "phase") {
      EXPECT_NE(std::find(labels.begin(), labels.end(), "RCP line (random close packing)"), labels.end()) << read(path);
      for (const auto& l : labels) EXPECT_EQ(l.find("rcp_line"), std::string::npos) << l;
    }
  }
}

TEST(CliFirstHour, DaemonWarnsOfATokenFileReadableByAll) {
  const auto dir = temp_dir("open-token");
  {
    Daemon open(dir / "open", "t0ken");
    open.start(1, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read | fs::perms::others_read);
    Daemon priv(dir / "private", "t0ken");
    priv.start(1);
    open.stop();
    priv.stop();
  }
  std::ifstream ol(dir / "open" / "daemon.log"), pl(dir / "private" / "daemon.log");
  const std::string open_log{std::istreambuf_iterator<char>(ol), {}}, private_log{std::istreambuf_iterator<char>(pl), {}};
  EXPECT_NE(open_log.find("is readable by all users"), std::string::npos) << open_log;
  EXPECT_EQ(private_log.find("readable by all"), std::string::npos) << private_log;
  std::error_code ec;
  fs::remove_all(dir, ec);
}

// The README's examples must measure a bed: the demo sweep's every point is a spec the daemon
// accepts (an inlet refuses initial_volume_fraction), and the draft deposition settles with φ and Z.
TEST(CliFirstHour, ExamplesAreAcceptedAndTheDraftDepositionMeasuresABed) {
  const fs::path examples = fs::path(ADH_SOURCE_DIR) / "examples";
  std::ifstream sf(examples / "demo-sweep.json");
  const json sweep = json::parse(sf);
  const auto dir = temp_dir("examples");
  for (const auto& ad : sweep.at("axes").at("adhesion_number")) {
    json spec = sweep.at("base");
    spec["deposition"]["adhesion_number"] = ad;
    const auto path = dir / "point.json";
    std::ofstream(path) << spec.dump();
    auto e = run(ADHPACKD_PATH, {"run", "--estimate", path.string()});
    EXPECT_EQ(e.code, 0) << "demo sweep point Ad = " << ad << ": " << e.err;
  }
  auto r = run(ADHPACKD_PATH, {"run", (examples / "deposition-draft.json").string()}, {}, 170);
  ASSERT_EQ(r.code, 0) << r.err;
  const json res = json::parse(r.out);
  EXPECT_TRUE(res.at("analysis_valid").get<bool>()) << res.value("analysis_reason", "");
  ASSERT_TRUE(res.at("phi").is_number()) << r.out.substr(0, 400);
  ASSERT_TRUE(res.at("z_mean").is_number());
  EXPECT_GT(res["phi"].get<double>(), 0.1);
  EXPECT_LT(res["phi"].get<double>(), 0.7);
  EXPECT_TRUE(res.at("settled").get<bool>());
  std::error_code ec;
  fs::remove_all(dir, ec);
}

TEST(CliRefusals, AServerThatIsNotAdhpackdIsNamedNotDumped) {
  const std::string page = "<!DOCTYPE html><html><head><title>Welcome to nginx!</title></head><body>hi</body></html>";
  for (const std::string status : {"200 OK", "404 Not Found"}) {
    FakeServer web("HTTP/1.1 " + status + "\r\nServer: nginx/1.22.1\r\nContent-Type: text/html\r\nContent-Length: " +
                   std::to_string(page.size()) + "\r\nConnection: close\r\n\r\n" + page);
    auto r = run(ADHPACK_PATH, {"--url", web.url(), "status", "1"});
    EXPECT_EQ(r.code, 1) << status;
    EXPECT_NE(r.err.find("the server at " + web.url() + " is not an adhpackd"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("<html"), std::string::npos) << "raw HTML printed: " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  // No Server header, no content type, markup: the same.
  FakeServer bare("HTTP/1.1 200 OK\r\nContent-Length: " + std::to_string(page.size()) + "\r\nConnection: close\r\n\r\n" + page);
  auto b = run(ADHPACK_PATH, {"--url", bare.url(), "list"});
  EXPECT_EQ(b.code, 1);
  EXPECT_NE(b.err.find("is not an adhpackd"), std::string::npos) << b.err;
}

TEST(CliRefusals, UnreachableServer) {
  const auto port = free_port();  // nothing listens there once the probe socket closed
  auto r = run(ADHPACK_PATH, {"--url", "http://127.0.0.1:" + std::to_string(port), "health"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("cannot reach adhpackd"), std::string::npos) << r.err;
  auto u = run(ADHPACK_PATH, {"--url", "ftp://x", "health"});
  EXPECT_EQ(u.code, 2) << u.err;
}

TEST(CliRefusals, ServerThatNeverAnswersTimesOut) {
  FakeServer silent("");
  const auto t0 = std::chrono::steady_clock::now();
  auto r = run(ADHPACK_PATH, {"--url", silent.url(), "--timeout", "1", "status", "1"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("did not answer"), std::string::npos) << r.err;
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
}

TEST(CliRefusals, MalformedReplies) {
  FakeServer garbage("this is not HTTP at all\r\n\r\n");
  auto r = run(ADHPACK_PATH, {"--url", garbage.url(), "status", "1"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("malformed"), std::string::npos) << r.err;
  FakeServer not_json("HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: 5\r\nConnection: close\r\n\r\n{oops");
  auto j = run(ADHPACK_PATH, {"--url", not_json.url(), "status", "1"});
  EXPECT_EQ(j.code, 1);
  EXPECT_NE(j.err.find("malformed reply"), std::string::npos) << j.err;
  FakeServer wrong_shape("HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: 2\r\nConnection: close\r\n\r\n[]");
  auto w = run(ADHPACK_PATH, {"--url", wrong_shape.url(), "results"});
  EXPECT_EQ(w.code, 1);
  EXPECT_NE(w.err.find("unexpected reply"), std::string::npos) << w.err;
}

}  // namespace
}  // namespace adh::cli_test
