// Results exchange end to end, with two real daemons: `adhpack export` from one (spec, hash,
// code version, label, host, times, result, snapshot), `adhpack import` into the other, a second
// import that adds nothing, and bundles that must import nothing at all: a file changed after
// export (checksum), a record edited with its checksum redone (spec hash, checked by the daemon,
// in the middle of a bundle whose first record is good), a foreign bundle version, a directory
// that is no bundle. `adhpackd run --out` bundles import the same way, and `adhpackd import`
// merges one offline, refused while a daemon serves the directory.
#include "tests/client/cli/cli_helpers.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bundle/bundle.hpp"

#include <sstream>

namespace adh::cli_test {
namespace {
using nlohmann::json;

void spit(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary | std::ios::trunc) << s; }
// Rewrites a file of a bundle and its manifest entry, as someone editing it by hand would.
void edit_with_checksum(const fs::path& bundle, const std::string& path, const std::string& text) {
  spit(bundle / path, text);
  json m = json::parse(slurp(bundle / "manifest.json"));
  for (auto& f : m["files"])
    if (f["path"] == path) f["sha256"] = adh::bundle::sha256_hex(text), f["bytes"] = text.size();
  spit(bundle / "manifest.json", m.dump(2));
}

json collision(int seed) { return {{"scene", "collision"}, {"seed", seed}, {"collision", {{"velocity_m_s", 0.5 + 0.1 * seed}}}}; }

class ExchangeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = temp_dir("exchange");
    a_ = std::make_unique<Daemon>(dir_ / "a", "token-a");
    b_ = std::make_unique<Daemon>(dir_ / "b", "token-b");
    a_->start(2);
    b_->start(1);
  }
  void TearDown() override {
    a_.reset();
    b_.reset();
    remove_unless_kept(dir_, HasFailure());
  }
  RunResult cli(const Daemon& d, const std::string& token, std::vector<std::string> args) {
    args.insert(args.begin(), {"--url", d.url()});
    return run(ADHPACK_PATH, args, {{"ADHPACK_TOKEN", token}, {"XDG_CONFIG_HOME", (dir_ / "xdg").string()}});
  }
  RunResult on_a(std::vector<std::string> args) { return cli(*a_, "token-a", std::move(args)); }
  RunResult on_b(std::vector<std::string> args) { return cli(*b_, "token-b", std::move(args)); }
  std::int64_t submit_wait(const json& spec, const std::string& label) {
    const auto f = dir_ / ("spec-" + std::to_string(spec_count_++) + ".json");
    std::ofstream(f) << spec.dump();
    auto r = on_a({"--json", "submit", f.string(), "--label", label, "--wait"});
    EXPECT_EQ(r.code, 0) << r.err;
    return json::parse(r.out).at("job_id").get<std::int64_t>();
  }
  json results_of_b() {
    auto r = on_b({"--json", "results"});
    EXPECT_EQ(r.code, 0) << r.err;
    return json::parse(r.out);
  }
  fs::path dir_;
  std::unique_ptr<Daemon> a_, b_;
  int spec_count_ = 0;
};

