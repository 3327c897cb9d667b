#pragma once
// The files a Slurm job and the daemon exchange through the spool directory (a filesystem both
// the daemon's machine and the compute nodes mount). Every file is written whole under a
// temporary name and renamed into place, so a reader sees the old file, the new one, or none —
// never half of one, even across a crash of either side.
#include <filesystem>
#include <optional>
#include <string>

namespace adh::jobs::spool {

// Writes `text` to PATH.tmp-<pid>, fsyncs it and renames it to PATH. Throws std::runtime_error.
void write_atomically(const std::filesystem::path& path, const std::string& text);
// The whole file, or nullopt if it does not exist (or cannot be read).
std::optional<std::string> read_file(const std::filesystem::path& path);

// Names inside one attempt's folder SPOOL/jobs/<job id>/<batch name>/.
inline constexpr const char* kSpecFile = "spec.json";          // written by the daemon
inline constexpr const char* kResultFile = "result.json";      // {status, error, result}: `adhpackd run --result`
inline constexpr const char* kProgressFile = "progress.json";  // `adhpackd run --progress-file`
inline constexpr const char* kSnapshotFile = "snapshot.h5";    // `adhpackd run --snapshot`
inline constexpr const char* kExitFile = "exit";               // the run's exit status, written last by the batch script
inline constexpr const char* kPidFile = "pid";                 // the run's process id and host, for an admin

}  // namespace adh::jobs::spool
