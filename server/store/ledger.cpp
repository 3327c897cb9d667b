#include "server/store/ledger.hpp"

#include "server/thread_name.hpp"

#include <spdlog/spdlog.h>
#include <sqlite3.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <chrono>
#include <set>
#include <fstream>

namespace adh::store {
namespace {

// Migration i brings the schema from user_version i to i + 1. Never edit a shipped entry; append.
const char* const kMigrations[] = {
    R"SQL(
CREATE TABLE sweeps(
  id         INTEGER PRIMARY KEY AUTOINCREMENT,
  request    TEXT NOT NULL,
  created_at REAL NOT NULL
);
CREATE TABLE jobs(
  id           INTEGER PRIMARY KEY AUTOINCREMENT,
  state        TEXT NOT NULL CHECK (state IN ('queued','running','succeeded','failed','cancelled')),
  spec         TEXT NOT NULL,
  spec_hash    TEXT NOT NULL,
  seed         INTEGER NOT NULL,
  code_version TEXT NOT NULL,
  scene        TEXT NOT NULL,
  sweep_id     INTEGER REFERENCES sweeps(id),
  attempts     INTEGER NOT NULL DEFAULT 0,
  created_at   REAL NOT NULL,
  started_at   REAL,
  finished_at  REAL,
  error        TEXT
);
CREATE INDEX jobs_by_hash  ON jobs(spec_hash);
CREATE INDEX jobs_by_state ON jobs(state, id);
CREATE INDEX jobs_by_sweep ON jobs(sweep_id, id);
CREATE TABLE sweep_jobs(
  sweep_id INTEGER NOT NULL REFERENCES sweeps(id),
  position INTEGER NOT NULL,
  job_id   INTEGER NOT NULL REFERENCES jobs(id),
  PRIMARY KEY (sweep_id, position)
);
CREATE TABLE results(
  job_id                 INTEGER PRIMARY KEY REFERENCES jobs(id),
  scene                  TEXT NOT NULL,
  ad                     REAL,
  radius_um              REAL,
  work_of_adhesion_mJ_m2 REAL,
  fidelity               TEXT,
  phi                    REAL,
  z_mean                 REAL,
  result                 TEXT NOT NULL,
  summary                TEXT NOT NULL,
  snapshot               TEXT,
  finished_at            REAL NOT NULL
);
CREATE INDEX results_by_ad     ON results(ad);
CREATE INDEX results_by_radius ON results(radius_um);
)SQL",
    // 2: job labels (free text for the lab, kept beside the spec), where an imported run came
    // from (origin, JSON), and stored results name their
    // snapshot by its API path instead of the file's path on the server's disk.
    R"SQL(
ALTER TABLE jobs ADD COLUMN label TEXT;
ALTER TABLE jobs ADD COLUMN origin TEXT;
CREATE INDEX jobs_by_label ON jobs(label, id);
UPDATE results SET
  result  = json_set(result,  '$.snapshot', '/v1/results/' || job_id || '/snapshot'),
  summary = json_set(summary, '$.snapshot', '/v1/results/' || job_id || '/snapshot')
WHERE json_type(result, '$.snapshot') = 'text';
  )SQL",
    // 3: who submitted each job and sweep (copied onto its result, so results filter by it
    // without a join), the named tokens (their SHA-256 only) and the admin log.
    R"SQL(
ALTER TABLE sweeps  ADD COLUMN submitter TEXT NOT NULL DEFAULT 'unrecorded';
ALTER TABLE jobs    ADD COLUMN submitter TEXT NOT NULL DEFAULT 'unrecorded';
ALTER TABLE results ADD COLUMN submitter TEXT NOT NULL DEFAULT 'unrecorded';
CREATE INDEX jobs_by_submitter    ON jobs(submitter, id);
CREATE INDEX results_by_submitter ON results(submitter, job_id);
CREATE TABLE tokens(
  name       TEXT PRIMARY KEY,
  sha256     TEXT NOT NULL,
  created_at REAL NOT NULL,
  created_by TEXT NOT NULL,
  revoked_at REAL
);
CREATE TABLE admin_log(
  id      INTEGER PRIMARY KEY AUTOINCREMENT,
  at      REAL NOT NULL,
  actor   TEXT NOT NULL,
  action  TEXT NOT NULL,
  subject TEXT NOT NULL
);
)SQL",
    // 4: the order results were stored in, which result listings page by (a cursor by job id
    // skipped a job that finished after one with a higher id). Rows already stored keep their
    // job-id order (which the listing showed them in); each new row takes the next number from
    // the trigger, whoever inserts it (one writer at a time, so MAX + 1 is unique; the index
    // makes it a lookup and a row without a number impossible to miss).
    R"SQL(
ALTER TABLE results ADD COLUMN stored_seq INTEGER;
UPDATE results SET stored_seq = job_id;
CREATE UNIQUE INDEX results_by_seq ON results(stored_seq);
DROP INDEX results_by_submitter;
CREATE INDEX results_by_submitter ON results(submitter, stored_seq);
CREATE TRIGGER results_stored_seq AFTER INSERT ON results WHEN NEW.stored_seq IS NULL
BEGIN
  UPDATE results SET stored_seq = (SELECT IFNULL(MAX(stored_seq), 0) + 1 FROM results) WHERE job_id = NEW.job_id;
