#pragma once
// A results bundle: what `adhpack export` and `adhpackd run --out` write and `adhpack import` /
// `adhpackd import` merge into a lab's ledger. A directory:
//   manifest.json   {"format": "adhpack-results-bundle", "version": 1, "created_at", "host",
//                    "exported_by", "source", "records", "files": [{"path", "bytes", "sha256"}],
//                    optionally "signature": an Ed25519 signature of the rest (bundle/signature.hpp)}
//   results.jsonl   one record per line: the run's canonical spec, spec_hash, code_version, seed,
//                   scene, label, submitter (when the ledger had one), host, created_at,
//                   finished_at (RFC 3339), origin_job_id, result, snapshot ("snapshots/N.h5" or null)
//   snapshots/      the H5MD snapshots the records name (optional)
// Every file is listed with its size and SHA-256; reading refuses a bundle whose files differ
// from the manifest, lacks one, holds one it does not list, or is of another format or version,
// and one whose signature is malformed or does not verify (SignatureError, checked first).
// On the wire (POST /v1/import) the same bundle travels as {"manifest", "files": {path: base64}}.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace adh::bundle {

inline constexpr const char* kFormat = "adhpack-results-bundle";
inline constexpr int kVersion = 1;
inline constexpr const char* kManifestFile = "manifest.json";
inline constexpr const char* kRecordsFile = "results.jsonl";
inline constexpr const char* kSnapshotDir = "snapshots";
inline constexpr std::size_t kMaxRecords = 100000;  // one bundle; a larger export is split by filters

class BundleError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The key whose signature of the manifest verified (bundle/signature.hpp).
struct Signer {
  std::string public_key;   // base64 of the raw 32 bytes, as the manifest gives it
  std::string fingerprint;  // key_fingerprint: the first 16 hex of its SHA-256
};

struct Bundle {
  nlohmann::json manifest;
  std::vector<nlohmann::json> records;
  std::map<std::string, std::string> files;  // path in the bundle -> bytes (results.jsonl and snapshots)
  std::optional<Signer> signer;              // none: the manifest is unsigned
};

class SigningKey;

// What a bundle says about itself (the manifest's fields besides files and records).
struct Meta {
  std::string exported_by;  // "adhpack 0.1.0+..." or "adhpackd run 0.1.0+..."
  std::string source;       // the daemon's URL, or "adhpackd run"
};

std::string sha256_hex(std::string_view bytes);
std::string base64_encode(std::string_view bytes);
std::string base64_decode(std::string_view text);  // throws BundleError on bad input
std::string rfc3339(double unix_s);
double parse_rfc3339(const std::string& text);  // throws BundleError
std::string host_name();

// Writes `dir` (must not exist or be empty): results.jsonl, the snapshots (path -> bytes, each
// under snapshots/), then the manifest, signed with `key` when one is given. Throws BundleError.
void write_bundle(const std::filesystem::path& dir, const Meta& meta, const std::vector<nlohmann::json>& records,
                  const std::map<std::string, std::string>& snapshots, const SigningKey* key = nullptr);

// Reads and verifies a bundle directory (see above). Throws BundleError saying what is wrong.
Bundle read_bundle(const std::filesystem::path& dir);

// The wire form, and back (verified as read_bundle does).
nlohmann::json to_wire(const Bundle& b);
Bundle from_wire(const nlohmann::json& body);

}  // namespace adh::bundle
