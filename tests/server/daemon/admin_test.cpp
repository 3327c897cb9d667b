// The admin's commands on a data directory, against a real daemon: `adhpackd backup` while the
// daemon serves and a job runs (SQLite's online backup API, no lock needed), `adhpackd restore`
// into a new directory (integrity_check, every result and snapshot back, the daemon serves it),
// and the refusals: a restore beside a serving daemon, over a ledger, from a corrupt backup.
#include "tests/server/daemon/daemon_fixture.hpp"

#include "tests/support/sqlite_query.hpp"

#include <fstream>
#include <map>

namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using namespace adh::test;

// Runs `adhpackd ARGS...` to its end.
RunResult adhpackd(const std::vector<std::string>& args) { return run(ADHPACKD_PATH, args); }

class AdminTest : public DaemonFixture {
 protected:
  static std::int64_t submit(Daemon& d, const json& spec) { return submit_to(d, spec, {202, 200}); }
};

TEST_F(AdminTest, BackupWhileServingThenRestoreGivesEveryResultBack) {
  auto& d = start_on(dir_ / "data", 2);
  std::vector<std::int64_t> done;
  for (int seed : {1, 2, 3}) done.push_back(submit(d, collision_spec(seed)));
  for (int seed : {4, 5}) done.push_back(submit(d, small_deposition(seed)));
  for (auto id : done) ASSERT_EQ(d.wait_job(id)["state"], "succeeded") << id;
  const auto running = submit(d, long_spec(9));  // runs through the backup
  d.wait_state(running, "running");
  std::map<std::int64_t, std::string> before;
  for (auto id : done) before[id] = d.get("/v1/results/" + std::to_string(id)).body;

  // Beside the daemon's lock on the data directory, and while it keeps taking jobs.
  const auto backup = dir_ / "backup";
  const auto b = adhpackd({"backup", "--data", (dir_ / "data").string(), backup.string()});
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
  const auto again = adhpackd({"backup", "--data", (dir_ / "data").string(), backup.string()});
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.err.find("is not an empty directory"), std::string::npos) << again.err;
  // Restoring beside the serving daemon, into its own directory, is refused by the lock.
  const auto busy = adhpackd({"restore", backup.string(), "--data", (dir_ / "data").string()});
  EXPECT_EQ(busy.code, 2);
  EXPECT_NE(busy.err.find("is locked"), std::string::npos) << busy.err;

  const auto restored = dir_ / "restored";
  const auto r = adhpackd({"restore", backup.string(), "--data", restored.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["results"], 5);
  EXPECT_EQ(sql_one(restored / "adhpack.sqlite", "PRAGMA integrity_check"), "ok");
  // Over a ledger: refused.
  const auto over = adhpackd({"restore", backup.string(), "--data", restored.string()});
  EXPECT_EQ(over.code, 2);
  EXPECT_NE(over.err.find("already holds a ledger"), std::string::npos) << over.err;

  auto& d2 = start_on(restored, 1);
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
  auto& d = start_on(dir_ / "data", 1);
  ASSERT_EQ(d.wait_job(submit(d, collision_spec(1)))["state"], "succeeded");
  const auto backup = dir_ / "backup";
  ASSERT_EQ(adhpackd({"backup", "--data", (dir_ / "data").string(), backup.string()}).code, 0);
  EXPECT_EQ(adhpackd({"restore", "--check", backup.string()}).code, 0);
  {  // every page after the first (the schema) overwritten: the tables are junk
    const auto size = fs::file_size(backup / "adhpack.sqlite");
    ASSERT_GT(size, 4096u);
    std::fstream f(backup / "adhpack.sqlite", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(4096);
    const std::string junk(size - 4096, '\x5a');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  const auto r = adhpackd({"restore", backup.string(), "--data", (dir_ / "new").string()});
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "new" / "adhpack.sqlite"));
  EXPECT_NE(r.err.find("adhpackd restore:"), std::string::npos) << r.err;
  const auto missing = adhpackd({"restore", (dir_ / "data" / "snapshots").string(), "--data", (dir_ / "x").string()});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("is not an adhpackd backup"), std::string::npos) << missing.err;
}

// A backup killed part-way restored "61 results and 8 snapshots" with exit 0, and a truncated
// snapshot in a backup was not detected at all (issue 37 item 11). A backup is now written to
// DEST.partial and renamed only when complete, with a manifest of sizes and SHA-256; restore checks
// what --check checks and refuses: a truncated file, a missing snapshot, a backup never finished.
TEST_F(AdminTest, APartialOrTruncatedBackupIsRefusedAndRestoresNothing) {
  auto& d = start_on(dir_ / "data", 1);
  ASSERT_EQ(d.wait_job(submit(d, small_deposition(7)))["state"], "succeeded");
  const auto backup = dir_ / "backup";
  const auto b = adhpackd({"backup", "--data", (dir_ / "data").string(), backup.string()});
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_TRUE(fs::exists(backup / "backup-manifest.json"));
  EXPECT_FALSE(fs::exists(backup.string() + ".partial"));
  const auto check = adhpackd({"restore", "--check", backup.string()});
  EXPECT_EQ(check.code, 0) << check.err;
  EXPECT_TRUE(json::parse(check.out)["manifest_checked"].get<bool>());

  fs::path snapshot;
  for (const auto& e : fs::directory_iterator(backup / "snapshots")) snapshot = e.path();
  ASSERT_FALSE(snapshot.empty());
  const auto size = fs::file_size(snapshot);
  fs::resize_file(snapshot, size / 2);  // what a copy killed part-way leaves
  for (const auto& args : {std::vector<std::string>{"restore", "--check", backup.string()},
                           std::vector<std::string>{"restore", backup.string(), "--data", (dir_ / "new").string()}}) {
    const auto r = adhpackd(args);
    EXPECT_NE(r.code, 0) << r.out;
    EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "new" / "adhpack.sqlite"));
  fs::remove(snapshot);  // gone altogether: refused too
  EXPECT_NE(adhpackd({"restore", backup.string(), "--data", (dir_ / "new2").string()}).code, 0);
  EXPECT_FALSE(fs::exists(dir_ / "new2" / "adhpack.sqlite"));
  // A backup that never finished has no DEST at all, only DEST.partial: nothing to restore from.
  fs::create_directories(dir_ / "unfinished.partial" / "snapshots");
  fs::copy_file(backup / "adhpack.sqlite", dir_ / "unfinished.partial" / "adhpack.sqlite");
  EXPECT_NE(adhpackd({"restore", (dir_ / "unfinished").string(), "--data", (dir_ / "new3").string()}).code, 0);
}

}  // namespace
