#pragma once
// Options of `adhpackd serve`, from flags and an optional JSON config file (flags win).
#include "server/config/limits.hpp"

#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace adh::server {

// How the Slurm executor submits jobs (docs/cluster.md). Used only with executor "slurm".
struct SlurmOptions {
  std::filesystem::path spool;              // required: a directory the daemon and every compute node mount
  std::string partition, account, qos;      // empty: the cluster's default
  std::vector<std::string> sbatch_args;     // further sbatch options, one per element ("--constraint=avx2")
  std::filesystem::path adhpackd;           // the binary compute nodes run; empty: this daemon's own executable
  std::filesystem::path bin_dir;            // where sbatch, squeue and scancel are; empty: PATH
  std::string job_name = "adhpack";         // Slurm job names are <job_name>-<batch>
  int cpus_per_job = 1;                     // --cpus-per-task, and `adhpackd run --threads`
  double poll_interval_s = 10;              // one squeue for all jobs this often
  int max_array_size = 1000;                // jobs per sbatch (one job array); below Slurm's MaxArraySize
  int max_submitted = 1000;                 // Slurm jobs outstanding at once; the rest wait in the ledger
  double time_limit_factor = 2.0;           // --time = factor x the estimate's wall time at the cap, + a margin
  int memory_mb = 0;                        // --mem per job; 0: from the sphere count
  // Not a key of the "slurm" object: serve copies the daemon's checkpoint_interval_s here. > 0: each
  // job's run checkpoints to SPOOL/jobs/<id>/restart.ckpt, and an attempt Slurm stopped (time
  // limit, preemption, requeue) resumes from it.
  double checkpoint_interval_s = 0;
};

struct ServeOptions {
  std::string listen = "127.0.0.1:8080";  // HOST:PORT; port 0 picks a free port
  std::filesystem::path data = "./adhpack-data";  // holds adhpack.sqlite and snapshots/
  int workers = 0;                         // 0: one per hardware thread
  int worker_nice = limits::kDefaultWorkerNice;  // added to the worker threads' niceness (0 to 19)
  // A job whose dry-run estimate is above this many seconds of wall time is refused (0: no limit).
  double max_expected_wall_s = limits::kDefaultMaxExpectedWall_s;
  // Executor local: wall time between two restart files of a running deposition (DATA/checkpoints/),
  // so a crash or a restart costs at most this much of its stepping; 0: none.
  double checkpoint_interval_s = limits::kDefaultCheckpointInterval_s;
  int io_threads = 2;                      // HTTP threads; they never run simulations
  std::filesystem::path token_file;        // empty: write endpoints are open
  int drain_timeout_s = 20;                // on SIGTERM, wait this long for running jobs
  std::string log_level = "info";
  // Host names (besides loopback and IP literals) the daemon answers to, "*" for any; origins
  // ("http://host:port") whose pages may write. See docs/security.md.
  std::vector<std::string> allowed_hosts;
  std::vector<std::string> allowed_origins;
  // The dashboard's bundle; empty: the installed copy beside the executable, else the build tree's.
  std::filesystem::path dashboard_dir;
  bool read_token_required = false;   // reads need a token too (/healthz and /readyz stay open)
  std::filesystem::path tls_cert;     // PEM certificate chain; with tls_key, the daemon speaks https only
  std::filesystem::path tls_key;      // PEM private key of tls_cert
  std::string executor = "local";          // "local" (worker threads) or "slurm"
  SlurmOptions slurm;
  // Open connections admitted, in total and per remote address (limits.hpp has the defaults and
  // why there is a per-client share; a load balancer or a benchmark on one address needs more).
  int max_connections = limits::kMaxConnections;
  int max_connections_per_client = limits::kMaxConnectionsPerClient;
  bool response_cache = true;  // false: every read is computed (--no-response-cache, for measuring)
};

// The ranges of max_connections and max_connections_per_client.
inline constexpr int kMaxConnectionsRange[] = {1, 65536};
// Throws std::invalid_argument naming the key (and its flag) and the allowed range.
void validate_connection_limits(const ServeOptions& o);

struct ListenAddress {
  std::string host;
  std::uint16_t port = 0;
};
// "HOST:PORT" or "[v6]:PORT"; throws std::invalid_argument with the reason.
ListenAddress parse_listen(const std::string& text);

// True when the daemon would answer beyond this machine (not a loopback address) with no token:
// then anyone who reaches the port can submit and cancel jobs, and the start-up log says so.
bool exposed_without_token(const ListenAddress& addr, bool has_token);

// Reads the token (first line, surrounding whitespace removed); throws if missing or empty.
std::string read_token_file(const std::filesystem::path& path);

// The keys a config file may hold, each the long flag's name with '_' for '-' (kConfigFlags
// pairs the three whose flag is spelt otherwise).
inline constexpr const char* kConfigKeys[] = {"listen",          "data",          "workers",         "io_threads",
                                              "token_file",      "drain_timeout_s", "log_level",     "allowed_hosts",
                                              "allowed_origins", "read_token_required", "tls_cert",  "tls_key",
                                              "executor",        "dashboard_dir", "max_connections",
                                              "max_connections_per_client", "worker_nice", "max_expected_wall_s",
                                              "checkpoint_interval_s"};

// Applies the keys of a JSON config file (kConfigKeys) to `opts`, except those named in `given`
// (",key,key,": set on the command line). Unknown keys are an error.
// Those keys and "slurm" (an object of SlurmOptions' keys), as strings (docs/lab-admin.md lists
// each; a test keeps the two in step).
const std::vector<std::string>& config_file_keys();

void apply_config_file(const std::filesystem::path& path, ServeOptions& opts, const std::string& given);

// Applies the "slurm" object of a config file; every key of SlurmOptions by its name. Keys in
// `given` (",spool,partition," ...: set by a flag) are skipped. Throws std::runtime_error naming
// an unknown key or a value out of range.
void apply_slurm_config(const nlohmann::json& j, SlurmOptions& o, const std::string& given);
// Throws std::invalid_argument naming checkpoint_interval_s (--checkpoint-interval-s) and its range.
void validate_checkpoint_interval(const ServeOptions& o);
// Throws std::invalid_argument naming worker_nice (--worker-nice) and its range, 0 to 19.
void validate_worker_nice(const ServeOptions& o);
// Throws std::invalid_argument naming the option and its allowed values.
void validate_executor(const ServeOptions& o);
// Throws std::invalid_argument naming dashboard_dir when it is set but not a directory (the flag
// checks its value itself; a config file's value is checked here, by the key's name).
void validate_dashboard_dir(const ServeOptions& o);

}  // namespace adh::server
