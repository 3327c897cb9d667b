#include "bundle/signature.hpp"

#include "api/sha256.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>

#include <array>

namespace adh::bundle {
using nlohmann::json;

namespace {
std::shared_ptr<EVP_PKEY> own(EVP_PKEY* k) { return std::shared_ptr<EVP_PKEY>(k, EVP_PKEY_free); }

struct MdCtx {
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  ~MdCtx() { EVP_MD_CTX_free(ctx); }
};

// OpenSSL's error queue is per thread: emptied after every failure, so a later call on this
// thread (an HTTP handler thread) does not read a stale error.
std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "unknown OpenSSL error";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

// Base64 of RFC 4648's alphabet with padding, in its one canonical spelling (what base64_encode
// writes): anything else (whitespace, line breaks, other characters, padding in the middle,
// non-zero bits in the padding) is refused rather than read leniently.
std::optional<std::string> strict_base64(std::string_view text) {
  if (text.empty() || text.size() % 4 != 0) return std::nullopt;
  auto in_alphabet = [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '+' || c == '/';
  };
  const std::size_t pad = text.back() != '=' ? 0 : text[text.size() - 2] == '=' ? 2 : 1;
  for (std::size_t i = 0; i + pad < text.size(); ++i)
    if (!in_alphabet(text[i])) return std::nullopt;
  std::string out(3 * (text.size() / 4), '\0');
  const int n = EVP_DecodeBlock(reinterpret_cast<unsigned char*>(out.data()),
                                reinterpret_cast<const unsigned char*>(text.data()), static_cast<int>(text.size()));
  if (n < 0 || static_cast<std::size_t>(n) < pad) return std::nullopt;
  out.resize(static_cast<std::size_t>(n) - pad);  // EVP_DecodeBlock counts the padding as zero bytes
  if (base64_encode(out) != text) return std::nullopt;
  return out;
}

// "null", "a string", "an object": what a member was instead.
std::string described(const json& j) {
  if (j.is_null()) return "null";
  const std::string t = j.type_name();
  return (t == "object" || t == "array" ? "an " : "a ") + t;
}
}  // namespace

SigningKey SigningKey::generate() {
  EVP_PKEY_CTX* ctx = EVP_PKEY_CTX_new_id(EVP_PKEY_ED25519, nullptr);
  EVP_PKEY* key = nullptr;
  const bool ok = ctx && EVP_PKEY_keygen_init(ctx) == 1 && EVP_PKEY_keygen(ctx, &key) == 1;
  EVP_PKEY_CTX_free(ctx);
  if (!ok) throw BundleError("cannot generate an Ed25519 key: " + openssl_error());
  return SigningKey(own(key));
}

SigningKey SigningKey::from_pem(std::string_view pem) {
  BIO* bio = BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size()));
  if (!bio) throw BundleError("cannot read a private key: " + openssl_error());
  EVP_PKEY* key = PEM_read_bio_PrivateKey(bio, nullptr, nullptr, nullptr);
  BIO_free(bio);
  if (!key) throw BundleError("not a PEM private key (" + openssl_error() + ")");
  auto owned = own(key);
  if (EVP_PKEY_get_id(key) != EVP_PKEY_ED25519) throw BundleError("the private key is not an Ed25519 key");
  return SigningKey(std::move(owned));
}

std::string SigningKey::private_pem() const {
  BIO* bio = BIO_new(BIO_s_mem());
  if (!bio) throw BundleError("cannot write the private key: " + openssl_error());
  std::string out;
  if (PEM_write_bio_PrivateKey(bio, key_.get(), nullptr, nullptr, 0, nullptr, nullptr) == 1) {
    char* data = nullptr;
    const long n = BIO_get_mem_data(bio, &data);
    out.assign(data, static_cast<std::size_t>(n));
  }
  BIO_free(bio);
  if (out.empty()) throw BundleError("cannot write the private key: " + openssl_error());
  return out;
}

std::string SigningKey::public_key_raw() const {
  std::string out(kPublicKeyBytes, '\0');
  std::size_t n = out.size();
  if (EVP_PKEY_get_raw_public_key(key_.get(), reinterpret_cast<unsigned char*>(out.data()), &n) != 1 || n != kPublicKeyBytes)
    throw BundleError("cannot read the public key: " + openssl_error());
  return out;
}

std::string SigningKey::public_key_base64() const { return base64_encode(public_key_raw()); }

std::string SigningKey::sign(std::string_view message) const {
  MdCtx md;
  std::string sig(kSignatureBytes, '\0');
  std::size_t n = sig.size();
  if (!md.ctx || EVP_DigestSignInit(md.ctx, nullptr, nullptr, nullptr, key_.get()) != 1 ||
      EVP_DigestSign(md.ctx, reinterpret_cast<unsigned char*>(sig.data()), &n,
                     reinterpret_cast<const unsigned char*>(message.data()), message.size()) != 1 ||
      n != kSignatureBytes)
    throw BundleError("cannot sign: " + openssl_error());
  return sig;
}

