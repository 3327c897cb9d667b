#pragma once
// The Slurm executor: every queued job becomes one task of a Slurm job array that runs
// `adhpackd run` on a compute node, in SPOOL/jobs/<job id>/<batch>/ on a filesystem the daemon
// and the nodes share; the daemon ingests what the run leaves there into the ledger.
//
// One tracker thread does all the talking to Slurm: at most one sbatch per group of jobs with the
// same resources, and one squeue for all jobs, each poll interval. Nothing lives only in memory:
// the ledger holds each job's state, SPOOL/batches/<batch>.json which job runs as which array task,
// and Slurm itself which of them still wait or run; a daemon started again rebuilds its view from
// the three (docs/cluster.md has the states and what happens on each failure).
#include "server/config/serve_options.hpp"
#include "server/jobs/executor.hpp"
#include "server/jobs/slurm.hpp"
#include "server/store/ledger.hpp"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <thread>

namespace adh::jobs {

// A job shows no result this long after Slurm says it ended (files written on a node can take
// that long to appear on another NFS client) before its attempt counts as lost.
inline constexpr std::chrono::seconds kSpoolVisibilityGrace{30};
// After the first job of a burst is queued, wait this long for the rest of a sweep before sbatch.
inline constexpr std::chrono::milliseconds kSubmitGatherDelay{200};

class SlurmExecutor final : public Executor {
 public:
  // scene::dry_run(spec, threads): the cost estimate the time limit is derived from.
  using Estimator = std::function<nlohmann::json(const nlohmann::json& spec, int threads)>;
  SlurmExecutor(store::Store& store, std::filesystem::path snapshot_dir, server::SlurmOptions options,
                std::size_t max_queue, Estimator estimate);
  ~SlurmExecutor() override;

  // Checks that squeue answers and the spool is writable (throws std::runtime_error saying
  // which is not), reconciles the ledger with the spool and Slurm, starts the tracker.
  void start() override;
  void shutdown(std::chrono::milliseconds drain) override;

  bool has_room(std::size_t n) const override;
  void enqueue(std::int64_t id) override;
  CancelOutcome cancel(std::int64_t id) override;
  std::optional<LiveProgress> progress(std::int64_t id) const override;
  std::optional<nlohmann::json> placement(std::int64_t id) const override;

  std::size_t queue_depth() const override;
  std::optional<std::size_t> queue_position(std::int64_t id) const override;
  std::size_t running_count() const override;
  double live_particle_steps_per_s() const override;
  int workers() const override { return opt_.max_submitted; }
  bool ready() const override { return started_ && !stopping_; }
  const std::filesystem::path& snapshot_dir() const override { return snapshot_dir_; }

 private:
  struct Tracked {
    std::string batch;          // the Slurm job name is <job_name>-<batch>
    int task = 0;               // array task index
    std::string slurm_id;       // "<array job id>_<task>", once known
    bool submitted = false;     // sbatch returned an id (false: the daemon stopped before it did)
    std::string ledger_state;   // what this executor last wrote: queued | running | cancelled
    std::string slurm_state = "PENDING";
    std::string reason = "submitted";
    int restarts_seen = 0;      // SLURM_RESTART_COUNT of the run we counted last
    bool cancel_requested = false;
    bool scancel_sent = false;
    double submitted_at = 0;
    std::optional<double> ended_without_result_since;  // steady seconds: when the result was first missing
    std::optional<LiveProgress> progress;
    double particles = 2;
  };
  std::filesystem::path attempt_dir(std::int64_t id, const std::string& batch) const;
  void tracker_loop();
  void submit_waiting();
  void submit_group(const slurm::Resources& r, const std::vector<std::int64_t>& ids);
  void poll();
  void reconcile(std::int64_t id, Tracked t, const slurm::QueueEntry* entry);
  void ingest(std::int64_t id, Tracked& t);
  void attempt_failed(std::int64_t id, Tracked& t, const std::string& why);
  void mark_started(std::int64_t id, Tracked& t);
  void drop(std::int64_t id, bool remove_spool);
  void save(std::int64_t id, const Tracked& t);
  void resubmit(std::int64_t id);
  bool sleep_unless_stopping(std::chrono::milliseconds d);

  store::Store& store_;
  std::filesystem::path snapshot_dir_;
  server::SlurmOptions opt_;
  std::filesystem::path adhpackd_;
  std::size_t max_queue_;
  Estimator estimate_;

  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::int64_t> waiting_;            // queued in the ledger, not yet handed to Slurm
  std::map<std::int64_t, Tracked> tracked_;     // handed to Slurm
  std::map<std::string, int> batch_members_;    // batch -> tracked jobs still in it
  std::string submit_error_;                    // the last sbatch failure, until one succeeds
  std::string poll_error_;                      // the last squeue failure, until one succeeds
  bool submit_wanted_ = false;
  std::uint64_t batch_seq_ = 0;
  std::atomic<bool> started_{false};
  std::atomic<bool> stopping_{false};
  std::thread tracker_;
};

}  // namespace adh::jobs
