#include "server/auth/tokens.hpp"

#include "api/sha256.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/rand.h>

#include <cctype>
#include <stdexcept>

namespace adh::auth {
namespace {
std::string hex(const unsigned char* p, std::size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  out.reserve(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    out += digits[p[i] >> 4];
    out += digits[p[i] & 15];
  }
  return out;
}
}  // namespace

std::string new_token() {
  unsigned char bytes[kTokenBytes];
  if (RAND_bytes(bytes, sizeof bytes) != 1) throw std::runtime_error("the system's random number generator failed");
  return kTokenPrefix + hex(bytes, sizeof bytes);
}

std::string sha256_hex(const std::string& text) { return api::sha256_hex(text); }

bool constant_time_equal(const std::string& a, const std::string& b) {
  // Both sides are hashes of equal length where it matters; a length difference is no secret.
  if (a.size() != b.size()) return false;
  return CRYPTO_memcmp(a.data(), b.data(), a.size()) == 0;
}

std::string token_name_problem(const std::string& name) {
  if (name.empty() || name.size() > kMaxTokenNameLength)
    return "a token name has 1 to " + std::to_string(kMaxTokenNameLength) + " characters";
  for (unsigned char c : name)
    if (!(std::isalnum(c) || c == '.' || c == '_' || c == '-'))
      return "a token name may hold only letters, digits, '.', '_' and '-' (got '" + name + "')";
  for (const char* fixed : {store::kSharedTokenSubmitter, store::kAnonymousSubmitter, store::kUnrecordedSubmitter})
    if (name == fixed) return "'" + name + "' is a fixed submitter name; choose another";
  return {};
}

std::optional<Identity> identify(const std::string& presented, const Credentials& creds, store::Store& store) {
  const std::string hash = sha256_hex(presented);
  bool shared = false;
  if (creds.shared_token) shared = constant_time_equal(hash, sha256_hex(*creds.shared_token));
  std::optional<std::string> named;
  for (const auto& t : store.live_token_hashes())
    if (constant_time_equal(hash, t.sha256_hex) && !named) named = t.name;
  if (named) return Identity{*named, true};
  if (shared) return Identity{store::kSharedTokenSubmitter, true};
  return std::nullopt;
}

}  // namespace adh::auth
