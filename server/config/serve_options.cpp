#include "server/config/serve_options.hpp"

#include <boost/asio/ip/address.hpp>
#include <nlohmann/json.hpp>

#include <charconv>
#include <fstream>
#include <sstream>
#include <stdexcept>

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
  static const std::vector<std::string> keys(std::begin(kConfigKeys), std::end(kConfigKeys));
  return keys;
}

void apply_config_file(const std::filesystem::path& path, ServeOptions& o, const std::string& given) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read config file " + path.string());
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("config file " + path.string() + ": " + e.what());
  }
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
    if (wanted("io_threads")) o.io_threads = j["io_threads"].get<int>();
    if (wanted("token_file")) o.token_file = j["token_file"].get<std::string>();
    if (wanted("drain_timeout_s")) o.drain_timeout_s = j["drain_timeout_s"].get<int>();
    if (wanted("log_level")) o.log_level = j["log_level"].get<std::string>();
    if (wanted("allowed_hosts")) o.allowed_hosts = j["allowed_hosts"].get<std::vector<std::string>>();
    if (wanted("allowed_origins")) o.allowed_origins = j["allowed_origins"].get<std::vector<std::string>>();
    if (wanted("read_token_required")) o.read_token_required = j["read_token_required"].get<bool>();
    if (wanted("tls_cert")) o.tls_cert = j["tls_cert"].get<std::string>();
    if (wanted("tls_key")) o.tls_key = j["tls_key"].get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("config file " + path.string() + ": " + e.what());
  }
}

}  // namespace adh::server
