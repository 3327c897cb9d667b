#include "server/http/request_policy.hpp"

#include <boost/asio/ip/address.hpp>

#include <algorithm>

namespace adh::http {
namespace {

// RFC 9110 5.6.2 tchar.
bool is_tchar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
         std::string_view("!#$%&'*+-.^_`|~").find(c) != std::string_view::npos;
}
bool is_token(std::string_view s) { return !s.empty() && std::all_of(s.begin(), s.end(), is_tchar); }

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

bool is_port(std::string_view p) {
  return !p.empty() && p.size() <= 5 && std::all_of(p.begin(), p.end(), [](char c) { return c >= '0' && c <= '9'; });
}

bool listed(const std::vector<std::string>& list, std::string_view v) {
  return std::find(list.begin(), list.end(), v) != list.end();
}

}  // namespace

std::optional<std::string> media_type_essence(std::string_view ct) {
  const std::string_view essence = trim(ct.substr(0, ct.find(';')));
  const auto slash = essence.find('/');
  if (slash == std::string_view::npos) return std::nullopt;
  if (!is_token(essence.substr(0, slash)) || !is_token(essence.substr(slash + 1))) return std::nullopt;
  return ascii_lower(essence);
}

bool is_json_media_type(std::string_view ct) {
  const auto e = media_type_essence(ct);
  if (!e) return false;
  // "application/+json" has no subtype name before the suffix.
  return *e == "application/json" || (e->rfind("application/", 0) == 0 && ends_with(*e, "+json") &&
                                      e->size() > std::string_view("application/+json").size());
}

std::optional<std::string> host_name(std::string_view h) {
  h = trim(h);
  std::string_view name;
  if (!h.empty() && h.front() == '[') {
    const auto close = h.find(']');
    if (close == std::string_view::npos) return std::nullopt;
    name = h.substr(1, close - 1);
    const auto rest = h.substr(close + 1);
    if (!rest.empty() && (rest.front() != ':' || !is_port(rest.substr(1)))) return std::nullopt;
    if (!is_ip_literal(name)) return std::nullopt;
    return ascii_lower(name);
  }
  const auto colon = h.find(':');
  name = h.substr(0, colon);
  if (colon != std::string_view::npos && !is_port(h.substr(colon + 1))) return std::nullopt;
  if (name.empty()) return std::nullopt;
  for (char c : name)
    if (!is_tchar(c) || c == '*') return std::nullopt;  // reg-name characters, no wildcards
  std::string out = ascii_lower(name);
  if (out.back() == '.') out.pop_back();  // "localhost." is the same name
  if (out.empty()) return std::nullopt;
  return out;
}

bool is_ip_literal(std::string_view name) {
  boost::system::error_code ec;
  (void)boost::asio::ip::make_address(std::string(name), ec);
  return !ec;
}

bool host_allowed(std::string_view host_header, const HostPolicy& policy) {
  const auto name = host_name(host_header);
  if (!name) return false;
  return is_ip_literal(*name) || listed(policy.names, *name) || listed(policy.names, "*");
}

bool origin_allowed(std::string_view origin, std::string_view host_header, const HostPolicy& policy) {
  const std::string o = ascii_lower(trim(origin));
  if (o == "null") return false;
  if (listed(policy.origins, o)) return true;
  // Same origin: the page was served by this daemon under the very name and port it was asked by.
  return o == (policy.tls ? "https://" : "http://") + ascii_lower(trim(host_header));
}

std::optional<std::string_view> bearer_credentials(std::string_view a) {
  constexpr std::string_view scheme = "bearer";
  if (a.size() <= scheme.size() || ascii_lower(a.substr(0, scheme.size())) != scheme) return std::nullopt;
  std::string_view rest = a.substr(scheme.size());
  if (rest.front() != ' ') return std::nullopt;  // "Bearerx" is another scheme
  rest = trim(rest);
  if (rest.empty()) return std::nullopt;
  return rest;
}

}  // namespace adh::http
