#pragma once
// The local executor: the job queue and its worker threads. Only these threads run simulations;
// the HTTP threads (the handler pool, and the I/O threads for event streams) only enqueue, cancel
// and read progress. The SQLite ledger is the source of truth: the in-memory queue is rebuilt
// from it at start-up.
#include "scene/runner.hpp"
#include "server/jobs/executor.hpp"
#include "server/store/ledger.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace adh::jobs {

using Runner = std::function<scene::RunOutcome(const nlohmann::json&, const scene::RunControl&)>;

// Restart files of the local executor's depositions (docs/lab-admin.md, Restart files): DIR/<id>.ckpt,
// written every interval of wall time while the job runs, taken up when a crash or a restart
// left the job to run again, deleted once the job has a verdict. interval_s 0: none.
struct CheckpointPolicy {
  std::filesystem::path dir;
  double interval_s = 0;
};

class JobManager final : public Executor {
 public:
  // `worker_nice`: added to each worker thread's niceness (0: the daemon's own priority), so
  // simulations yield a core to the HTTP threads whenever both want one. `threads_per_job`: each
  // job's engine threads (serve passes auto_threads: the cores the workers leave free, shared).
  JobManager(store::Store& store, std::filesystem::path snapshot_dir, int workers, std::size_t max_queue,
             Runner runner, int worker_nice = 0, int threads_per_job = 1, CheckpointPolicy checkpoints = {});
  ~JobManager() override;
  JobManager(const JobManager&) = delete;
  JobManager& operator=(const JobManager&) = delete;

  // Re-queues jobs a crash left running, loads the queue from the ledger, starts the workers.
  void start() override;
  // Stops taking jobs, waits up to `drain` for the running ones, then interrupts and re-queues them.
  void shutdown(std::chrono::milliseconds drain) override;

  bool has_room(std::size_t n) const override;
  void enqueue(std::int64_t id) override;
  CancelOutcome cancel(std::int64_t id) override;
  std::optional<LiveProgress> progress(std::int64_t id) const override;

  std::size_t queue_depth() const override;
  std::optional<std::size_t> queue_position(std::int64_t id) const override;
  std::vector<std::int64_t> queue_order() const override;
  std::size_t running_count() const override;
  RunningEtas running_etas() const override;
  double live_particle_steps_per_s() const override;
  int workers() const override { return n_workers_; }
  bool ready() const override { return started_ && !stopping_; }
  const std::filesystem::path& snapshot_dir() const override { return snapshot_dir_; }

 private:
  struct Running {
    std::atomic<bool> cancel{false};
    std::atomic<bool> interrupted{false};  // cancelled by shutdown: re-queue, do not record a verdict
    mutable std::mutex mu;
    scene::Progress latest;
    bool has_progress = false;
    double particles = 0;  // spheres in the scene, for the live particle-steps rate
  };
  void worker_loop(int index);
  // True: the job could not be started for want of storage and goes back to the queue.
  bool run_one(std::int64_t id, const std::shared_ptr<Running>& r);
  void record_verdict(std::int64_t id, const scene::RunOutcome& out, const store::JobRow& job,
                      const scene::RunControl& ctl, double wall);
  bool persist(std::int64_t id, const char* what, const std::function<void()>& write);
  void wait_for_storage();
  bool sleep_unless_stopping(std::chrono::milliseconds d);
  // The job's restart file, set into `ctl` (and taken up if one is there); empty if none.
  std::filesystem::path plan_checkpoint(std::int64_t id, const store::JobRow& job, scene::RunControl& ctl) const;
  void remove_orphan_checkpoints(const std::vector<std::int64_t>& queued) const;

  store::Store& store_;
  std::filesystem::path snapshot_dir_;
  CheckpointPolicy checkpoints_;
  int n_workers_;
  std::size_t max_queue_;
  Runner runner_;
  int worker_nice_;
  int threads_per_job_;

  mutable std::mutex mu_;
  std::condition_variable cv_;       // queue or stopping changed
  std::condition_variable idle_cv_;  // a running job finished
  std::condition_variable stop_cv_;  // stopping: ends the waits for the disk to take writes
  std::deque<std::int64_t> queue_;
  std::map<std::int64_t, std::shared_ptr<Running>> running_;
  // False while the snapshot directory refuses writes (a full disk): a deposition that could not
  // store its snapshot went back to the queue, and the workers hold until a probe write succeeds.
  std::atomic<bool> snapshots_writable_{true};
  std::atomic<bool> started_{false};
  std::atomic<bool> stopping_{false};
  std::vector<std::thread> threads_;
};

}  // namespace adh::jobs
