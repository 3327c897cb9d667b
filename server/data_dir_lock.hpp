#pragma once
// One writer per data directory. `adhpackd serve`, `restore` and the offline `import` hold the
// lock for as long as they write; `backup` only reads (SQLite's own locks make its read safe
// beside a serving daemon), so it never takes it and works while the daemon runs.
#include <filesystem>

namespace adh::server {

// flock on the directory itself, held open for the holder's life: a lock *file* can be deleted
// (then a second daemon creates a new one and locks that), the directory cannot while it holds
// the database. The kernel drops the lock when the process dies, so kill -9 leaves none stale.
// adhpackd.lock only tells an admin which process holds it. (flock needs a local filesystem, as
// SQLite's WAL does.) Throws std::runtime_error naming the directory when another process holds it.
class DataDirLock {
 public:
  explicit DataDirLock(const std::filesystem::path& dir);
  ~DataDirLock();
  DataDirLock(const DataDirLock&) = delete;
  DataDirLock& operator=(const DataDirLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace adh::server
