// What a lab's ledger takes from outside through an import, against a real `adhpackd` on a
// loopback port and a real SQLite file:
// - a bundle record nested 120 000 arrays deep (a 240 KB line) is refused with the depth named,
//   offline (`adhpackd import` exited 139 on it) and over HTTP (the daemon died of SIGSEGV);
// - an import's body is read only once its headers pass the token check: an anonymous 200 MB
//   Content-Length gets its 401 before a byte of the body is sent (the daemon buffered it all first);
// - the import route's limit is one limit, by Content-Length or chunked: a 1.5 MB bundle with
//   Content-Length is imported (it got 413 naming the 512 MiB limit), a body over the limit gets
//   413 naming the limit that applied;
// - the body streams to a file and is parsed from it: 64 MiB that stop being JSON at byte 14 raise
//   the daemon's peak RSS by less than a quarter of that, the file is gone afterwards, and at most
//   kMaxConcurrentUploads bodies stream at once (503).
#include "tests/server/daemon/daemon_fixture.hpp"
#include "tests/support/small_tmpfs.hpp"

#include "api/job_spec.hpp"
#include "bundle/bundle.hpp"
#include "server/config/limits.hpp"

#include <hdf5.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <functional>
#include <sstream>

namespace adh::test {
namespace {
using nlohmann::json;
namespace fs = std::filesystem;
namespace lim = adh::server::limits;

constexpr const char* kToken = "import-test-token";

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

std::map<std::string, std::string> bearer() { return {{"Authorization", std::string("Bearer ") + kToken}}; }

// The daemon's peak resident memory (VmHWM), in bytes.
std::size_t peak_rss_bytes(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stoull(line.substr(6)) * 1024;
  return 0;
}

// A connection that sends a request's head (and maybe part of its body) and stays open.
struct OpenUpload {
  boost::asio::io_context ioc;
  boost::asio::ip::tcp::socket socket{ioc};
  OpenUpload(unsigned short port, const std::string& bytes) {
    socket.connect({boost::asio::ip::make_address("127.0.0.1"), port});
    boost::asio::write(socket, boost::asio::buffer(bytes));
  }
};

std::string import_head(std::size_t content_length, bool with_token) {
  return "POST /v1/import HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n" +
         std::string(with_token ? std::string("Authorization: Bearer ") + kToken + "\r\n" : "") +
         "Content-Length: " + std::to_string(content_length) + "\r\n\r\n";
}

class ImportTest : public DaemonFixture {
 protected:
  Daemon& start_with_token() {
    const auto token_file = dir_ / "token";
    std::ofstream(token_file) << kToken << "\n";
    fs::permissions(token_file, fs::perms::owner_read | fs::perms::owner_write);
    return start_on(dir_ / "data", 1, {"--token-file", token_file.string()});
  }
  // A genuine bundle: one collision run by `adhpackd run --out`.
  bundle::Bundle collision_bundle() {
    const auto spec = dir_ / "collision.json";
    std::ofstream(spec) << collision_spec(4).dump();
    const auto out = dir_ / "run-bundle";
    const auto r = run(ADHPACKD_PATH, {"run", spec.string(), "--out", out.string()});
    EXPECT_EQ(r.code, 0) << r.err;
    return bundle::read_bundle(out);
  }
  // A bundle whose one record is an array nested `depth` deep, with its checksums right: the
  // directory, and its wire form in `wire`.
  fs::path deep_bundle(std::size_t depth, std::string& wire) {
    const auto b = dir_ / "deep-bundle";
    fs::create_directories(b);
    const std::string line = std::string(depth, '[') + std::string(depth, ']') + "\n";
    std::ofstream(b / bundle::kRecordsFile, std::ios::binary) << line;
    const json manifest{{"format", bundle::kFormat},
                        {"version", bundle::kVersion},
                        {"records", 1},
                        {"files", {{{"path", bundle::kRecordsFile}, {"bytes", line.size()}, {"sha256", bundle::sha256_hex(line)}}}}};
    std::ofstream(b / bundle::kManifestFile) << manifest.dump(2);
    wire = json{{"manifest", manifest}, {"files", {{bundle::kRecordsFile, bundle::base64_encode(line)}}}}.dump();
    return b;
  }
};

// Replaces a snapshot's positions with a dataset that declares 30 M spheres and stores none of them
// (HDF5 allocates contiguous storage only when written): a file of a few KB.
std::string snapshot_bomb(const fs::path& genuine, const fs::path& scratch) {
  fs::copy_file(genuine, scratch, fs::copy_options::overwrite_existing);
  const hid_t f = H5Fopen(scratch.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  EXPECT_GE(f, 0);
  EXPECT_GE(H5Ldelete(f, "/particles/all/position/value", H5P_DEFAULT), 0);
  const hsize_t dims[3] = {1, 30000000, 3};
  const hid_t space = H5Screate_simple(3, dims, nullptr);
  const hid_t ds = H5Dcreate2(f, "/particles/all/position/value", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(ds, 0);
  H5Dclose(ds);
  H5Sclose(space);
  H5Fclose(f);
  std::ifstream in(scratch, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A deposition's bundle with its snapshot replaced by `bytes` (checksums redone, as a forger would).
std::string bundle_with_snapshot(bundle::Bundle b, const std::string& bytes) {
  for (auto& [path, content] : b.files)
    if (path != bundle::kRecordsFile) content = bytes;
  for (auto& f : b.manifest["files"])
    if (f["path"] != bundle::kRecordsFile) f["bytes"] = bytes.size(), f["sha256"] = bundle::sha256_hex(bytes);
  return bundle::to_wire(b).dump();
}

TEST_F(ImportTest, ASnapshotBombOrAnUnreadableSnapshotIsRefusedAndNothingIsImported) {
  auto& d = start_with_token();
  const auto spec = dir_ / "deposition.json";
  std::ofstream(spec) << small_deposition(5).dump();
  const auto out = dir_ / "dep-bundle";
  const auto made = run(ADHPACKD_PATH, {"run", spec.string(), "--out", out.string()});
  ASSERT_EQ(made.code, 0) << made.err;
  const bundle::Bundle genuine = bundle::read_bundle(out);
  fs::path snapshot_file;
  for (const auto& e : fs::directory_iterator(out / bundle::kSnapshotDir)) snapshot_file = e.path();
  ASSERT_FALSE(snapshot_file.empty());

  const std::string bomb = snapshot_bomb(snapshot_file, dir_ / "bomb.h5");
  EXPECT_LT(bomb.size(), 64u << 10) << "the bomb is small";
  auto r = http_request(d.port(), "POST", "/v1/import", bundle_with_snapshot(genuine, bomb), bearer());
  EXPECT_EQ(r.status, 422) << r.body.substr(0, 400);
  EXPECT_NE(r.body.find("declares 90000000 elements"), std::string::npos) << r.body.substr(0, 600);
  r = http_request(d.port(), "POST", "/v1/import", bundle_with_snapshot(genuine, "not an HDF5 file at all"), bearer());
  EXPECT_EQ(r.status, 422) << r.body.substr(0, 400);
  EXPECT_NE(r.body.find("not a readable H5MD snapshot"), std::string::npos) << r.body.substr(0, 600);
  EXPECT_EQ(d.get_json("/v1/results")["items"].size(), 0u);
  // The genuine one is imported, and its packing answered.
  r = http_request(d.port(), "POST", "/v1/import", bundle::to_wire(genuine).dump(), bearer());
  ASSERT_EQ(r.status, 200) << r.body.substr(0, 400);
  const auto id = json::parse(r.body)["jobs"][0]["id"].get<std::int64_t>();
  EXPECT_EQ(d.get("/v1/results/" + std::to_string(id) + "/packing").status, 200);
  // Damaged on disk afterwards: a named problem, not a parse's 500.
  for (const auto& e : fs::directory_iterator(d.data() / "snapshots")) std::ofstream(e.path(), std::ios::trunc) << "garbage";
  const auto damaged = d.get("/v1/results/" + std::to_string(id) + "/packing");
  EXPECT_EQ(damaged.status, 500);
  EXPECT_NE(damaged.body.find("snapshot-damaged"), std::string::npos) << damaged.body;
}

// A genuine bundle of one small deposition (with its snapshot), made by `adhpackd run --out`.
bundle::Bundle deposition_bundle(const fs::path& dir, int seed) {
  const auto spec = dir / ("deposition-" + std::to_string(seed) + ".json");
  std::ofstream(spec) << small_deposition(seed).dump();
  const auto out = dir / ("dep-bundle-" + std::to_string(seed));
  const auto made = run(ADHPACKD_PATH, {"run", spec.string(), "--out", out.string()});
  EXPECT_EQ(made.code, 0) << made.err;
  return bundle::read_bundle(out);
}

// A full disk during an import (issue 37 item 9): it answered 200 and stored a snapshot truncated to
// 274 432 of 1 057 717 bytes (an unchecked ofstream, then rename), served on download. Now every
// file is written whole or the import fails whole: 507, no new result, no partial file.
TEST_F(ImportTest, AFullDiskFailsTheImportWholeAndLeavesNoTruncatedSnapshot) {
  SmallTmpfs disk(dir_ / "disk", 8u << 20);
  if (!disk.ok()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root/CAP_SYS_ADMIN)";
  const bundle::Bundle first = deposition_bundle(dir_, 21), second = deposition_bundle(dir_, 22);
  const auto token_file = dir_ / "token";
  std::ofstream(token_file) << kToken << "\n";
  fs::permissions(token_file, fs::perms::owner_read | fs::perms::owner_write);
  auto& d = start_on(dir_ / "disk", 1, {"--token-file", token_file.string()});
  ASSERT_EQ(http_request(d.port(), "POST", "/v1/import", bundle::to_wire(first).dump(), bearer()).status, 200);
  const auto filler = disk.fill();
  fs::resize_file(filler, fs::file_size(filler) - 8192);  // room for the ledger's pages, not the snapshot
  // Over HTTP the body itself no longer fits (it streams to the data directory): 507, said so.
  const auto r = http_request(d.port(), "POST", "/v1/import", bundle::to_wire(second).dump(), bearer());
  EXPECT_EQ(r.status, 507) << r.status << " " << r.body.substr(0, 400);
  EXPECT_NE(r.body.find("full"), std::string::npos) << r.body.substr(0, 400);
  // Offline the bundle is read from elsewhere and its snapshot is what meets the full disk.
  ASSERT_EQ(d.stop(SIGTERM), 0);
  const auto second_dir = dir_ / "dep-bundle-22";
  const auto offline = run(ADHPACKD_PATH, {"import", second_dir.string(), "--data", (dir_ / "disk").string()});
  EXPECT_NE(offline.code, 0) << offline.err;
  EXPECT_NE(offline.err.find("No space left on device"), std::string::npos) << offline.err;
  fs::remove(filler);
  auto& after = start_on(dir_ / "disk", 1, {"--token-file", token_file.string()});
  const auto results = after.get_json("/v1/results")["items"];
  EXPECT_EQ(results.size(), 1u) << "the failed import stored a result";
  for (const auto& e : fs::directory_iterator(after.data() / "snapshots")) {
    if (!e.is_regular_file()) continue;
    EXPECT_EQ(e.file_size(), first.files.rbegin()->second.size()) << e.path() << " is not the first import's whole snapshot";
  }
  EXPECT_TRUE(fs::is_empty(after.data() / "snapshots" / ".staging"));
}

// What a kill -9 during an import leaves (snapshots of a batch that never committed, in staging; a
// committed batch killed before its files moved in; a run's snapshot whose result was never stored):
// a restart moves the committed one into place and removes the rest, so no id is reused with a
// stale file (18 files, 54 MB, were left and their ids reused).
TEST_F(ImportTest, ARestartSweepsWhatAKilledImportLeft) {
  auto& d = start_with_token();
  const bundle::Bundle genuine = deposition_bundle(dir_, 23);
  const auto r = http_request(d.port(), "POST", "/v1/import", bundle::to_wire(genuine).dump(), bearer());
  ASSERT_EQ(r.status, 200) << r.body.substr(0, 300);
  const auto id = json::parse(r.body)["jobs"][0]["id"].get<std::int64_t>();
  ASSERT_EQ(d.stop(SIGTERM), 0);
  const auto snaps = d.data() / "snapshots", staging = snaps / ".staging";
  fs::create_directories(staging);
  fs::rename(snaps / (std::to_string(id) + ".h5"), staging / (std::to_string(id) + ".h5"));  // committed, not moved
  std::ofstream(staging / "77.h5") << "an uncommitted batch's snapshot";
  std::ofstream(snaps / "78.h5") << "a run killed before its result was stored";
  std::ofstream(snaps / "79.h5.partial") << "half a file";
  auto& again = start_on(d.data(), 1, {"--token-file", (dir_ / "token").string()});
  EXPECT_TRUE(fs::exists(snaps / (std::to_string(id) + ".h5")));
  EXPECT_FALSE(fs::exists(staging / "77.h5"));
  EXPECT_FALSE(fs::exists(snaps / "78.h5"));
  EXPECT_FALSE(fs::exists(snaps / "79.h5.partial"));
  EXPECT_EQ(again.get("/v1/results/" + std::to_string(id) + "/packing").status, 200);
}

// A record of `b` rewritten by `edit`, its spec hash and the bundle's checksums redone (a forger's).
bundle::Bundle forged(bundle::Bundle b, const std::function<void(json&)>& edit) {
  std::string& lines = b.files[bundle::kRecordsFile];
  json r = json::parse(lines.substr(0, lines.find('\n')));
  edit(r);
  r["spec_hash"] = api::spec_hash(r["spec"], r["code_version"].get<std::string>());
  lines = r.dump() + "\n";
  for (auto& f : b.manifest["files"])
    if (f["path"] == bundle::kRecordsFile) f["bytes"] = lines.size(), f["sha256"] = bundle::sha256_hex(lines);
  return b;
}

// Imported results were trusted as if computed here (issue 37 item 6, in part): a spec the schema
// refuses (count 1e12), a result field of the wrong type ("settled": "yes" made /v1/mlp answer 500
// for everyone), a forged result for the canonical spec a colleague submits next (whose POST
// /v1/jobs then answered 200 with the forged job instead of running it), and a --force rerun
// skipped at import as "already there" with its label and submitter lost. An unsigned bundle's runs
// are kept as untrusted, with who imported it (signed ones: signing_test.cpp).
TEST_F(ImportTest, ImportedRecordsAreValidatedAndNeverStandInForARun) {
  auto& d = start_with_token();
  const bundle::Bundle genuine = collision_bundle();
  auto refused = [&](const bundle::Bundle& b, const std::string& says) {
    const auto r = http_request(d.port(), "POST", "/v1/import", bundle::to_wire(b).dump(), bearer());
    EXPECT_EQ(r.status, 422) << r.body.substr(0, 400);
    EXPECT_NE(r.body.find(says), std::string::npos) << r.body.substr(0, 600);
  };
  refused(forged(genuine, [](json& r) { r["spec"]["particles"]["count"] = 1e12; }), "/particles/count");
  refused(forged(genuine, [](json& r) { r["result"]["settled"] = "yes"; }), "'settled'");
  refused(forged(genuine, [](json& r) { r["result"]["phi"] = "0.2"; }), "'phi'");
  EXPECT_EQ(d.get_json("/v1/results")["items"].size(), 0u);
  EXPECT_EQ(d.get("/v1/mlp").status, 200);

  // The genuine run, and a rerun of the same spec (another finish time): both kept.
  bundle::Bundle two = genuine;
  {
    std::string& lines = two.files[bundle::kRecordsFile];
    json rerun = json::parse(lines.substr(0, lines.find('\n')));
    rerun["finished_at"] = "2026-12-01T00:00:09.000Z";
    rerun["label"] = "the --force rerun";
    lines += rerun.dump() + "\n";
    two.manifest["records"] = 2;
    for (auto& f : two.manifest["files"])
      if (f["path"] == bundle::kRecordsFile) f["bytes"] = lines.size(), f["sha256"] = bundle::sha256_hex(lines);
  }
  const auto r = http_request(d.port(), "POST", "/v1/import", bundle::to_wire(two).dump(), bearer());
  ASSERT_EQ(r.status, 200) << r.body.substr(0, 400);
  EXPECT_EQ(json::parse(r.body)["imported"], 2) << r.body;
  const auto imported = json::parse(r.body)["jobs"][0]["id"].get<std::int64_t>();
  const auto job = d.get_json("/v1/jobs/" + std::to_string(imported));
  EXPECT_EQ(job["origin"]["imported_by"], "shared-token") << job.dump();
  EXPECT_EQ(job["origin"]["trusted"], false);

  // The same canonical spec submitted here runs here: 202, a new job, not the imported one.
  const auto submitted = http_request(d.port(), "POST", "/v1/jobs", collision_spec(4).dump(), bearer());
  EXPECT_EQ(submitted.status, 202) << submitted.body.substr(0, 300);
  EXPECT_NE(json::parse(submitted.body)["id"].get<std::int64_t>(), imported);
}

TEST_F(ImportTest, DeeplyNestedRecordIsRefusedOfflineAndOverHttpWithoutACrash) {
  std::string body;
  const auto bundle_dir = deep_bundle(120000, body);
  // Offline: a clean refusal (exit 2, the admin commands' "refused"), not a signal (it was 139).
  const auto offline = run(ADHPACKD_PATH, {"import", bundle_dir.string(), "--data", (dir_ / "offline").string()});
  EXPECT_EQ(offline.code, 2) << offline.err;
  EXPECT_NE(offline.err.find("nested deeper than 64 levels"), std::string::npos) << offline.err;
  EXPECT_NE(offline.err.find("results.jsonl line 1"), std::string::npos) << offline.err;

  auto& d = start_with_token();
  const auto r = http_request(d.port(), "POST", "/v1/import", body, bearer());
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_NE(r.body.find("nested deeper than 64 levels"), std::string::npos) << r.body;
  EXPECT_EQ(d.get("/healthz").status, 200);  // still serving
  EXPECT_EQ(d.get_json("/v1/results")["items"].size(), 0u);
}

TEST_F(ImportTest, AnonymousImportIsRefusedBeforeItsBodyIsSent) {
  auto& d = start_with_token();
  // The head alone, announcing 200 MB: the answer comes without one byte of the body.
  const std::string answer = raw_request(d.port(), import_head(200u << 20, false));
  EXPECT_EQ(answer.rfind("HTTP/1.1 401", 0), 0u) << answer.substr(0, 400);
  EXPECT_NE(answer.find("write endpoints need"), std::string::npos) << answer.substr(0, 400);
  // A wrong token too.
  const std::string wrong = raw_request(d.port(), "POST /v1/import HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
                                                  "application/json\r\nAuthorization: Bearer nope\r\nContent-Length: "
                                                  "209715200\r\n\r\n");
  EXPECT_EQ(wrong.rfind("HTTP/1.1 401", 0), 0u) << wrong.substr(0, 400);
  // A foreign Origin is refused from the headers as well.
  const std::string cross = raw_request(d.port(), "POST /v1/import HTTP/1.1\r\nHost: 127.0.0.1\r\nOrigin: "
                                                  "http://evil.example\r\nContent-Length: 209715200\r\n\r\n");
  EXPECT_EQ(cross.rfind("HTTP/1.1 403", 0), 0u) << cross.substr(0, 400);
}

TEST_F(ImportTest, OneLimitByContentLengthOrChunkedAndSaidTruly) {
  auto& d = start_with_token();
  const bundle::Bundle b = collision_bundle();
  // 1.5 MB: the wire form padded with whitespace, which JSON ignores (a bundle with snapshots is
  // this size and more).
  const std::string body = "{" + std::string(1500000, ' ') + bundle::to_wire(b).dump().substr(1);
  ASSERT_GT(body.size(), lim::kMaxBodyBytes);
  const auto r = http_request(d.port(), "POST", "/v1/import", body, bearer());  // sent with Content-Length
  ASSERT_EQ(r.status, 200) << r.body.substr(0, 400);
  EXPECT_EQ(json::parse(r.body)["imported"], 1);

  const std::string over = raw_request(d.port(), import_head(lim::kMaxImportBodyBytes + 1, true));
  EXPECT_EQ(over.rfind("HTTP/1.1 413", 0), 0u) << over.substr(0, 400);
  EXPECT_NE(over.find(std::to_string(lim::kMaxImportBodyBytes) + " bytes"), std::string::npos) << over.substr(0, 600);
  // Another route keeps its own 1 MiB, and says that one.
  const std::string job = raw_request(d.port(), "POST /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
                                                 "application/json\r\nContent-Length: 2000000\r\n\r\n");
  EXPECT_EQ(job.rfind("HTTP/1.1 413", 0), 0u) << job.substr(0, 400);
  EXPECT_NE(job.find(std::to_string(lim::kMaxBodyBytes) + " bytes"), std::string::npos) << job.substr(0, 600);
  // Chunked, over the limit: the same 413 and the same number (sent as one oversized chunk).
  std::ostringstream hex;
  hex << std::hex << (lim::kMaxImportBodyBytes + 1);
  const std::string chunked = raw_request(d.port(), "POST /v1/import HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
                                                     "application/json\r\nAuthorization: Bearer " +
                                                         std::string(kToken) + "\r\nTransfer-Encoding: chunked\r\n\r\n" +
                                                         hex.str() + "\r\n");
  EXPECT_EQ(chunked.rfind("HTTP/1.1 413", 0), 0u) << chunked.substr(0, 400);
  EXPECT_NE(chunked.find(std::to_string(lim::kMaxImportBodyBytes) + " bytes"), std::string::npos);
}

TEST_F(ImportTest, TheBodyStreamsToAFileAndAtMostTwoAtOnce) {
  auto& d = start_with_token();
  // 64 MiB that is not JSON from byte 14 on: read from its file, the parse stops there and the
  // rest never reaches memory; buffered, the body alone added 64 MiB to the daemon's peak.
  const std::size_t junk = 64u << 20;
  const std::string body = "{\"manifest\": x" + std::string(junk, 'x');
  const std::size_t before = peak_rss_bytes(d.pid());
  ASSERT_GT(before, 0u);
  const auto r = http_request(d.port(), "POST", "/v1/import", body, bearer());
  EXPECT_EQ(r.status, 400) << r.body.substr(0, 400);
  EXPECT_NE(r.body.find("invalid-json"), std::string::npos) << r.body.substr(0, 400);
  const std::size_t after = peak_rss_bytes(d.pid());
  // Under AddressSanitizer freed memory sits in its quarantine (256 MB by default), so the peak
  // follows what was allocated and freed, not what was held: the figure says nothing there.
  if (!kAddressSanitizer) {
    EXPECT_LT(after - before, junk / 4) << "peak RSS " << before << " -> " << after << " bytes";
  }
  EXPECT_TRUE(fs::is_empty(d.data() / "uploads"));  // the file is gone once answered

  // Two uploads in flight (heads sent, bodies not yet): a third is turned away, with Retry-After.
  OpenUpload one(d.port(), import_head(1000, true) + "{"), two(d.port(), import_head(1000, true) + "{");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  auto streaming = [&] { return std::distance(fs::directory_iterator(d.data() / "uploads"), fs::directory_iterator{}); };
  while (streaming() < 2 && std::chrono::steady_clock::now() < deadline)  // both admitted: their files exist
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ(streaming(), 2);
  const std::string third = raw_request(d.port(), import_head(1000, true));
  EXPECT_EQ(third.rfind("HTTP/1.1 503", 0), 0u) << third.substr(0, 400);
  EXPECT_NE(third.find("Retry-After"), std::string::npos);
  one.socket.close();
  two.socket.close();
}

}  // namespace
}  // namespace adh::test
