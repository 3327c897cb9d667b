// `adhpackd serve`'s command line (CLI11): the flags, the config file they override, and the
// exit status. Part of the adhpackd executable, not of adh_server, which runs the daemon
// (run_serve) without knowing how its options were given.
#include "server/serve_cli.hpp"

#include "server/config/limits.hpp"
#include "server/serve_command.hpp"

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace adh::server {
namespace {
// `done` receives the exit status once the daemon has stopped (or failed to start).
void register_serve(CLI::App& app, std::function<void(int)> done) {
  auto opts = std::make_shared<ServeOptions>();
  auto config = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("serve", "Run the HTTP daemon: queue, run and serve deposition jobs");
  cmd->add_option("--listen", opts->listen, "HOST:PORT to listen on")->capture_default_str();
  cmd->add_option("--data", opts->data, "data directory (adhpack.sqlite, snapshots/)")->capture_default_str();
  cmd->add_option("--workers", opts->workers, "worker threads that run jobs (0: one per core)")
      ->check(CLI::Range(0, limits::kMaxWorkers));
  cmd->add_option("--worker-nice", opts->worker_nice,
                  "added to the worker threads' niceness, so simulations yield the CPU to requests (0: same priority)")
      ->check(CLI::Range(0, limits::kMaxWorkerNice))->capture_default_str();
  cmd->add_option("--max-expected-wall-s", opts->max_expected_wall_s,
                  "refuse a job whose dry-run estimate is above this many seconds of wall time (0: no limit)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--checkpoint-interval-s", opts->checkpoint_interval_s,
                  "executor local: seconds of wall time between two restart files of a running deposition "
                  "(DATA/checkpoints/); a job a crash or restart interrupted resumes from its last one (0: none)")
      ->capture_default_str();
  cmd->add_option("--io-threads", opts->io_threads, "HTTP I/O threads")->check(CLI::Range(1, 64))->capture_default_str();
  cmd->add_option("--token-file", opts->token_file, "file holding the bearer token write endpoints require")
      ->check(CLI::ExistingFile);
  cmd->add_option("--config", *config, "JSON config file (flags override it)")->check(CLI::ExistingFile);
  cmd->add_option("--drain-timeout", opts->drain_timeout_s, "seconds to wait for running jobs on SIGTERM")
      ->check(CLI::Range(0, 86400))->capture_default_str();
  cmd->add_option("--log-level", opts->log_level, "trace|debug|info|warn|error")->capture_default_str();
  cmd->add_option("--allowed-host", opts->allowed_hosts,
                  "host name clients use to reach the daemon (repeatable; loopback and IP literals always work; * for any)");
  cmd->add_option("--allowed-origin", opts->allowed_origins,
                  "origin (http://host:port) whose web pages may write (repeatable)");
  cmd->add_option("--dashboard-dir", opts->dashboard_dir,
                  "folder of the bundled dashboard served at / (default: the installed one, else the build tree's)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--executor", opts->executor, "where jobs run: local (worker threads) or slurm (docs/cluster.md)")
      ->check(CLI::IsMember({"local", "slurm"}))->capture_default_str();
  cmd->add_option("--slurm-spool", opts->slurm.spool, "executor slurm: spool directory every compute node mounts");
  cmd->add_option("--slurm-partition", opts->slurm.partition, "executor slurm: partition (sbatch --partition)");
  cmd->add_option("--slurm-account", opts->slurm.account, "executor slurm: account (sbatch --account)");
  cmd->add_option("--slurm-qos", opts->slurm.qos, "executor slurm: QOS (sbatch --qos)");
  cmd->add_option("--slurm-poll-interval", opts->slurm.poll_interval_s, "executor slurm: seconds between squeue polls")
      ->check(CLI::Range(0.2, 3600.0));
  cmd->add_flag("--read-token-required", opts->read_token_required,
                "reads need a token too (named or --token-file); /healthz and /readyz stay open");
  cmd->add_option("--tls-cert", opts->tls_cert, "PEM certificate (chain) to serve https with; needs --tls-key");
  cmd->add_option("--tls-key", opts->tls_key, "PEM private key of --tls-cert");
  cmd->add_option("--max-connections", opts->max_connections, "open connections admitted; more are closed at accept")
      ->check(CLI::Range(kMaxConnectionsRange[0], kMaxConnectionsRange[1]))->capture_default_str();
  cmd->add_option("--max-connections-per-client", opts->max_connections_per_client,
                  "open connections admitted from one remote address (at most --max-connections)")
      ->check(CLI::Range(kMaxConnectionsRange[0], kMaxConnectionsRange[1]))->capture_default_str();
  cmd->add_flag("--no-response-cache{false}", opts->response_cache,
                "compute every read anew instead of answering repeated ones from the response cache (for measuring)");
  cmd->callback([cmd, opts, config, done = std::move(done)] {
    ServeOptions o = *opts;
    if (!config->empty()) {
      std::string given = ",";  // keys set by a flag, which win over the file
      for (const auto& [flag, key] : std::vector<std::pair<std::string, std::string>>{
               {"--executor", "executor"},
               {"--slurm-spool", "slurm.spool"},
               {"--slurm-partition", "slurm.partition"},
               {"--slurm-account", "slurm.account"},
               {"--slurm-qos", "slurm.qos"},
               {"--slurm-poll-interval", "slurm.poll_interval_s"}})
        if (cmd->count(flag) > 0) given += key + ",";
      for (const char* f : kConfigKeys) {
        std::string flag = std::string("--") + f;
        for (auto& c : flag) c = c == '_' ? '-' : c;
        if (flag == "--drain-timeout-s") flag = "--drain-timeout";
        if (flag == "--allowed-hosts") flag = "--allowed-host";
        if (flag == "--allowed-origins") flag = "--allowed-origin";
        if (cmd->count(flag) > 0) given += std::string(f) + ",";
      }
      try {
        apply_config_file(*config, o, given);
      } catch (const std::exception& e) {
        spdlog::error("{}", e.what());
        return done(2);
      }
    }
    try {
      validate_connection_limits(o);
      validate_executor(o);
      validate_worker_nice(o);
      validate_checkpoint_interval(o);
      validate_dashboard_dir(o);
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      return done(2);
    }
    int rc = 1;
    try {
      rc = run_serve(o);
    } catch (const std::exception& e) {
      spdlog::critical("adhpackd serve: {}", e.what());
    }
    done(rc);
  });
}
}  // namespace

void add_serve_command(CLI::App& app, int& exit_code) {
  register_serve(app, [&exit_code](int rc) { exit_code = rc; });
}

}  // namespace adh::server
