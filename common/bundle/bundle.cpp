#include "bundle/bundle.hpp"
#include "bundle/signature.hpp"

#include "api/sha256.hpp"
#include "json/strict_json.hpp"

#include <openssl/evp.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <set>
#include <sstream>

namespace adh::bundle {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw BundleError("cannot read " + p.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_file(const fs::path& p, std::string_view bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw BundleError("cannot write " + p.string());
}

// A path inside the bundle: relative, no "..", only the two places a bundle has.
bool safe_path(const std::string& p) {
  if (p == kRecordsFile) return true;
  const std::string prefix = std::string(kSnapshotDir) + "/";
  if (p.rfind(prefix, 0) != 0) return false;
  const std::string name = p.substr(prefix.size());
  return !name.empty() && name.find('/') == std::string::npos && name != "." && name != ".." &&
         name.find('\0') == std::string::npos;
}

// The fields every record carries, and their JSON types.
void check_record(const json& r, std::size_t line, const std::map<std::string, std::string>& files) {
  const std::string where = std::string(kRecordsFile) + " line " + std::to_string(line) + ": ";
  if (!r.is_object()) throw BundleError(where + "not a JSON object");
  auto need = [&](const char* k, bool (json::*is)() const noexcept, const char* type) {
    if (!r.contains(k) || !(r[k].*is)()) throw BundleError(where + "'" + k + "' is missing or not " + type);
  };
  need("spec", &json::is_object, "an object");
  need("spec_hash", &json::is_string, "a string");
  need("code_version", &json::is_string, "a string");
  need("scene", &json::is_string, "a string");
  need("seed", &json::is_number_integer, "an integer");
  need("result", &json::is_object, "an object");
  need("created_at", &json::is_string, "an RFC 3339 time");
  need("finished_at", &json::is_string, "an RFC 3339 time");
  (void)parse_rfc3339(r["created_at"].get<std::string>());
  (void)parse_rfc3339(r["finished_at"].get<std::string>());
  for (const char* k : {"label", "submitter", "host", "snapshot"})
    if (r.contains(k) && !r[k].is_null() && !r[k].is_string()) throw BundleError(where + "'" + k + "' must be a string or null");
  if (r.contains("snapshot") && r["snapshot"].is_string()) {
    const std::string p = r["snapshot"].get<std::string>();
    if (p == kRecordsFile || !safe_path(p) || !files.count(p))
      throw BundleError(where + "its snapshot '" + p + "' is not a file of the bundle");
  }
}

Bundle verify(json manifest, std::map<std::string, std::string> files) {
  if (!manifest.is_object() || manifest.value("format", "") != kFormat)
    throw BundleError(std::string("not an adhpack results bundle (the manifest's format is not '") + kFormat + "')");
  if (!manifest.contains("version") || !manifest["version"].is_number_integer() || manifest["version"].get<int>() != kVersion)
    throw BundleError("bundle version " + (manifest.contains("version") ? manifest["version"].dump() : std::string("(none)")) +
                      " is not supported: this build reads version " + std::to_string(kVersion));
  // Before the files: a signed manifest that was edited is refused as such, whatever else it says.
  std::optional<Signer> signer = verify_manifest_signature(manifest);
  if (!manifest.contains("files") || !manifest["files"].is_array()) throw BundleError("the manifest lists no files");
  std::set<std::string> listed;
  for (const auto& f : manifest["files"]) {
    if (!f.is_object() || !f.contains("path") || !f["path"].is_string() || !f.contains("sha256") || !f["sha256"].is_string() ||
        !f.contains("bytes") || !f["bytes"].is_number_unsigned())
      throw BundleError("a manifest entry lacks path, bytes or sha256: " + f.dump());
    const std::string path = f["path"].get<std::string>();
    if (!safe_path(path)) throw BundleError("the manifest names '" + path + "', which is not a place in a bundle");
    if (!listed.insert(path).second) throw BundleError("the manifest lists '" + path + "' twice");
    auto it = files.find(path);
    if (it == files.end()) throw BundleError("'" + path + "' is listed in the manifest but missing from the bundle");
    if (it->second.size() != f["bytes"].get<std::uint64_t>() || sha256_hex(it->second) != f["sha256"].get<std::string>())
      throw BundleError("'" + path + "' does not match its checksum in the manifest: the bundle is corrupt or was edited");
  }
  for (const auto& [path, _] : files)
    if (!listed.count(path)) throw BundleError("'" + path + "' is in the bundle but not in its manifest");
  if (!files.count(kRecordsFile)) throw BundleError(std::string("the bundle has no ") + kRecordsFile);
  Bundle b;
  std::istringstream lines(files[kRecordsFile]);
  std::size_t n = 0;
  for (std::string line; std::getline(lines, line);) {
    ++n;
    if (line.empty()) continue;
    if (b.records.size() >= kMaxRecords)
      throw BundleError("the bundle holds more than " + std::to_string(kMaxRecords) + " records");
    json r;
    try {
      r = json_io::read_json(line, std::string(kRecordsFile) + " line " + std::to_string(n));
    } catch (const json_io::JsonReadError& e) {
      throw BundleError(e.what());
    }
    check_record(r, n, files);
    b.records.push_back(std::move(r));
  }
  if (manifest.contains("records") && manifest["records"] != b.records.size())
    throw BundleError("the manifest counts " + manifest["records"].dump() + " records, " + kRecordsFile + " holds " +
                      std::to_string(b.records.size()));
  b.manifest = std::move(manifest);
  b.files = std::move(files);
  b.signer = std::move(signer);
  return b;
}
}  // namespace

std::string sha256_hex(std::string_view bytes) { return api::sha256_hex(bytes); }

std::string base64_encode(std::string_view bytes) {
  std::string out(4 * ((bytes.size() + 2) / 3), '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()),
                                reinterpret_cast<const unsigned char*>(bytes.data()), static_cast<int>(bytes.size()));
  out.resize(static_cast<std::size_t>(n));
  return out;
}

std::string base64_decode(std::string_view text) {
  if (text.size() % 4 != 0) throw BundleError("a file of the bundle is not valid base64");
  std::string out(3 * (text.size() / 4), '\0');
  const int n = EVP_DecodeBlock(reinterpret_cast<unsigned char*>(out.data()),
                                reinterpret_cast<const unsigned char*>(text.data()), static_cast<int>(text.size()));
  if (n < 0) throw BundleError("a file of the bundle is not valid base64");
  std::size_t len = static_cast<std::size_t>(n);
  // EVP_DecodeBlock counts the padding as zero bytes.
  if (!text.empty() && text.back() == '=') --len;
  if (text.size() >= 2 && text[text.size() - 2] == '=') --len;
  out.resize(len);
  return out;
}

std::string rfc3339(double unix_s) {
  const auto secs = static_cast<std::time_t>(std::floor(unix_s));
  const int ms = static_cast<int>((unix_s - std::floor(unix_s)) * 1000.0);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, ms);
  return buf;
}

