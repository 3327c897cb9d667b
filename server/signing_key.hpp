#pragma once
// The daemon's Ed25519 key, which signs the bundles it writes (`adhpackd run --out` with --data):
//   DATA/signing-key.pem  the private key, PKCS#8 PEM, owner-only (0600): never leaves the machine
//   DATA/signing-key.pub  its public key, base64 of the raw 32 bytes and a newline: what another lab
//                         is given to trust (`adhpackd key trust NAME "$(cat signing-key.pub)"`)
// Made once by `adhpackd key generate`; a second generate refuses rather than replace a key other
// labs may trust (server/key_command.cpp).
#include "bundle/signature.hpp"

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

namespace adh::server {

inline constexpr const char* kSigningKeyFile = "signing-key.pem";
inline constexpr const char* kPublicKeyFile = "signing-key.pub";

// What the key files refuse: a data directory that is not one, a key that exists already, a key
// readable by others, a file that is no Ed25519 key.
class SigningKeyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The data directory's key, or nullopt when it has none. Throws SigningKeyError for a key file
// that is not a regular file, is readable or writable by group or others, or is not an Ed25519 key.
std::optional<bundle::SigningKey> load_signing_key(const std::filesystem::path& data);

// Makes the key pair under `data` (an existing directory): the private key written whole under a
// temporary name and linked into place, so two at once make one key and a crash leaves none.
// Throws SigningKeyError when `data` is no directory or already has a key.
bundle::SigningKey generate_signing_key(const std::filesystem::path& data);

}  // namespace adh::server