std::string key_fingerprint(std::string_view raw_public_key) { return api::sha256_hex(raw_public_key).substr(0, 16); }

std::string decode_public_key(std::string_view base64) {
  const auto raw = strict_base64(base64);
  if (!raw)
    throw SignatureError("the public key is not base64 (RFC 4648, with padding, no spaces or line breaks)",
                         "/signature/public_key");
  if (raw->size() != kPublicKeyBytes)
    throw SignatureError("the public key decodes to " + std::to_string(raw->size()) + " bytes; an Ed25519 public key is " +
                             std::to_string(kPublicKeyBytes),
                         "/signature/public_key");
  return *raw;
}

std::string canonical_manifest(const json& manifest) {
  if (!manifest.is_object()) throw BundleError("a manifest is a JSON object");
  json rest = manifest;
  rest.erase(kSignatureMember);
  try {
    return rest.dump(-1, ' ', false, json::error_handler_t::strict);
  } catch (const json::type_error&) {
    throw BundleError("the manifest holds text that is not UTF-8, so it has no canonical form to sign or verify");
  }
}

std::string signed_message(const json& manifest) { return std::string(kSignatureContext) + canonical_manifest(manifest); }

void sign_manifest(json& manifest, const SigningKey& key) {
  const std::string sig = key.sign(signed_message(manifest));
  manifest[kSignatureMember] = {{"algorithm", kSignatureAlgorithm},
                                {"public_key", key.public_key_base64()},
                                {"signature", base64_encode(sig)}};
}

bool ed25519_verify(std::string_view raw_public_key, std::string_view message, std::string_view signature) {
  if (raw_public_key.size() != kPublicKeyBytes || signature.size() != kSignatureBytes) return false;
  EVP_PKEY* key = EVP_PKEY_new_raw_public_key(EVP_PKEY_ED25519, nullptr,
                                              reinterpret_cast<const unsigned char*>(raw_public_key.data()), raw_public_key.size());
  if (!key) {
    ERR_clear_error();
    return false;
  }
  auto owned = own(key);
  MdCtx md;
  const bool ok = md.ctx && EVP_DigestVerifyInit(md.ctx, nullptr, nullptr, nullptr, key) == 1 &&
                  EVP_DigestVerify(md.ctx, reinterpret_cast<const unsigned char*>(signature.data()), signature.size(),
                                   reinterpret_cast<const unsigned char*>(message.data()), message.size()) == 1;
  ERR_clear_error();
  return ok;
}

std::optional<Signer> verify_manifest_signature(const json& manifest) {
  if (!manifest.is_object() || !manifest.contains(kSignatureMember)) return std::nullopt;
  const json& s = manifest[kSignatureMember];
  const std::string what = "the manifest's signature";
  if (!s.is_object())
    throw SignatureError(what + " must be an object {\"algorithm\": \"ed25519\", \"public_key\", \"signature\"}, not " +
                             described(s),
                         "/signature");
  for (auto it = s.begin(); it != s.end(); ++it)
    if (it.key() != "algorithm" && it.key() != "public_key" && it.key() != "signature")
      throw SignatureError(what + " has a member '" + it.key().substr(0, 40) +
                               "' it does not define (it holds algorithm, public_key and signature)",
                           "/signature");
  for (const char* k : {"algorithm", "public_key", "signature"})
    if (!s.contains(k) || !s[k].is_string())
      throw SignatureError(what + "'s '" + k + "' is " + (s.contains(k) ? described(s[k]) : std::string("missing")) +
                               "; it must be a string",
                           std::string("/signature/") + k);
  const std::string algorithm = s["algorithm"].get<std::string>();
  if (algorithm != kSignatureAlgorithm)
    throw SignatureError(what + " is of algorithm '" + algorithm.substr(0, 40) + "'; this build verifies only '" +
                             kSignatureAlgorithm + "'",
                         "/signature/algorithm");
  std::string key;
  try {
    key = decode_public_key(s["public_key"].get<std::string>());
  } catch (const SignatureError& e) {
    throw SignatureError(what + ": " + e.what(), e.pointer());
  }
  const auto sig = strict_base64(s["signature"].get<std::string>());
  if (!sig) throw SignatureError(what + "'s 'signature' is not base64 (RFC 4648, with padding)", "/signature/signature");
  if (sig->size() != kSignatureBytes)
    throw SignatureError(what + "'s 'signature' decodes to " + std::to_string(sig->size()) + " bytes; an Ed25519 signature is " +
                             std::to_string(kSignatureBytes),
                         "/signature/signature");
  std::string message;
  try {
    message = signed_message(manifest);
  } catch (const BundleError& e) {
    throw SignatureError(what + " cannot be checked: " + e.what(), "/signature");
  }
  const std::string fingerprint = key_fingerprint(key);
  if (!ed25519_verify(key, message, *sig))
    throw SignatureError(what + " does not verify against its public key (fingerprint " + fingerprint +
                             "): the manifest was changed after it was signed, or the signature is not that key's",
                         "/signature");
  return Signer{s["public_key"].get<std::string>(), fingerprint};
}

}  // namespace adh::bundle