END;
)SQL",
    // 5: the import's dedup lookup (spec hash, code version, succeeded) as one index: through the
    // state index it scanned every succeeded job per record (8k records 23.7 s, 100k not done in 12 min).
    R"SQL(
CREATE INDEX jobs_by_hash_version_state ON jobs(spec_hash, code_version, state, id);
)SQL",
    // 6: the other labs' keys whose signed bundles are imported as trusted (`adhpackd key trust`).
    // A name or key has at most one live entry; untrusting ends it (untrusted_at) and keeps the
    // row, so the list still says which key a run imported as trusted earlier was signed with.
    R"SQL(
CREATE TABLE trusted_keys(
  id           INTEGER PRIMARY KEY AUTOINCREMENT,
  name         TEXT NOT NULL,
  public_key   TEXT NOT NULL,
  fingerprint  TEXT NOT NULL,
  trusted_at   REAL NOT NULL,
  trusted_by   TEXT NOT NULL,
  untrusted_at REAL
);
CREATE UNIQUE INDEX trusted_keys_live_name ON trusted_keys(name) WHERE untrusted_at IS NULL;
CREATE UNIQUE INDEX trusted_keys_live_key  ON trusted_keys(public_key) WHERE untrusted_at IS NULL;
)SQL",
};
static_assert(std::size(kMigrations) == kSchemaVersion);

int user_version(Connection& c) {
  Statement s(c, "PRAGMA user_version");
  return s.step() ? static_cast<int>(s.get_int(0)) : 0;
}

}  // namespace

void migrate(Connection& c, int target) {
  int v = user_version(c);
  if (v > kSchemaVersion)
    throw DbError("database schema version " + std::to_string(v) + " is newer than this daemon (" +
                      std::to_string(kSchemaVersion) + ")",
                  0);
  for (; v < target && v < kSchemaVersion; ++v) {
    Transaction t(c);
    c.exec(kMigrations[v]);
    c.exec("PRAGMA user_version = " + std::to_string(v + 1));
    t.commit();
    spdlog::info("database migrated to schema version {}", v + 1);
  }
}

namespace {

constexpr const char* kJobColumns =
    "id, state, spec, spec_hash, seed, code_version, scene, sweep_id, attempts, created_at, "
    "started_at, finished_at, error, EXISTS(SELECT 1 FROM results r WHERE r.job_id = jobs.id), label, origin, submitter, "
    "EXISTS(SELECT 1 FROM results r WHERE r.job_id = jobs.id AND r.snapshot IS NOT NULL)";

// Stored JSON text as a document; text that no longer parses is a damaged ledger, said as such
// (`what`: "the spec of job 3").
nlohmann::json stored_json(const std::string& text, const std::string& what) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error&) {
    throw DbError(what + " is not valid JSON: the ledger is damaged; restore the latest backup (adhpackd restore)",
                  DbError::kDamagedText);
  }
}

JobRow read_job(const Statement& s) {
  JobRow j;
  j.id = s.get_int(0);
  j.state = s.get_text(1);
  j.spec = stored_json(s.get_text(2), "the stored spec of job " + std::to_string(j.id));
  j.spec_hash = s.get_text(3);
  j.seed = s.get_int(4);
  j.code_version = s.get_text(5);
  j.scene = s.get_text(6);
  if (!s.is_null(7)) j.sweep_id = s.get_int(7);
  j.attempts = static_cast<int>(s.get_int(8));
  j.created_at = s.get_double(9);
  j.started_at = s.get_opt_double(10);
  j.finished_at = s.get_opt_double(11);
  j.error = s.get_opt_text(12);
  j.has_result = s.get_int(13) != 0;
  j.label = s.get_opt_text(14);
  if (auto o = s.get_opt_text(15)) j.origin = stored_json(*o, "the stored origin of job " + std::to_string(j.id));
  j.submitter = s.get_text(16);
  j.has_snapshot = s.get_int(17) != 0;
  return j;
}

constexpr const char* kResultIndexColumns =
    "job_id, scene, ad, radius_um, work_of_adhesion_mJ_m2, fidelity, phi, z_mean, snapshot, finished_at, submitter";
// The job's label beside a result row (column 12 of a results query).
constexpr const char* kResultLabelColumn = "(SELECT label FROM jobs WHERE jobs.id = results.job_id)";
// What follows the document column in a results query: the label (12) and the stored order (13).
const std::string kResultTailColumns = std::string(", ") + kResultLabelColumn + ", stored_seq";

