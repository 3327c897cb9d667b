#pragma once
// ASCII case folding for protocol tokens: HTTP header names (RFC 9110 5.1: case-insensitive),
// media types, URL schemes. Locale-independent, unlike std::tolower, and header-only, so the
// daemon, the CLI client and the tests normalise header names with this one function without
// linking anything.
#include <string>
#include <string_view>

namespace adh::api {

inline std::string ascii_lower(std::string_view s) {
  std::string out(s);
  for (auto& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

}  // namespace adh::api
