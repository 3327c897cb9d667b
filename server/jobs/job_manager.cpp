#include "server/jobs/job_manager.hpp"

#include "core/thread_count.hpp"
#include "scene/checkpoint.hpp"
#include "server/config/limits.hpp"
#include "server/thread_name.hpp"
#include "server/thread_priority.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>


namespace adh::jobs {

void Metrics::render(std::string& out) const {
  std::lock_guard lk(mu_);
  std::ostringstream o;
  o << "# HELP adhpack_job_duration_seconds Wall time of finished job runs.\n"
       "# TYPE adhpack_job_duration_seconds histogram\n";
  for (std::size_t i = 0; i < kDurationBuckets.size(); ++i)
    o << "adhpack_job_duration_seconds_bucket{le=\"" << kDurationBuckets[i] << "\"} " << bucket_[i] << "\n";
  o << "adhpack_job_duration_seconds_bucket{le=\"+Inf\"} " << count_ << "\n"
    << "adhpack_job_duration_seconds_sum " << sum_ << "\n"
    << "adhpack_job_duration_seconds_count " << count_ << "\n"
    << "# HELP adhpack_job_runs_total Job runs finished by this process, by verdict.\n"
       "# TYPE adhpack_job_runs_total counter\n"
    << "adhpack_job_runs_total{state=\"succeeded\"} " << finished_ok_ << "\n"
    << "adhpack_job_runs_total{state=\"failed\"} " << finished_failed_ << "\n"
    << "adhpack_job_runs_total{state=\"cancelled\"} " << finished_cancelled_ << "\n"
    << "# HELP adhpack_particle_steps_total Particle-steps integrated by this process.\n"
       "# TYPE adhpack_particle_steps_total counter\n"
    << "adhpack_particle_steps_total " << particle_steps_total_ << "\n"
    << "# HELP adhpack_last_job_particle_steps_per_second Particle-steps per second of the last finished job.\n"
       "# TYPE adhpack_last_job_particle_steps_per_second gauge\n"
    << "adhpack_last_job_particle_steps_per_second " << last_rate_ << "\n"
    << "# HELP adhpack_http_responses_total HTTP responses by class.\n"
       "# TYPE adhpack_http_responses_total counter\n"
    << "adhpack_http_responses_total{class=\"ok\"} " << http_ok_.load() << "\n"
    << "adhpack_http_responses_total{class=\"4xx\"} " << http_4xx_.load() << "\n"
    << "adhpack_http_responses_total{class=\"5xx\"} " << http_5xx_.load() << "\n"
    << "# HELP adhpack_connections_refused_total Connections closed at accept, by reason.\n"
       "# TYPE adhpack_connections_refused_total counter\n"
    << "adhpack_connections_refused_total{reason=\"per_client\"} " << refused_per_client_.load() << "\n"
    << "adhpack_connections_refused_total{reason=\"total\"} " << refused_total_.load() << "\n"
    << "# HELP adhpack_accept_errors_total Failed accepts (out of file descriptors, ...), each followed by a pause.\n"
       "# TYPE adhpack_accept_errors_total counter\n"
    << "adhpack_accept_errors_total " << accept_errors_.load() << "\n";
  out += o.str();
}

JobManager::JobManager(store::Store& store, std::filesystem::path snapshot_dir, int workers,
                       std::size_t max_queue, Runner runner, int worker_nice, int threads_per_job,
                       CheckpointPolicy checkpoints)
    : store_(store),
      snapshot_dir_(std::move(snapshot_dir)),
      checkpoints_(std::move(checkpoints)),
      n_workers_(std::max(1, workers)),
      max_queue_(max_queue),
      runner_(std::move(runner)),
      worker_nice_(worker_nice),
      threads_per_job_(std::max(1, threads_per_job)) {}

JobManager::~JobManager() { shutdown(std::chrono::milliseconds(0)); }

void JobManager::start() {
  std::filesystem::create_directories(snapshot_dir_);
  const auto rec = store_.recover_interrupted(server::limits::kMaxAttempts);
  if (rec.requeued > 0) spdlog::warn("re-queued {} job(s) left running by an earlier stop", rec.requeued);
  if (rec.failed > 0)
    spdlog::error("{} job(s) were running at {} stops in a row and are marked failed", rec.failed,
                  server::limits::kMaxAttempts);
  {
    std::lock_guard lk(mu_);
    for (auto id : store_.queued_ids()) queue_.push_back(id);
    remove_orphan_checkpoints({queue_.begin(), queue_.end()});
    spdlog::info("{} job(s) queued at start-up, {} worker(s)", queue_.size(), n_workers_);
  }
  for (int i = 0; i < n_workers_; ++i)
    threads_.emplace_back([this, i] {
      server::name_this_thread("adh-worker-" + std::to_string(i));
      if (server::lower_this_thread_priority(worker_nice_) == -100)
        spdlog::warn("worker {}: could not add {} to its niceness ({}); it runs at the daemon's priority", i,
                     worker_nice_, std::strerror(errno));
      worker_loop(i);
    });
  started_ = true;
}

void JobManager::shutdown(std::chrono::milliseconds drain) {
  {
    std::unique_lock lk(mu_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
    cv_.notify_all();
    stop_cv_.notify_all();
    if (!running_.empty()) {
      spdlog::info("draining: waiting up to {} ms for {} running job(s)", drain.count(), running_.size());
      idle_cv_.wait_for(lk, drain, [&] { return running_.empty(); });
    }
    for (auto& [id, r] : running_) {
      spdlog::info("job {} interrupted by shutdown; it will be re-queued", id);
      r->interrupted = true;
      r->cancel = true;
    }
  }
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
}

bool JobManager::has_room(std::size_t n) const {
  std::lock_guard lk(mu_);
  return queue_.size() + n <= max_queue_;
}

void JobManager::enqueue(std::int64_t id) {
  {
    std::lock_guard lk(mu_);
    if (std::find(queue_.begin(), queue_.end(), id) != queue_.end() || running_.count(id)) return;
    queue_.push_back(id);
  }
  cv_.notify_one();
}

CancelOutcome JobManager::cancel(std::int64_t id) {
  {
    std::lock_guard lk(mu_);
    if (auto it = running_.find(id); it != running_.end()) {
      it->second->cancel = true;
      return CancelOutcome::cancelling;
    }
    if (auto it = std::find(queue_.begin(), queue_.end(), id); it != queue_.end()) queue_.erase(it);
  }
  if (store_.cancel_queued(id)) return CancelOutcome::cancelled;
  // Not queued in the ledger: it is finished, unknown, or a worker took it a moment ago.
  {
    std::lock_guard lk(mu_);
    if (auto it = running_.find(id); it != running_.end()) {
      it->second->cancel = true;
      return CancelOutcome::cancelling;
    }
  }
  return store_.job(id) ? CancelOutcome::already_finished : CancelOutcome::not_found;
}

std::optional<LiveProgress> JobManager::progress(std::int64_t id) const {
  std::shared_ptr<Running> r;
  {
    std::lock_guard lk(mu_);
    auto it = running_.find(id);
    if (it == running_.end()) return std::nullopt;
    r = it->second;
  }
  std::lock_guard lk(r->mu);
  if (!r->has_progress) return LiveProgress{};
  return LiveProgress{r->latest, scene::time_left_s(r->latest)};
}

Executor::RunningEtas JobManager::running_etas() const {
  std::vector<std::shared_ptr<Running>> now;
  {
    std::lock_guard lk(mu_);
    for (const auto& [id, r] : running_) now.push_back(r);
  }
  RunningEtas out;
  for (const auto& r : now) {
    std::lock_guard lk(r->mu);
    if (!r->has_progress) continue;
    if (const auto eta = scene::time_left_s(r->latest)) ++out.with_eta, out.total_s += *eta;
  }
  return out;
}

std::size_t JobManager::queue_depth() const {
  std::lock_guard lk(mu_);
  return queue_.size();
}

std::optional<std::size_t> JobManager::queue_position(std::int64_t id) const {
  std::lock_guard lk(mu_);
  const auto it = std::find(queue_.begin(), queue_.end(), id);
  if (it == queue_.end()) return std::nullopt;
  return static_cast<std::size_t>(it - queue_.begin());
}

std::vector<std::int64_t> JobManager::queue_order() const {
  std::lock_guard lk(mu_);
  return {queue_.begin(), queue_.end()};
}

double JobManager::live_particle_steps_per_s() const {
  std::vector<std::shared_ptr<Running>> now;
  {
    std::lock_guard lk(mu_);
    for (const auto& [id, r] : running_) now.push_back(r);
  }
  double sum = 0;
  for (const auto& r : now) {
    std::lock_guard lk(r->mu);
    if (r->has_progress && r->latest.wall_time_s > 0)
      sum += r->particles * static_cast<double>(r->latest.steps) / r->latest.wall_time_s;
  }
  return sum;
}

std::size_t JobManager::running_count() const {
  std::lock_guard lk(mu_);
  return running_.size();
}

bool JobManager::sleep_unless_stopping(std::chrono::milliseconds d) {
  std::unique_lock lk(mu_);
  return !stop_cv_.wait_for(lk, d, [&] { return stopping_.load(); });
}

// While the ledger cannot be written, taking a job would only fail to mark it running: hold
// every queued job where it is and look again each kStoreRetryInterval.
void JobManager::wait_for_storage() {
  while (!store_.writable() && sleep_unless_stopping(server::limits::kStoreRetryInterval)) store_.probe_write();
  while (!snapshots_writable_ && sleep_unless_stopping(server::limits::kStoreRetryInterval)) {
    if (store::directory_write_problem(snapshot_dir_).empty()) {
      snapshots_writable_ = true;
      spdlog::info("the snapshot directory {} takes writes again; jobs resume", snapshot_dir_.string());
    }
  }
}

// Runs a ledger write until it commits. A full disk is retried each kStoreRetryInterval; if the
// daemon stops first the job stays `running` in the ledger, which start-up recovery re-queues,
// so no job is ever left in a state nothing picks up again.
bool JobManager::persist(std::int64_t id, const char* what, const std::function<void()>& write) {
  for (bool logged = false;; logged = true) {
    try {
      write();
      if (logged) spdlog::info("job {}: {} recorded after the ledger became writable again", id, what);
      return true;
    } catch (const store::DbError& e) {
      if (!e.storage_unavailable()) throw;
      if (!logged) spdlog::error("job {}: cannot record {} ({}); retrying until the disk takes writes", id, what, e.what());
    }
    if (!sleep_unless_stopping(server::limits::kStoreRetryInterval)) return false;
  }
}

void JobManager::worker_loop(int index) {
  spdlog::debug("worker {} started", index);
  for (;;) {
    wait_for_storage();
    std::int64_t id = 0;
    auto r = std::make_shared<Running>();
    {
      std::unique_lock lk(mu_);
      cv_.wait(lk, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      id = queue_.front();
      queue_.pop_front();
      running_[id] = r;
    }
    bool put_back = false;
    try {
      put_back = run_one(id, r);
    } catch (const std::exception& e) {
      // The ledger could not record the verdict: leave the row as it is; start-up recovery re-queues it.
      spdlog::error("job {}: ledger error: {}", id, e.what());
    }
    {
      std::lock_guard lk(mu_);
      running_.erase(id);
      if (put_back) queue_.push_front(id);  // under the same lock, so no other worker holds it
    }
    idle_cv_.notify_all();
  }
}

bool JobManager::run_one(std::int64_t id, const std::shared_ptr<Running>& r) {
  try {
    if (!store_.mark_running(id)) return false;  // cancelled between queue and start
  } catch (const store::DbError& e) {
    if (!e.storage_unavailable()) throw;
    return true;  // still `queued` in the ledger: back to the head of the queue
  }
  const auto job = store_.job(id);
  if (!job) return false;
  spdlog::info("job {} ({}) started, attempt {}", id, job->scene, job->attempts);
  {
    // Depositions hold particles.count spheres; the validation scenes are two-body.
    const nlohmann::json::json_pointer count("/particles/count");
    std::lock_guard lk(r->mu);
    r->particles = job->scene == "deposition" && job->spec.contains(count) && job->spec.at(count).is_number()
                       ? job->spec.at(count).get<double>()
                       : 2.0;
  }

  scene::RunControl ctl;
  ctl.cancel = &r->cancel;
  ctl.threads = threads_worth_using(threads_per_job_, r->particles);  // the team pays only for a large bed
  ctl.on_progress = [r](const scene::Progress& p) {
    std::lock_guard lk(r->mu);
    r->latest = p;
    r->has_progress = true;
  };
  const auto snapshot_name = std::to_string(id) + ".h5";
  const auto snapshot_path = snapshot_dir_ / snapshot_name;
  if (job->scene == "deposition") {
    std::error_code ec;
    std::filesystem::remove(snapshot_path, ec);  // a stale file from an interrupted attempt
    ctl.snapshot_path = snapshot_path.string();
  }

  const std::filesystem::path checkpoint = plan_checkpoint(id, *job, ctl);
  const auto t0 = std::chrono::steady_clock::now();
  scene::RunOutcome out;
  auto run_it = [&] {
    try {
      out = runner_(job->spec, ctl);
    } catch (const std::exception& e) {
      out.status = scene::RunStatus::failed;
      out.error = std::string("internal error: ") + e.what();
    }
  };
  run_it();
  // A restart file the run refuses (written by the code before an upgrade, damaged on disk) costs
  // the job its progress, not its verdict: it runs again from the start.
  if (out.status == scene::RunStatus::failed && !ctl.resume_path.empty() &&
      out.error.rfind("checkpoint '" + ctl.resume_path + "' refused", 0) == 0) {
    spdlog::warn("job {}: {}; it runs again from the start", id, out.error);
    ctl.resume_path.clear();
    run_it();
  }
  if (const auto from = out.result.find("resumed"); from != out.result.end() && from->is_object())
    spdlog::info("job {} resumed from its checkpoint at step {} (t = {} s)", id, from->value("steps", 0),
                 from->value("sim_time_s", 0.0));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // A deposition that failed while its snapshot could not be written (a full disk) is not a verdict
  // on the job: it goes back to the head of the queue and the workers hold until the directory
  // takes writes again, as they hold while the ledger cannot be written.
  if (out.status == scene::RunStatus::failed && !ctl.snapshot_path.empty()) {
    if (const std::string why = store::directory_write_problem(snapshot_dir_); !why.empty()) {
      spdlog::error("job {}: the snapshot directory {} cannot be written ({}); re-queued until it can", id,
                    snapshot_dir_.string(), why);
      if (!persist(id, "its re-queue", [&] { store_.requeue(id, "the snapshot disk was full (" + why + "): re-queued"); }))
        return false;  // stopping: start-up recovery re-queues it
      snapshots_writable_ = false;
      return true;  // back to the head of the queue
    }
  }
  if (out.status == scene::RunStatus::cancelled && r->interrupted) {
    // If even this fails the job stays `running`, and start-up recovery re-queues it. Its restart
    // file stays: the next attempt takes it up.
    store_.requeue(id, "interrupted by daemon shutdown; re-queued");
    spdlog::info("job {} re-queued after shutdown interrupt", id);
    return false;
  }
  record_verdict(id, out, *job, ctl, wall);
  if (!checkpoint.empty()) {
    std::error_code ec;
    std::filesystem::remove(checkpoint, ec);  // the job has its verdict: nothing to resume
  }
  return false;
}

std::filesystem::path JobManager::plan_checkpoint(std::int64_t id, const store::JobRow& job, scene::RunControl& ctl) const {
  if (job.scene != "deposition" || !(checkpoints_.interval_s > 0.0)) return {};
  try {
    if (const std::string why = scene::checkpoint_refusal(job.spec); !why.empty()) {
      spdlog::info("job {}: no restart files ({})", id, why);
      return {};
    }
  } catch (const std::exception&) {
    return {};  // a spec the scene refuses fails in the run itself, with its reason
  }
  const std::filesystem::path path = checkpoints_.dir / (std::to_string(id) + ".ckpt");
  ctl.checkpoint.path = path.string();
  ctl.checkpoint.interval_s = checkpoints_.interval_s;
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) ctl.resume_path = path.string();
  return path;
}

// A restart file whose job is no longer queued (it got its verdict while the daemon was stopping,
// or was cancelled) and a temporary file a kill -9 left mid-write are removed at start.
void JobManager::remove_orphan_checkpoints(const std::vector<std::int64_t>& queued) const {
  if (checkpoints_.dir.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(checkpoints_.dir, ec);
  for (const auto& entry : std::filesystem::directory_iterator(checkpoints_.dir, ec)) {
    const std::string name = entry.path().filename().string();
    const std::string stem = entry.path().stem().string();
    const bool ours = entry.path().extension() == ".ckpt" && !stem.empty() && stem.size() <= 18 &&
                      stem.find_first_not_of("0123456789") == std::string::npos;
    if (ours && std::find(queued.begin(), queued.end(), std::stoll(stem)) != queued.end()) continue;
    if (ours || name.ends_with(".ckpt.tmp")) {
      std::error_code rm;
      std::filesystem::remove(entry.path(), rm);
      spdlog::info("checkpoints: removed {}, of no queued job", name);
    }
  }
}

void JobManager::record_verdict(std::int64_t id, const scene::RunOutcome& run, const store::JobRow& job,
                                const scene::RunControl& ctl, double wall) {
  scene::RunOutcome out = run;
  if (!out.result.is_object()) out.result = nlohmann::json::object();
  auto number = [&](const char* key, double fallback) {
    auto it = out.result.find(key);
    return it != out.result.end() && it->is_number() ? it->get<double>() : fallback;
  };
  const double rate = number("particle_steps_per_s", 0.0);
  const double psteps = rate * number("wall_time_s", wall);
  const auto snapshot_name = std::to_string(id) + ".h5";
  switch (out.status) {
    case scene::RunStatus::succeeded: {
      std::optional<std::string> snap;
      if (!ctl.snapshot_path.empty() && std::filesystem::exists(ctl.snapshot_path)) snap = snapshot_name;
      // The scene records where it wrote the file; a result names it by the route that serves it,
      // never by a path on the server's disk (which a lab member cannot open, and which a backup,
      // an export or a move of the data directory would leave wrong).
      if (out.result.contains("snapshot"))
        out.result["snapshot"] = snap ? nlohmann::json("/v1/results/" + std::to_string(id) + "/snapshot") : nlohmann::json();
      const auto index = store::index_of(job.spec, out.result);
      if (!persist(id, "its result", [&] { store_.finish_succeeded(id, out.result, index, snap); })) return;
      metrics_.observe_job("succeeded", wall, psteps, rate);
      spdlog::info("job {} succeeded in {:.3f} s", id, wall);
      break;
    }
    case scene::RunStatus::cancelled: {
      const std::string why = out.error.empty() ? "cancelled by request" : out.error;
      if (!persist(id, "its cancellation", [&] { store_.finish_failed(id, "cancelled", why); })) return;
      metrics_.observe_job("cancelled", wall, psteps, rate);
      spdlog::info("job {} cancelled", id);
      break;
    }
    case scene::RunStatus::failed: {
      const std::string why = out.error.empty() ? "failed" : out.error;
      if (!persist(id, "its failure", [&] { store_.finish_failed(id, "failed", why); })) return;
      metrics_.observe_job("failed", wall, psteps, rate);
      spdlog::warn("job {} failed: {}", id, out.error);
      break;
    }
  }
}

}  // namespace adh::jobs