// Columns 0-10 as kResultIndexColumns, then the document at column 11 (the full result, or
// the scalar summary that listings use so they never parse the large arrays), the label at 12,
// stored_seq at 13. A summary is parsed only if asked: a JSON listing splices its text.
ResultRow read_result(const Statement& s, bool full, bool parse_summary = true) {
  ResultRow r;
  r.job_id = s.get_int(0);
  r.scene = s.get_text(1);
  r.index.ad = s.get_opt_double(2);
  r.index.radius_um = s.get_opt_double(3);
  r.index.work_of_adhesion_mJ_m2 = s.get_opt_double(4);
  r.index.fidelity = s.get_opt_text(5);
  r.index.phi = s.get_opt_double(6);
  r.index.z_mean = s.get_opt_double(7);
  r.snapshot = s.get_opt_text(8);
  r.finished_at = s.get_double(9);
  r.submitter = s.get_text(10);
  if (full) {
    r.result = stored_json(s.get_text(11), "the stored result of job " + std::to_string(r.job_id));
  } else {
    r.summary_text = s.get_text(11);
    if (parse_summary) r.summary = stored_json(r.summary_text, "the stored result summary of job " + std::to_string(r.job_id));
  }
  r.label = s.get_opt_text(12);
  r.stored_seq = s.get_int(13);
  return r;
}

std::optional<double> number_at(const nlohmann::json& doc, const char* pointer) {
  const nlohmann::json::json_pointer p(pointer);
  if (!doc.contains(p)) return std::nullopt;
  const auto& v = doc.at(p);
  if (!v.is_number()) return std::nullopt;
  return v.get<double>();
}

template <class... P>
std::optional<double> first_number(const nlohmann::json& doc, P... pointers) {
  std::optional<double> out;
  ((out = out ? out : number_at(doc, pointers)), ...);
  return out;
}

}  // namespace

nlohmann::json scalar_summary(const nlohmann::json& result) {
  nlohmann::json out = nlohmann::json::object();
  if (!result.is_object()) return out;
  for (auto it = result.begin(); it != result.end(); ++it)
    if (it.value().is_primitive()) out[it.key()] = it.value();
  return out;
}

double now_unix() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

ResultIndex index_of(const nlohmann::json& spec, const nlohmann::json& result) {
  ResultIndex ix;
  ix.ad = first_number(result, "/ad", "/adhesion_number");
  if (!ix.ad) ix.ad = number_at(spec, "/deposition/adhesion_number");
  ix.radius_um = first_number(spec, "/particles/radius_um", "/particle/radius_um");
  if (!ix.radius_um) {
    if (auto r = first_number(spec, "/particles/radius_m", "/particle/radius_m")) ix.radius_um = *r * 1e6;
  }
  ix.work_of_adhesion_mJ_m2 = first_number(spec, "/material/work_of_adhesion_mJ_m2");
  if (!ix.work_of_adhesion_mJ_m2) {
    if (auto w = first_number(spec, "/material/work_of_adhesion_J_m2")) ix.work_of_adhesion_mJ_m2 = *w * 1e3;
    else if (auto g = first_number(spec, "/material/surface_energy_J_m2")) ix.work_of_adhesion_mJ_m2 = *g * 2e3;
  }
  ix.phi = first_number(result, "/phi");
  ix.z_mean = first_number(result, "/z_mean");
  const nlohmann::json::json_pointer fp("/fidelity/preset");
  if (spec.contains(fp) && spec.at(fp).is_string()) ix.fidelity = spec.at(fp).get<std::string>();
  else if (spec.contains("fidelity") && spec["fidelity"].is_string()) ix.fidelity = spec["fidelity"].get<std::string>();
  return ix;
}

Store::Lease::Lease(Store& s) : store(s) {
  {
    std::lock_guard lk(s.rmu_);
    if (!s.readers_.empty()) {
      conn = std::move(s.readers_.back());
      s.readers_.pop_back();
    }
  }
  if (!conn) conn = std::make_unique<Connection>(s.path_.string(), Connection::Mode::read_only);
}

Store::Lease::~Lease() {
  std::lock_guard lk(store.rmu_);
  store.readers_.push_back(std::move(conn));
}

Store::Store(const std::filesystem::path& db_path) : path_(db_path) {
  writer_ = std::make_unique<Connection>(path_.string(), Connection::Mode::read_write);
  writer_->exec("PRAGMA journal_mode=WAL");
  writer_->exec("PRAGMA synchronous=FULL");  // a committed job state survives power loss
  writer_->exec("PRAGMA foreign_keys=ON");
  migrate(*writer_);
  writer_thread_ = std::thread([this] {
    server::name_this_thread("adh-ledger");
    writer_loop();
  });
}

Store::~Store() {
  {
    std::lock_guard lk(wmu_);
    stopping_ = true;
  }
  wcv_.notify_all();
  if (writer_thread_.joinable()) writer_thread_.join();
  readers_.clear();
  try {
    writer_->exec("PRAGMA wal_checkpoint(TRUNCATE)");
  } catch (const std::exception& e) {
    spdlog::warn("checkpoint at close: {}", e.what());
  }
}

void Store::enqueue(std::function<void(Connection&)> fn) {
  {
    std::lock_guard lk(wmu_);
    if (stopping_) throw DbError("store is closing", 0);
    wqueue_.push_back(std::move(fn));
  }
  wcv_.notify_one();
}

void Store::writer_loop() {
  for (;;) {
    std::function<void(Connection&)> fn;
    {
      std::unique_lock lk(wmu_);
      wcv_.wait(lk, [&] { return stopping_ || !wqueue_.empty(); });
      if (wqueue_.empty()) return;  // stopping and drained
      fn = std::move(wqueue_.front());
      wqueue_.pop_front();
    }
    fn(*writer_);  // packaged_task stores any exception in its future
  }
}

