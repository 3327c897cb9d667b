#include "server/config/serve_options.hpp"

#include "json/strict_json.hpp"

#include <boost/asio/ip/address.hpp>
#include <nlohmann/json.hpp>

#include <charconv>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace adh::server {

ListenAddress parse_listen(const std::string& text) {
  ListenAddress a;
  std::string port;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':')
      throw std::invalid_argument("listen address '" + text + "' is not [IPv6]:PORT");
    a.host = text.substr(1, close - 1);
    port = text.substr(close + 2);
  } else {
    const auto colon = text.rfind(':');
    if (colon == std::string::npos || colon == 0) throw std::invalid_argument("listen address '" + text + "' is not HOST:PORT");
    a.host = text.substr(0, colon);
    port = text.substr(colon + 1);
  }
  if (a.host == "localhost") a.host = "127.0.0.1";
  unsigned v = 0;
  auto [p, ec] = std::from_chars(port.data(), port.data() + port.size(), v);
  if (port.empty() || ec != std::errc() || p != port.data() + port.size() || v > 65535)
    throw std::invalid_argument("listen port '" + port + "' is not in 0..65535");
  a.port = static_cast<std::uint16_t>(v);
  return a;
}

bool exposed_without_token(const ListenAddress& addr, bool has_token) {
  if (has_token) return false;
  boost::system::error_code ec;
  const auto a = boost::asio::ip::make_address(addr.host, ec);
  return ec || !a.is_loopback();  // a name we cannot read as an address counts as exposed
}

std::string read_token_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read token file " + path.string());
  std::string line;
  std::getline(in, line);
  const auto b = line.find_first_not_of(" \t\r\n");
  const auto e = line.find_last_not_of(" \t\r\n");
  if (b == std::string::npos) throw std::runtime_error("token file " + path.string() + " is empty");
  return line.substr(b, e - b + 1);
}

const std::vector<std::string>& config_file_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k(std::begin(kConfigKeys), std::end(kConfigKeys));
    k.push_back("slurm");  // an object of SlurmOptions' keys (apply_slurm_config)
    return k;
  }();
  return keys;
}

void apply_config_file(const std::filesystem::path& path, ServeOptions& o, const std::string& given) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read config file " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  const nlohmann::json j = json_io::read_json(text.str(), "config file " + path.string());
  if (!j.is_object()) throw std::runtime_error("config file " + path.string() + " must hold a JSON object");
  auto wanted = [&](const char* k) { return j.contains(k) && given.find(std::string(",") + k + ",") == std::string::npos; };
  const auto& known = config_file_keys();
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool ok = false;
    for (const auto& k : known) ok = ok || it.key() == k;
    if (!ok) {
      std::string names;
      for (const auto& k : known) names += (names.empty() ? "" : ", ") + k;
      throw std::runtime_error("config file " + path.string() + ": unknown key '" + it.key() + "'; the keys it may hold: " +
                               names);
    }
  }
  try {
    if (wanted("listen")) o.listen = j["listen"].get<std::string>();
    if (wanted("data")) o.data = j["data"].get<std::string>();
    if (wanted("workers")) o.workers = j["workers"].get<int>();
    if (wanted("worker_nice")) o.worker_nice = j["worker_nice"].get<int>();
    if (wanted("max_expected_wall_s")) o.max_expected_wall_s = j["max_expected_wall_s"].get<double>();
    if (wanted("checkpoint_interval_s")) o.checkpoint_interval_s = j["checkpoint_interval_s"].get<double>();
    if (wanted("io_threads")) o.io_threads = j["io_threads"].get<int>();
    if (wanted("token_file")) o.token_file = j["token_file"].get<std::string>();
    if (wanted("drain_timeout_s")) o.drain_timeout_s = j["drain_timeout_s"].get<int>();
    if (wanted("log_level")) o.log_level = j["log_level"].get<std::string>();
    if (wanted("allowed_hosts")) o.allowed_hosts = j["allowed_hosts"].get<std::vector<std::string>>();
    if (wanted("allowed_origins")) o.allowed_origins = j["allowed_origins"].get<std::vector<std::string>>();
    if (wanted("read_token_required")) o.read_token_required = j["read_token_required"].get<bool>();
    if (wanted("tls_cert")) o.tls_cert = j["tls_cert"].get<std::string>();
    if (wanted("tls_key")) o.tls_key = j["tls_key"].get<std::string>();
    if (wanted("executor")) o.executor = j["executor"].get<std::string>();
    if (wanted("dashboard_dir")) o.dashboard_dir = j["dashboard_dir"].get<std::string>();
    if (wanted("max_connections")) o.max_connections = j["max_connections"].get<int>();
    if (wanted("max_connections_per_client")) o.max_connections_per_client = j["max_connections_per_client"].get<int>();
    if (j.contains("slurm")) apply_slurm_config(j["slurm"], o.slurm, given);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("config file " + path.string() + ": " + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("config file " + path.string() + ": " + e.what());
  }
}

