// The ledger on its own: migrations by user_version, start-up recovery, dedup inside submit.
#include "server/store/ledger.hpp"
#include "tests/support/scratch.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
struct TempDb {
  adh::test::TempDir scratch{"store"};
  const fs::path& dir = scratch.path;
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

// A database written by a daemon of schema version 1 (no labels; results naming their snapshot by
// its path on the server's disk) opens under this build: the migration keeps every job and result,
// adds the label column, and rewrites the snapshot field to the route that serves the file.
TEST(Store, MigratesASchemaOneDatabaseKeepingItsRowsAndRenamingSnapshots) {
  TempDb t;
  {
    adh::store::Connection c(t.db().string(), adh::store::Connection::Mode::read_write);
    adh::store::migrate(c, 1);
    c.exec(R"SQL(
INSERT INTO jobs(id, state, spec, spec_hash, seed, code_version, scene, created_at, finished_at)
  VALUES (1, 'succeeded', '{"scene":"deposition"}', 'h1', 1, 'old', 'deposition', 10, 20),
         (2, 'succeeded', '{"scene":"collision"}', 'h2', 1, 'old', 'collision', 11, 21);
INSERT INTO results(job_id, scene, phi, z_mean, result, summary, snapshot, finished_at)
  VALUES (1, 'deposition', 0.25, 3.5,
          '{"phi":0.25,"z_mean":3.5,"snapshot":"/var/lib/adhpack/snapshots/1.h5","contacts":[1,2]}',
          '{"phi":0.25,"z_mean":3.5,"snapshot":"/var/lib/adhpack/snapshots/1.h5"}', '1.h5', 20),
         (2, 'collision', NULL, NULL, '{"restitution":0.5}', '{"restitution":0.5}', NULL, 21);
)SQL");
  }
  ASSERT_EQ(user_version(t.db()), 1);
  adh::store::Store s(t.db());
  EXPECT_EQ(user_version(t.db()), adh::store::kSchemaVersion);
  auto j1 = s.job(1);
  ASSERT_TRUE(j1);
  EXPECT_EQ(j1->state, "succeeded");
  EXPECT_FALSE(j1->label.has_value());
  auto r1 = s.result(1);
  ASSERT_TRUE(r1);
  EXPECT_EQ(r1->result.at("snapshot"), "/v1/results/1/snapshot");
  EXPECT_DOUBLE_EQ(r1->result.at("phi").get<double>(), 0.25);
  EXPECT_EQ(r1->result.at("contacts"), json::array({1, 2}));
  EXPECT_EQ(r1->snapshot, "1.h5");  // the file name under snapshots/ stays for the daemon's own use
  auto r2 = s.result(2);
  ASSERT_TRUE(r2);
  EXPECT_FALSE(r2->result.contains("snapshot"));
  adh::store::ResultFilter all;
  auto listed = s.results(all);
  ASSERT_EQ(listed.size(), 2u);
  EXPECT_EQ(listed[0].summary.at("snapshot"), "/v1/results/1/snapshot");
  EXPECT_EQ(s.integrity_check(), "ok");
}

TEST(Store, LabelsAreKeptOutsideTheSpecAndFilterJobsAndResults) {
  TempDb t;
  adh::store::Store s(t.db());
  auto a = job("a"), b = job("b"), c = job("c");
  a.label = "silica 5 um";
  b.label = "glass";
  auto [sweep, r] = s.submit({a, b, c}, false);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(s.job(r[0].id)->label, "silica 5 um");
  EXPECT_FALSE(s.job(r[2].id)->label.has_value());
  EXPECT_FALSE(s.job(r[0].id)->spec.contains("label"));
  adh::store::JobFilter f;
  f.label = "silica 5 um";
  auto jobs = s.jobs(f);
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].id, r[0].id);
  for (const auto& x : r) {
    ASSERT_TRUE(s.mark_running(x.id));
    s.finish_succeeded(x.id, json{{"phi", 0.3}}, {}, std::nullopt);
  }
  adh::store::ResultFilter rf;
  rf.label = "glass";
  auto res = s.results(rf);
  ASSERT_EQ(res.size(), 1u);
  EXPECT_EQ(res[0].job_id, r[1].id);
  EXPECT_EQ(res[0].label, "glass");
  EXPECT_EQ(s.result(r[0].id)->label, "silica 5 um");
}