TEST_F(ExchangeTest, ExportFromOneDaemonImportIntoAnotherOnceAndRefuseWhatIsBroken) {
  const auto c1 = submit_wait(collision(1), "lab A"), c2 = submit_wait(collision(2), "lab A");
  const auto dep = submit_wait(adh::test::small_deposition(3), "lab A bed");
  const auto bundle = dir_ / "bundle";
  auto e = on_a({"--json", "export", bundle.string(), "--snapshots"});
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_EQ(json::parse(e.out)["records"], 3);
  EXPECT_EQ(json::parse(e.out)["snapshots"], 1);
  const json manifest = json::parse(slurp(bundle / "manifest.json"));
  EXPECT_EQ(manifest["format"], "adhpack-results-bundle");
  EXPECT_EQ(manifest["version"], 1);
  EXPECT_EQ(manifest["source"], a_->url());
  EXPECT_EQ(manifest["files"].size(), 2u);  // results.jsonl and the deposition's snapshot
  std::istringstream lines(slurp(bundle / "results.jsonl"));
  std::string first;
  std::getline(lines, first);
  const json rec = json::parse(first);
  EXPECT_EQ(rec["origin_job_id"], c1);
  for (const char* k : {"spec", "spec_hash", "code_version", "seed", "label", "host", "created_at", "finished_at", "result"})
    EXPECT_TRUE(rec.contains(k) && !rec[k].is_null()) << k << " in " << first;

  auto i = on_b({"--json", "import", bundle.string()});
  ASSERT_EQ(i.code, 0) << i.err;
  const json s = json::parse(i.out);
  EXPECT_EQ(s["records"], 3);
  EXPECT_EQ(s["imported"], 3);
  EXPECT_EQ(s["existing"], 0);
  EXPECT_EQ(s["snapshots"], 1);
  json in_b = results_of_b();
  ASSERT_EQ(in_b.size(), 3u);
  std::map<std::string, json> by_hash;
  for (const auto& r : in_b) {
    const auto job = json::parse(on_b({"--json", "status", std::to_string(r["job_id"].get<std::int64_t>())}).out);
    by_hash[job.value("spec_hash", std::string())] = r;
    EXPECT_EQ(job["state"], "succeeded");
    EXPECT_TRUE(job["origin"].is_object()) << job.dump();
    EXPECT_EQ(job["origin"]["source"], a_->url());
  }
  // The same numbers, labels and snapshot bytes as on A, under B's own ids and routes.
  for (auto id : {c1, c2, dep}) {
    const auto ja = json::parse(on_a({"--json", "status", std::to_string(id)}).out);
    ASSERT_TRUE(by_hash.count(ja["spec_hash"].get<std::string>())) << ja.dump();
    const json& rb = by_hash[ja["spec_hash"].get<std::string>()];
    EXPECT_EQ(rb["label"], ja["label"]);
    const auto ra = json::parse(on_a({"--json", "results", "--label", ja["label"].get<std::string>()}).out);
    for (const auto& x : ra)
      if (x["job_id"] == id) {
        EXPECT_EQ(rb["phi"], x["phi"]);
        EXPECT_EQ(rb["z_mean"], x["z_mean"]);
        EXPECT_EQ(rb["result"]["wall_time_s"], x["result"]["wall_time_s"]);
      }
  }
  const auto dep_hash = json::parse(on_a({"--json", "status", std::to_string(dep)}).out)["spec_hash"].get<std::string>();
  const auto b_dep = by_hash[dep_hash]["job_id"].get<std::int64_t>();
  EXPECT_EQ(by_hash[dep_hash]["result"]["snapshot"], "/v1/results/" + std::to_string(b_dep) + "/snapshot");
  ASSERT_EQ(on_a({"download", std::to_string(dep), "-o", (dir_ / "a.h5").string()}).code, 0);
  ASSERT_EQ(on_b({"download", std::to_string(b_dep), "-o", (dir_ / "b.h5").string()}).code, 0);
  EXPECT_EQ(slurp(dir_ / "a.h5"), slurp(dir_ / "b.h5"));

  // Again: nothing new.
  auto again = on_b({"--json", "import", bundle.string()});
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(json::parse(again.out)["imported"], 0);
  EXPECT_EQ(json::parse(again.out)["existing"], 3);
  EXPECT_EQ(results_of_b().size(), 3u);

  // A result changed after export: the checksum no longer matches; refused here, nothing sent.
  const auto tampered = dir_ / "tampered";
  fs::copy(bundle, tampered, fs::copy_options::recursive);
  std::string text = slurp(tampered / "results.jsonl");
  const auto at = text.find("\"phi\":");
  ASSERT_NE(at, std::string::npos);
  text.insert(at + 6, "9");
  spit(tampered / "results.jsonl", text);
  auto t = on_b({"import", tampered.string()});
  EXPECT_EQ(t.code, 2) << t.err;
  EXPECT_NE(t.err.find("does not match its checksum"), std::string::npos) << t.err;

  // A new record (a new seed) first, then one whose spec was edited, checksums redone: the
  // daemon refuses the bundle on the second record and stores neither.
  const auto edited = dir_ / "edited";
  fs::copy(bundle, edited, fs::copy_options::recursive);
  json good = rec, bad = rec;
  good["spec"]["seed"] = 999;
  good["seed"] = 999;
  bad["spec"]["collision"]["velocity_m_s"] = 3.0;
  {  // the good record's hash as the daemon computes it: from A, by submitting its spec (dry run)
    spit(dir_ / "good.json", good["spec"].dump());
    auto dry = on_a({"--json", "submit", (dir_ / "good.json").string(), "--dry-run"});
    ASSERT_EQ(dry.code, 0) << dry.err;
    good["spec_hash"] = json::parse(dry.out)["spec_hash"];
  }
  edit_with_checksum(edited, "results.jsonl", good.dump() + "\n" + bad.dump() + "\n");
  {
    json m = json::parse(slurp(edited / "manifest.json"));
    m["records"] = 2;
    json files = json::array();
    for (const auto& f : m["files"])
      if (f["path"] == "results.jsonl") files.push_back(f);
    m["files"] = files;
    spit(edited / "manifest.json", m.dump(2));
    fs::remove_all(edited / "snapshots");
  }
  auto ed = on_b({"import", edited.string()});
  EXPECT_EQ(ed.code, 1) << ed.err;
  EXPECT_NE(ed.err.find("record 2: spec_hash does not match its spec and code version"), std::string::npos) << ed.err;
  EXPECT_NE(ed.err.find("nothing was imported"), std::string::npos) << ed.err;
  EXPECT_EQ(results_of_b().size(), 3u) << "the good first record must not be stored either";

  // Another bundle version, and a directory that is no bundle.
  const auto future = dir_ / "future";
  fs::copy(bundle, future, fs::copy_options::recursive);
  json m = json::parse(slurp(future / "manifest.json"));
  m["version"] = 2;
  spit(future / "manifest.json", m.dump());
  auto fv = on_b({"import", future.string()});
  EXPECT_EQ(fv.code, 2);
  EXPECT_NE(fv.err.find("bundle version 2 is not supported: this build reads version 1"), std::string::npos) << fv.err;
  auto wrong = on_b({"import", (dir_ / "a").string()});
  EXPECT_EQ(wrong.code, 2);
  EXPECT_NE(wrong.err.find("is not an adhpack results bundle"), std::string::npos) << wrong.err;
  EXPECT_EQ(results_of_b().size(), 3u);
}