void Store::note_write_ok() {
  if (writable_.exchange(true)) return;
  spdlog::info("the ledger takes writes again");
}

void Store::note_write_error(const DbError& e) {
  if (!e.storage_unavailable()) return;  // a constraint or a logic error says nothing about the disk
  {
    std::lock_guard lk(health_mu_);
    write_error_ = e.what();
  }
  if (writable_.exchange(false)) spdlog::error("the ledger cannot be written: {}", e.what());
}

std::string Store::write_error() const {
  std::lock_guard lk(health_mu_);
  return writable_ ? std::string() : write_error_;
}

bool Store::probe_write() {
  try {
    // Rewriting user_version dirties the header page: one WAL frame, as small as a real write.
    write([](Connection& c) {
      Transaction t(c);
      c.exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
      t.commit();
    }).get();
  } catch (const DbError& e) {
    if (!e.storage_unavailable()) throw;
  }
  return writable();
}

std::pair<std::optional<std::int64_t>, std::vector<SubmitResult>> Store::submit(
    const std::vector<NewJob>& jobs, bool force, const nlohmann::json* sweep_request) {
  std::optional<nlohmann::json> sweep_copy;
  if (sweep_request) sweep_copy = *sweep_request;
  return write([&jobs, force, sweep_copy](Connection& c) {
           Transaction t(c);
           const double now = now_unix();
           std::optional<std::int64_t> sweep_id;
           if (sweep_copy) {
             // A sweep's jobs are one request's: they share its submitter.
             const std::string submitter = jobs.empty() ? kAnonymousSubmitter : jobs.front().submitter;
             Statement s(c, "INSERT INTO sweeps(request, created_at, submitter) VALUES (?, ?, ?)");
             s.bind(1, std::string_view(sweep_copy->dump())).bind(2, now).bind(3, std::string_view(submitter)).run();
             sweep_id = c.last_insert_rowid();
           }
           // An imported result never stands in for a run asked for here: anyone with a write token
           // can import one for the canonical spec a colleague will submit next (origin set: imported).
           Statement find(c,
                          "SELECT id, state FROM jobs WHERE spec_hash = ? AND origin IS NULL AND "
                          "state IN ('queued','running','succeeded') ORDER BY id DESC LIMIT 1");
           Statement ins(c,
                         "INSERT INTO jobs(state, spec, spec_hash, seed, code_version, scene, sweep_id, "
                         "created_at, label, submitter) VALUES ('queued', ?, ?, ?, ?, ?, ?, ?, ?, ?)");
           Statement link(c, "INSERT INTO sweep_jobs(sweep_id, position, job_id) VALUES (?, ?, ?)");
           std::vector<SubmitResult> out;
           out.reserve(jobs.size());
           for (const auto& j : jobs) {
             if (!force) {
               find.reset();
               find.bind(1, std::string_view(j.spec_hash));
               if (find.step()) {
                 out.push_back({find.get_int(0), false, find.get_text(1)});
                 continue;
               }
             }
             ins.reset();
             ins.bind(1, std::string_view(j.spec.dump()))
                 .bind(2, std::string_view(j.spec_hash))
                 .bind(3, j.seed)
                 .bind(4, std::string_view(j.code_version))
                 .bind(5, std::string_view(j.scene));
             if (sweep_id) ins.bind(6, *sweep_id);
             else ins.bind(6, std::nullopt);
             ins.bind(7, now).bind(8, j.label).bind(9, std::string_view(j.submitter)).run();
             out.push_back({c.last_insert_rowid(), true, "queued"});
           }
           if (sweep_id) {
             for (std::size_t k = 0; k < out.size(); ++k) {
               link.reset();
               link.bind(1, *sweep_id).bind(2, static_cast<std::int64_t>(k)).bind(3, out[k].id).run();
             }
           }
           t.commit();
           return std::make_pair(sweep_id, std::move(out));
         })
      .get();
}

namespace {
// One job's state change, guarded by the state its WHERE names (`sql` binds the time, then the
// id): a writer task that says whether the job was in that state.
auto guarded_state_change(const char* sql, std::int64_t id) {
  return [sql, id](Connection& c) {
    Statement s(c, sql);
    s.bind(1, now_unix()).bind(2, id).run();
    return c.changes() == 1;
  };
}
}  // namespace

bool Store::mark_running(std::int64_t id) {
  return write(guarded_state_change("UPDATE jobs SET state = 'running', attempts = attempts + 1, started_at = ?, "
                                    "finished_at = NULL WHERE id = ? AND state = 'queued'",
                                    id))
      .get();
}

