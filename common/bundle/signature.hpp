#pragma once
// Signed bundles: an Ed25519 signature over a bundle's manifest (OpenSSL 3's EVP API). The
// manifest lists the size and SHA-256 of every file of the bundle, so signing it signs the files.
//
// A signed manifest carries one more member:
//   "signature": {"algorithm": "ed25519",
//                 "public_key": base64 (RFC 4648, with padding) of the raw 32-byte public key,
//                 "signature":  base64 of the 64-byte Ed25519 signature}
// The signed message is the ASCII text kSignatureContext followed by the canonical manifest:
//   canonical_manifest(m) = m without its "signature" member, as nlohmann::json::dump() with no
//   indent writes it: no whitespace at all; object members sorted by the UTF-8 bytes of their
//   keys; strings with `"`, `\` and the control characters escaped (\b \f \n \r \t, others as
//   \u00xx in lower-case hex) and every other character as its raw UTF-8; integers in decimal;
//   other numbers as the shortest text that reads back as the same double, with ".0" on an
//   integral value and "e+N" exponents (2.5, -0.0, 1e+300; adhpack's manifests hold none). A
//   manifest holding text that is not UTF-8 has no canonical form and is refused. Example: the
//   manifest {"b": 1, "a": "x\n", "signature": {...}} is signed as
//   "adhpack-results-bundle manifest signature v1\n{\"a\":\"x\\n\",\"b\":1}".
// The canonical form is computed from the parsed manifest (whose reader refuses duplicate keys, so
// the parse is unambiguous), so manifest.json may be laid out in any way (adhpack writes it
// indented); it is what a verifier recomputes, never text it is handed.
// The context prefix keeps a signature made for a manifest from meaning anything else the same
// key might ever sign.
//
// Verifying (verify_manifest_signature, called by read_bundle and from_wire before any file is
// checked): no "signature" member is an unsigned bundle; a member that is not exactly the object
// above (another type, another algorithm, a member too many, base64 that is not canonical, a key
// that is not 32 bytes, a signature that is not 64), or a signature that does not verify against
// the public key it names, is a SignatureError and the bundle is refused whole. Whether a key that
// verifies is one the lab trusts is the importer's question (server/import.cpp): the bundle only
// says which key signed it.
#include "bundle/bundle.hpp"

#include <nlohmann/json.hpp>

#include <memory>
#include <optional>
#include <string>
#include <string_view>

struct evp_pkey_st;  // OpenSSL's EVP_PKEY, kept out of this header

namespace adh::bundle {

inline constexpr const char* kSignatureMember = "signature";
inline constexpr const char* kSignatureAlgorithm = "ed25519";
inline constexpr std::size_t kPublicKeyBytes = 32;
inline constexpr std::size_t kSignatureBytes = 64;
inline constexpr std::string_view kSignatureContext = "adhpack-results-bundle manifest signature v1\n";

// A signature that is malformed or does not verify. pointer(): the JSON pointer of the offending
// member inside the manifest ("/signature", "/signature/public_key").
class SignatureError : public BundleError {
 public:
  SignatureError(const std::string& what, std::string pointer) : BundleError(what), pointer_(std::move(pointer)) {}
  const std::string& pointer() const { return pointer_; }

 private:
  std::string pointer_;
};

// An Ed25519 private key (copies share the key).
class SigningKey {
 public:
  static SigningKey generate();
  // A PKCS#8 PEM private key ("BEGIN PRIVATE KEY"); throws BundleError unless it is an Ed25519 key.
  static SigningKey from_pem(std::string_view pem);
  std::string private_pem() const;
  std::string public_key_raw() const;  // 32 bytes
  std::string public_key_base64() const;
  std::string sign(std::string_view message) const;  // 64 bytes

 private:
  explicit SigningKey(std::shared_ptr<evp_pkey_st> key) : key_(std::move(key)) {}
  std::shared_ptr<evp_pkey_st> key_;
};

// The first 16 hex digits of the SHA-256 of a raw public key: how people name a key.
std::string key_fingerprint(std::string_view raw_public_key);
// Canonical base64 of exactly 32 bytes (what `adhpackd key trust` takes), as raw bytes; throws
// SignatureError (pointer "/signature/public_key") saying what is wrong.
std::string decode_public_key(std::string_view base64);

// The bytes that are signed (see above); throws BundleError for a manifest that is not an object
// or holds text that is not UTF-8.
std::string canonical_manifest(const nlohmann::json& manifest);
std::string signed_message(const nlohmann::json& manifest);

// Adds (or replaces) the manifest's "signature" member, signed with `key`.
void sign_manifest(nlohmann::json& manifest, const SigningKey& key);
// nullopt for an unsigned manifest; the signer for one whose signature verifies; SignatureError
// for anything else.
std::optional<Signer> verify_manifest_signature(const nlohmann::json& manifest);

// One Ed25519 verification of raw bytes (false for a key or signature of the wrong length).
bool ed25519_verify(std::string_view raw_public_key, std::string_view message, std::string_view signature);

}  // namespace adh::bundle