namespace {
// What a daemon of schema version 1 (before submitters and named tokens) left on disk: its
// tables as it created them, one succeeded job with its result and one queued job.
void write_version1_database(const fs::path& db) {
  adh::store::Connection c(db.string(), adh::store::Connection::Mode::read_write);
  c.exec(R"SQL(
CREATE TABLE sweeps(id INTEGER PRIMARY KEY AUTOINCREMENT, request TEXT NOT NULL, created_at REAL NOT NULL);
CREATE TABLE jobs(
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  state TEXT NOT NULL CHECK (state IN ('queued','running','succeeded','failed','cancelled')),
  spec TEXT NOT NULL, spec_hash TEXT NOT NULL, seed INTEGER NOT NULL, code_version TEXT NOT NULL,
  scene TEXT NOT NULL, sweep_id INTEGER REFERENCES sweeps(id), attempts INTEGER NOT NULL DEFAULT 0,
  created_at REAL NOT NULL, started_at REAL, finished_at REAL, error TEXT);
CREATE INDEX jobs_by_hash  ON jobs(spec_hash);
CREATE INDEX jobs_by_state ON jobs(state, id);
CREATE INDEX jobs_by_sweep ON jobs(sweep_id, id);
CREATE TABLE sweep_jobs(sweep_id INTEGER NOT NULL REFERENCES sweeps(id), position INTEGER NOT NULL,
  job_id INTEGER NOT NULL REFERENCES jobs(id), PRIMARY KEY (sweep_id, position));
CREATE TABLE results(
  job_id INTEGER PRIMARY KEY REFERENCES jobs(id), scene TEXT NOT NULL, ad REAL, radius_um REAL,
  work_of_adhesion_mJ_m2 REAL, fidelity TEXT, phi REAL, z_mean REAL, result TEXT NOT NULL,
  summary TEXT NOT NULL, snapshot TEXT, finished_at REAL NOT NULL);
CREATE INDEX results_by_ad     ON results(ad);
CREATE INDEX results_by_radius ON results(radius_um);
INSERT INTO jobs(state, spec, spec_hash, seed, code_version, scene, created_at, finished_at)
  VALUES ('succeeded', '{"scene":"collision"}', 'old-hash', 1, 'v0', 'collision', 1.0, 2.0);
INSERT INTO results(job_id, scene, phi, result, summary, finished_at)
  VALUES (1, 'collision', 0.5, '{"phi":0.5}', '{"phi":0.5}', 2.0);
INSERT INTO jobs(state, spec, spec_hash, seed, code_version, scene, created_at)
  VALUES ('queued', '{"scene":"collision"}', 'old-queued', 2, 'v0', 'collision', 3.0);
PRAGMA user_version = 1;
)SQL");
}
}  // namespace

TEST(Store, AVersionOneDatabaseUpgradesInPlaceKeepingItsJobs) {
  TempDb t;
  write_version1_database(t.db());
  adh::store::Store s(t.db());
  EXPECT_EQ(user_version(t.db()), adh::store::kSchemaVersion);
  // The old rows are all there, with a submitter that says it was not recorded.
  auto old = s.job(1);
  ASSERT_TRUE(old);
  EXPECT_EQ(old->state, "succeeded");
  EXPECT_EQ(old->spec_hash, "old-hash");
  EXPECT_EQ(old->submitter, adh::store::kUnrecordedSubmitter);
  EXPECT_TRUE(old->has_result);
  auto res = s.result(1);
  ASSERT_TRUE(res);
  EXPECT_DOUBLE_EQ(res->result.at("phi").get<double>(), 0.5);
  EXPECT_EQ(res->submitter, adh::store::kUnrecordedSubmitter);
  EXPECT_EQ(s.queued_ids(), std::vector<std::int64_t>{2});
  // New work records its submitter, on the job and on its result, and filters by it.
  auto j = job("new");
  j.submitter = "alice";
  auto [sweep, r] = s.submit({j}, false);
  ASSERT_TRUE(s.mark_running(r[0].id));
  s.finish_succeeded(r[0].id, json{{"phi", 0.6}}, {}, std::nullopt);
  EXPECT_EQ(s.job(r[0].id)->submitter, "alice");
  adh::store::ResultFilter by_alice;
  by_alice.submitter = "alice";
  auto mine = s.results(by_alice);
  ASSERT_EQ(mine.size(), 1u);
  EXPECT_EQ(mine[0].job_id, r[0].id);
  EXPECT_EQ(mine[0].submitter, "alice");
  adh::store::JobFilter unrecorded;
  unrecorded.submitter = adh::store::kUnrecordedSubmitter;
  EXPECT_EQ(s.jobs(unrecorded).size(), 2u);
  EXPECT_FALSE(s.tokens_configured());
  EXPECT_EQ(s.integrity_check(), "ok");
}