TEST_F(ExchangeTest, RunOutBundlesImportThroughTheDaemonAndOffline) {
  spit(dir_ / "laptop.json", json{{"scene", "collision"}, {"seed", 5}, {"label", "laptop"}, {"collision", {{"velocity_m_s", 0.7}}}}.dump());
  const auto out = dir_ / "laptop-run";
  auto r = run(ADHPACKD_PATH, {"run", (dir_ / "laptop.json").string(), "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const json printed = json::parse(r.out);
  auto i = on_b({"--json", "import", out.string()});
  ASSERT_EQ(i.code, 0) << i.err;
  EXPECT_EQ(json::parse(i.out)["imported"], 1);
  json in_b = results_of_b();
  ASSERT_EQ(in_b.size(), 1u);
  EXPECT_EQ(in_b[0]["label"], "laptop");
  EXPECT_EQ(in_b[0]["result"]["restitution"], printed["restitution"]) << in_b.dump();
  EXPECT_EQ(json::parse(on_b({"--json", "import", out.string()}).out)["imported"], 0);

  // Offline into B's data directory: refused while B serves it, merged once B is stopped.
  spit(dir_ / "laptop2.json", json{{"scene", "collision"}, {"seed", 6}, {"collision", {{"velocity_m_s", 0.8}}}}.dump());
  const auto out2 = dir_ / "laptop-run-2";
  ASSERT_EQ(run(ADHPACKD_PATH, {"run", (dir_ / "laptop2.json").string(), "--out", out2.string()}).code, 0);
  const auto data_b = (dir_ / "b" / "store").string();
  auto busy = run(ADHPACKD_PATH, {"import", out2.string(), "--data", data_b});
  EXPECT_EQ(busy.code, 2);
  EXPECT_NE(busy.err.find("import through it instead: adhpack import"), std::string::npos) << busy.err;
  b_->stop();
  auto off = run(ADHPACKD_PATH, {"import", out2.string(), "--data", data_b});
  ASSERT_EQ(off.code, 0) << off.err;
  EXPECT_EQ(json::parse(off.out)["imported"], 1);
  auto off_again = run(ADHPACKD_PATH, {"import", out.string(), "--data", data_b});
  ASSERT_EQ(off_again.code, 0) << off_again.err;
  EXPECT_EQ(json::parse(off_again.out)["existing"], 1);
  b_->start(1);
  EXPECT_EQ(results_of_b().size(), 2u);
}

}  // namespace
}  // namespace adh::cli_test
