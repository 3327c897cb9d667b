#pragma once
// What a request must carry before any route sees it: the checks that keep a web page the user
// happens to visit from driving a tokenless daemon (CSRF, DNS rebinding), and the parsing of the
// headers they read. Pure functions of header text, so they are unit-tested and fuzzed directly.
#include "api/ascii.hpp"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace adh::http {

// Which Host and Origin values the daemon answers to.
struct HostPolicy {
  // Host names (lower case, no port) accepted in Host; "*" accepts any. IP literals are always
  // accepted: a DNS-rebinding page reaches the daemon under the attacker's *name*, never an IP.
  std::vector<std::string> names{"localhost"};
  // Origins ("http://host:port", lower case) allowed to write besides the daemon's own.
  std::vector<std::string> origins;
  // The scheme the daemon serves (https under --tls-cert): its own origin is this scheme and the Host.
  bool tls = false;
};

// "application/json; charset=utf-8" -> "application/json"; lower case, parameters dropped.
// nullopt when the text is not "type/subtype" made of token characters.
std::optional<std::string> media_type_essence(std::string_view content_type);
// application/json, or a structured-syntax +json type such as application/merge-patch+json.
bool is_json_media_type(std::string_view content_type);

// The host part of a Host header ("Example.org:8080" -> "example.org", "[::1]:80" -> "::1");
// nullopt if it is not host[:port].
std::optional<std::string> host_name(std::string_view host_header);
bool is_ip_literal(std::string_view name);
bool host_allowed(std::string_view host_header, const HostPolicy& policy);

// A write that carries Origin must come from the daemon's own origin (http://<Host>) or one the
// policy lists; "null" (sandboxed or file: pages) never writes. No Origin: not a browser.
bool origin_allowed(std::string_view origin, std::string_view host_header, const HostPolicy& policy);

// The credentials of "Authorization: Bearer <token>", scheme matched case-insensitively
// (RFC 9110 11.1); nullopt for any other scheme or an empty token.
std::optional<std::string_view> bearer_credentials(std::string_view authorization);

using api::ascii_lower;  // header names and tokens are compared lower-cased

}  // namespace adh::http