void apply_slurm_config(const nlohmann::json& j, SlurmOptions& o, const std::string& given) {
  if (!j.is_object()) throw std::runtime_error("'slurm' must be an object");
  static const char* known[] = {"spool",          "partition",        "account",       "qos",
                                "sbatch_args",    "adhpackd",         "bin_dir",       "job_name",
                                "cpus_per_job",   "poll_interval_s",  "max_array_size", "max_submitted",
                                "time_limit_factor", "memory_mb"};
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool ok = false;
    for (const char* k : known) ok = ok || it.key() == k;
    if (!ok) throw std::runtime_error("unknown key 'slurm." + it.key() + "'");
  }
  auto wanted = [&](const char* k) { return j.contains(k) && given.find(std::string(",slurm.") + k + ",") == std::string::npos; };
  if (wanted("spool")) o.spool = j["spool"].get<std::string>();
  if (wanted("partition")) o.partition = j["partition"].get<std::string>();
  if (wanted("account")) o.account = j["account"].get<std::string>();
  if (wanted("qos")) o.qos = j["qos"].get<std::string>();
  if (wanted("sbatch_args")) o.sbatch_args = j["sbatch_args"].get<std::vector<std::string>>();
  if (wanted("adhpackd")) o.adhpackd = j["adhpackd"].get<std::string>();
  if (wanted("bin_dir")) o.bin_dir = j["bin_dir"].get<std::string>();
  if (wanted("job_name")) o.job_name = j["job_name"].get<std::string>();
  if (wanted("cpus_per_job")) o.cpus_per_job = j["cpus_per_job"].get<int>();
  if (wanted("poll_interval_s")) o.poll_interval_s = j["poll_interval_s"].get<double>();
  if (wanted("max_array_size")) o.max_array_size = j["max_array_size"].get<int>();
  if (wanted("max_submitted")) o.max_submitted = j["max_submitted"].get<int>();
  if (wanted("time_limit_factor")) o.time_limit_factor = j["time_limit_factor"].get<double>();
  if (wanted("memory_mb")) o.memory_mb = j["memory_mb"].get<int>();
}

void validate_connection_limits(const ServeOptions& o) {
  const int lo = kMaxConnectionsRange[0], hi = kMaxConnectionsRange[1];
  if (o.max_connections < lo || o.max_connections > hi)
    throw std::invalid_argument("max_connections (--max-connections) = " + std::to_string(o.max_connections) +
                                " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  if (o.max_connections_per_client < lo || o.max_connections_per_client > o.max_connections)
    throw std::invalid_argument("max_connections_per_client (--max-connections-per-client) = " +
                                std::to_string(o.max_connections_per_client) + " is outside [" + std::to_string(lo) +
                                ", max_connections = " + std::to_string(o.max_connections) + "]");
}

void validate_checkpoint_interval(const ServeOptions& o) {
  const double s = o.checkpoint_interval_s;
  if (!(s == 0.0 || (s >= limits::kMinCheckpointInterval_s && s <= limits::kMaxCheckpointInterval_s)))
    throw std::invalid_argument("checkpoint_interval_s (--checkpoint-interval-s) = " + std::to_string(s) +
                                " is outside [" + std::to_string(limits::kMinCheckpointInterval_s) + ", " +
                                std::to_string(limits::kMaxCheckpointInterval_s) + "] seconds (0: no restart files)");
}

void validate_worker_nice(const ServeOptions& o) {
  if (o.worker_nice < 0 || o.worker_nice > limits::kMaxWorkerNice)
    throw std::invalid_argument("worker_nice (--worker-nice) = " + std::to_string(o.worker_nice) + " is outside [0, " +
                                std::to_string(limits::kMaxWorkerNice) + "]");
}

void validate_executor(const ServeOptions& o) {
  if (o.executor == "local") return;
  if (o.executor != "slurm")
    throw std::invalid_argument("executor '" + o.executor + "' is not one of: local, slurm");
  const SlurmOptions& s = o.slurm;
  auto range = [](const char* name, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))
      throw std::invalid_argument(std::string("slurm.") + name + " = " + std::to_string(v) + " is outside [" +
                                  std::to_string(lo) + ", " + std::to_string(hi) + "]");
  };
  if (s.spool.empty())
    throw std::invalid_argument("executor slurm needs slurm.spool (--slurm-spool): a directory every compute node mounts");
  if (s.job_name.empty() || s.job_name.find_first_of(" \t\n,/'\"") != std::string::npos)
    throw std::invalid_argument("slurm.job_name must be a non-empty name without spaces, commas, slashes or quotes");
  range("cpus_per_job", s.cpus_per_job, 1, 256);
  range("poll_interval_s", s.poll_interval_s, 0.2, 3600);
  range("max_array_size", s.max_array_size, 1, 100000);
  range("max_submitted", s.max_submitted, 1, 1000000);
  range("time_limit_factor", s.time_limit_factor, 1, 100);
  range("memory_mb", s.memory_mb, 0, 16 << 20);
}

void validate_dashboard_dir(const ServeOptions& o) {
  if (o.dashboard_dir.empty()) return;
  std::error_code ec;
  if (!std::filesystem::is_directory(o.dashboard_dir, ec))
    throw std::invalid_argument("dashboard_dir '" + o.dashboard_dir.string() +
                                "' is not a directory: it must name the folder of the bundled dashboard "
                                "(build/dashboard, or <prefix>/share/adhpack/dashboard)");
}

}  // namespace adh::server