namespace {
// The INSERT of one results row, and its values bound in kResultIndexColumns' order, then the
// result and its scalar summary: the one place that knows that order (finishing and importing).
// stored_seq is given by the trigger of migration 4.
std::string insert_result_sql(const char* verb) {
  return std::string(verb) + " INTO results(" + kResultIndexColumns + ", result, summary) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?)";
}
void run_result_insert(Statement& s, std::int64_t job_id, std::string_view scene, const ResultIndex& ix,
                       const std::optional<std::string>& snapshot, double finished_at, std::string_view submitter,
                       const nlohmann::json& result) {
  s.bind(1, job_id)
      .bind(2, scene)
      .bind(3, ix.ad)
      .bind(4, ix.radius_um)
      .bind(5, ix.work_of_adhesion_mJ_m2)
      .bind(6, ix.fidelity)
      .bind(7, ix.phi)
      .bind(8, ix.z_mean)
      .bind(9, snapshot)
      .bind(10, finished_at)
      .bind(11, submitter)
      .bind(12, std::string_view(result.dump()))
      .bind(13, std::string_view(scalar_summary(result).dump()))
      .run();
}
}  // namespace

void Store::finish_succeeded(std::int64_t id, const nlohmann::json& result, const ResultIndex& ix,
                             const std::optional<std::string>& snapshot) {
  write([&](Connection& c) {
    const ResultsChange change(results_generation_);  // ends after the commit (or the rollback)
    Transaction t(c);
    const double now = now_unix();
    std::string scene, submitter;
    {
      Statement q(c, "SELECT scene, submitter FROM jobs WHERE id = ?");
      q.bind(1, id);
      if (!q.step()) throw DbError("no job " + std::to_string(id), 0);
      scene = q.get_text(0);
      submitter = q.get_text(1);
    }
    Statement r(c, insert_result_sql("INSERT OR REPLACE"));
    run_result_insert(r, id, scene, ix, snapshot, now, submitter, result);
    Statement u(c, "UPDATE jobs SET state = 'succeeded', finished_at = ?, error = NULL WHERE id = ?");
    u.bind(1, now).bind(2, id).run();
    t.commit();
  }).get();
}

void Store::finish_failed(std::int64_t id, const std::string& state, const std::string& error) {
  write([&](Connection& c) {
    Statement u(c, "UPDATE jobs SET state = ?, finished_at = ?, error = ? WHERE id = ?");
    u.bind(1, std::string_view(state)).bind(2, now_unix()).bind(3, std::string_view(error)).bind(4, id).run();
  }).get();
}

bool Store::cancel_queued(std::int64_t id) {
  return write(guarded_state_change("UPDATE jobs SET state = 'cancelled', finished_at = ?, error = 'cancelled by request' "
                                    "WHERE id = ? AND state = 'queued'",
                                    id))
      .get();
}

void Store::requeue(std::int64_t id, const std::string& note) {
  write([&](Connection& c) {
    Statement u(c, "UPDATE jobs SET state = 'queued', started_at = NULL, error = ? WHERE id = ? AND state = 'running'");
    u.bind(1, std::string_view(note)).bind(2, id).run();
  }).get();
}

Store::Recovery Store::recover_interrupted(int max_attempts) {
  return write([max_attempts](Connection& c) {
           Transaction t(c);
           Recovery r;
           Statement f(c,
                       "UPDATE jobs SET state = 'failed', finished_at = ?, "
                       "error = 'the daemon stopped while it ran, ' || attempts || ' times; not retried' "
                       "WHERE state = 'running' AND attempts >= ?");
           f.bind(1, now_unix()).bind(2, static_cast<std::int64_t>(max_attempts)).run();
           r.failed = c.changes();
           Statement u(c,
                       "UPDATE jobs SET state = 'queued', started_at = NULL, "
                       "error = 'interrupted: the daemon stopped while it ran; re-queued' "
                       "WHERE state = 'running'");
           u.run();
           r.requeued = c.changes();
           t.commit();
           return r;
         })
      .get();
}

namespace {
// Writes `bytes` to `path` whole: every write checked, flushed to the disk (fsync) and the size
// read back, or DbError (SQLITE_FULL on a full disk, so the caller answers 507 and keeps nothing).
// An unchecked ofstream stored a snapshot truncated to 274 432 of 1 057 717 bytes on a full disk.
void write_whole(const std::filesystem::path& path, const std::string& bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  auto fail = [&](const char* what) {
    const int err = errno;
    if (fd >= 0) ::close(fd);
    std::error_code ec;
    std::filesystem::remove(path, ec);
    throw DbError(std::string("cannot ") + what + " " + path.string() + ": " + std::strerror(err),
                  err == ENOSPC || err == EDQUOT ? SQLITE_FULL : SQLITE_IOERR);
  };
  if (fd < 0) fail("create");
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("write");
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail("flush");
  struct stat st {};
  if (::fstat(fd, &st) != 0 || static_cast<std::size_t>(st.st_size) != bytes.size()) {
    errno = EIO;
    fail("check the size of");
  }
  if (::close(fd) != 0) {
    const int err = errno;
    std::error_code ec;
    std::filesystem::remove(path, ec);
    throw DbError("cannot close " + path.string() + ": " + std::strerror(err), err == ENOSPC ? SQLITE_FULL : SQLITE_IOERR);
  }
}
}  // namespace

