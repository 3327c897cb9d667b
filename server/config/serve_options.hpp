#pragma once
// Options of `adhpackd serve`, from flags and an optional JSON config file (flags win).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace adh::server {

struct ServeOptions {
  std::string listen = "127.0.0.1:8080";  // HOST:PORT; port 0 picks a free port
  std::filesystem::path data = "./adhpack-data";  // holds adhpack.sqlite and snapshots/
  int workers = 0;                         // 0: one per hardware thread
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
};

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
                                              "allowed_origins", "read_token_required", "tls_cert",  "tls_key"};

// Applies the keys of a JSON config file (kConfigKeys) to `opts`, except those named in `given`
// (",key,key,": set on the command line). Unknown keys are an error.
// The same keys as strings (docs/lab-admin.md lists each; a test keeps the two in step).
const std::vector<std::string>& config_file_keys();

void apply_config_file(const std::filesystem::path& path, ServeOptions& opts, const std::string& given);

}  // namespace adh::server
