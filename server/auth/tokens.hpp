#pragma once
// Bearer tokens: making a named token, its stored form (SHA-256, hex) and finding who presents
// one. A token is 256 random bits; only its hash is stored, so a copy of the database (a backup)
// gives nobody a working token.
#include "server/store/ledger.hpp"

#include <optional>
#include <string>

namespace adh::auth {

inline constexpr std::size_t kTokenBytes = 32;  // 256 bits from the OS's CSPRNG
inline constexpr std::size_t kMaxTokenNameLength = 64;
inline constexpr const char* kTokenPrefix = "adh_";  // so a token in a log or a paste is recognisable

// "adh_" + 64 hex digits.
std::string new_token();
std::string sha256_hex(const std::string& text);
// Compares without an early exit, so the time taken says nothing about where two strings differ.
bool constant_time_equal(const std::string& a, const std::string& b);

// Empty if `name` may name a token (1-64 of A-Z a-z 0-9 . _ -, not a fixed submitter name),
// else why not.
std::string token_name_problem(const std::string& name);

// Who a request is, from its bearer token: the shared token of --token-file ("shared-token"),
// a live named token (its name), or nobody.
struct Identity {
  std::string name;         // the submitter recorded for its writes
  bool authenticated = false;
};
struct Credentials {
  std::optional<std::string> shared_token;  // --token-file
};
// `presented` is the bearer token of the request. Every live token's hash is compared (no early
// exit), so the time taken does not depend on which one matched.
std::optional<Identity> identify(const std::string& presented, const Credentials& creds, store::Store& store);

}  // namespace adh::auth
