#include "server/store/backup.hpp"

#include "server/store/ledger.hpp"
#include "server/store/sqlite.hpp"

#include <stdexcept>
#include <vector>

namespace adh::store {
namespace fs = std::filesystem;

namespace {
constexpr const char* kDbName = "adhpack.sqlite";
constexpr const char* kSnapshotDir = "snapshots";

std::int64_t count(Connection& c, const char* sql) {
  Statement s(c, sql);
  return s.step() ? s.get_int(0) : 0;
}

std::vector<std::string> snapshot_names(Connection& c) {
  Statement s(c, "SELECT snapshot FROM results WHERE snapshot IS NOT NULL ORDER BY job_id");
  std::vector<std::string> out;
  while (s.step()) out.push_back(s.get_text(0));
  return out;
}

// A snapshot name is a plain file name the daemon chose ("<job id>.h5"); anything with a path in
// it is refused rather than followed out of the snapshots directory.
bool plain_file_name(const std::string& name) {
  return !name.empty() && name.find('/') == std::string::npos && name != "." && name != "..";
}

BackupSummary summarize(Connection& c) {
  BackupSummary s;
  s.schema_version = static_cast<int>(count(c, "PRAGMA user_version"));
  s.jobs = count(c, "SELECT COUNT(*) FROM jobs");
  s.results = count(c, "SELECT COUNT(*) FROM results");
  Statement ic(c, "PRAGMA integrity_check");
  while (ic.step()) s.integrity += (s.integrity.empty() ? "" : "; ") + ic.get_text(0);
  return s;
}

// Copies the database file `from` to `to` through the backup API, written beside `to` and renamed
// into place, so a half-written copy never carries the final name.
void copy_database(const fs::path& from, const fs::path& to) {
  const fs::path partial = to.string() + ".partial";
  fs::remove(partial);
  {
    Connection src(from.string(), Connection::Mode::read_write);  // reads only; SQLite's locks order it
    Connection dst(partial.string(), Connection::Mode::read_write);
    backup_database(src, dst);
    dst.exec("PRAGMA journal_mode=DELETE");  // one self-contained file, no -wal beside it
  }
  fs::rename(partial, to);
}

void require_empty_or_absent(const fs::path& dir, const char* what) {
  if (fs::exists(dir) && !(fs::is_directory(dir) && fs::is_empty(dir)))
    throw std::runtime_error(std::string(what) + " " + dir.string() + " exists and is not an empty directory");
}
}  // namespace

nlohmann::json BackupSummary::to_json() const {
  return {{"schema_version", schema_version}, {"jobs", jobs},           {"results", results},
          {"snapshots", snapshots},           {"snapshots_missing", snapshots_missing}, {"integrity", integrity}};
}

BackupSummary backup_data_dir(const fs::path& data_dir, const fs::path& dest_dir) {
  const fs::path db = data_dir / kDbName;
  if (!fs::exists(db)) throw std::runtime_error("no ledger at " + db.string() + " (is --data the daemon's data directory?)");
  require_empty_or_absent(dest_dir, "the backup destination");
  fs::create_directories(dest_dir / kSnapshotDir);
  copy_database(db, dest_dir / kDbName);
  Connection c((dest_dir / kDbName).string(), Connection::Mode::read_write);
  BackupSummary s = summarize(c);
  // Snapshot files are complete before their result row commits (written, then renamed) and never
  // change after it, so copying them now, after the database, gives each result of the copy its file.
  for (const auto& name : snapshot_names(c)) {
    const fs::path from = data_dir / kSnapshotDir / name;
    if (!plain_file_name(name) || !fs::exists(from)) {
      ++s.snapshots_missing;
      continue;
    }
    fs::copy_file(from, dest_dir / kSnapshotDir / name, fs::copy_options::overwrite_existing);
    ++s.snapshots;
  }
  return s;
}

BackupSummary check_backup(const fs::path& backup_dir) {
  const fs::path db = backup_dir / kDbName;
  if (!fs::exists(db)) throw std::runtime_error(backup_dir.string() + " is not an adhpackd backup (no " + kDbName + ")");
  Connection c(db.string(), Connection::Mode::read_only);
  BackupSummary s = summarize(c);
  if (s.integrity != "ok") throw std::runtime_error("the backup's database fails integrity_check: " + s.integrity);
  if (s.schema_version > kSchemaVersion)
    throw std::runtime_error("the backup's schema version " + std::to_string(s.schema_version) +
                             " is newer than this adhpackd (" + std::to_string(kSchemaVersion) + "); restore it with a newer build");
  for (const auto& name : snapshot_names(c)) {
    if (plain_file_name(name) && fs::exists(backup_dir / kSnapshotDir / name)) ++s.snapshots;
    else ++s.snapshots_missing;
  }
  return s;
}

BackupSummary restore_data_dir(const fs::path& backup_dir, const fs::path& data_dir) {
  BackupSummary checked = check_backup(backup_dir);
  const fs::path db = data_dir / kDbName;
  if (fs::exists(db) || fs::exists(db.string() + "-wal"))
    throw std::runtime_error(data_dir.string() + " already holds a ledger; move it aside (or restore into a new directory)");
  fs::create_directories(data_dir / kSnapshotDir);
  for (const auto& entry : fs::directory_iterator(backup_dir / kSnapshotDir))
    if (entry.is_regular_file())
      fs::copy_file(entry.path(), data_dir / kSnapshotDir / entry.path().filename(), fs::copy_options::overwrite_existing);
  copy_database(backup_dir / kDbName, db);  // last: a ledger only appears once its snapshots are in place
  { Store migrated(db); }                    // brings an older backup to this build's schema
  Connection c(db.string(), Connection::Mode::read_write);
  BackupSummary s = summarize(c);
  s.snapshots = checked.snapshots;
  s.snapshots_missing = checked.snapshots_missing;
  if (s.integrity != "ok") throw std::runtime_error("the restored database fails integrity_check: " + s.integrity);
  return s;
}

}  // namespace adh::store
