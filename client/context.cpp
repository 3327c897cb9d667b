#include "client/context.hpp"

#include "json/strict_json.hpp"

#include "common/api/ascii.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <vector>

namespace adh::client {
using nlohmann::json;
namespace fs = std::filesystem;

namespace {
std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

std::optional<fs::path> default_config_file() {
  std::string base = env("XDG_CONFIG_HOME");
  if (base.empty()) {
    const std::string home = env("HOME");
    if (home.empty()) return std::nullopt;
    base = home + "/.config";
  }
  return fs::path(base) / "adhpack" / "config.json";
}

// adhpackd answers every request with "Server: adhpackd" and a JSON, problem+json, CSV or HDF5
// body. A reply that names another server, or carries an HTML page, comes from something else
// listening on that address (a web server, a proxy's error page).
bool from_another_server(const HttpResponse& r) {
  const std::string server = api::ascii_lower(r.header("server"));
  const std::string type = api::ascii_lower(r.content_type());
  if (!server.empty() && server.rfind("adhpackd", 0) != 0) return true;
  if (type.find("html") != std::string::npos) return true;
  if (type.empty() && server.empty()) {
    const auto b = r.body.find_first_not_of(" \t\r\n");
    return b != std::string::npos && r.body[b] == '<';  // markup, not JSON
  }
  return false;
}

// The keys a config file may hold; anything else is most likely a misspelling.
constexpr const char* kConfigKeys[] = {"url", "token", "ca_file"};

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t prev = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cur = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = cur;
    }
  }
  return d[b.size()];
}

std::string fmt_g(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
}  // namespace

void Context::resolve() {
  json cfg = json::object();
  std::string cfg_name;
  std::optional<fs::path> path;
  if (!g.config_file.empty()) path = g.config_file;
  else path = default_config_file();
  if (path && (fs::exists(*path) || !g.config_file.empty())) {
    std::ifstream in(*path);
    if (!in) throw CliError(kExitError, "cannot read the config file " + path->string());
    try {
      cfg = json_io::read_json(std::string(std::istreambuf_iterator<char>(in), {}), path->string());
    } catch (const json_io::JsonReadError& e) {
      throw CliError(kExitError, "the config file " + path->string() + " is not valid JSON", {e.what()});
    }
    if (!cfg.is_object()) throw CliError(kExitError, "the config file " + path->string() + " must hold a JSON object");
    for (const char* k : kConfigKeys)
      if (cfg.contains(k) && !cfg[k].is_string())
        throw CliError(kExitError, "the config file " + path->string() + ": '" + k + "' must be a string");
    cfg_name = path->string();
    for (auto it = cfg.begin(); it != cfg.end(); ++it) {
      if (std::find_if(std::begin(kConfigKeys), std::end(kConfigKeys), [&](const char* k) { return it.key() == k; }) !=
          std::end(kConfigKeys))
        continue;
      // Refused, not ignored: a misspelt "token" would otherwise send every write without one.
      std::string hint, known;
      for (const char* k : kConfigKeys) {
        if (edit_distance(api::ascii_lower(it.key()), k) <= 2) hint = " (did you mean '" + std::string(k) + "'?)";
        known += std::string(known.empty() ? "" : ", ") + k;
      }
      throw CliError(kExitUsage, "the config file " + cfg_name + " has an unknown key '" + it.key() + "'" + hint,
                     {"the keys a config file may hold: " + known});
    }
    // A token that others on the machine can read is a token they can use.
    std::error_code ec;
    const auto perms = fs::status(*path, ec).permissions();
    if (!ec && cfg.contains("token") && (perms & (fs::perms::group_read | fs::perms::others_read)) != fs::perms::none)
      std::cerr << "warning: the config file " << cfg_name << " holds a token and is readable by "
                << ((perms & fs::perms::others_read) != fs::perms::none ? "all users" : "its group")
                << "; restrict it with `chmod 600 " << cfg_name << "`\n";
  }
  if (!g.url.empty()) url = g.url, url_source = "--url";
  else if (!env("ADHPACK_URL").empty()) url = env("ADHPACK_URL"), url_source = "ADHPACK_URL";
  else if (cfg.contains("url")) url = cfg["url"].get<std::string>(), url_source = cfg_name;
  else url = kDefaultUrl, url_source = "default";
  if (!g.token.empty()) token = g.token;
  else if (!env("ADHPACK_TOKEN").empty()) token = env("ADHPACK_TOKEN");
  else if (cfg.contains("token")) token = cfg["token"].get<std::string>();
  if (!g.ca_file.empty()) ca_file = g.ca_file;
  else if (!env("ADHPACK_CA_FILE").empty()) ca_file = env("ADHPACK_CA_FILE");
  else if (cfg.contains("ca_file")) ca_file = cfg["ca_file"].get<std::string>();
  try {
    (void)parse_url(url);
  } catch (const std::invalid_argument& e) {
    throw CliError(kExitUsage, std::string("bad server URL (from ") + url_source + "): " + e.what());
  }
}

HttpClient Context::http() const {
  Timeouts t;
  t.connect = std::chrono::milliseconds(static_cast<long long>(g.connect_timeout_s * 1000));
  t.request = std::chrono::milliseconds(static_cast<long long>(g.timeout_s * 1000));
  return HttpClient(parse_url(url), token, t, TlsOptions{ca_file});
}