TEST(Store, TokensAreAddedOnceRevokedThenReissuedAndEveryChangeIsLogged) {
  TempDb t;
  adh::store::Store s(t.db());
  EXPECT_FALSE(s.tokens_configured());
  EXPECT_TRUE(s.add_token("alice", std::string(64, 'a'), "admin"));
  EXPECT_FALSE(s.add_token("alice", std::string(64, 'b'), "admin"));  // a live token: revoke first
  EXPECT_TRUE(s.tokens_configured());
  ASSERT_EQ(s.live_token_hashes().size(), 1u);
  EXPECT_EQ(s.live_token_hashes()[0].sha256_hex, std::string(64, 'a'));
  EXPECT_TRUE(s.revoke_token("alice", "admin"));
  EXPECT_FALSE(s.revoke_token("alice", "admin"));  // nothing live to revoke
  EXPECT_TRUE(s.live_token_hashes().empty());
  EXPECT_TRUE(s.tokens_configured());  // revoking the last token never opens the daemon
  ASSERT_EQ(s.tokens().size(), 1u);
  EXPECT_TRUE(s.tokens()[0].revoked_at.has_value());
  EXPECT_TRUE(s.add_token("alice", std::string(64, 'c'), "admin2"));  // a fresh secret for the same person
  EXPECT_EQ(s.live_token_hashes().at(0).sha256_hex, std::string(64, 'c'));
  EXPECT_FALSE(s.tokens()[0].revoked_at.has_value());
  const auto log = s.admin_log(100);
  ASSERT_EQ(log.size(), 3u);
  EXPECT_EQ(log[0].action, "token add");
  EXPECT_EQ(log[1].action, "token revoke");
  EXPECT_EQ(log[2].action, "token add");
  EXPECT_EQ(log[2].actor, "admin2");
  EXPECT_EQ(log[2].subject, "alice");
}

// Two workers: job b (the higher id) finishes first and a client pages the results while job a
// still runs. A cursor by job id ("after b") passes a by for good once a is stored; the
// cursor by stored order ("after the row stored last") finds it.
TEST(Store, PagingInStoredOrderSkipsNoResultThatFinishesOutOfIdOrder) {
  TempDb t;
  adh::store::Store s(t.db());
  auto [sweep, r] = s.submit({job("a"), job("b")}, false);
  const auto a = r[0].id, b = r[1].id;
  ASSERT_LT(a, b);
  ASSERT_TRUE(s.mark_running(a));
  ASSERT_TRUE(s.mark_running(b));
  s.finish_succeeded(b, json{{"phi", 0.2}}, {}, std::nullopt);
  adh::store::ResultFilter first;
  first.limit = 10;
  const auto page1 = s.results(first);
  ASSERT_EQ(page1.size(), 1u);
  EXPECT_EQ(page1[0].job_id, b);
  s.finish_succeeded(a, json{{"phi", 0.3}}, {}, std::nullopt);

  // The old semantics (before schema 4): rows after the last job id seen, in job-id order.
  std::vector<std::int64_t> by_id;
  {
    adh::store::Connection c(t.db().string(), adh::store::Connection::Mode::read_only);
    adh::store::Statement q(c, "SELECT job_id FROM results WHERE job_id > ? ORDER BY job_id");
    q.bind(1, page1.back().job_id);
    while (q.step()) by_id.push_back(q.get_int(0));
  }
  EXPECT_TRUE(by_id.empty()) << "job a was skipped: that is the bug stored order fixes";

  adh::store::ResultFilter next;
  next.after_seq = page1.back().stored_seq;
  const auto page2 = s.results(next);
  ASSERT_EQ(page2.size(), 1u);
  EXPECT_EQ(page2[0].job_id, a);
  EXPECT_GT(page2[0].stored_seq, page1[0].stored_seq);
  next.after_seq = page2.back().stored_seq;
  EXPECT_TRUE(s.results(next).empty());
}

