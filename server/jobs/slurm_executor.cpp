#include "server/jobs/slurm_executor.hpp"

#include "json/strict_json.hpp"
#include "server/config/limits.hpp"
#include "server/thread_name.hpp"
#include "server/jobs/spool.hpp"

#include <spdlog/spdlog.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace adh::jobs {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

double steady_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

fs::path self_executable() {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path("adhpackd") : p;
}

// The last lines of an attempt's run.log, for a failure's reason.
std::string log_tail(const fs::path& log) {
  constexpr std::size_t kTailBytes = 300;
  auto text = spool::read_file(log);
  if (!text || text->empty()) return {};
  std::string t = text->size() > kTailBytes ? text->substr(text->size() - kTailBytes) : *text;
  while (!t.empty() && (t.back() == '\n' || t.back() == ' ')) t.pop_back();
  std::replace(t.begin(), t.end(), '\n', ' ');
  return t;
}

std::string exit_meaning(int code) {
  if (code > 128) return "exit status " + std::to_string(code) + " (killed by signal " + std::to_string(code - 128) + ")";
  return "exit status " + std::to_string(code);
}

}  // namespace

SlurmExecutor::SlurmExecutor(store::Store& store, fs::path snapshot_dir, server::SlurmOptions options,
                             std::size_t max_queue, Estimator estimate)
    : store_(store),
      snapshot_dir_(std::move(snapshot_dir)),
      opt_(std::move(options)),
      adhpackd_(opt_.adhpackd.empty() ? self_executable() : opt_.adhpackd),
      max_queue_(max_queue),
      estimate_(std::move(estimate)) {}

SlurmExecutor::~SlurmExecutor() { shutdown(std::chrono::milliseconds(0)); }

fs::path SlurmExecutor::attempt_dir(std::int64_t id, const std::string& batch) const {
  return opt_.spool / "jobs" / std::to_string(id) / batch;
}

