#include "server/serve_command.hpp"

#include "api/job_spec.hpp"
#include "core/thread_count.hpp"
#include "scene/runner.hpp"
#include "scene/scenes.hpp"
#include "server/config/limits.hpp"
#include "server/data_dir_lock.hpp"
#include "server/http/query.hpp"
#include "server/http/server.hpp"
#include "server/jobs/job_manager.hpp"
#include "server/jobs/slurm_executor.hpp"
#include "server/store/ledger.hpp"
#include "server/thread_name.hpp"

#include <boost/asio.hpp>
#include <openssl/rand.h>
#include <spdlog/spdlog.h>

#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <thread>

namespace adh::server {

namespace {
#ifndef ADH_DASHBOARD_BUILD_DIR
#define ADH_DASHBOARD_BUILD_DIR ""
#endif
// The dashboard's files, read once at start-up; a daemon without them still serves the API.
std::optional<http::DashboardAssets> dashboard_assets(const ServeOptions& o) {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  const auto dir = http::find_dashboard_dir(o.dashboard_dir, ec ? std::filesystem::path() : exe, ADH_DASHBOARD_BUILD_DIR);
  auto assets = dir.empty() ? std::nullopt : http::load_dashboard(dir);
  if (assets) spdlog::info("dashboard at / from {}", assets->dir.string());
  else spdlog::warn("no dashboard files found{}; / answers 404 (the API is unaffected)",
                    o.dashboard_dir.empty() ? "" : " in " + o.dashboard_dir.string());
  return assets;
}

// Loopback names, IP literals (in host_allowed) and what the admin listed.
http::HostPolicy host_policy(const ServeOptions& o) {
  http::HostPolicy p;
  for (const auto& h : o.allowed_hosts) p.names.push_back(http::ascii_lower(h));
  for (const auto& origin : o.allowed_origins) p.origins.push_back(http::ascii_lower(origin));
  p.tls = !o.tls_cert.empty();
  return p;
}

// The data directory's key for signing cursors (32 random bytes, hex, mode 600), made once.
std::string cursor_key_of(const std::filesystem::path& data) {
  const auto path = data / "cursor.key";
  if (!std::filesystem::exists(path)) {
    unsigned char k[32];
    if (RAND_bytes(k, sizeof k) != 1) throw std::runtime_error("no random bytes for " + path.string());
    std::string hex;
    for (unsigned char c : k) hex += "0123456789abcdef"[c >> 4], hex += "0123456789abcdef"[c & 15];
    {
      std::ofstream out(path.string() + ".tmp", std::ios::trunc);
      out << hex << "\n";
      if (!out.flush()) throw std::runtime_error("cannot write " + path.string());
    }
    std::filesystem::permissions(path.string() + ".tmp", std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
    std::filesystem::rename(path.string() + ".tmp", path);
  }
  std::ifstream in(path);
  std::string key;
  std::getline(in, key);
  if (key.size() != 64) throw std::runtime_error(path.string() + " is not a cursor key (64 hex digits); remove it to make a new one");
  return key;
}

// Import bodies a previous daemon was streaming when it stopped: nothing refers to them.
void clear_uploads(const std::filesystem::path& dir) {
  std::error_code ec;
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) n += std::filesystem::remove(e.path(), ec) ? 1 : 0;
  if (n > 0) spdlog::info("removed {} unfinished import upload(s) from {}", n, dir.string());
}

}  // namespace

int run_serve(const ServeOptions& o) {
  spdlog::set_level(spdlog::level::from_str(o.log_level));
  ListenAddress addr;
  std::optional<http::TlsFiles> tls;
  std::optional<std::string> token;
  std::unique_ptr<DataDirLock> lock;
  try {
    addr = parse_listen(o.listen);
    if (o.tls_cert.empty() != o.tls_key.empty())
      throw std::runtime_error(o.tls_cert.empty() ? "--tls-key needs --tls-cert (the certificate it belongs to)"
                                                  : "--tls-cert needs --tls-key (the certificate's private key)");
    if (!o.tls_cert.empty()) {
      tls = http::TlsFiles{o.tls_cert, o.tls_key};
      http::check_tls_files(*tls);
    }
    if (!o.token_file.empty()) {
      token = read_token_file(o.token_file);
      // Anyone who can read the token can submit and cancel jobs.
      std::error_code pec;
      const auto perms = std::filesystem::status(o.token_file, pec).permissions();
      if (!pec && (perms & std::filesystem::perms::others_read) != std::filesystem::perms::none)
        spdlog::warn("the token file {} is readable by all users; restrict it with `chmod 600 {}` (or 640 and a group)",
                     o.token_file.string(), o.token_file.string());
    }
    std::filesystem::create_directories(o.data / "snapshots");
    lock = std::make_unique<DataDirLock>(o.data);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int workers = o.workers > 0 ? o.workers : cores;
  // Each local job takes the cores the workers leave free, shared evenly (one each by default,
  // a worker per core); a Slurm job its cpus_per_job.
  const int job_threads = o.executor == "slurm" ? o.slurm.cpus_per_job : auto_threads(cores, workers, 0.0);

  // A damaged ledger is refused before it serves anything (it started ready and answered 500s).
  if (const std::string check = store::Store::quick_check(o.data / "adhpack.sqlite"); check != "ok") {
    spdlog::error("the ledger {} is damaged (SQLite quick_check: {}); nothing was served. Restore the latest backup "
                  "with `adhpackd restore BACKUP --data {}` (docs/lab-admin.md), then start the daemon again",
                  (o.data / "adhpack.sqlite").string(), check.substr(0, 400), o.data.string());
    return 2;
  }
  store::Store store(o.data / "adhpack.sqlite");
  // What a kill -9 left: snapshots of an import that never committed (their ids would be reused),
  // files of runs whose result was never stored. The data directory's lock makes this safe.
  if (const auto swept = store.sweep_snapshot_orphans(o.data / "snapshots"); swept.removed + swept.moved_in > 0)
    spdlog::info("snapshots: {} unreferenced file(s) removed, {} committed import(s) moved into place", swept.removed,
                 swept.moved_in);
  std::unique_ptr<jobs::Executor> executor;
  if (o.executor == "slurm") {
    SlurmOptions slurm = o.slurm;
    slurm.checkpoint_interval_s = o.checkpoint_interval_s;
    executor = std::make_unique<jobs::SlurmExecutor>(
        store, o.data / "snapshots", slurm, limits::kMaxQueuedJobs,
        [](const nlohmann::json& spec, int threads) { return scene::dry_run(spec, threads, false); });
  } else {
    executor = std::make_unique<jobs::JobManager>(
        store, o.data / "snapshots", workers, limits::kMaxQueuedJobs,
        [](const nlohmann::json& spec, const scene::RunControl& ctl) { return scene::run_job(spec, ctl); },
        o.worker_nice, job_threads, jobs::CheckpointPolicy{o.data / "checkpoints", o.checkpoint_interval_s});
  }
  jobs::Executor& jobs = *executor;
  http::SchemaSet schemas;
  const std::string version(api::code_version());
  // A spec the engine would refuse (JKR invalid this soft, an under-resolved explicit Δt) is
  // refused at submission, not queued to fail.
  auto normalize = [](const nlohmann::json& raw) {
    nlohmann::json spec = api::normalize_job_spec(raw);
    (void)scene::preflight(spec);
    return spec;
  };
  http::AppContext ctx{.store = store,
                       .jobs = jobs,
                       .schemas = schemas,
                       .token = token,
                       .normalize = normalize,
                       .hash = [version](const nlohmann::json& spec) { return api::spec_hash(spec, version); },
                       .code_version = version,
                       // A job runs job_threads: the estimate is of that.
                       .dry_run = [threads = job_threads](const nlohmann::json& spec) { return scene::dry_run(spec, threads); },
                       .hosts = host_policy(o)};
  ctx.estimate = [threads = job_threads](const nlohmann::json& spec) {
    return scene::dry_run(spec, threads, false);
  };
  ctx.max_expected_wall_s = o.max_expected_wall_s;
  const auto dashboard = dashboard_assets(o);
  if (dashboard) ctx.dashboard = &*dashboard;
  ctx.read_token_required = o.read_token_required;
  ctx.response_cache.set_enabled(o.response_cache);
  ctx.upload_dir = o.data / "uploads";
  try {
    http::set_cursor_key(cursor_key_of(o.data));
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  clear_uploads(ctx.upload_dir);

  boost::asio::io_context ioc(o.io_threads);
  std::unique_ptr<http::Server> server;
  try {
    server = std::make_unique<http::Server>(ioc, ctx, addr.host, addr.port, tls,
                                            http::ConnectionLimits{o.max_connections, o.max_connections_per_client});
  } catch (const std::exception& e) {
    spdlog::error("cannot listen on {}: {}", o.listen, e.what());
    return 2;
  }
  try {
    jobs.start();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  server->start();
  const bool named_tokens = store.tokens_configured();
  const bool writes_guarded = token.has_value() || named_tokens;
  const std::string guard = o.read_token_required ? ", reads and writes need a token"
                            : writes_guarded     ? ", writes need a token"
                                                 : "";
  const std::string named = named_tokens ? " (named tokens: adhpackd token list)" : "";
  if (o.executor == "slurm")
    spdlog::info("adhpackd {} listening on {}:{}{}, jobs run as Slurm jobs (spool {}), data in {}{}{}", version,
                 addr.host, server->port(), tls ? " (https)" : "", o.slurm.spool.string(), o.data.string(), guard,
                 named);
  else
    spdlog::info("adhpackd {} listening on {}:{}{} with {} worker(s), data in {}{}{}", version, addr.host,
                 server->port(), tls ? " (https)" : "", workers, o.data.string(), guard, named);
  if (o.read_token_required && !writes_guarded)
    spdlog::warn("--read-token-required with no token yet: nothing but /healthz and /readyz answers until "
                 "`adhpackd token --data {} add NAME` makes one",
                 o.data.string());
  if (exposed_without_token(addr, writes_guarded))
    spdlog::warn("listening on {} beyond loopback WITHOUT a token: anyone who reaches the port can submit and cancel "
                 "jobs; give --token-file (docs/security.md)",
                 addr.host);
  else if (!tls && exposed_without_token(addr, false))
    spdlog::warn("listening on {} beyond loopback over plain HTTP: tokens and results cross the network in clear "
                 "text; give --tls-cert and --tls-key (docs/lab-admin.md)",
                 addr.host);

  boost::asio::signal_set signals(ioc, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code& ec, int sig) {
    if (ec) return;
    spdlog::info("signal {}: draining", sig);
    ctx.draining = true;
    server->stop_accepting();
    // Let responses in flight finish, then stop the I/O threads.
    auto t = std::make_shared<boost::asio::steady_timer>(ioc, std::chrono::milliseconds(300));
    t->async_wait([&ioc, t](const boost::system::error_code&) { ioc.stop(); });
  });

  std::vector<std::thread> io;
  // The main thread is I/O thread 0 and keeps the executable's name.
  for (int i = 1; i < o.io_threads; ++i)
    io.emplace_back([&ioc, i] {
      name_this_thread("adh-io-" + std::to_string(i));
      ioc.run();
    });
  ioc.run();
  for (auto& t : io) t.join();

  jobs.shutdown(std::chrono::seconds(o.drain_timeout_s));
  spdlog::info("stopped cleanly");
  return 0;
}

}  // namespace adh::server