// A ledger of schema version 3 (as this code's migrations build it) opened by this daemon: every
// job, result, sweep, token and log row is kept, each stored result keeps its job-id place
// (stored_seq = job id) and its summary text byte for byte, and new results come after them.
TEST(Store, AVersionThreeDatabaseMigratesToStoredOrderKeepingEveryRow) {
  TempDb t;
  const std::string summary3 = R"({"phi":0.25,"snapshot":"/v1/results/3/snapshot","z_mean":3.5})";
  {
    adh::store::Connection c(t.db().string(), adh::store::Connection::Mode::read_write);
    adh::store::migrate(c, 3);
    c.exec(R"SQL(
INSERT INTO sweeps(id, request, created_at, submitter) VALUES (1, '{"axes":{}}', 1, 'bob');
INSERT INTO jobs(id, state, spec, spec_hash, seed, code_version, scene, sweep_id, created_at, finished_at, label, submitter)
  VALUES (1, 'succeeded', '{"scene":"collision"}', 'h1', 1, 'v3', 'collision', 1, 10, 20, 'glass', 'bob'),
         (2, 'failed',    '{"scene":"collision"}', 'h2', 2, 'v3', 'collision', NULL, 11, 21, NULL, 'alice'),
         (3, 'succeeded', '{"scene":"deposition"}', 'h3', 3, 'v3', 'deposition', NULL, 12, 22, 'Ω 5 µm', 'alice'),
         (4, 'queued',    '{"scene":"collision"}', 'h4', 4, 'v3', 'collision', NULL, 13, NULL, NULL, 'anonymous');
INSERT INTO sweep_jobs(sweep_id, position, job_id) VALUES (1, 0, 1);
INSERT INTO results(job_id, scene, phi, z_mean, result, summary, snapshot, finished_at, submitter)
  VALUES (3, 'deposition', 0.25, 3.5, '{"phi":0.25,"z_mean":3.5,"contacts":[1,2]}',
          '{"phi":0.25,"snapshot":"/v1/results/3/snapshot","z_mean":3.5}', '3.h5', 22, 'alice'),
         (1, 'collision', NULL, NULL, '{"restitution":0.5}', '{"restitution":0.5}', NULL, 20, 'bob');
INSERT INTO tokens(name, sha256, created_at, created_by) VALUES ('alice', 'ab', 5, 'root');
INSERT INTO admin_log(at, actor, action, subject) VALUES (5, 'root', 'token add', 'alice');
)SQL");
  }
  ASSERT_EQ(user_version(t.db()), 3);
  adh::store::Store s(t.db());
  EXPECT_EQ(user_version(t.db()), adh::store::kSchemaVersion);  // through 4 (stored order) and on
  for (std::int64_t id : {1, 2, 3, 4}) EXPECT_TRUE(s.job(id)) << id;
  EXPECT_EQ(s.job(3)->label, "Ω 5 µm");
  EXPECT_EQ(s.job(2)->state, "failed");
  EXPECT_EQ(s.queued_ids(), std::vector<std::int64_t>{4});
  EXPECT_EQ(s.sweep(1)->job_ids, std::vector<std::int64_t>{1});
  EXPECT_TRUE(s.tokens_configured());
  EXPECT_EQ(s.admin_log(10).size(), 1u);
  adh::store::ResultFilter all;
  auto listed = s.results(all);
  ASSERT_EQ(listed.size(), 2u);
  EXPECT_EQ(listed[0].job_id, 1);  // job-id order, as the listing showed them before
  EXPECT_EQ(listed[0].stored_seq, 1);
  EXPECT_EQ(listed[1].job_id, 3);
  EXPECT_EQ(listed[1].stored_seq, 3);
  EXPECT_EQ(listed[1].summary_text, summary3);
  EXPECT_EQ(listed[1].label, "Ω 5 µm");
  EXPECT_EQ(listed[1].submitter, "alice");
  EXPECT_EQ(s.result(3)->result.at("contacts"), json::array({1, 2}));
  // A result stored now comes after both, whatever its job id.
  auto [sweep, r] = s.submit({job("new")}, false);
  ASSERT_TRUE(s.mark_running(r[0].id));
  s.finish_succeeded(r[0].id, json{{"phi", 0.4}}, {}, std::nullopt);
  all.after_seq = listed.back().stored_seq;
  auto after = s.results(all);
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0].job_id, r[0].id);
  EXPECT_EQ(after[0].stored_seq, 4);
  EXPECT_EQ(s.integrity_check(), "ok");
}

// Every change to results moves the generation the response cache keys on, and it is even
// (no change under way) once the write has returned.
TEST(Store, StoringOrImportingAResultMovesTheResultsGeneration) {
  TempDb t;
  adh::store::Store s(t.db());
  const auto g0 = s.results_generation();
  EXPECT_EQ(g0 % 2, 0u);
  auto [sweep, r] = s.submit({job("a")}, false);
  ASSERT_TRUE(s.mark_running(r[0].id));
  EXPECT_EQ(s.results_generation(), g0);  // no result changed
  s.finish_succeeded(r[0].id, json{{"phi", 0.2}}, {}, std::nullopt);
  const auto g1 = s.results_generation();
  EXPECT_GT(g1, g0);
  EXPECT_EQ(g1 % 2, 0u);
  adh::store::ImportedRun run;
  run.job = job("imported");
  run.result = json{{"phi", 0.3}};
  run.origin = json{{"host", "elsewhere"}};
  s.import_runs({run}, t.dir);
  EXPECT_GT(s.results_generation(), g1);
  EXPECT_EQ(s.results_generation() % 2, 0u);
}
