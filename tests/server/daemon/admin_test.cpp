// The admin's commands on a data directory, against a real daemon: `adhpackd backup` while the
// daemon serves and a job runs (SQLite's online backup API, no lock needed), `adhpackd restore`
// into a new directory (integrity_check, every result and snapshot back, the daemon serves it),
// and the refusals: a restore beside a serving daemon, over a ledger, from a corrupt backup.
#include "tests/server/daemon/daemon_fixture.hpp"

#include <sqlite3.h>

#include <fcntl.h>

#include <fstream>
#include <map>

namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using namespace adh::test;

struct ToolRun {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

// Runs adhpackd with `args`, stdout and stderr to files, and waits for it.
ToolRun adhpackd(const std::vector<std::string>& args, const fs::path& scratch) {
  const auto out = scratch / "tool.out", err = scratch / "tool.err";
  const pid_t pid = fork();
  if (pid == 0) {
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    dup2(o, 1);
    dup2(e, 2);
    std::vector<std::string> a{ADHPACKD_PATH};
    a.insert(a.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int st = 0;
  waitpid(pid, &st, 0);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st), slurp(out), slurp(err)};
}

std::string sql_one(const fs::path& db, const std::string& sql) {
  sqlite3* h = nullptr;
  if (sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) return "open failed";
  sqlite3_stmt* st = nullptr;
  std::string out;
  if (sqlite3_prepare_v2(h, sql.c_str(), -1, &st, nullptr) == SQLITE_OK) {
    while (sqlite3_step(st) == SQLITE_ROW) {
      const auto* t = sqlite3_column_text(st, 0);
      out += (out.empty() ? "" : "\n") + std::string(t ? reinterpret_cast<const char*>(t) : "NULL");
    }
  } else {
    out = sqlite3_errmsg(h);
  }
  sqlite3_finalize(st);
  sqlite3_close(h);
  return out;
}

// A deposition that ends in about a second and writes a snapshot (20 spheres, capped time).
json small_deposition(int seed) {
  return {{"scene", "deposition"},
          {"seed", seed},
          {"particles", {{"count", 20}}},
          {"fidelity", {{"preset", "draft"}}},
          {"deposition",
           {{"adhesion_number", 10}, {"box_side_radii", 5}, {"insertion", "column"}, {"initial_volume_fraction", 0.2},
            {"max_sim_time_s", 2e-4}}}};
}

class AdminTest : public ::testing::Test {
 protected:
  void SetUp() override { root_ = temp_dir("admin"); }
  void TearDown() override {
    for (auto& d : daemons_) d.reset();
    if (!HasFailure()) {
      std::error_code ec;
      fs::remove_all(root_, ec);
    } else {
      std::cerr << "directories kept: " << root_ << "\n";
    }
  }
  Daemon& start(const fs::path& data, int workers = 2) {
    daemons_.push_back(std::make_unique<Daemon>(data));
    daemons_.back()->start(workers);
    return *daemons_.back();
  }
  static std::int64_t submit(Daemon& d, const json& spec) {
    auto r = d.post("/v1/jobs", spec);
    EXPECT_TRUE(r.status == 202 || r.status == 200) << r.body;
    return json::parse(r.body).at("id").get<std::int64_t>();
  }
  fs::path root_;
  std::vector<std::unique_ptr<Daemon>> daemons_;
};

TEST_F(AdminTest, BackupWhileServingThenRestoreGivesEveryResultBack) {
  auto& d = start(root_ / "data", 2);
  std::vector<std::int64_t> done;
  for (int seed : {1, 2, 3}) done.push_back(submit(d, collision_spec(seed)));
  for (int seed : {4, 5}) done.push_back(submit(d, small_deposition(seed)));
  for (auto id : done) ASSERT_EQ(d.wait_job(id)["state"], "succeeded") << id;
  const auto running = submit(d, long_spec(9));  // runs through the backup
  d.wait_state(running, "running");
  std::map<std::int64_t, std::string> before;
  for (auto id : done) before[id] = d.get("/v1/results/" + std::to_string(id)).body;

  // Beside the daemon's lock on the data directory, and while it keeps taking jobs.
  const auto backup = root_ / "backup";
  const auto b = adhpackd({"backup", "--data", (root_ / "data").string(), backup.string()}, root_);
  ASSERT_EQ(b.code, 0) << b.err;
  const json summary = json::parse(b.out);
  EXPECT_EQ(summary["integrity"], "ok");
  EXPECT_EQ(summary["results"], 5);
  EXPECT_EQ(summary["jobs"], 6);
  EXPECT_EQ(summary["snapshots"], 2);
  EXPECT_EQ(summary["snapshots_missing"], 0);
  EXPECT_EQ(d.get("/readyz").status, 200);
  const auto after = submit(d, collision_spec(10));  // not in the backup
  ASSERT_EQ(d.wait_job(after)["state"], "succeeded");

  // A second backup into the same place is refused, and leaves the first as it was.
  const auto again = adhpackd({"backup", "--data", (root_ / "data").string(), backup.string()}, root_);
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.err.find("is not an empty directory"), std::string::npos) << again.err;
  // Restoring beside the serving daemon, into its own directory, is refused by the lock.
  const auto busy = adhpackd({"restore", backup.string(), "--data", (root_ / "data").string()}, root_);
  EXPECT_EQ(busy.code, 2);
  EXPECT_NE(busy.err.find("is locked"), std::string::npos) << busy.err;

