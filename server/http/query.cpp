#include "server/http/query.hpp"

#include "json/strict_json.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <openssl/rand.h>

#include <mutex>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include <charconv>

namespace adh::http {
namespace {
int hexval(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}
std::optional<std::string> pct_decode(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '+') {
      out += ' ';
    } else if (s[i] == '%') {
      if (i + 2 >= s.size()) return std::nullopt;
      const int h = hexval(s[i + 1]), l = hexval(s[i + 2]);
      if (h < 0 || l < 0) return std::nullopt;
      out += static_cast<char>(h * 16 + l);
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}
constexpr char kB64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
}  // namespace

Target parse_target(std::string_view target) {
  Target t;
  const auto q = target.find('?');
  t.path = std::string(target.substr(0, q));
  std::string_view p = t.path;
  while (!p.empty()) {
    const auto s = p.find('/');
    auto seg = p.substr(0, s);
    if (!seg.empty()) t.segments.emplace_back(seg);
    if (s == std::string_view::npos) break;
    p.remove_prefix(s + 1);
  }
  if (q == std::string_view::npos) return t;
  std::string_view qs = target.substr(q + 1);
  while (!qs.empty()) {
    const auto amp = qs.find('&');
    auto kv = qs.substr(0, amp);
    if (!kv.empty()) {
      const auto eq = kv.find('=');
      auto k = pct_decode(kv.substr(0, eq));
      auto v = pct_decode(eq == std::string_view::npos ? std::string_view() : kv.substr(eq + 1));
      if (!k || !v) t.ok = false;
      else t.params.emplace(std::move(*k), std::move(*v));
    }
    if (amp == std::string_view::npos) break;
    qs.remove_prefix(amp + 1);
  }
  return t;
}

bool is_valid_utf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t n = 0;              // continuation bytes
    unsigned lo = 0x80, hi = 0xBF;  // the range the first of them must lie in
    if (c >= 0xC2 && c <= 0xDF) n = 1;
    else if (c == 0xE0) n = 2, lo = 0xA0;  // no overlong 3-byte forms
    else if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF) n = 2;
    else if (c == 0xED) n = 2, hi = 0x9F;  // no UTF-16 surrogates
    else if (c == 0xF0) n = 3, lo = 0x90;  // no overlong 4-byte forms
    else if (c >= 0xF1 && c <= 0xF3) n = 3;
    else if (c == 0xF4) n = 3, hi = 0x8F;  // nothing above U+10FFFF
    else return false;                     // a continuation byte, C0, C1 or F5..FF
    if (s.size() - i - 1 < n) return false;  // truncated sequence
    for (std::size_t k = 1; k <= n; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      if (b < (k == 1 ? lo : 0x80u) || b > (k == 1 ? hi : 0xBFu)) return false;
    }
    i += n + 1;
  }
  return true;
}

std::optional<std::int64_t> parse_id(std::string_view s) {
  if (s.empty() || s.size() > 18) return std::nullopt;
  std::int64_t v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || v <= 0) return std::nullopt;
  return v;
}

std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string base64url_encode(std::string_view in) {
  std::string out;
  std::uint32_t buf = 0;
  int bits = 0;
  for (unsigned char c : in) {
    buf = (buf << 8) | c;
    bits += 8;
    while (bits >= 6) {
      bits -= 6;
      out += kB64[(buf >> bits) & 0x3f];
    }
  }
  if (bits > 0) out += kB64[(buf << (6 - bits)) & 0x3f];
  return out;
}

std::optional<std::string> base64url_decode(std::string_view in) {
  std::string out;
  std::uint32_t buf = 0;
  int bits = 0;
  for (char c : in) {
    const char* p = nullptr;
    for (const char* k = kB64; *k; ++k)
      if (*k == c) p = k;
    if (!p) return std::nullopt;
    buf = (buf << 6) | static_cast<std::uint32_t>(p - kB64);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((buf >> bits) & 0xff);
    }
  }
  return out;
}

namespace {
// The daemon's key for cursors (set_cursor_key: the data directory's; else one drawn for this
// process). A cursor's check was an unkeyed FNV-1a that anyone could compute.
std::mutex cursor_key_mu;
std::string& cursor_key() {
  static std::string key = [] {
    std::string k(32, '\0');
    if (RAND_bytes(reinterpret_cast<unsigned char*>(k.data()), static_cast<int>(k.size())) != 1)
      throw std::runtime_error("no random bytes for the cursor key");
    return k;
  }();
  return key;
}

std::string signature(std::string_view text) {
  unsigned char mac[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  std::string key;
  {
    std::lock_guard lk(cursor_key_mu);
    key = cursor_key();
  }
  HMAC(EVP_sha256(), key.data(), static_cast<int>(key.size()), reinterpret_cast<const unsigned char*>(text.data()),
       text.size(), mac, &n);
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < n; ++i) out += hex[mac[i] >> 4], out += hex[mac[i] & 15];
  return out;
}
}  // namespace

void set_cursor_key(std::string key) {
  std::lock_guard lk(cursor_key_mu);
  cursor_key() = std::move(key);
}

std::string encode_cursor(std::string_view listing, std::int64_t after_id, std::string_view filter_key) {
  nlohmann::json c{{"v", 2}, {"l", listing}, {"a", after_id}, {"f", fnv1a(filter_key)}};
  c["s"] = signature(c.dump());
  return base64url_encode(c.dump());
}

std::optional<std::int64_t> decode_cursor(std::string_view cursor, std::string_view listing,
                                          std::string_view filter_key) {
  if (cursor.empty() || cursor.size() > 512) return std::nullopt;
  auto raw = base64url_decode(cursor);
  if (!raw) return std::nullopt;
  // A cursor is the client's text: every field's type is checked before it is read (value()
  // throws on a field of another type, which answered 500).
  auto parsed = json_io::parse_strict_json(*raw, 2);
  if (parsed.fault != json_io::JsonFault::none) return std::nullopt;
  auto& c = parsed.doc;
  if (!c.is_object() || !c.contains("s") || !c["s"].is_string()) return std::nullopt;
  const std::string sig = c["s"].get<std::string>();
  c.erase("s");
  const std::string want = signature(c.dump());
  if (sig.size() != want.size() || CRYPTO_memcmp(sig.data(), want.data(), want.size()) != 0) return std::nullopt;
  if (!c.contains("v") || !c["v"].is_number_integer() || c["v"].get<std::int64_t>() != 2) return std::nullopt;
  if (!c.contains("l") || !c["l"].is_string() || c["l"].get<std::string>() != listing) return std::nullopt;
  if (!c.contains("f") || !c["f"].is_number_unsigned() || c["f"].get<std::uint64_t>() != fnv1a(filter_key))
    return std::nullopt;
  if (!c.contains("a") || !c["a"].is_number_integer() || c["a"].get<std::int64_t>() < 0) return std::nullopt;
  return c["a"].get<std::int64_t>();
}

}  // namespace adh::http
