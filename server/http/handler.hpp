#pragma once
// The request handler: a pure function of (request, application context) to a response, so every
// route is testable without sockets. The Beast session calls it on the handler pool (server.cpp),
// off the I/O threads, since a route may block on SQLite, unless cached_answer() answers the
// request from the response cache at once; nothing in it runs a simulation (jobs go to the
// executor: worker threads or Slurm).
#include "server/http/dashboard.hpp"
#include "server/http/message.hpp"
#include "server/http/request_policy.hpp"
#include "server/http/response_cache.hpp"
#include "server/http/schemas.hpp"
#include "server/jobs/executor.hpp"
#include "server/jobs/forecast.hpp"
#include "server/predict/material_map_service.hpp"
#include "server/store/ledger.hpp"

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace adh::http {

// The dry-run estimate's wall time of each job the queue's forecast has needed, by job id (a
// job's spec never changes); dropped whole when it outgrows the queue limit twice over.
// The queue's forecast (id -> its expected times and wall time), made at most once per
// kForecastShareInterval and shared by every request and event stream that reads it.
using QueueForecast = std::map<std::int64_t, std::pair<jobs::Expected, double>>;
struct SharedForecast {
  std::mutex mu;
  std::chrono::steady_clock::time_point made_at{};
  std::vector<std::int64_t> queue_order;  // the queue it was made for: another order makes it again
  std::size_t running = 0;
  jobs::Executor::RunningEtas etas;  // the running jobs' ETAs it was made with
  std::shared_ptr<const QueueForecast> value;
};

struct EstimateCache {
  std::mutex mu;
  std::unordered_map<std::int64_t, double> wall_s;
};

struct AppContext {
  store::Store& store;
  jobs::Executor& jobs;
  const SchemaSet& schemas;
  // The --token-file token. With it, or once a named token exists in the ledger, write endpoints
  // need "Authorization: Bearer <token>"; a request that sends a token must send a valid one.
  std::optional<std::string> token;
  // Spec normalisation (adh::api::normalize_job_spec in the daemon); throws adh::api::SpecError.
  std::function<nlohmann::json(const nlohmann::json&)> normalize;
  std::function<std::string(const nlohmann::json&)> hash;  // spec_hash(canonical, code_version)
  std::string code_version;
  // What a run would cost, without queueing it (adh::scene::dry_run in the daemon); throws
  // adh::api::SpecError. Empty: POST /v1/jobs?dry_run=true answers 501.
  std::function<nlohmann::json(const nlohmann::json&)> dry_run;
  std::atomic<bool> draining{false};
  std::atomic<int> event_streams{0};
  // Answers of the read routes: result listings, the EOS curve, and the MLP check and phase
  // diagram, which read every stored result and fit the EOS (seconds for 10 000 runs).
  ResponseCache response_cache{};
  // Host names and origins the daemon answers to (DNS rebinding, CSRF); the default is loopback.
  HostPolicy hosts{};
  // The dashboard's files served at / (null: started without them; / then says so).
  const DashboardAssets* dashboard = nullptr;
  // Reads too need a token (of --token-file or a named one); /healthz and /readyz stay open.
  bool read_token_required = false;
  EstimateCache estimate_cache{};
  // Bundle imports streaming to disk now (kMaxConcurrentUploads), and where their bodies go: a
  // folder of the data directory's, beside snapshots/ (empty: derived from the snapshot directory).
  std::atomic<int> uploads{0};
  std::filesystem::path upload_dir{};
  // The dry run without the contact regime's measurement (cheap): the queue forecast and the
  // wall-time limit use it; empty: they use dry_run.
  std::function<nlohmann::json(const nlohmann::json&)> estimate{};
  SharedForecast shared_forecast{};
  // The lab's material map over its stored results (POST /v1/predict, GET /v1/suggest, dry runs).
  std::shared_ptr<server::MaterialMapService> material_map = std::make_shared<server::MaterialMapService>();
  // A job whose estimated wall time is above this is refused (422 naming the estimate); 0: no limit.
  double max_expected_wall_s = 0;
};

Response handle(const Request& req, AppContext& ctx);

// Whether a large body (a bundle import) may be read at all, from its headers alone: the answer
// handle() would give for the Host, the Origin and the caller's token, before one byte of the
// body is buffered. nullopt: read it (to a file; Request::body_file).
std::optional<Response> admit_upload(const Request& head, AppContext& ctx);

// The folder import bodies stream into (created on demand; emptied when the daemon starts).
std::filesystem::path upload_directory(const AppContext& ctx);

// The answer handle() would give from the response cache, where it can be given at once on the
// I/O thread (no SQLite, nothing that blocks): a GET or HEAD without a token, from an allowed
// Host, that the cache holds a current answer for. Shared, not copied; null otherwise (then
// handle() on the handler pool answers it). Counted in the metrics as handle() counts.
std::shared_ptr<const Response> cached_answer(const Request& req, AppContext& ctx);

// One Server-Sent Events frame for a job: its current JSON state. `terminal` is set once the job
// reached succeeded/failed/cancelled (the stream then ends). Empty if the job does not exist.
struct JobEvent {
  std::string event;  // "progress" or "state"
  std::string data;   // JSON
  bool terminal = false;
};
std::optional<JobEvent> job_event(AppContext& ctx, std::int64_t id);

// Whether an open event stream's caller may still read it (a token revoked while it streams is
// refused within kSseReauthInterval): nullopt when it may.
std::optional<Response> stream_refusal(const std::map<std::string, std::string>& caller, AppContext& ctx);

}  // namespace adh::http
