#pragma once
// URL target parsing and opaque, validated pagination cursors.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace adh::http {

struct Target {
  std::string path;
  std::vector<std::string> segments;  // path split on '/', empty ones dropped
  std::multimap<std::string, std::string> params;
  bool ok = true;                     // false: bad percent-encoding
};
Target parse_target(std::string_view target);

std::optional<std::int64_t> parse_id(std::string_view s);  // positive decimal id

// Well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, nothing above U+10FFFF).
// Percent-decoded query text can be any bytes; valijson's string-length check reads past its
// table on malformed UTF-8, so such text must never reach it.
bool is_valid_utf8(std::string_view s);

// A cursor says "after row id N of the listing with these filters". It is base64url of a small
// JSON document signed with the daemon's key (HMAC-SHA256), so a forged, truncated or
// reused-with-other-filters cursor is a 400, and one cannot be made without the key.
std::string encode_cursor(std::string_view listing, std::int64_t after_id, std::string_view filter_key);
std::optional<std::int64_t> decode_cursor(std::string_view cursor, std::string_view listing,
                                          std::string_view filter_key);

// The key cursors are signed with: the serve command installs the data directory's, so cursors
// outlive a restart; until then one drawn for this process.
void set_cursor_key(std::string key);

std::string base64url_encode(std::string_view bytes);
std::optional<std::string> base64url_decode(std::string_view text);
std::uint64_t fnv1a(std::string_view bytes);

}  // namespace adh::http