std::vector<ImportOutcome> Store::import_runs(const std::vector<ImportedRun>& runs,
                                             const std::filesystem::path& snapshot_dir) {
  // Each batch is a transaction of its own on the writer thread, so submissions and job states are
  // written between them (an 8k-record import held every write for 24 s). Snapshots are written
  // into the staging folder and moved into place only after their batch commits: a kill -9 before
  // the commit leaves nothing under snapshots/ (sweep_snapshot_orphans clears the staging folder).
  const auto staging = snapshot_dir / kSnapshotStagingDir;
  std::filesystem::create_directories(staging);
  std::vector<ImportOutcome> out;
  out.reserve(runs.size());
  for (std::size_t begin = 0; begin < runs.size(); begin += kImportBatchRecords) {
    const std::size_t end = std::min(runs.size(), begin + kImportBatchRecords);
    auto part = write([this, &runs, &snapshot_dir, &staging, begin, end](Connection& c) {
                  std::vector<std::string> staged;  // file names under staging/, moved in after the commit
                  const ResultsChange change(results_generation_);  // ends after the commit (or the rollback)
                  std::vector<ImportOutcome> done;
                  try {
                    Transaction t(c);
                    // The same run, not the same spec: a --force rerun is a result of its own (it was
                    // skipped, its label and submitter lost), so its finish time is part of the key.
                    // A trusted import is the same run only as a run of this daemon or another trusted
                    // import: an untrusted copy imported first (anyone with a write token can) must not
                    // keep the signed one out.
                    Statement find(c,
                                   "SELECT id FROM jobs WHERE spec_hash = ? AND code_version = ? AND state = 'succeeded' "
                                   "AND finished_at = ? AND (? = 0 OR origin IS NULL OR json_extract(origin, '$.trusted') = 1) "
                                   "ORDER BY id LIMIT 1");
                    Statement job(c,
                                  "INSERT INTO jobs(state, spec, spec_hash, seed, code_version, scene, created_at, finished_at, "
                                  "attempts, label, origin, submitter) VALUES ('succeeded', ?, ?, ?, ?, ?, ?, ?, 1, ?, ?, ?)");
                    Statement res(c, insert_result_sql("INSERT"));
                    for (std::size_t k = begin; k < end; ++k) {
                      const ImportedRun& run = runs[k];
                      find.reset();
                      find.bind(1, std::string_view(run.job.spec_hash))
                          .bind(2, std::string_view(run.job.code_version))
                          .bind(3, run.finished_at)
                          .bind(4, std::int64_t{run.origin.is_object() && run.origin.contains("trusted") &&
                                                run.origin["trusted"] == true});
                      if (find.step()) {
                        done.push_back({find.get_int(0), false});
                        continue;
                      }
                      job.reset();
                      job.bind(1, std::string_view(run.job.spec.dump()))
                          .bind(2, std::string_view(run.job.spec_hash))
                          .bind(3, run.job.seed)
                          .bind(4, std::string_view(run.job.code_version))
                          .bind(5, std::string_view(run.job.scene))
                          .bind(6, run.created_at)
                          .bind(7, run.finished_at)
                          .bind(8, run.job.label)
                          .bind(9, std::string_view(run.origin.dump()))
                          .bind(10, std::string_view(run.job.submitter))
                          .run();
                      const std::int64_t id = c.last_insert_rowid();
                      nlohmann::json result = run.result;
                      std::optional<std::string> snap;
                      if (run.snapshot) {
                        snap = std::to_string(id) + ".h5";
                        write_whole(staging / *snap, *run.snapshot);
                        staged.push_back(*snap);
                      }
                      // The route of this ledger, or none: the source's route names a job of another daemon.
                      if (result.contains("snapshot"))
                        result["snapshot"] = snap ? nlohmann::json("/v1/results/" + std::to_string(id) + "/snapshot") : nlohmann::json();
                      const ResultIndex ix = index_of(run.job.spec, result);
                      res.reset();
                      run_result_insert(res, id, run.job.scene, ix, snap, run.finished_at, run.job.submitter, result);
                      done.push_back({id, true});
                    }
                    t.commit();
                  } catch (...) {
                    std::error_code ec;
                    for (const auto& name : staged) std::filesystem::remove(staging / name, ec);  // nothing of a failed batch stays
                    throw;
                  }
                  for (const auto& name : staged) std::filesystem::rename(staging / name, snapshot_dir / name);
                  return done;
                })
                    .get();
    out.insert(out.end(), part.begin(), part.end());
  }
  return out;
}

std::string directory_write_problem(const std::filesystem::path& dir) {
  const auto probe = dir / ".write-probe";
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return std::strerror(errno);
  static const std::string block(4096, '\0');
  const ssize_t n = ::write(fd, block.data(), block.size());
  const int err = n == static_cast<ssize_t>(block.size()) ? 0 : (n < 0 ? errno : ENOSPC);
  ::close(fd);
  ::unlink(probe.c_str());
  return err == 0 ? std::string() : std::strerror(err);
}

