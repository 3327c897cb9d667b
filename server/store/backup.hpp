#pragma once
// Backups of a data directory (adhpack.sqlite and the snapshots its results name) and their
// restore. A backup is a directory: adhpack.sqlite, a copy made through SQLite's online backup
// API while the daemon may be serving, and snapshots/ with every file a result in that copy names.
#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace adh::store {

struct BackupSummary {
  int schema_version = 0;
  std::int64_t jobs = 0, results = 0, snapshots = 0;
  std::int64_t snapshots_missing = 0;  // named by a result but not on disk (were missing at the source)
  std::string integrity;               // PRAGMA integrity_check: "ok"
  bool manifest_checked = false;       // every file against the backup's manifest (none before manifests)
  nlohmann::json to_json() const;
};

// Copies data_dir's ledger into dest_dir (which must not exist or be empty) and the snapshots
// its results name. Needs no lock: it only reads, beside a serving daemon. Throws std::runtime_error.
BackupSummary backup_data_dir(const std::filesystem::path& data_dir, const std::filesystem::path& dest_dir);

// Checks a backup directory: its database passes integrity_check, is not newer than this build,
// and every snapshot its results name is there. Throws std::runtime_error with what is wrong.
BackupSummary check_backup(const std::filesystem::path& backup_dir);

// Restores a checked backup into data_dir, which must hold no adhpack.sqlite (move an old one
// aside first); the caller holds data_dir's lock. Migrates it to this build's schema.
BackupSummary restore_data_dir(const std::filesystem::path& backup_dir, const std::filesystem::path& data_dir);

}  // namespace adh::store
