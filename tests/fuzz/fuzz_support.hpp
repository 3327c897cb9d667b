#pragma once
// What the fuzz targets share: reading the input as the daemon reads a body, and a failure that
// libFuzzer records with its input (an abort, like any sanitizer report).
#include "server/config/limits.hpp"
#include "json/strict_json.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string_view>

namespace adh::fuzz {

inline std::string_view text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// The input parsed exactly as POST bodies are; nullopt for what the daemon answers 400 to.
inline std::optional<nlohmann::json> json_body(const std::uint8_t* data, std::size_t size) {
  auto parsed = json_io::parse_strict_json(text(data, size), server::limits::kMaxJsonDepth);
  if (parsed.fault != json_io::JsonFault::none) return std::nullopt;
  return std::move(parsed.doc);
}

// A broken contract: report it and abort, so libFuzzer keeps the input as a crash.
[[noreturn]] inline void violated(const char* what, std::string_view detail = {}) {
  std::fprintf(stderr, "contract violated: %s\n%.*s\n", what, static_cast<int>(detail.size()), detail.data());
  std::abort();
}

}  // namespace adh::fuzz
