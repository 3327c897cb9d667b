// The ledger on its own: migrations by user_version, start-up recovery, dedup inside submit.
#include "server/store/ledger.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
struct TempDb {
  fs::path dir = fs::temp_directory_path() / ("adh-store-" + std::to_string(std::random_device{}()));
  TempDb() { fs::create_directories(dir); }
  ~TempDb() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  fs::path db() const { return dir / "adhpack.sqlite"; }
};
adh::store::NewJob job(const std::string& hash) { return {json{{"scene", "collision"}}, hash, 1, "v", "collision"}; }
int user_version(const fs::path& db) {
  adh::store::Connection c(db.string(), adh::store::Connection::Mode::read_only);
  adh::store::Statement s(c, "PRAGMA user_version");
  return s.step() ? static_cast<int>(s.get_int(0)) : -1;
}
}  // namespace

TEST(Store, MigratesOnceAndRefusesANewerSchema) {
  TempDb t;
  { adh::store::Store s(t.db()); }
  EXPECT_EQ(user_version(t.db()), adh::store::kSchemaVersion);
  { adh::store::Store s(t.db()); }  // re-open: nothing to do
  EXPECT_EQ(user_version(t.db()), adh::store::kSchemaVersion);
  {
    adh::store::Connection c(t.db().string(), adh::store::Connection::Mode::read_write);
    c.exec("PRAGMA user_version = 99");
  }
  EXPECT_THROW(adh::store::Store s(t.db()), adh::store::DbError);
}

TEST(Store, RecoveryRequeuesRunningJobsAndKeepsFinishedOnes) {
  TempDb t;
  adh::store::Store s(t.db());
  auto [sweep, r] = s.submit({job("a"), job("b")}, false);
  ASSERT_EQ(r.size(), 2u);
  ASSERT_TRUE(s.mark_running(r[0].id));
  ASSERT_TRUE(s.mark_running(r[1].id));
  s.finish_succeeded(r[0].id, json{{"phi", 0.5}}, {}, std::nullopt);
  EXPECT_EQ(s.recover_interrupted(3).requeued, 1);
  EXPECT_EQ(s.job(r[0].id)->state, "succeeded");
  EXPECT_EQ(s.job(r[1].id)->state, "queued");
  EXPECT_EQ(s.job(r[1].id)->attempts, 1);
  ASSERT_TRUE(s.mark_running(r[1].id));
  EXPECT_EQ(s.job(r[1].id)->attempts, 2);
  EXPECT_EQ(s.integrity_check(), "ok");
}

TEST(Store, SubmitDeduplicatesLiveJobsUnlessForced) {
  TempDb t;
  adh::store::Store s(t.db());
  const auto first = s.submit({job("h")}, false).second.at(0);
  const auto again = s.submit({job("h")}, false).second.at(0);
  EXPECT_TRUE(first.created);
  EXPECT_FALSE(again.created);
  EXPECT_EQ(first.id, again.id);
  EXPECT_TRUE(s.submit({job("h")}, true).second.at(0).created);
  // A cancelled job does not block a new run of the same spec.
  const auto other = s.submit({job("k")}, false).second.at(0);
  ASSERT_TRUE(s.cancel_queued(other.id));
  EXPECT_TRUE(s.submit({job("k")}, false).second.at(0).created);
}

TEST(Store, AJobRunningAtRepeatedCrashesFailsInsteadOfLooping) {
  TempDb t;
  adh::store::Store s(t.db());
  const auto id = s.submit({job("crashy")}, false).second.at(0).id;
  for (int crash = 1; crash <= 2; ++crash) {
    ASSERT_TRUE(s.mark_running(id));
    const auto r = s.recover_interrupted(3);
    EXPECT_EQ(r.requeued, 1);
    EXPECT_EQ(r.failed, 0);
  }
  ASSERT_TRUE(s.mark_running(id));  // third attempt
  const auto r = s.recover_interrupted(3);
  EXPECT_EQ(r.requeued, 0);
  EXPECT_EQ(r.failed, 1);
  const auto j = s.job(id);
  EXPECT_EQ(j->state, "failed");
  EXPECT_EQ(j->attempts, 3);
  EXPECT_NE(j->error->find("3 times"), std::string::npos) << *j->error;
}
