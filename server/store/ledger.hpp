#pragma once
// The job ledger: SQLite in WAL mode, one writer thread (every write is a closure queued to it),
// a pool of read-only connections for queries, schema migrations by PRAGMA user_version.
#include "server/store/sqlite.hpp"

#include <nlohmann/json.hpp>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

namespace adh::store {

inline constexpr int kSchemaVersion = 6;
inline constexpr std::size_t kImportBatchRecords = 1000;  // records per import transaction
inline constexpr const char* kSnapshotStagingDir = ".staging";  // under snapshots/: imports before their commit

// Whether `dir` takes a write now: a small file created, written and removed. "" when it does,
// else what the filesystem said (a full disk, a read-only mount). The ledger's own probe is
// probe_write(); the snapshot directory may sit on another disk, so it is probed on its own.
std::string directory_write_problem(const std::filesystem::path& dir);

struct OrphanSweep {
  int moved_in = 0;  // staged snapshots of a committed import, moved into place
  int removed = 0;   // files nothing refers to
};  // PRAGMA user_version after all migrations

// Who submitted a job or sweep: a named token's name, or one of these fixed names.
inline constexpr const char* kSharedTokenSubmitter = "shared-token";  // the --token-file token
inline constexpr const char* kAnonymousSubmitter = "anonymous";       // no token (writes open)
inline constexpr const char* kUnrecordedSubmitter = "unrecorded";     // stored before submitters were

struct JobRow {
  std::int64_t id = 0;
  std::string state;  // queued | running | succeeded | failed | cancelled
  nlohmann::json spec;
  std::string spec_hash;
  std::int64_t seed = 0;
  std::string code_version;
  std::string scene;
  std::optional<std::int64_t> sweep_id;
  int attempts = 0;
  double created_at = 0;
  std::optional<double> started_at, finished_at;
  std::optional<std::string> error;
  bool has_result = false;
  bool has_snapshot = false;  // its result stored a snapshot (an imported run may come without one)
  std::optional<std::string> label;  // free text for the lab (the spec's or the sweep's label)
  std::optional<nlohmann::json> origin;  // an imported run: where it ran (host, bundle, job id there)
  std::string submitter;
};

struct NewJob {
  nlohmann::json spec;  // normalised (canonical) spec
  std::string spec_hash;
  std::int64_t seed = 0;
  std::string code_version;
  std::string scene;
  std::optional<std::string> label{};  // stored beside the spec, not in it: no part of the hash
  std::string submitter = kAnonymousSubmitter;
};

struct SubmitResult {
  std::int64_t id = 0;
  bool created = false;  // false: an identical job already existed and is returned
  std::string state;
};

// Columns people filter results on, pulled from the spec and result documents.
struct ResultIndex {
  std::optional<double> ad, radius_um, work_of_adhesion_mJ_m2, phi, z_mean;
  std::optional<std::string> fidelity;
};
ResultIndex index_of(const nlohmann::json& spec, const nlohmann::json& result);
// The scalar (non-array, non-object) fields of a result: what job and result listings show.
nlohmann::json scalar_summary(const nlohmann::json& result);

struct ResultRow {
  std::int64_t job_id = 0;
  std::int64_t stored_seq = 0;  // the order it was stored in: results listings page by it
  std::string scene;
  ResultIndex index;
  nlohmann::json result;   // the full document: filled by Store::result(id) only
  nlohmann::json summary;  // its scalar fields: filled by Store::results(filter) when parse_summary
  // The summary as stored: nlohmann's dump of scalar_summary (run_result_insert writes no other
  // form), so a listing splices it into the page as is. Filled by Store::results(filter) only.
  std::string summary_text;
  std::optional<std::string> snapshot;  // file name under snapshots/
  double finished_at = 0;
  std::optional<std::string> label;  // its job's label
  std::string submitter;  // the job's
  nlohmann::json spec;    // the job's stored spec: filled by Store::results(filter) when with_spec
};

struct JobFilter {
  std::optional<std::string> state;
  std::optional<std::int64_t> sweep_id;
  std::optional<std::string> label;  // exact match
  std::optional<std::string> submitter;
  std::int64_t after_id = 0;  // cursor
  int limit = 100;
};

struct ResultFilter {
  std::optional<double> ad_min, ad_max, radius_um, w_min, w_max;
  std::optional<std::string> fidelity, scene, submitter;
  std::optional<std::string> label;  // exact match on the job's label
  // Cursor: rows stored after this stored_seq. Paging by stored order, not job id: with two
  // workers a job can finish before one with a lower id, and a cursor by id passed it by.
  std::int64_t after_seq = 0;
  int limit = 100;
  bool parse_summary = true;  // false: summary_text only (a listing that splices it)
  bool with_spec = false;     // also the job's stored spec (ResultRow::spec): the material map needs it
};

// A finished run from elsewhere (an export bundle, `adhpackd run --out`), stored as a succeeded job.
struct ImportedRun {
  NewJob job;
  nlohmann::json result;
  double created_at = 0, finished_at = 0;
  nlohmann::json origin;                // host, bundle and job id where it ran, its submitter there
  std::optional<std::string> snapshot;  // the H5MD file's bytes
};
struct ImportOutcome {
  std::int64_t id = 0;
  bool created = false;  // false: a succeeded job of the same spec hash and code version was there
};

struct SweepRow {
  std::int64_t id = 0;
  nlohmann::json request;
  double created_at = 0;
  std::vector<std::int64_t> job_ids;
  std::string submitter;
};

// GET /v1/sweeps: a sweep is active while one of its jobs is queued or running, finished after.
struct SweepFilter {
  std::optional<std::string> state;      // "active" or "finished"
  std::optional<std::string> label;      // exact match on the request's label
  std::optional<std::string> submitter;
  bool newest_first = false;
  std::int64_t after_id = 0;             // cursor: ids above it (below it, newest first); 0: from the start
  int limit = 100;
};
// A sweep with its jobs counted by state, and its points (the jobs that differ only in the seed:
// one (Ad, r_p) of the axes): how many there are, how many have every replica finished, and how
// many have every replica succeeded.
struct SweepSummary {
  SweepRow sweep;  // job_ids left empty
  std::map<std::string, std::int64_t> counts;
  std::int64_t jobs = 0;
  std::int64_t points = 0, points_finished = 0, points_succeeded = 0;
};

// A named token (server/store/tokens.cpp). Only the SHA-256 of the token is stored.
struct TokenRow {
  std::string name;
  double created_at = 0;
  std::string created_by;  // the account that ran `adhpackd token add`
  std::optional<double> revoked_at;
};
struct TokenHash {
  std::string name;
  std::string sha256_hex;
};
// A key of another lab whose signed bundles this ledger imports as trusted
// (server/store/tokens.cpp, `adhpackd key trust`). Untrusting keeps the row.
struct TrustedKeyRow {
  std::string name;
  std::string public_key;   // base64 of the raw 32-byte Ed25519 key
  std::string fingerprint;  // the first 16 hex of its SHA-256
  double trusted_at = 0;
  std::string trusted_by;  // the account that ran `adhpackd key trust`
  std::optional<double> untrusted_at;
};
struct TrustOutcome {
  bool added = false;
  std::string held_by;  // when not added: the name whose live entry holds that name or key
};
// One line of the admin log: token added or revoked, key trusted or untrusted, and by whom.
struct AdminLogRow {
  double at = 0;
  std::string actor, action, subject;
};

class Store {
 public:
  // Opens (creating) DATA/adhpack.sqlite, migrates it and starts the writer thread.
  explicit Store(const std::filesystem::path& db_path);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // Runs fn on the writer thread; the future carries its value or exception. Every outcome
  // also updates writable(): a storage error (disk full, I/O) clears it, any commit sets it.
  template <class F>
  auto write(F&& fn) -> std::future<decltype(fn(std::declval<Connection&>()))> {
    using R = decltype(fn(std::declval<Connection&>()));
    auto tracked = [this, fn = std::forward<F>(fn)](Connection& c) mutable -> R {
      try {
        if constexpr (std::is_void_v<R>) {
          fn(c);
          note_write_ok();
        } else {
          R r = fn(c);
          note_write_ok();
          return r;
        }
      } catch (const DbError& e) {
        note_write_error(e);
        throw;
      }
    };
    auto task = std::make_shared<std::packaged_task<R(Connection&)>>(std::move(tracked));
    auto fut = task->get_future();
    enqueue([task](Connection& c) { (*task)(c); });
    return fut;
  }

