#include "client/context.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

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
      cfg = json::parse(in);
    } catch (const json::parse_error& e) {
      throw CliError(kExitError, "the config file " + path->string() + " is not valid JSON", {e.what()});
    }
    if (!cfg.is_object()) throw CliError(kExitError, "the config file " + path->string() + " must hold a JSON object");
    for (const char* k : {"url", "token"})
      if (cfg.contains(k) && !cfg[k].is_string())
        throw CliError(kExitError, "the config file " + path->string() + ": '" + k + "' must be a string");
    cfg_name = path->string();
  }
  if (!g.url.empty()) url = g.url, url_source = "--url";
  else if (!env("ADHPACK_URL").empty()) url = env("ADHPACK_URL"), url_source = "ADHPACK_URL";
  else if (cfg.contains("url")) url = cfg["url"].get<std::string>(), url_source = cfg_name;
  else url = kDefaultUrl, url_source = "default";
  if (!g.token.empty()) token = g.token;
  else if (!env("ADHPACK_TOKEN").empty()) token = env("ADHPACK_TOKEN");
  else if (cfg.contains("token")) token = cfg["token"].get<std::string>();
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
  return HttpClient(parse_url(url), token, t);
}

HttpResponse Context::raw(const std::string& method, const std::string& target, const std::string& body) const {
  try {
    return http().request(method, target, body);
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
    p = json::parse(r.body);
  } catch (const json::parse_error&) {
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
    return json::parse(r.body);
  } catch (const json::parse_error& e) {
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
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw CliError(kExitError, (path == "-" ? std::string("stdin") : path) + " is not valid JSON",
                   {"byte " + std::to_string(e.byte) + ": " + e.what()});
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
