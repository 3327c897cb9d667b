#pragma once
// What the Slurm executor says to Slurm and reads back from it, as pure functions (tested in
// tests/server/slurm without a cluster): the resources of a job, the batch script, the sbatch
// command line, squeue's answer and what each Slurm state means for a job. And the one place the
// daemon starts a program (sbatch, squeue, scancel).
#include "server/config/serve_options.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <tuple>
#include <vector>

namespace adh::jobs::slurm {

// sbatch's --time covers the estimate at the simulated-time cap times time_limit_factor, plus
// this for start-up, loading and writing the snapshot to a shared filesystem.
inline constexpr double kTimeLimitMarginS = 120;
inline constexpr int kMinTimeLimitMin = 5;
// --mem when memory_mb is 0: a base for the process and HDF5, plus a per-sphere share. A
// 30-sphere deposition peaks at 19 MB resident; the per-sphere share covers the neighbour list,
// the contact histories and the analysis of a 10 000-sphere bed with room to spare.
inline constexpr int kBaseMemoryMb = 256;
inline constexpr double kMemoryPerSphereBytes = 16384;
// sbatch, squeue and scancel get this long before they are killed and the call counts as failed.
inline constexpr std::chrono::seconds kCommandTimeout{60};

struct Resources {
  int cpus = 1;
  int time_limit_min = kMinTimeLimitMin;
  int memory_mb = kBaseMemoryMb;
  auto key() const { return std::tie(cpus, time_limit_min, memory_mb); }
  bool operator<(const Resources& o) const { return key() < o.key(); }
  bool operator==(const Resources& o) const { return key() == o.key(); }
};
// `estimate` is the "estimate" object of scene::dry_run (max_wall_time_s at the cap).
Resources resources_for(const nlohmann::json& spec, const nlohmann::json& estimate, const server::SlurmOptions& o);

// The batch script of one submission: array task i runs ledger job ids[i] in
// SPOOL/jobs/<id>/<batch>/ and writes the exit status of `adhpackd run` to `exit` last. With
// checkpoint_interval_s > 0 the run checkpoints to SPOOL/jobs/<id>/restart.ckpt (kRestartFile,
// outside the attempt's folder) every that many seconds and resumes from it when it is there: an
// attempt Slurm stopped (time limit, preemption) or requeued continues where its last checkpoint
// left it, in the same batch or a new one.
inline constexpr const char* kRestartFile = "restart.ckpt";
std::string batch_script(const std::filesystem::path& spool, const std::string& batch,
                         const std::vector<std::int64_t>& ids, const std::filesystem::path& adhpackd, int threads,
                         double checkpoint_interval_s = 0);

// sbatch's arguments (without the program) for an array of n tasks.
std::vector<std::string> sbatch_args(const server::SlurmOptions& o, const std::string& job_name, std::size_t n,
                                     const Resources& r, const std::filesystem::path& script,
                                     const std::filesystem::path& log_pattern);
// The job id of `sbatch --parsable` ("1234" or "1234;cluster"); throws std::runtime_error.
std::string parse_sbatch_id(const std::string& out);

// One line of `squeue --array --noheader --format=<kSqueueFormat>`.
inline constexpr const char* kSqueueFormat = "%F|%K|%j|%T|%r";
struct QueueEntry {
  std::string array_job_id;  // %F
  int task = 0;              // %K (0 for a job that is not an array)
  std::string name;          // %j
  std::string state;         // %T: PENDING, RUNNING, COMPLETED, ...
  std::string reason;        // %r: why it waits or ended ("Resources", "None", ...)
  std::string slurm_id() const { return array_job_id + "_" + std::to_string(task); }
};
// Lines whose name starts with `name_prefix`; other lines (other users' jobs) are skipped.
std::vector<QueueEntry> parse_squeue(const std::string& out, const std::string& name_prefix);

// What a Slurm state means for the ledger. `finished` includes every end (COMPLETED, FAILED,
// TIMEOUT, NODE_FAIL, PREEMPTED, CANCELLED, OUT_OF_MEMORY, ...); COMPLETING counts as running,
// since a job Slurm requeues passes through it too.
enum class Phase { pending, running, finished };
Phase phase_of(const std::string& state);

struct ProgramResult {
  int exit_code = -1;  // -1: could not start or killed at the timeout
  std::string out, err;
};
// Runs argv (argv[0] looked up in bin_dir if set, else PATH) with stdin from /dev/null.
ProgramResult run_program(const std::vector<std::string>& argv, const std::filesystem::path& bin_dir,
                          std::chrono::milliseconds timeout = kCommandTimeout);

}  // namespace adh::jobs::slurm