  // False from a write that failed for want of storage until one succeeds again.
  bool writable() const { return writable_.load(); }
  std::string write_error() const;
  // A one-page write transaction, to learn whether the disk takes writes again; returns writable().
  bool probe_write();

  // Runs fn on a pooled read-only connection in the calling thread.
  template <class F>
  auto read(F&& fn) -> decltype(fn(std::declval<Connection&>())) {
    Lease lease(*this);
    return fn(*lease.conn);
  }

  // ---- writes (block until the writer thread committed) ----
  // Inserts the jobs in one transaction; each one identical to a live (queued/running/succeeded)
  // job returns that job instead, unless force. A sweep row is created first if sweep_request is set.
  std::pair<std::optional<std::int64_t>, std::vector<SubmitResult>> submit(
      const std::vector<NewJob>& jobs, bool force, const nlohmann::json* sweep_request = nullptr);
  // queued -> running, attempts + 1. Returns false if the job is no longer queued.
  bool mark_running(std::int64_t id);
  // running -> succeeded with its result row, in one transaction.
  void finish_succeeded(std::int64_t id, const nlohmann::json& result, const ResultIndex& index,
                        const std::optional<std::string>& snapshot);
  // running -> failed | cancelled with the reason.
  void finish_failed(std::int64_t id, const std::string& state, const std::string& error);
  // queued -> cancelled. Returns false if it was not queued.
  bool cancel_queued(std::int64_t id);
  // running -> queued without a verdict (daemon shutting down); attempts are kept.
  void requeue(std::int64_t id, const std::string& note);
  // Start-up recovery: every job left `running` by a crash goes back to `queued`, unless it
  // has already started max_attempts times (it may be what crashes the daemon): that one fails.
  struct Recovery {
    int requeued = 0;
    int failed = 0;
  };
  Recovery recover_interrupted(int max_attempts);
  // Stores runs done elsewhere (verified whole by the caller), in transactions of
  // kImportBatchRecords that let other writes through between them: each one whose spec hash and
  // code version already have a succeeded job returns that job instead; snapshots are written whole
  // (checked and fsynced) under snapshot_dir/.staging and moved to snapshot_dir/<id>.h5 once their
  // batch commits. A batch is all or nothing; a storage fault in a later batch keeps the ones before.
  std::vector<ImportOutcome> import_runs(const std::vector<ImportedRun>& runs, const std::filesystem::path& snapshot_dir);
  // At start, under the data directory's lock: staged snapshots of committed imports moved into
  // place, everything else in staging and every file under snapshot_dir no result names removed.
  OrphanSweep sweep_snapshot_orphans(const std::filesystem::path& snapshot_dir);

