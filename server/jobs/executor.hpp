#pragma once
// Where queued jobs run. The HTTP handler and the serve command know only this interface; the
// daemon builds one implementation at start-up from `executor` in its options:
//   local  JobManager (job_manager.hpp): worker threads of this process
//   slurm  SlurmExecutor (slurm_executor.hpp): one Slurm job per queued job, `adhpackd run` on a
//          compute node, results ingested from a shared spool directory
// Either way the SQLite ledger is the source of truth for a job's state; an executor moves rows
// through queued -> running -> succeeded | failed | cancelled and may put a row back to queued.
#include "scene/runner.hpp"
#include "server/jobs/metrics.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

namespace adh::jobs {

struct LiveProgress {
  scene::Progress progress;
  std::optional<double> eta_s;
};

enum class CancelOutcome { cancelled, cancelling, already_finished, not_found };

class Executor {
 public:
  virtual ~Executor() = default;

  // Reconciles the ledger with what happened while the daemon was down, then starts taking jobs.
  virtual void start() = 0;
  // Stops taking jobs. The local executor waits up to `drain` for running jobs, then re-queues
  // them; the Slurm executor leaves its Slurm jobs running (a restarted daemon picks them up).
  virtual void shutdown(std::chrono::milliseconds drain) = 0;

  virtual bool has_room(std::size_t n) const = 0;
  // A job the ledger now holds as `queued`.
  virtual void enqueue(std::int64_t id) = 0;
  virtual CancelOutcome cancel(std::int64_t id) = 0;
  // Progress of a running job; nullopt when the job is not running here.
  virtual std::optional<LiveProgress> progress(std::int64_t id) const = 0;
  // Where a queued or running job sits outside the ledger (the Slurm job id, Slurm's state and
  // reason); nullopt for the local executor and for jobs it does not hold.
  virtual std::optional<nlohmann::json> placement(std::int64_t) const { return std::nullopt; }

  virtual std::size_t queue_depth() const = 0;
  // How many queued jobs start before this one (0: it is next); nullopt if it is not queued here
  // or, under Slurm, once Slurm holds it (Slurm's reason says why it waits).
  virtual std::optional<std::size_t> queue_position(std::int64_t id) const = 0;
  // The queued jobs in the order this executor will start them, for the queue's forecast
  // (forecast.hpp); empty where another scheduler decides (Slurm), and then no forecast is made.
  virtual std::vector<std::int64_t> queue_order() const { return {}; }
  virtual std::size_t running_count() const = 0;
  // How many running jobs report a live ETA and those ETAs added up: the queue's forecast is made
  // again at once when one starts to report one (its basis changes from an estimate less the time
  // run to the ETA) or when they have moved by more than the forecast's tolerance.
  struct RunningEtas {
    std::size_t with_eta = 0;
    double total_s = 0;
  };
  virtual RunningEtas running_etas() const { return {}; }
  // Sum over running jobs of particles x steps / wall time so far.
  virtual double live_particle_steps_per_s() const = 0;
  // Jobs that may run at once: worker threads, or the Slurm executor's in-flight limit.
  virtual int workers() const = 0;
  virtual bool ready() const = 0;
  // Where stored snapshots live (DATA/snapshots), whichever executor wrote them.
  virtual const std::filesystem::path& snapshot_dir() const = 0;
  Metrics& metrics() { return metrics_; }

 protected:
  Metrics metrics_;
};

}  // namespace adh::jobs