  const auto restored = root_ / "restored";
  const auto r = adhpackd({"restore", backup.string(), "--data", restored.string()}, root_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["results"], 5);
  EXPECT_EQ(sql_one(restored / "adhpack.sqlite", "PRAGMA integrity_check"), "ok");
  // Over a ledger: refused.
  const auto over = adhpackd({"restore", backup.string(), "--data", restored.string()}, root_);
  EXPECT_EQ(over.code, 2);
  EXPECT_NE(over.err.find("already holds a ledger"), std::string::npos) << over.err;

  auto& d2 = start(restored, 1);
  for (auto id : done) EXPECT_EQ(d2.get("/v1/results/" + std::to_string(id)).body, before[id]) << id;
  EXPECT_EQ(d2.get("/v1/results/" + std::to_string(after)).status, 404);
  for (auto id : {done[3], done[4]}) {
    auto snap = d2.get("/v1/results/" + std::to_string(id) + "/snapshot");
    ASSERT_EQ(snap.status, 200) << id;
    EXPECT_EQ(snap.body, d.get("/v1/results/" + std::to_string(id) + "/snapshot").body) << id;
  }
  // The job that was running at the backup is queued again in the copy (the restored daemon
  // picks it up); cancel it there and in the original.
  EXPECT_NE(d2.get_json("/v1/jobs/" + std::to_string(running))["state"], "succeeded");
  d2.del("/v1/jobs/" + std::to_string(running));
  d.del("/v1/jobs/" + std::to_string(running));
}

TEST_F(AdminTest, ACorruptBackupIsRefusedAndRestoresNothing) {
  auto& d = start(root_ / "data", 1);
  ASSERT_EQ(d.wait_job(submit(d, collision_spec(1)))["state"], "succeeded");
  const auto backup = root_ / "backup";
  ASSERT_EQ(adhpackd({"backup", "--data", (root_ / "data").string(), backup.string()}, root_).code, 0);
  EXPECT_EQ(adhpackd({"restore", "--check", backup.string()}, root_).code, 0);
  {  // every page after the first (the schema) overwritten: the tables are junk
    const auto size = fs::file_size(backup / "adhpack.sqlite");
    ASSERT_GT(size, 4096u);
    std::fstream f(backup / "adhpack.sqlite", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(4096);
    const std::string junk(size - 4096, '\x5a');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  const auto r = adhpackd({"restore", backup.string(), "--data", (root_ / "new").string()}, root_);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_FALSE(fs::exists(root_ / "new" / "adhpack.sqlite"));
  EXPECT_NE(r.err.find("adhpackd restore:"), std::string::npos) << r.err;
  const auto missing = adhpackd({"restore", (root_ / "data" / "snapshots").string(), "--data", (root_ / "x").string()}, root_);
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("is not an adhpackd backup"), std::string::npos) << missing.err;
}

}  // namespace