void SlurmExecutor::start() {
  fs::create_directories(snapshot_dir_);
  fs::create_directories(opt_.spool / "jobs");
  fs::create_directories(opt_.spool / "batches");
  spool::write_atomically(opt_.spool / "batches" / ".writable", "adhpackd\n");  // throws when it is not
  const auto probe = slurm::run_program({"squeue", "--version"}, opt_.bin_dir);
  if (probe.exit_code != 0)
    throw std::runtime_error("executor slurm: cannot run squeue" +
                             (opt_.bin_dir.empty() ? std::string(" (PATH)") : " in " + opt_.bin_dir.string()) + ": " +
                             probe.err);

  // Which array task each job last went to, from the batch records (newest wins).
  struct Placement {
    std::string batch;
    int task = 0;
    bool submitted = false;
    double submitted_at = 0;
  };
  std::map<std::int64_t, Placement> placed;
  for (const auto& e : fs::directory_iterator(opt_.spool / "batches")) {
    if (e.path().extension() != ".json") continue;
    try {
      const auto doc = json_io::read_json(spool::read_file(e.path()).value_or("{}"), e.path().string());
      const auto& ids = doc.at("ids");
      for (std::size_t i = 0; i < ids.size(); ++i) {
        const auto id = ids[i].get<std::int64_t>();
        const double at = doc.value("submitted_at", 0.0);
        auto it = placed.find(id);
        if (it != placed.end() && it->second.submitted_at > at) continue;
        placed[id] = {doc.at("batch").get<std::string>(), static_cast<int>(i), !doc.at("slurm_job_id").is_null(), at};
      }
    } catch (const std::exception& ex) {
      spdlog::warn("slurm: ignoring unreadable batch record {}: {}", e.path().string(), ex.what());
    }
  }

  std::vector<store::JobRow> open;
  for (const char* state : {"running", "queued"}) {
    store::JobFilter f;
    f.state = state;
    f.limit = server::limits::kMaxPageSize;
    for (;;) {
      auto page = store_.jobs(f);
      if (page.empty()) break;
      f.after_id = page.back().id;
      for (auto& j : page) open.push_back(std::move(j));
    }
  }
  std::sort(open.begin(), open.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  int resumed = 0, fresh = 0;
  {
    std::lock_guard lk(mu_);
    for (const auto& j : open) {
      auto it = placed.find(j.id);
      // An attempt already resolved (failed and renamed, or ingested) has no folder any more.
      if (it != placed.end() && fs::is_directory(attempt_dir(j.id, it->second.batch))) {
        Tracked t;
        t.batch = it->second.batch;
        t.task = it->second.task;
        t.submitted = it->second.submitted;
        t.submitted_at = it->second.submitted_at;
        t.ledger_state = j.state;
        t.reason = "resumed after a daemon restart";
        const json::json_pointer count("/particles/count");
        if (j.spec.contains(count) && j.spec.at(count).is_number()) t.particles = j.spec.at(count).get<double>();
        if (auto pid = spool::read_file(attempt_dir(j.id, t.batch) / spool::kPidFile)) {
          std::istringstream in(*pid);
          long long p = 0;
          std::string host;
          in >> p >> host >> t.restarts_seen;
        }
        ++batch_members_[t.batch];
        tracked_[j.id] = std::move(t);
        ++resumed;
        continue;
      }
      if (j.state == "running") {
        // Running, but not in any Slurm batch: a local worker ran it when the daemon stopped.
        store_.requeue(j.id, "interrupted: the daemon stopped while it ran; re-queued");
      }
      waiting_.push_back(j.id);
      ++fresh;
    }
  }
  // Batch records no job refers to any more.
  for (const auto& e : fs::directory_iterator(opt_.spool / "batches")) {
    const std::string name = e.path().filename().string();
    const std::string batch = name.substr(0, name.find('.'));  // batch names hold no dot
    if (batch.empty()) continue;
    std::lock_guard lk(mu_);
    if (!batch_members_.count(batch)) {
      std::error_code ec;
      fs::remove(e.path(), ec);
    }
  }
  spdlog::info("slurm: {} job(s) resumed from Slurm and the spool, {} waiting to be submitted; spool {}, poll every {} s",
               resumed, fresh, opt_.spool.string(), opt_.poll_interval_s);
  submit_wanted_ = !waiting_.empty();
  tracker_ = std::thread([this] {
    server::name_this_thread("adh-slurm");
    tracker_loop();
  });
  started_ = true;
}

void SlurmExecutor::shutdown(std::chrono::milliseconds) {
  {
    std::lock_guard lk(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (tracker_.joinable()) tracker_.join();
}

bool SlurmExecutor::sleep_unless_stopping(std::chrono::milliseconds d) {
  std::unique_lock lk(mu_);
  return !cv_.wait_for(lk, d, [&] { return stopping_.load(); });
}

bool SlurmExecutor::has_room(std::size_t n) const { return queue_depth() + n <= max_queue_; }

void SlurmExecutor::enqueue(std::int64_t id) {
  {
    std::lock_guard lk(mu_);
    if (tracked_.count(id) || std::find(waiting_.begin(), waiting_.end(), id) != waiting_.end()) return;
    waiting_.push_back(id);
    submit_wanted_ = true;
  }
  cv_.notify_all();
}

CancelOutcome SlurmExecutor::cancel(std::int64_t id) {
  std::string slurm_id, ledger_state;
  {
    std::lock_guard lk(mu_);
    if (auto w = std::find(waiting_.begin(), waiting_.end(), id); w != waiting_.end()) {
      waiting_.erase(w);
    } else if (auto it = tracked_.find(id); it != tracked_.end()) {
      it->second.cancel_requested = true;
      slurm_id = it->second.slurm_id;
      ledger_state = it->second.ledger_state;
    }
  }
  if (!slurm_id.empty()) {
    const auto r = slurm::run_program({"scancel", slurm_id}, opt_.bin_dir);
    if (r.exit_code != 0) spdlog::warn("slurm: scancel {} (job {}): {}", slurm_id, id, r.err);
    else spdlog::info("slurm: scancel {} (job {})", slurm_id, id);
    std::lock_guard lk(mu_);
    if (auto it = tracked_.find(id); it != tracked_.end()) it->second.scancel_sent = r.exit_code == 0;
  }
  if (store_.cancel_queued(id)) {
    std::lock_guard lk(mu_);
    if (auto it = tracked_.find(id); it != tracked_.end()) it->second.ledger_state = "cancelled";
    return CancelOutcome::cancelled;
  }
  if (ledger_state == "running" || ledger_state == "queued") return CancelOutcome::cancelling;
  return store_.job(id) ? CancelOutcome::already_finished : CancelOutcome::not_found;
}

std::optional<LiveProgress> SlurmExecutor::progress(std::int64_t id) const {
  std::lock_guard lk(mu_);
  auto it = tracked_.find(id);
  if (it == tracked_.end() || it->second.ledger_state != "running") return std::nullopt;
  return it->second.progress.value_or(LiveProgress{});
}

std::optional<json> SlurmExecutor::placement(std::int64_t id) const {
  std::lock_guard lk(mu_);
  if (auto it = tracked_.find(id); it != tracked_.end()) {
    const Tracked& t = it->second;
    json p{{"kind", "slurm"},
           {"slurm_job_id", t.slurm_id.empty() ? json() : json(t.slurm_id)},
           {"slurm_job_name", opt_.job_name + "-" + t.batch},
           {"slurm_state", t.slurm_state},
           {"reason", t.reason}};
    if (!poll_error_.empty()) p["tracking_error"] = poll_error_;
    return p;
  }
  if (std::find(waiting_.begin(), waiting_.end(), id) != waiting_.end()) {
    std::string why = submit_error_.empty() ? "waiting to be submitted" : "sbatch failed, retrying: " + submit_error_;
    if (submit_error_.empty() && tracked_.size() >= static_cast<std::size_t>(opt_.max_submitted))
      why = "waiting: " + std::to_string(tracked_.size()) + " Slurm jobs outstanding (slurm.max_submitted)";
    return json{{"kind", "slurm"}, {"slurm_job_id", nullptr}, {"slurm_state", nullptr}, {"reason", why}};
  }
  return std::nullopt;
}

std::size_t SlurmExecutor::queue_depth() const {
  std::lock_guard lk(mu_);
  std::size_t n = waiting_.size();
  for (const auto& [id, t] : tracked_) n += t.ledger_state == "queued";
  return n;
}

std::optional<std::size_t> SlurmExecutor::queue_position(std::int64_t id) const {
  std::lock_guard lk(mu_);
  // Only jobs not yet handed to Slurm have a place this daemon decides: behind every job Slurm holds.
  auto w = std::find(waiting_.begin(), waiting_.end(), id);
  if (w == waiting_.end()) return std::nullopt;
  std::size_t ahead = static_cast<std::size_t>(w - waiting_.begin());
  for (const auto& [tid, t] : tracked_) ahead += t.ledger_state == "queued";
  return ahead;
}

std::size_t SlurmExecutor::running_count() const {
  std::lock_guard lk(mu_);
  std::size_t n = 0;
  for (const auto& [id, t] : tracked_) n += t.ledger_state == "running";
  return n;
}

double SlurmExecutor::live_particle_steps_per_s() const {
  std::lock_guard lk(mu_);
  double sum = 0;
  for (const auto& [id, t] : tracked_)
    if (t.ledger_state == "running" && t.progress && t.progress->progress.wall_time_s > 0)
      sum += t.particles * static_cast<double>(t.progress->progress.steps) / t.progress->progress.wall_time_s;
  return sum;
}

void SlurmExecutor::tracker_loop() {
  const auto interval = std::chrono::milliseconds(static_cast<long>(opt_.poll_interval_s * 1000));
  auto next_poll = std::chrono::steady_clock::now();
  for (;;) {
    bool submit = false;
    {
      std::unique_lock lk(mu_);
      cv_.wait_until(lk, next_poll, [&] { return stopping_ || submit_wanted_; });
      if (stopping_) return;
      submit = submit_wanted_;
    }
    if (submit && !sleep_unless_stopping(kSubmitGatherDelay)) return;
    try {
      submit_waiting();
      if (std::chrono::steady_clock::now() >= next_poll) {
        poll();
        next_poll = std::chrono::steady_clock::now() + interval;
      }
    } catch (const std::exception& e) {
      // A ledger that cannot be written (disk full): everything stays where it is until the next poll.
      spdlog::error("slurm: {}", e.what());
      next_poll = std::chrono::steady_clock::now() + interval;
    }
  }
}

void SlurmExecutor::submit_waiting() {
  std::vector<std::int64_t> take;
  {
    std::lock_guard lk(mu_);
    submit_wanted_ = false;
    const std::size_t room = tracked_.size() >= static_cast<std::size_t>(opt_.max_submitted)
                                 ? 0
                                 : static_cast<std::size_t>(opt_.max_submitted) - tracked_.size();
    // Groups of equal resources become one array each; max_array_size bounds each sbatch.
    const std::size_t n = std::min(room, waiting_.size());
    take.assign(waiting_.begin(), waiting_.begin() + static_cast<std::ptrdiff_t>(n));
    waiting_.erase(waiting_.begin(), waiting_.begin() + static_cast<std::ptrdiff_t>(n));
  }
  if (take.empty()) return;
  std::map<slurm::Resources, std::vector<std::int64_t>> groups;
  for (auto id : take) {
    const auto job = store_.job(id);
    if (!job || job->state != "queued") continue;  // cancelled while it waited
    try {
      const json dry = estimate_(job->spec, opt_.cpus_per_job);
      groups[slurm::resources_for(job->spec, dry.value("estimate", json::object()), opt_)].push_back(id);
    } catch (const std::exception& e) {
      // The preflight passed at submission; a daemon of another version may refuse it now.
      store_.mark_running(id);
      store_.finish_failed(id, "failed", std::string("cannot run: ") + e.what());
    }
  }
  for (auto& [r, ids] : groups)
    for (std::size_t at = 0; at < ids.size(); at += static_cast<std::size_t>(opt_.max_array_size)) {
      const auto end = std::min(ids.size(), at + static_cast<std::size_t>(opt_.max_array_size));
      submit_group(r, std::vector<std::int64_t>(ids.begin() + static_cast<std::ptrdiff_t>(at),
                                                ids.begin() + static_cast<std::ptrdiff_t>(end)));
    }
}

void SlurmExecutor::submit_group(const slurm::Resources& r, const std::vector<std::int64_t>& ids) {
  using namespace std::chrono;
  const auto ms = duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
  const std::string batch = "b" + std::to_string(ms) + "-" + std::to_string(::getpid()) + "-" + std::to_string(++batch_seq_);
  const std::string job_name = opt_.job_name + "-" + batch;
  const fs::path record = opt_.spool / "batches" / (batch + ".json");
  const fs::path script = opt_.spool / "batches" / (batch + ".sh");
  json doc{{"batch", batch}, {"ids", ids}, {"slurm_job_id", nullptr}, {"submitted_at", store::now_unix()},
           {"resources", {{"cpus", r.cpus}, {"time_limit_min", r.time_limit_min}, {"memory_mb", r.memory_mb}}}};
  std::string error;
  std::string array_id;
  try {
    for (auto id : ids) {
      const auto dir = attempt_dir(id, batch);
      fs::create_directories(dir);
      spool::write_atomically(dir / spool::kSpecFile, store_.job(id)->spec.dump());
    }
    // Written before sbatch: a daemon that stops before sbatch answers still finds the batch by
    // its name in squeue, or knows it never reached Slurm.
    spool::write_atomically(record, doc.dump());
    spool::write_atomically(script, slurm::batch_script(opt_.spool, batch, ids, adhpackd_, r.cpus, opt_.checkpoint_interval_s));
    fs::permissions(script, fs::perms::owner_exec, fs::perm_options::add);
    auto args = slurm::sbatch_args(opt_, job_name, ids.size(), r, script,
                                   opt_.spool / "batches" / (batch + ".log-%a"));
    args.insert(args.begin(), "sbatch");
    const auto res = slurm::run_program(args, opt_.bin_dir);
    if (res.exit_code != 0) throw std::runtime_error("sbatch: " + (res.err.empty() ? res.out : res.err));
    array_id = slurm::parse_sbatch_id(res.out);
    doc["slurm_job_id"] = array_id;
    spool::write_atomically(record, doc.dump());
  } catch (const std::exception& e) {
    error = e.what();
    while (!error.empty() && error.back() == '\n') error.pop_back();
  }
  std::lock_guard lk(mu_);
  if (!error.empty()) {
    std::error_code ec;
    fs::remove(record, ec);
    fs::remove(script, ec);
    for (auto id : ids) fs::remove_all(attempt_dir(id, batch), ec);
    spdlog::error("slurm: submitting {} job(s) failed; they stay queued and are tried again: {}", ids.size(), error);
    submit_error_ = error;
    waiting_.insert(waiting_.begin(), ids.begin(), ids.end());
    return;
  }
  submit_error_.clear();
  spdlog::info("slurm: submitted {} job(s) as array {} ({}; {} cpu, {} min, {} MB each)", ids.size(), array_id,
               job_name, r.cpus, r.time_limit_min, r.memory_mb);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    Tracked t;
    t.batch = batch;
    t.task = static_cast<int>(i);
    t.slurm_id = array_id + "_" + std::to_string(i);
    t.submitted = true;
    t.ledger_state = "queued";
    t.submitted_at = doc["submitted_at"].get<double>();
    const auto job = store_.job(ids[i]);
    const json::json_pointer count("/particles/count");
    if (job && job->spec.contains(count) && job->spec.at(count).is_number()) t.particles = job->spec.at(count).get<double>();
    tracked_[ids[i]] = std::move(t);
    ++batch_members_[batch];
  }
}

void SlurmExecutor::poll() {
  {
    std::lock_guard lk(mu_);
    if (tracked_.empty()) return;
  }
  const auto res = slurm::run_program({"squeue", "--noheader", "--array", "--states=all",
                                       "--user=" + std::to_string(::getuid()),
                                       std::string("--format=") + slurm::kSqueueFormat},
                                      opt_.bin_dir);
  if (res.exit_code != 0) {
    // Without an answer nothing can be concluded: a job missing from no list is not lost.
    std::lock_guard lk(mu_);
    poll_error_ = "squeue failed: " + res.err;
    spdlog::warn("slurm: {}", poll_error_);
    return;
  }
  std::map<std::pair<std::string, int>, slurm::QueueEntry> seen;
  for (auto& e : slurm::parse_squeue(res.out, opt_.job_name + "-")) {
    const std::string batch = e.name.substr(opt_.job_name.size() + 1);
    seen[{batch, e.task}] = std::move(e);
  }
  std::vector<std::pair<std::int64_t, Tracked>> now;
  {
    std::lock_guard lk(mu_);
    poll_error_.clear();
    now.assign(tracked_.begin(), tracked_.end());
  }
  for (auto& [id, t] : now) {
    auto it = seen.find({t.batch, t.task});
    reconcile(id, std::move(t), it == seen.end() ? nullptr : &it->second);
  }
}

// Brings one job's ledger row in line with what Slurm and the spool say.
void SlurmExecutor::reconcile(std::int64_t id, Tracked t, const slurm::QueueEntry* e) {
  {
    // What cancel() changed since the poll took its copy.
    std::lock_guard lk(mu_);
    auto live = tracked_.find(id);
    if (live == tracked_.end()) return;
    t.cancel_requested = live->second.cancel_requested;
    if (live->second.ledger_state == "cancelled") t.ledger_state = "cancelled";
  }
  if (e) {
    t.slurm_id = e->slurm_id();
    t.slurm_state = e->state;
    t.reason = e->reason;
    t.submitted = true;
  }
  if (t.cancel_requested && !t.scancel_sent && e && slurm::phase_of(e->state) != slurm::Phase::finished) {
    // A cancel that came before the Slurm job id was known (just after a restart).
    slurm::run_program({"scancel", t.slurm_id}, opt_.bin_dir);
    t.scancel_sent = true;
  }
  const slurm::Phase phase = e ? slurm::phase_of(e->state) : slurm::Phase::finished;
  if (t.ledger_state == "cancelled") {
    if (phase == slurm::Phase::finished) drop(id, true);
    return;
  }
  if (phase == slurm::Phase::pending) {
    if (t.ledger_state == "running") {
      store_.requeue(id, "Slurm requeued the job (" + t.reason + "); it runs again when Slurm starts it");
      t.ledger_state = "queued";
      t.progress.reset();
      spdlog::warn("slurm: job {} ({}) requeued by Slurm: {}", id, t.slurm_id, t.reason);
    }
    save(id, t);
    return;
  }
  const fs::path dir = attempt_dir(id, t.batch);
  if (phase == slurm::Phase::running) {
    int restarts = t.restarts_seen;
    if (auto pid = spool::read_file(dir / spool::kPidFile)) {
      std::istringstream in(*pid);
      long long p = 0;
      std::string host;
      in >> p >> host >> restarts;
    }
    if (t.ledger_state == "queued") {
      mark_started(id, t);
      t.restarts_seen = restarts;
    } else if (restarts > t.restarts_seen) {
      // Requeued and started again between two polls: that was another attempt.
      store_.requeue(id, "Slurm requeued the job");
      t.ledger_state = "queued";
      mark_started(id, t);
      t.restarts_seen = restarts;
    }
    if (t.ledger_state == "cancelled") return save(id, t);
    if (auto text = spool::read_file(dir / spool::kProgressFile)) {
      try {
        const auto p = json_io::read_json(*text, (dir / spool::kProgressFile).string());
        LiveProgress lp;
        lp.progress.fraction = p.value("fraction", 0.0);
        lp.progress.sim_time_s = p.value("sim_time_s", 0.0);
        lp.progress.steps = p.value("steps", std::uint64_t{0});
        lp.progress.kinetic_energy_J = p.value("kinetic_energy_J", 0.0);
        lp.progress.wall_time_s = p.value("wall_time_s", 0.0);
        lp.progress.work_fraction = p.value("work_fraction", -1.0);
        lp.progress.particle_steps = p.value("particle_steps", 0.0);
        lp.eta_s = scene::time_left_s(lp.progress);
        t.progress = lp;
      } catch (const std::exception&) {
      }
    }
    save(id, t);
    return;
  }
  // Slurm says it ended, or no longer lists it.
  if (fs::exists(dir / spool::kExitFile)) return ingest(id, t);
  if (!e && !t.submitted) {
    // The daemon stopped between writing the batch record and sbatch's answer, and Slurm does
    // not know the batch: it never ran. Submit it again; no attempt is counted.
    spdlog::info("slurm: job {} was never accepted by Slurm; submitting it again", id);
    drop(id, true);
    return resubmit(id);
  }
  if (e && e->state == "CANCELLED" && t.cancel_requested) {
    if (t.ledger_state == "queued") mark_started(id, t);
    store_.finish_failed(id, "cancelled", "cancelled by request");
    metrics_.observe_job("cancelled", 0, 0, 0);
    drop(id, true);
    return;
  }
  if (!t.ended_without_result_since) t.ended_without_result_since = steady_s();
  if (steady_s() - *t.ended_without_result_since < kSpoolVisibilityGrace.count()) return save(id, t);
  const std::string what = e ? "Slurm ended it as " + e->state + (e->reason == "None" ? "" : " (" + e->reason + ")")
                             : "it left Slurm's queue";
  const std::string tail = log_tail(dir / "run.log");
  attempt_failed(id, t, what + " without a result" + (tail.empty() ? "" : "; run.log ends: " + tail));
}

void SlurmExecutor::mark_started(std::int64_t id, Tracked& t) {
  if (!store_.mark_running(id)) {
    // No longer queued: cancelled meanwhile, or marked running by a poll whose later write
    // failed (a full disk) before this executor's own view was updated.
    const auto row = store_.job(id);
    t.ledger_state = row && row->state == "running" ? "running" : "cancelled";
    return;
  }
  t.ledger_state = "running";
  const auto job = store_.job(id);
  spdlog::info("slurm: job {} running as {}, attempt {}", id, t.slurm_id, job ? job->attempts : 0);
  if (job && job->attempts > server::limits::kMaxAttempts) {
    // Slurm requeues on its own (node failure, scontrol requeue): past the limit, end it here.
    slurm::run_program({"scancel", t.slurm_id}, opt_.bin_dir);
    store_.finish_failed(id, "failed", "Slurm started it " + std::to_string(job->attempts) + " times (limit " +
                                           std::to_string(server::limits::kMaxAttempts) + "); cancelled, not retried");
    t.ledger_state = "cancelled";
  }
}

void SlurmExecutor::ingest(std::int64_t id, Tracked& t) {
  const fs::path dir = attempt_dir(id, t.batch);
  int code = -1;
  if (auto text = spool::read_file(dir / spool::kExitFile)) {
    try {
      code = std::stoi(*text);
    } catch (const std::exception&) {
    }
  }
  json envelope;
  if (auto text = spool::read_file(dir / spool::kResultFile)) {
    try {
      envelope = json_io::read_json(*text, (dir / spool::kResultFile).string());
    } catch (const std::exception&) {
      envelope = nullptr;  // the rename makes this impossible unless the file was damaged
    }
  }
  const std::string status = envelope.is_object() ? envelope.value("status", "") : "";
  const std::string slurm_end = t.slurm_state.empty() || t.slurm_state == "PENDING" ? std::string() : t.slurm_state;
  if (status == "cancelled" && !t.cancel_requested) {
    // Slurm signalled the run (time limit, preemption): not a verdict on the job.
    return attempt_failed(id, t, "Slurm stopped the run" + (slurm_end.empty() ? "" : " (" + slurm_end + ")"));
  }
  if (status != "succeeded" && status != "failed" && status != "cancelled") {
    const std::string tail = log_tail(dir / "run.log");
    return attempt_failed(id, t, "the run ended with " + exit_meaning(code) + " and left no result" +
                                     (slurm_end.empty() ? "" : "; Slurm state " + slurm_end) +
                                     (tail.empty() ? "" : "; run.log ends: " + tail));
  }
  if (t.ledger_state == "queued") {
    mark_started(id, t);  // it ran between two polls
    if (t.ledger_state != "running") return drop(id, true);
  }
  json result = envelope.value("result", json::object());
  if (!result.is_object()) result = json::object();
  const double wall = result.value("wall_time_s", 0.0);
  const double rate = result.value("particle_steps_per_s", 0.0);
  if (status == "succeeded") {
    std::optional<std::string> snap;
    const fs::path from = dir / spool::kSnapshotFile;
    if (fs::exists(from)) {
      // Copy under a temporary name, then rename: the spool is usually another filesystem.
      const std::string name = std::to_string(id) + ".h5";
      const fs::path tmp = snapshot_dir_ / (name + ".ingest");
      fs::copy_file(from, tmp, fs::copy_options::overwrite_existing);
      fs::rename(tmp, snapshot_dir_ / name);
      snap = name;
    }
    store_.finish_succeeded(id, result, store::index_of(store_.job(id)->spec, result), snap);
    metrics_.observe_job("succeeded", wall, rate * wall, rate);
    spdlog::info("slurm: job {} ({}) succeeded; result ingested", id, t.slurm_id);
  } else if (status == "cancelled") {
    store_.finish_failed(id, "cancelled", "cancelled by request");
    metrics_.observe_job("cancelled", wall, rate * wall, rate);
    spdlog::info("slurm: job {} ({}) cancelled", id, t.slurm_id);
  } else {
    const std::string why = envelope.value("error", std::string());
    store_.finish_failed(id, "failed", why.empty() ? "failed" : why);
    metrics_.observe_job("failed", wall, rate * wall, rate);
    spdlog::warn("slurm: job {} ({}) failed: {}", id, t.slurm_id, why);
  }
  drop(id, true);
}

void SlurmExecutor::attempt_failed(std::int64_t id, Tracked& t, const std::string& why) {
  if (t.ledger_state == "queued") mark_started(id, t);  // the attempt counts even if no poll saw it run
  if (t.ledger_state != "running") return drop(id, true);
  const auto job = store_.job(id);
  const int attempts = job ? job->attempts : server::limits::kMaxAttempts;
  // Keep the failed attempt's folder (its run.log) under another name; a restarted daemon
  // then no longer takes it for the job's current attempt.
  std::error_code ec;
  const fs::path dir = attempt_dir(id, t.batch);
  fs::rename(dir, dir.string() + ".failed", ec);
  if (attempts >= server::limits::kMaxAttempts) {
    fs::remove(opt_.spool / "jobs" / std::to_string(id) / slurm::kRestartFile, ec);  // nothing will resume it
    store_.finish_failed(id, "failed", why + "; attempt " + std::to_string(attempts) + " of " +
                                           std::to_string(server::limits::kMaxAttempts) + ", not retried");
    metrics_.observe_job("failed", 0, 0, 0);
    spdlog::error("slurm: job {} ({}) failed for good: {}", id, t.slurm_id, why);
    drop(id, false);
    return;
  }
  store_.requeue(id, why + "; re-queued after attempt " + std::to_string(attempts) + " of " +
                         std::to_string(server::limits::kMaxAttempts));
  spdlog::warn("slurm: job {} ({}) attempt {} ended without a verdict ({}); submitting it again", id, t.slurm_id,
               attempts, why);
  drop(id, false);
  resubmit(id);
}

void SlurmExecutor::resubmit(std::int64_t id) {
  {
    std::lock_guard lk(mu_);
    waiting_.push_back(id);
    submit_wanted_ = true;
  }
  cv_.notify_all();
}

void SlurmExecutor::save(std::int64_t id, const Tracked& t) {
  std::lock_guard lk(mu_);
  auto it = tracked_.find(id);
  if (it == tracked_.end()) return;
  const bool cancel = it->second.cancel_requested;  // a cancel() that came in during the poll
  const bool sent = it->second.scancel_sent;
  const std::string ledger = it->second.ledger_state == "cancelled" ? "cancelled" : t.ledger_state;
  it->second = t;
  it->second.cancel_requested = it->second.cancel_requested || cancel;
  it->second.scancel_sent = it->second.scancel_sent || sent;
  it->second.ledger_state = ledger;
}

void SlurmExecutor::drop(std::int64_t id, bool remove_spool) {
  std::string batch;
  {
    std::lock_guard lk(mu_);
    auto it = tracked_.find(id);
    if (it == tracked_.end()) return;
    batch = it->second.batch;
    tracked_.erase(it);
    if (--batch_members_[batch] > 0) batch.clear();
    else batch_members_.erase(batch);
  }
  std::error_code ec;
  if (remove_spool) fs::remove_all(opt_.spool / "jobs" / std::to_string(id), ec);
  if (!batch.empty()) {
    // The batch's last job is resolved: its record, script and Slurm logs go.
    for (const auto& e : fs::directory_iterator(opt_.spool / "batches", ec))
      if (e.path().filename().string().rfind(batch + ".", 0) == 0) fs::remove(e.path(), ec);
  }
}

}  // namespace adh::jobs