std::string Context::whoami() const { return get("/v1/whoami").at("name").get<std::string>(); }

Context::Pages Context::get_pages(const std::string& path, const Query& filters, int limit) const {
  Pages p;
  std::string cursor;
  do {
    Query q = filters;
    q.add("limit", std::optional<long long>(std::min(1000, limit - static_cast<int>(p.items.size())))).add("cursor", cursor);
    nlohmann::json page = get(path + q.str());
    for (auto& j : page.at("items")) p.items.push_back(std::move(j));
    cursor = page.contains("next_cursor") && page["next_cursor"].is_string() ? page["next_cursor"].get<std::string>() : "";
  } while (!cursor.empty() && static_cast<int>(p.items.size()) < limit);
  p.more = !cursor.empty();
  return p;
}

HttpResponse Context::download(const std::string& target) const {
  HttpResponse r;
  try {
    r = http().request_with_timeout("GET", target, kDownloadTimeout, std::size_t{4} << 30);
  } catch (const TransportError& e) {
    throw CliError(kExitError, e.what());
  }
  if (r.status != 200) throw_http_error(r, "GET " + target);
  return r;
}

HttpResponse Context::raw(const std::string& method, const std::string& target, const std::string& body) const {
  try {
    HttpResponse r = http().request(method, target, body);
    if (from_another_server(r)) {
      std::vector<std::string> details;
      std::string what = "it answered " + method + " " + target + " with HTTP " + std::to_string(r.status);
      if (!r.content_type().empty()) what += " (" + r.content_type() + ")";
      if (!r.header("server").empty()) what += " from '" + r.header("server") + "'";
      details.push_back(what);
      details.push_back("check --url, ADHPACK_URL or the config file (URL from " + url_source + ")");
      throw CliError(kExitError, "the server at " + url + " is not an adhpackd", details);
    }
    return r;
  } catch (const TransportError& e) {
    throw CliError(kExitError, e.what());
  }
}

[[noreturn]] void throw_http_error(const HttpResponse& r, const std::string& what) {
  int code = kExitError;
  if (r.status == 401 || r.status == 403) code = kExitAuth;
  else if (r.status == 404) code = kExitNotFound;
  json p;
  try {
    p = json_io::read_json(r.body, "the reply");
  } catch (const json_io::JsonReadError&) {
  }
  std::vector<std::string> details;
  std::string msg;
  if (p.is_object() && p.contains("title")) {
    msg = p.value("title", std::string("error"));
    if (p.contains("detail") && p["detail"].is_string()) msg += ": " + p["detail"].get<std::string>();
    if (p.contains("errors") && p["errors"].is_array())
      for (const auto& e : p["errors"]) {
        const std::string ptr = e.value("pointer", std::string());
        details.push_back((ptr.empty() ? std::string("(body)") : ptr) + ": " + e.value("message", std::string()));
      }
  } else {
    msg = "HTTP " + std::to_string(r.status) + " from " + what;
    std::string body = r.body.substr(0, 200);
    if (!body.empty()) details.push_back(body);
  }
  msg += " (HTTP " + std::to_string(r.status) + ")";
  if (code == kExitAuth)
    details.push_back("hint: pass the daemon's token with --token, ADHPACK_TOKEN or the config file");
  throw CliError(code, msg, details);
}

json parse_reply(const HttpResponse& r, const std::string& what) {
  if (r.status < 200 || r.status >= 300) throw_http_error(r, what);
  try {
    return json_io::read_json(r.body, "the reply");
  } catch (const json_io::JsonReadError& e) {
    throw CliError(kExitError, "malformed reply to " + what + ": not JSON (" + std::string(e.what()) + ")");
  }
}

json Context::get(const std::string& target) const { return parse_reply(raw("GET", target), "GET " + target); }
json Context::post(const std::string& target, const json& body) const {
  return parse_reply(raw("POST", target, body.dump()), "POST " + target);
}
json Context::del(const std::string& target, int* status) const {
  auto r = raw("DELETE", target);
  if (status) *status = r.status;
  return parse_reply(r, "DELETE " + target);
}

json read_json_file(const std::string& path) {
  std::string text;
  if (path == "-") {
    text.assign(std::istreambuf_iterator<char>(std::cin), {});
  } else {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw CliError(kExitError, "cannot read " + path);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  try {
    return json_io::read_json(text, path == "-" ? std::string("stdin") : path);
  } catch (const json_io::JsonReadError& e) {
    throw CliError(kExitError, (path == "-" ? std::string("stdin") : path) + " is not valid JSON", {e.what()});
  }
}

Query& Query::add(const std::string& k, const std::string& v) {
  if (v.empty()) return *this;
  if (!s.empty()) s += '&';
  s += url_encode(k) + "=" + url_encode(v);
  return *this;
}
Query& Query::add(const std::string& k, std::optional<double> v) { return v ? add(k, fmt_g(*v)) : *this; }
Query& Query::add(const std::string& k, std::optional<long long> v) { return v ? add(k, std::to_string(*v)) : *this; }

bool stderr_is_tty() { return ::isatty(2) == 1; }

}  // namespace adh::client
