#pragma once
// What every subcommand shares: the global options, the resolved server URL and token, the
// output format, the exit codes and the calls that turn HTTP replies into JSON or errors.
#include "client/http.hpp"

#include <nlohmann/json.hpp>

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>

namespace adh::client {

enum ExitCode : int {
  kExitOk = 0,
  kExitError = 1,
  kExitUsage = 2,
  kExitJobFailed = 3,  // a job ended failed or cancelled
  kExitAuth = 4,
  kExitNotFound = 5,
  kExitInterrupted = 130,  // Ctrl-C while waiting (the job keeps running)
};

inline constexpr const char* kDefaultUrl = "http://127.0.0.1:8080";

// An error meant for the person at the terminal: printed as "error: <message>" plus the
// detail lines, then the process exits with `code`.
class CliError : public std::runtime_error {
 public:
  CliError(int code, std::string message, std::vector<std::string> details = {})
      : std::runtime_error(std::move(message)), code_(code), details_(std::move(details)) {}
  int code() const { return code_; }
  const std::vector<std::string>& details() const { return details_; }

 private:
  int code_;
  std::vector<std::string> details_;
};

enum class Format { table, json, csv };

struct GlobalOptions {
  std::string url, token, config_file, ca_file;
  bool json = false, csv = false;
  double timeout_s = 30;
  double connect_timeout_s = 5;
};

// Query strings: only the parameters that were given.
struct Query {
  std::string s;
  Query& add(const std::string& k, const std::string& v);
  Query& add(const std::string& k, std::optional<double> v);
  Query& add(const std::string& k, std::optional<long long> v);
  std::string str() const { return s.empty() ? "" : "?" + s; }
};

struct Context {
  GlobalOptions g;
  std::string url;         // resolved
  std::string token;       // resolved (may be empty)
  std::string url_source;  // "--url", "ADHPACK_URL", the config file, or "default"
  std::string ca_file;     // resolved: --ca-file, ADHPACK_CA_FILE or "ca_file" (empty: the system's CAs)
  std::function<int()> run;  // set by the chosen subcommand's callback

  // Resolves URL, token and CA file: flags, then ADHPACK_URL/ADHPACK_TOKEN/ADHPACK_CA_FILE, then the config file
  // ($XDG_CONFIG_HOME/adhpack/config.json, else ~/.config/adhpack/config.json), then the default.
  void resolve();
  Format format() const { return g.json ? Format::json : g.csv ? Format::csv : Format::table; }
  HttpClient http() const;
  // The name the daemon records as this client's submitter (GET /v1/whoami).
  std::string whoami() const;

  // JSON calls: 2xx → the parsed body; anything else → CliError with the problem+json shown.
  nlohmann::json get(const std::string& target) const;
  nlohmann::json post(const std::string& target, const nlohmann::json& body) const;
  nlohmann::json del(const std::string& target, int* status = nullptr) const;
  HttpResponse raw(const std::string& method, const std::string& target, const std::string& body = "") const;
  // GET of a listing, page by page (following next_cursor, at most 1000 a page) until `limit`
  // items: `filters` plus limit and cursor. `more`: the server had more than `limit`.
  struct Pages {
    nlohmann::json items = nlohmann::json::array();
    bool more = false;
  };
  Pages get_pages(const std::string& path, const Query& filters, int limit) const;
  // GET of a large body (a snapshot, up to 4 GiB, kDownloadTimeout): 200 → the reply; anything else → CliError.
  HttpResponse download(const std::string& target) const;
};

// Turns a non-2xx reply into a CliError (title, detail and the bad fields of problem+json).
[[noreturn]] void throw_http_error(const HttpResponse& r, const std::string& what);
nlohmann::json parse_reply(const HttpResponse& r, const std::string& what);

// Reads a JSON document from a file ("-" for stdin); errors name the file and the byte.
nlohmann::json read_json_file(const std::string& path);

bool stderr_is_tty();

}  // namespace adh::client
