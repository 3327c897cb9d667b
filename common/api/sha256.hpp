#pragma once
// SHA-256 as lowercase hex (OpenSSL's EVP): the spec hash, the results bundle's checksums and the
// stored hashes of named tokens. Header-only, so that the bundle and the server, which do not
// link adh_api, use it too; each user links OpenSSL::Crypto itself.
#include <openssl/evp.h>

#include <stdexcept>
#include <string>
#include <string_view>

namespace adh::api {

inline std::string sha256_hex(std::string_view bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &length, EVP_sha256(), nullptr) != 1)
    throw std::runtime_error("SHA-256 failed");
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * length);
  for (unsigned int k = 0; k < length; ++k) {
    out += kHex[digest[k] >> 4];
    out += kHex[digest[k] & 0xf];
  }
  return out;
}

}  // namespace adh::api