OrphanSweep Store::sweep_snapshot_orphans(const std::filesystem::path& snapshot_dir) {
  OrphanSweep swept;
  const auto referenced = read([](Connection& c) {
    std::set<std::string> names;
    Statement s(c, "SELECT snapshot FROM results WHERE snapshot IS NOT NULL");
    while (s.step()) names.insert(s.get_text(0));
    return names;
  });
  std::error_code ec;
  const auto staging = snapshot_dir / kSnapshotStagingDir;
  for (const auto& e : std::filesystem::directory_iterator(staging, ec)) {
    const std::string name = e.path().filename().string();
    if (referenced.count(name) && !std::filesystem::exists(snapshot_dir / name)) {
      std::filesystem::rename(e.path(), snapshot_dir / name, ec);  // committed, killed before its move
      ++swept.moved_in;
    } else {
      std::filesystem::remove(e.path(), ec);
      ++swept.removed;
    }
  }
  for (const auto& e : std::filesystem::directory_iterator(snapshot_dir, ec)) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    if (!referenced.count(name)) {  // a run killed before its result was stored, an old .partial
      std::filesystem::remove(e.path(), ec);
      ++swept.removed;
    }
  }
  return swept;
}

std::optional<JobRow> Store::job(std::int64_t id) {
  return read([id](Connection& c) -> std::optional<JobRow> {
    Statement s(c, std::string("SELECT ") + kJobColumns + " FROM jobs WHERE id = ?");
    s.bind(1, id);
    if (!s.step()) return std::nullopt;
    return read_job(s);
  });
}

std::vector<JobRow> Store::jobs(const JobFilter& f) {
  return read([&f](Connection& c) {
    std::string sql = std::string("SELECT ") + kJobColumns + " FROM jobs WHERE id > ?";
    if (f.state) sql += " AND state = ?";
    if (f.sweep_id) sql += " AND sweep_id = ?";
    if (f.label) sql += " AND label = ?";
    if (f.submitter) sql += " AND submitter = ?";
    sql += " ORDER BY id LIMIT ?";
    Statement s(c, sql);
    int i = 1;
    s.bind(i++, f.after_id);
    if (f.state) s.bind(i++, std::string_view(*f.state));
    if (f.sweep_id) s.bind(i++, *f.sweep_id);
    if (f.label) s.bind(i++, std::string_view(*f.label));
    if (f.submitter) s.bind(i++, std::string_view(*f.submitter));
    s.bind(i++, static_cast<std::int64_t>(f.limit));
    std::vector<JobRow> out;
    while (s.step()) out.push_back(read_job(s));
    return out;
  });
}

std::vector<std::int64_t> Store::queued_ids() {
  return read([](Connection& c) {
    Statement s(c, "SELECT id FROM jobs WHERE state = 'queued' ORDER BY id");
    std::vector<std::int64_t> out;
    while (s.step()) out.push_back(s.get_int(0));
    return out;
  });
}

std::map<std::string, std::int64_t> Store::count_by_state() {
  return read([](Connection& c) {
    std::map<std::string, std::int64_t> out{
        {"queued", 0}, {"running", 0}, {"succeeded", 0}, {"failed", 0}, {"cancelled", 0}};
    Statement s(c, "SELECT state, COUNT(*) FROM jobs GROUP BY state");
    while (s.step()) out[s.get_text(0)] = s.get_int(1);
    return out;
  });
}

std::optional<ResultRow> Store::result(std::int64_t job_id) {
  return read([job_id](Connection& c) -> std::optional<ResultRow> {
    Statement s(c, std::string("SELECT ") + kResultIndexColumns + ", result" + kResultTailColumns +
                       " FROM results WHERE job_id = ?");
    s.bind(1, job_id);
    if (!s.step()) return std::nullopt;
    return read_result(s, true);
  });
}

std::vector<ResultRow> Store::results(const ResultFilter& f) {
  return read([&f](Connection& c) {
    std::string sql = std::string("SELECT ") + kResultIndexColumns + ", summary" + kResultTailColumns +
                      (f.with_spec ? ", (SELECT spec FROM jobs WHERE jobs.id = results.job_id)" : "") +
                      " FROM results WHERE stored_seq > ?";
    if (f.ad_min) sql += " AND ad >= ?";
    if (f.ad_max) sql += " AND ad <= ?";
    // Radii are stored from floating-point input: match within 1e-9 relative.
    if (f.radius_um) sql += " AND abs(radius_um - ?) <= 1e-9 * abs(radius_um)";
    if (f.w_min) sql += " AND work_of_adhesion_mJ_m2 >= ?";
    if (f.w_max) sql += " AND work_of_adhesion_mJ_m2 <= ?";
    if (f.fidelity) sql += " AND fidelity = ?";
    if (f.scene) sql += " AND scene = ?";
    if (f.label) sql += std::string(" AND ") + kResultLabelColumn + " = ?";
    if (f.submitter) sql += " AND submitter = ?";
    sql += " ORDER BY stored_seq LIMIT ?";
    Statement s(c, sql);
    int i = 1;
    s.bind(i++, f.after_seq);
    for (const auto* v : {&f.ad_min, &f.ad_max, &f.radius_um, &f.w_min, &f.w_max})
      if (*v) s.bind(i++, **v);
    if (f.fidelity) s.bind(i++, std::string_view(*f.fidelity));
    if (f.scene) s.bind(i++, std::string_view(*f.scene));
    if (f.label) s.bind(i++, std::string_view(*f.label));
    if (f.submitter) s.bind(i++, std::string_view(*f.submitter));
    s.bind(i++, static_cast<std::int64_t>(f.limit));
    std::vector<ResultRow> out;
    while (s.step()) {
      out.push_back(read_result(s, false, f.parse_summary));
      if (f.with_spec) out.back().spec = stored_json(s.get_text(14), "the stored spec of job " + std::to_string(out.back().job_id));
    }
    return out;
  });
}