  // ---- reads ----
  std::optional<JobRow> job(std::int64_t id);
  std::vector<JobRow> jobs(const JobFilter& f);
  std::vector<std::int64_t> queued_ids();  // oldest first
  std::map<std::string, std::int64_t> count_by_state();
  std::optional<ResultRow> result(std::int64_t job_id);
  std::vector<ResultRow> results(const ResultFilter& f);
  std::optional<SweepRow> sweep(std::int64_t id);
  std::vector<SweepSummary> sweeps(const SweepFilter& f);
  // Changes whenever a write that may change what result reads return (a result stored or
  // imported) begins and again when it has ended: odd while such a write is under way, even
  // otherwise. A reader that took an even value before its query and finds the same one after
  // it has read a state that is still current (what the handler's response cache keys on).
  std::uint64_t results_generation() const { return results_generation_.load(std::memory_order_acquire); }
  std::string integrity_check();
  // PRAGMA quick_check of a ledger file before a Store opens it: "ok", or what SQLite found (a
  // file that is no database, a damaged page). Never throws; a missing file is "ok" (a new ledger).
  static std::string quick_check(const std::filesystem::path& db_path);

  // ---- named tokens (server/store/tokens.cpp) ----
  // Stores a new token for `name` and logs it; false if `name` already has a live token (a
  // revoked name gets the new token: the same person, a fresh secret).
  bool add_token(const std::string& name, const std::string& sha256_hex, const std::string& actor);
  // Marks the name's token revoked and logs it; false if it has no live token.
  bool revoke_token(const std::string& name, const std::string& actor);
  std::vector<TokenRow> tokens();
  std::vector<TokenHash> live_token_hashes();
  // True once any named token was ever added: from then on writes need a token, even after the
  // last one is revoked (revoking must never open the daemon).
  bool tokens_configured();
  std::vector<AdminLogRow> admin_log(int limit);

