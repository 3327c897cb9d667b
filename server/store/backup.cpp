#include "server/store/backup.hpp"

#include "server/store/ledger.hpp"
#include "server/store/sqlite.hpp"

#include "api/sha256.hpp"
#include "json/strict_json.hpp"

#include <fstream>
#include <sstream>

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

constexpr const char* kManifestName = "backup-manifest.json";
constexpr const char* kManifestFormat = "adhpackd-backup";

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json file_entry(const fs::path& root, const std::string& relative) {
  const std::string bytes = file_bytes(root / relative);
  return {{"path", relative}, {"bytes", bytes.size()}, {"sha256", api::sha256_hex(bytes)}};
}

// The manifest's files against the directory: every listed file present with its size and
// SHA-256. Returns what is wrong, "" when nothing is. A backup written before manifests has none:
// "" with `had_manifest` false.
std::string verify_manifest(const fs::path& dir, bool& had_manifest) {
  had_manifest = fs::exists(dir / kManifestName);
  if (!had_manifest) return "";
  nlohmann::json m;
  try {
    m = json_io::read_json(file_bytes(dir / kManifestName), kManifestName);
  } catch (const std::exception& e) {
    return e.what();
  }
  if (!m.is_object() || m.value("format", "") != kManifestFormat || !m.contains("files") || !m["files"].is_array())
    return std::string(kManifestName) + " is not an adhpackd backup manifest";
  for (const auto& f : m["files"]) {
    if (!f.is_object() || !f.contains("path") || !f["path"].is_string() || !f.contains("bytes") || !f.contains("sha256"))
      return std::string(kManifestName) + " has an entry without path, bytes or sha256";
    const std::string rel = f["path"].get<std::string>();
    if (rel.find("..") != std::string::npos || (!rel.empty() && rel.front() == '/')) return "the manifest names '" + rel + "'";
    const fs::path p = dir / rel;
    if (!fs::exists(p)) return rel + " is listed in the manifest but missing";
    const std::string bytes = file_bytes(p);
    if (!f["bytes"].is_number_unsigned() || bytes.size() != f["bytes"].get<std::uint64_t>())
      return rel + " has " + std::to_string(bytes.size()) + " bytes, the manifest says " + f["bytes"].dump() + " (truncated?)";
    if (api::sha256_hex(bytes) != f["sha256"]) return rel + " does not match its SHA-256 in the manifest";
  }
  return "";
}

void require_empty_or_absent(const fs::path& dir, const char* what) {
  if (fs::exists(dir) && !(fs::is_directory(dir) && fs::is_empty(dir)))
    throw std::runtime_error(std::string(what) + " " + dir.string() + " exists and is not an empty directory");
}
}  // namespace

nlohmann::json BackupSummary::to_json() const {
  return {{"schema_version", schema_version}, {"jobs", jobs},           {"results", results},
          {"snapshots", snapshots},           {"snapshots_missing", snapshots_missing}, {"integrity", integrity},
          {"manifest_checked", manifest_checked}};
}

// Written into DEST.partial and renamed to DEST only once every file and the manifest of their
// checksums are in: a backup killed part-way has no DEST at all (one killed at 0.08 s restored
// "61 results and 8 snapshots" with exit 0).
BackupSummary backup_data_dir(const fs::path& data_dir, const fs::path& dest_dir) {
  const fs::path db = data_dir / kDbName;
  if (!fs::exists(db)) throw std::runtime_error("no ledger at " + db.string() + " (is --data the daemon's data directory?)");
  require_empty_or_absent(dest_dir, "the backup destination");
  const fs::path work = dest_dir.string() + ".partial";
  fs::remove_all(work);  // what an earlier, interrupted backup to this name left
  fs::create_directories(work / kSnapshotDir);
  copy_database(db, work / kDbName);
  BackupSummary s;
  nlohmann::json files = nlohmann::json::array({file_entry(work, kDbName)});
  {
    Connection c((work / kDbName).string(), Connection::Mode::read_write);
    s = summarize(c);
    // Snapshot files are complete before their result row commits (written, then renamed) and never
    // change after it, so copying them now, after the database, gives each result of the copy its file.
    for (const auto& name : snapshot_names(c)) {
      const fs::path from = data_dir / kSnapshotDir / name;
      if (!plain_file_name(name) || !fs::exists(from)) {
        ++s.snapshots_missing;
        continue;
      }
      fs::copy_file(from, work / kSnapshotDir / name, fs::copy_options::overwrite_existing);
      files.push_back(file_entry(work, std::string(kSnapshotDir) + "/" + name));
      ++s.snapshots;
    }
  }
  const nlohmann::json manifest = {{"format", kManifestFormat}, {"version", 1}, {"summary", s.to_json()}, {"files", files}};
  std::ofstream(work / kManifestName) << manifest.dump(1) << "\n";
  if (file_bytes(work / kManifestName).empty()) throw std::runtime_error("cannot write the backup's manifest");
  if (fs::exists(dest_dir)) fs::remove(dest_dir);  // an empty destination that was checked above
  fs::rename(work, dest_dir);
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
  bool had_manifest = false;
  if (const std::string wrong = verify_manifest(backup_dir, had_manifest); !wrong.empty())
    throw std::runtime_error("the backup is incomplete or damaged: " + wrong);
  s.manifest_checked = had_manifest;
  return s;
}

BackupSummary restore_data_dir(const fs::path& backup_dir, const fs::path& data_dir) {
  BackupSummary checked = check_backup(backup_dir);
  // What `restore --check` refuses, restore refuses: a backup missing some of its snapshots.
  if (checked.snapshots_missing > 0)
    throw std::runtime_error("the backup lacks " + std::to_string(checked.snapshots_missing) +
                             " snapshot(s) its results name; nothing was restored (restore --check lists the backup)");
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