double parse_rfc3339(const std::string& text) {
  std::tm tm{};
  int ms = 0, consumed = 0;
  const int got = std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d.%3dZ%n", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
                              &tm.tm_hour, &tm.tm_min, &tm.tm_sec, &ms, &consumed);
  if (got != 7 || consumed != static_cast<int>(text.size()))
    throw BundleError("'" + text + "' is not a time of the form 2026-12-15T13:54:18.000Z");
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return static_cast<double>(timegm(&tm)) + ms / 1000.0;
}

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

void write_bundle(const fs::path& dir, const Meta& meta, const std::vector<json>& records,
                  const std::map<std::string, std::string>& snapshots, const SigningKey* key) {
  if (fs::exists(dir) && !(fs::is_directory(dir) && fs::is_empty(dir)))
    throw BundleError(dir.string() + " exists and is not an empty directory");
  std::map<std::string, std::string> files;
  std::string lines;
  for (const auto& r : records) lines += r.dump() + "\n";
  files[kRecordsFile] = std::move(lines);
  for (const auto& [path, bytes] : snapshots) {
    if (!safe_path(path) || path == kRecordsFile) throw BundleError("'" + path + "' is not a snapshot path of a bundle");
    files[path] = bytes;
  }
  fs::create_directories(dir / kSnapshotDir);
  json listed = json::array();
  for (const auto& [path, bytes] : files) {
    write_file(dir / path, bytes);
    listed.push_back({{"path", path}, {"bytes", bytes.size()}, {"sha256", sha256_hex(bytes)}});
  }
  json manifest{{"format", kFormat},
                {"version", kVersion},
                {"created_at", rfc3339(static_cast<double>(std::time(nullptr)))},
                {"host", host_name()},
                {"exported_by", meta.exported_by},
                {"source", meta.source},
                {"records", records.size()},
                {"files", listed}};
  if (key) sign_manifest(manifest, *key);
  write_file(dir / kManifestFile, manifest.dump(2) + "\n");  // last: a bundle without it is no bundle
}

Bundle read_bundle(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw BundleError(dir.string() + " is not a bundle directory");
  const fs::path mpath = dir / kManifestFile;
  if (!fs::exists(mpath))
    throw BundleError(dir.string() + " is not an adhpack results bundle (no " + kManifestFile + ")");
  json manifest;
  try {
    manifest = json_io::read_json(read_file(mpath), mpath.string());
  } catch (const json_io::JsonReadError& e) {
    throw BundleError(e.what());
  }
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_directory()) continue;
    const std::string rel = fs::relative(entry.path(), dir).generic_string();
    if (rel == kManifestFile) continue;
    files[rel] = read_file(entry.path());
  }
  return verify(std::move(manifest), std::move(files));
}

json to_wire(const Bundle& b) {
  json files = json::object();
  for (const auto& [path, bytes] : b.files) files[path] = base64_encode(bytes);
  return {{"manifest", b.manifest}, {"files", files}};
}

Bundle from_wire(const json& body) {
  if (!body.is_object() || !body.contains("manifest") || !body.contains("files") || !body["files"].is_object())
    throw BundleError("an import body is {\"manifest\": {...}, \"files\": {\"PATH\": \"BASE64\"}}, as `adhpack import` sends");
  std::map<std::string, std::string> files;
  for (auto it = body["files"].begin(); it != body["files"].end(); ++it) {
    if (!it.value().is_string()) throw BundleError("file '" + it.key() + "' must be a base64 string");
    files[it.key()] = base64_decode(it.value().get<std::string>());
  }
  return verify(body["manifest"], std::move(files));
}

}  // namespace adh::bundle