  // ---- trusted lab keys (server/store/tokens.cpp) ----
  // Trusts `public_key` (base64 of 32 bytes, checked by the caller) as `name` and logs it; not
  // added when `name` or the key already has a live entry (held_by names it).
  TrustOutcome trust_key(const std::string& name, const std::string& public_key, const std::string& fingerprint,
                         const std::string& actor);
  // Ends the name's live entry and logs it; false if it has none.
  bool untrust_key(const std::string& name, const std::string& actor);
  std::vector<TrustedKeyRow> trusted_keys();  // every entry, live and ended, by name then time
  // The name under which `public_key` is trusted now, if it is.
  std::optional<std::string> trusted_key_name(const std::string& public_key);

  const std::filesystem::path& path() const { return path_; }

 private:
  struct Lease {
    explicit Lease(Store& s);
    ~Lease();
    Store& store;
    std::unique_ptr<Connection> conn;
  };
  void enqueue(std::function<void(Connection&)> fn);
  void writer_loop();
  void note_write_ok();
  void note_write_error(const DbError& e);
  // Held by a write closure across a change to results (odd generation while it lives).
  class ResultsChange {
   public:
    explicit ResultsChange(std::atomic<std::uint64_t>& g) : g_(g) { g_.fetch_add(1, std::memory_order_acq_rel); }
    ~ResultsChange() { g_.fetch_add(1, std::memory_order_acq_rel); }
    ResultsChange(const ResultsChange&) = delete;
    ResultsChange& operator=(const ResultsChange&) = delete;

   private:
    std::atomic<std::uint64_t>& g_;
  };
  std::atomic<std::uint64_t> results_generation_{0};

  std::atomic<bool> writable_{true};
  mutable std::mutex health_mu_;
  std::string write_error_;  // the last storage error while !writable_

  std::filesystem::path path_;
  std::unique_ptr<Connection> writer_;
  std::mutex wmu_;
  std::condition_variable wcv_;
  std::deque<std::function<void(Connection&)>> wqueue_;
  bool stopping_ = false;
  std::thread writer_thread_;

  std::mutex rmu_;
  std::vector<std::unique_ptr<Connection>> readers_;
};

double now_unix();

// Brings c's schema up to `target` (PRAGMA user_version), one transaction per step; throws if the
// database is newer than this build. Store does it at open; tests build old-schema databases with it.
void migrate(Connection& c, int target = kSchemaVersion);

}  // namespace adh::store