std::optional<SweepRow> Store::sweep(std::int64_t id) {
  return read([id](Connection& c) -> std::optional<SweepRow> {
    Statement s(c, "SELECT id, request, created_at, submitter FROM sweeps WHERE id = ?");
    s.bind(1, id);
    if (!s.step()) return std::nullopt;
    SweepRow w;
    w.id = s.get_int(0);
    w.request = stored_json(s.get_text(1), "the stored request of sweep " + std::to_string(w.id));
    w.created_at = s.get_double(2);
    w.submitter = s.get_text(3);
    Statement j(c, "SELECT job_id FROM sweep_jobs WHERE sweep_id = ? ORDER BY position");
    j.bind(1, id);
    while (j.step()) w.job_ids.push_back(j.get_int(0));
    return w;
  });
}

std::vector<SweepSummary> Store::sweeps(const SweepFilter& f) {
  return read([&f](Connection& c) {
    // One pass over the page's sweeps with their jobs (through sweep_jobs: a job a sweep reused
    // from before counts for it too), counted by state; the state filter needs the counts, so
    // it is a HAVING.
    std::string sql =
        "SELECT w.id, w.request, w.created_at, w.submitter, COUNT(j.id), "
        "IFNULL(SUM(j.state = 'queued'), 0), IFNULL(SUM(j.state = 'running'), 0), IFNULL(SUM(j.state = 'succeeded'), 0), "
        "IFNULL(SUM(j.state = 'failed'), 0), IFNULL(SUM(j.state = 'cancelled'), 0) "
        "FROM sweeps w LEFT JOIN sweep_jobs sj ON sj.sweep_id = w.id LEFT JOIN jobs j ON j.id = sj.job_id WHERE ";
    sql += f.newest_first ? (f.after_id > 0 ? "w.id < ?" : "w.id > ?") : "w.id > ?";
    if (f.label) sql += " AND json_extract(w.request, '$.label') = ?";
    if (f.submitter) sql += " AND w.submitter = ?";
    sql += " GROUP BY w.id";
    if (f.state) sql += *f.state == "active" ? " HAVING SUM(j.state IN ('queued', 'running')) > 0"
                                             : " HAVING IFNULL(SUM(j.state IN ('queued', 'running')), 0) = 0";
    sql += f.newest_first ? " ORDER BY w.id DESC LIMIT ?" : " ORDER BY w.id LIMIT ?";
    Statement s(c, sql);
    int i = 1;
    s.bind(i++, f.after_id);
    if (f.label) s.bind(i++, std::string_view(*f.label));
    if (f.submitter) s.bind(i++, std::string_view(*f.submitter));
    s.bind(i++, static_cast<std::int64_t>(f.limit));
    std::vector<SweepSummary> out;
    while (s.step()) {
      SweepSummary w;
      w.sweep.id = s.get_int(0);
      w.sweep.request = stored_json(s.get_text(1), "the stored request of sweep " + std::to_string(w.sweep.id));
      w.sweep.created_at = s.get_double(2);
      w.sweep.submitter = s.get_text(3);
      w.jobs = s.get_int(4);
      int col = 5;
      for (const char* k : {"queued", "running", "succeeded", "failed", "cancelled"}) w.counts[k] = s.get_int(col++);
      out.push_back(std::move(w));
    }
    // A point is a spec without its seed (and label): the replicas of one (Ad, r_p).
    Statement p(c,
                "SELECT COUNT(*), IFNULL(SUM(done), 0), IFNULL(SUM(ok), 0) FROM ("
                "SELECT json_remove(j.spec, '$.seed', '$.label') AS point, "
                "MIN(j.state IN ('succeeded', 'failed', 'cancelled')) AS done, MIN(j.state = 'succeeded') AS ok "
                "FROM sweep_jobs sj JOIN jobs j ON j.id = sj.job_id WHERE sj.sweep_id = ? GROUP BY point)");
    for (auto& w : out) {
      p.reset();
      p.bind(1, w.sweep.id);
      if (p.step()) {
        w.points = p.get_int(0);
        w.points_finished = p.get_int(1);
        w.points_succeeded = p.get_int(2);
      }
    }
    return out;
  });
}

std::string Store::quick_check(const std::filesystem::path& db_path) {
  if (!std::filesystem::exists(db_path)) return "ok";
  try {
    Connection c(db_path.string(), Connection::Mode::read_only);
    Statement s(c, "PRAGMA quick_check");
    std::string out;
    while (s.step()) out += (out.empty() ? "" : "; ") + s.get_text(0);
    return out;
  } catch (const std::exception& e) {
    return e.what();
  }
}

std::string Store::integrity_check() {
  return read([](Connection& c) {
    Statement s(c, "PRAGMA integrity_check");
    std::string out;
    while (s.step()) out += (out.empty() ? "" : "\n") + s.get_text(0);
    return out;
  });
}

}  // namespace adh::store
