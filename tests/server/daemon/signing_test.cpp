// Signed bundles against a real `adhpackd` on a loopback port and the real command line (issue 37
// item 6): `adhpackd key generate|show|trust|untrust|list`, `adhpackd run --out --data` signing
// with the data directory's key, and what an import makes of a signature:
// - a bundle signed by a key the ledger trusts is stored with origin.trusted true and signed_by
//   the key's name, over HTTP and offline (and is not kept out by an untrusted copy imported first);
// - signed by a key it does not trust, or unsigned: stored as before, untrusted (signed_by null,
//   signer_fingerprint the key's fingerprint or null);
// - a signature that does not verify (one hex digit of a file's SHA-256 changed in the manifest,
//   a forged record with its checksum redone), or a signature member that is malformed (wrong
//   type, wrong key length, base64 garbage, a megabyte of signature): 422 invalid-signature at
//   /manifest/signature..., offline exit 2, nothing imported, the daemon still serving.
#include "tests/server/daemon/daemon_fixture.hpp"
#include "tests/support/sqlite_query.hpp"

#include "bundle/bundle.hpp"
#include "bundle/signature.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/stat.h>

#include <fstream>
#include <functional>

namespace adh::test {
namespace {
using nlohmann::json;
namespace fs = std::filesystem;

constexpr const char* kToken = "signing-test-token";

std::map<std::string, std::string> bearer() { return {{"Authorization", std::string("Bearer ") + kToken}}; }

// The value of `name` in `adhpackd key show`'s "name<TAB>value" lines.
std::string field(const std::string& out, const std::string& name) {
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind(name + "\t", 0) == 0) return line.substr(name.size() + 1);
  return {};
}

class SigningTest : public DaemonFixture {
 protected:
  Daemon& start_with_token(const fs::path& data) {
    const auto token_file = dir_ / "token";
    std::ofstream(token_file) << kToken << "\n";
    fs::permissions(token_file, fs::perms::owner_read | fs::perms::owner_write);
    return start_on(data, 1, {"--token-file", token_file.string()});
  }
  // `adhpackd key generate` in a new directory; returns the public key it printed.
  std::string make_lab_key(const fs::path& lab) {
    fs::create_directories(lab);
    const auto r = run(ADHPACKD_PATH, {"key", "generate", "--data", lab.string()});
    EXPECT_EQ(r.code, 0) << r.err;
    return field(r.out, "public_key");
  }
  // One collision run written by `adhpackd run --out`, signed with `lab`'s key when given.
  bundle::Bundle run_bundle(const std::string& name, const fs::path& lab = {}, int seed = 4) {
    const auto spec = dir_ / (name + ".json");
    std::ofstream(spec) << collision_spec(seed).dump();
    std::vector<std::string> args{"run", spec.string(), "--out", (dir_ / name).string()};
    if (!lab.empty()) args.insert(args.end(), {"--data", lab.string()});
    const auto r = run(ADHPACKD_PATH, args);
    EXPECT_EQ(r.code, 0) << r.err;
    return bundle::read_bundle(dir_ / name);
  }
  HttpResult post_import(const Daemon& d, const bundle::Bundle& b) {
    return http_request(d.port(), "POST", "/v1/import", bundle::to_wire(b).dump(), bearer());
  }
  HttpResult post_import(const Daemon& d, const json& wire) {
    return http_request(d.port(), "POST", "/v1/import", wire.dump(), bearer());
  }
  // The origin of the job an import created first.
  json imported_origin(const Daemon& d, const HttpResult& r) {
    EXPECT_EQ(r.status, 200) << r.body.substr(0, 600);
    const json summary = json::parse(r.body);
    EXPECT_EQ(summary["imported"], 1) << r.body;
    return d.get_json("/v1/jobs/" + std::to_string(summary["jobs"][0]["id"].get<std::int64_t>()))["origin"];
  }
  RunResult key(const fs::path& data, std::vector<std::string> args) {
    args.insert(args.begin(), "key");
    args.insert(args.end(), {"--data", data.string()});
    return run(ADHPACKD_PATH, args);
  }
  static std::size_t stored_results(const fs::path& data) {
    return std::stoul(sql_one(data / "adhpack.sqlite", "SELECT COUNT(*) FROM results"));
  }
};

// A bundle whose manifest is edited after signing: one hex digit of a file's SHA-256.
bundle::Bundle with_hash_digit_changed(bundle::Bundle b) {
  std::string& hash = b.manifest["files"][0]["sha256"].get_ref<std::string&>();
  hash[7] = hash[7] == 'f' ? 'e' : 'f';
  return b;
}

TEST_F(SigningTest, KeyGenerateShowTrustUntrustAndList) {
  const auto lab = dir_ / "lab";
  const std::string pub = make_lab_key(lab);
  ASSERT_EQ(bundle::decode_public_key(pub).size(), 32u);
  struct stat st {};
  ASSERT_EQ(::stat((lab / "signing-key.pem").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(slurp(lab / "signing-key.pub"), pub + "\n");

  // A second generate refuses and leaves the key as it was.
  const std::string pem = slurp(lab / "signing-key.pem");
  const auto again = run(ADHPACKD_PATH, {"key", "generate", "--data", lab.string()});
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.err.find("already has a signing key"), std::string::npos) << again.err;
  EXPECT_EQ(slurp(lab / "signing-key.pem"), pem);

  const auto shown = key(lab, {"show"});
  ASSERT_EQ(shown.code, 0) << shown.err;
  EXPECT_EQ(field(shown.out, "public_key"), pub);
  EXPECT_EQ(field(shown.out, "fingerprint"), bundle::key_fingerprint(bundle::decode_public_key(pub)));
  EXPECT_EQ(field(shown.out, "fingerprint").size(), 16u);
  EXPECT_EQ(key(dir_ / "nokey", {"show"}).code, 1);

  // A key readable by others is refused where it would be used.
  fs::permissions(lab / "signing-key.pem", fs::perms::group_read, fs::perm_options::add);
  const auto open = key(lab, {"show"});
  EXPECT_EQ(open.code, 1);
  EXPECT_NE(open.err.find("chmod 600"), std::string::npos) << open.err;
  fs::permissions(lab / "signing-key.pem", fs::perms::group_read, fs::perm_options::remove);

  // The trust list lives in the ledger, written beside the serving daemon.
  const auto data = dir_ / "data";
  auto& d = start_with_token(data);
  const auto trusted = key(data, {"trust", "lab-b", pub});
  ASSERT_EQ(trusted.code, 0) << trusted.err;
  EXPECT_EQ(trusted.out, bundle::key_fingerprint(bundle::decode_public_key(pub)) + "\n");
  EXPECT_EQ(key(data, {"trust", "lab-b", make_lab_key(dir_ / "lab2")}).code, 1);  // the name is taken
  const auto twice = key(data, {"trust", "lab-c", pub});                           // the key is trusted already
  EXPECT_EQ(twice.code, 1);
  EXPECT_NE(twice.err.find("'lab-b'"), std::string::npos) << twice.err;
  EXPECT_EQ(key(data, {"trust", "lab c", pub}).code, 2);
  EXPECT_EQ(key(data, {"trust", "lab-d", pub.substr(0, 40)}).code, 2);
  EXPECT_EQ(key(data, {"trust", "lab-d", bundle::base64_encode(std::string(31, 'x'))}).code, 2);
  EXPECT_EQ(key(data, {"trust", "lab-d", "not base64 at all"}).code, 2);
  EXPECT_EQ(key(data, {"untrust", "nobody"}).code, 1);

  auto listed = key(data, {"list"});
  ASSERT_EQ(listed.code, 0) << listed.err;
  EXPECT_NE(listed.out.find("lab-b\ttrusted\t" + field(shown.out, "fingerprint") + "\t" + pub), std::string::npos) << listed.out;
  ASSERT_EQ(key(data, {"untrust", "lab-b"}).code, 0);
  listed = key(data, {"list"});
  EXPECT_NE(listed.out.find("lab-b\tuntrusted\t"), std::string::npos) << listed.out;
  // Trusted again under the same name: a new entry, the old one kept.
  ASSERT_EQ(key(data, {"trust", "lab-b", pub}).code, 0);
  listed = key(data, {"list"});
  EXPECT_NE(listed.out.find("lab-b\ttrusted\t"), std::string::npos) << listed.out;
  EXPECT_NE(listed.out.find("lab-b\tuntrusted\t"), std::string::npos) << listed.out;
  const auto log = run(ADHPACKD_PATH, {"token", "log", "--data", data.string()});
  EXPECT_NE(log.out.find("\tkey trust\tlab-b " + field(shown.out, "fingerprint")), std::string::npos) << log.out;
  EXPECT_NE(log.out.find("\tkey untrust\tlab-b "), std::string::npos) << log.out;
  EXPECT_EQ(d.get("/healthz").status, 200);
}

TEST_F(SigningTest, RunOutSignsWithTheDataDirectorysKeyAndRefusesAnOpenKeyBeforeRunning) {
  const auto lab = dir_ / "lab";
  const std::string pub = make_lab_key(lab);
  const bundle::Bundle b = run_bundle("signed", lab);
  ASSERT_TRUE(b.signer);
  EXPECT_EQ(b.signer->public_key, pub);
  EXPECT_EQ(b.manifest["signature"]["algorithm"], "ed25519");

  // No key there: written unsigned, and said so.
  const auto spec = dir_ / "signed.json";
  const auto unsigned_run = run(ADHPACKD_PATH, {"run", spec.string(), "--out", (dir_ / "u").string(), "--data", (dir_ / "none").string()});
  EXPECT_EQ(unsigned_run.code, 0) << unsigned_run.err;
  EXPECT_NE(unsigned_run.err.find("unsigned"), std::string::npos) << unsigned_run.err;
  EXPECT_FALSE(bundle::read_bundle(dir_ / "u").signer);

  // A key others can read: refused before the run (exit 2, no bundle).
  fs::permissions(lab / "signing-key.pem", fs::perms::others_read, fs::perm_options::add);
  const auto refused = run(ADHPACKD_PATH, {"run", spec.string(), "--out", (dir_ / "x").string(), "--data", lab.string()});
  EXPECT_EQ(refused.code, 2) << refused.err;
  EXPECT_NE(refused.err.find("open to group or others"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(dir_ / "x"));
  // --data without --out is a usage error.
  EXPECT_EQ(run(ADHPACKD_PATH, {"run", spec.string(), "--data", lab.string()}).code, 2);
}

TEST_F(SigningTest, ASignedBundleFromATrustedKeyImportsAsTrustedOverHttpAndOffline) {
  const auto lab = dir_ / "lab-b";
  const std::string pub = make_lab_key(lab);
  const std::string fingerprint = bundle::key_fingerprint(bundle::decode_public_key(pub));
  const bundle::Bundle b = run_bundle("signed", lab);

  // Over HTTP, trusted while the daemon serves.
  const auto data = dir_ / "data";
  auto& d = start_with_token(data);
  ASSERT_EQ(key(data, {"trust", "lab-b", pub}).code, 0);
  const json origin = imported_origin(d, post_import(d, b));
  EXPECT_EQ(origin["trusted"], true) << origin.dump();
  EXPECT_EQ(origin["signed_by"], "lab-b");
  EXPECT_EQ(origin["signer_fingerprint"], fingerprint);
  // Trusted, it still never stands in for a run here: the same spec submitted runs.
  const auto submitted = http_request(d.port(), "POST", "/v1/jobs", collision_spec(4).dump(), bearer());
  EXPECT_EQ(submitted.status, 202) << submitted.body.substr(0, 300);

  // Offline: first before the key is trusted (untrusted, with the fingerprint), then after it:
  // the untrusted copy does not keep the trusted one out.
  const auto offline = dir_ / "offline";
  auto imported = run(ADHPACKD_PATH, {"import", (dir_ / "signed").string(), "--data", offline.string()});
  ASSERT_EQ(imported.code, 0) << imported.err;
  ASSERT_EQ(key(offline, {"trust", "lab-b", pub}).code, 0);
  imported = run(ADHPACKD_PATH, {"import", (dir_ / "signed").string(), "--data", offline.string()});
  ASSERT_EQ(imported.code, 0) << imported.err;
  EXPECT_EQ(json::parse(imported.out)["imported"], 1) << imported.out;
  const std::string db = (offline / "adhpack.sqlite").string();
  EXPECT_EQ(sql_one(db, "SELECT json_extract(origin, '$.trusted') || ' ' || IFNULL(json_extract(origin, '$.signed_by'), 'null') "
                        "|| ' ' || json_extract(origin, '$.signer_fingerprint') || ' ' || json_extract(origin, '$.imported_by') "
                        "FROM jobs ORDER BY id"),
            "0 null " + fingerprint + " adhpackd import (offline)\n1 lab-b " + fingerprint + " adhpackd import (offline)");
  // A third import of it adds nothing: the trusted copy is there.
  imported = run(ADHPACKD_PATH, {"import", (dir_ / "signed").string(), "--data", offline.string()});
  EXPECT_EQ(json::parse(imported.out)["imported"], 0) << imported.out;
}

TEST_F(SigningTest, AnUntrustedKeyOrNoSignatureImportsAsUntrusted) {
  const auto lab = dir_ / "lab-b";
  const std::string pub = make_lab_key(lab);
  const auto data = dir_ / "data";
  auto& d = start_with_token(data);

  // Signed by a key this ledger does not trust.
  json origin = imported_origin(d, post_import(d, run_bundle("signed", lab, 4)));
  EXPECT_EQ(origin["trusted"], false) << origin.dump();
  EXPECT_TRUE(origin["signed_by"].is_null());
  EXPECT_EQ(origin["signer_fingerprint"], bundle::key_fingerprint(bundle::decode_public_key(pub)));

  // Unsigned.
  origin = imported_origin(d, post_import(d, run_bundle("unsigned", {}, 5)));
  EXPECT_EQ(origin["trusted"], false) << origin.dump();
  EXPECT_TRUE(origin["signed_by"].is_null());
  EXPECT_TRUE(origin["signer_fingerprint"].is_null());

  // Trusted, then untrusted again: its next bundle is untrusted.
  ASSERT_EQ(key(data, {"trust", "lab-b", pub}).code, 0);
  ASSERT_EQ(key(data, {"untrust", "lab-b"}).code, 0);
  origin = imported_origin(d, post_import(d, run_bundle("later", lab, 6)));
  EXPECT_EQ(origin["trusted"], false) << origin.dump();
  EXPECT_TRUE(origin["signed_by"].is_null());
}

TEST_F(SigningTest, ASignatureThatDoesNotVerifyIsRefusedWholeAndNothingIsImported) {
  const auto lab = dir_ / "lab-b";
  const std::string pub = make_lab_key(lab);
  const bundle::Bundle b = run_bundle("signed", lab);
  const auto data = dir_ / "data";
  auto& d = start_with_token(data);
  ASSERT_EQ(key(data, {"trust", "lab-b", pub}).code, 0);

  auto refused = [&](const bundle::Bundle& bad, const char* what) {
    const auto r = post_import(d, bad);
    EXPECT_EQ(r.status, 422) << what << ": " << r.body.substr(0, 600);
    const json p = json::parse(r.body);
    EXPECT_EQ(p["type"], "https://adhpack.dev/problems/invalid-signature") << what << ": " << r.body;
    EXPECT_EQ(p["errors"][0]["pointer"], "/manifest/signature") << what << ": " << r.body;
    EXPECT_NE(p["detail"].get<std::string>().find("the manifest's signature does not verify"), std::string::npos) << r.body;
    EXPECT_NE(p["detail"].get<std::string>().find("nothing was imported"), std::string::npos) << r.body;
  };
  // One hex digit of the file's SHA-256 in the manifest.
  refused(with_hash_digit_changed(b), "a changed hash");
  // A forged record with its size and checksum redone, as a forger without the key would.
  bundle::Bundle forged = b;
  {
    std::string& lines = forged.files[bundle::kRecordsFile];
    json r = json::parse(lines.substr(0, lines.find('\n')));
    r["result"]["restitution"] = 0.99;
    lines = r.dump() + "\n";
    forged.manifest["files"][0]["bytes"] = lines.size();
    forged.manifest["files"][0]["sha256"] = bundle::sha256_hex(lines);
  }
  refused(forged, "a forged record");
  // Another lab's key named on it, the signature left as it was.
  bundle::Bundle other = b;
  other.manifest["signature"]["public_key"] = bundle::SigningKey::generate().public_key_base64();
  refused(other, "another key");
  EXPECT_EQ(d.get_json("/v1/results")["items"].size(), 0u);
  EXPECT_EQ(stored_results(data), 0u);

  // Offline: the same refusal, exit 2, nothing imported.
  const auto tampered_dir = dir_ / "tampered";
  fs::copy(dir_ / "signed", tampered_dir, fs::copy_options::recursive);
  std::ofstream(tampered_dir / bundle::kManifestFile, std::ios::trunc) << with_hash_digit_changed(b).manifest.dump(2);
  const auto offline = dir_ / "offline";
  const auto r = run(ADHPACKD_PATH, {"import", tampered_dir.string(), "--data", offline.string()});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("the manifest's signature does not verify"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nothing was imported"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(offline / "adhpack.sqlite") && stored_results(offline) != 0);
}

// Hostile signature members over HTTP: each a clear 422 naming the member, never a crash or a 500.
TEST_F(SigningTest, HostileSignatureMembersAreRefusedWithoutACrash) {
  const auto lab = dir_ / "lab-b";
  make_lab_key(lab);
  const json wire = bundle::to_wire(run_bundle("signed", lab));
  const std::string sig = wire["manifest"]["signature"]["signature"];
  auto& d = start_with_token(dir_ / "data");
  struct Case {
    const char* name;
    std::function<void(json&)> edit;
    const char* pointer;
  };
  const std::vector<Case> cases{
      {"null", [](json& s) { s = nullptr; }, "/manifest/signature"},
      {"a string", [&](json& s) { s = sig; }, "/manifest/signature"},
      {"an array", [](json& s) { s = json::array({1, 2, 3}); }, "/manifest/signature"},
      {"a nested object", [](json& s) { s = {{"algorithm", {{"a", {{"b", {{"c", 1}}}}}}}}; }, "/manifest/signature/algorithm"},
      {"a key of 31 bytes", [](json& s) { s["public_key"] = bundle::base64_encode(std::string(31, 'k')); }, "/manifest/signature/public_key"},
      {"a key of 64 bytes", [](json& s) { s["public_key"] = bundle::base64_encode(std::string(64, 'k')); }, "/manifest/signature/public_key"},
      {"a key of garbage", [](json& s) { s["public_key"] = "%%%%garbage%%%%"; }, "/manifest/signature/public_key"},
      {"a key that is a number", [](json& s) { s["public_key"] = 12345; }, "/manifest/signature/public_key"},
      {"a signature of garbage", [](json& s) { s["signature"] = "@@@@"; }, "/manifest/signature/signature"},
      {"a megabyte of signature", [](json& s) { s["signature"] = bundle::base64_encode(std::string(1 << 20, 's')); }, "/manifest/signature/signature"},
      {"another algorithm", [](json& s) { s["algorithm"] = "none"; }, "/manifest/signature/algorithm"},
      {"an unknown member", [](json& s) { s["trusted"] = true; }, "/manifest/signature"},
  };
  for (const auto& c : cases) {
    json w = wire;
    c.edit(w["manifest"]["signature"]);
    const auto r = post_import(d, w);
    EXPECT_EQ(r.status, 422) << c.name << ": " << r.body.substr(0, 400);
    const json p = json::parse(r.body);
    EXPECT_EQ(p["type"], "https://adhpack.dev/problems/invalid-signature") << c.name << ": " << r.body.substr(0, 400);
    EXPECT_EQ(p["errors"][0]["pointer"], c.pointer) << c.name << ": " << r.body.substr(0, 400);
    EXPECT_EQ(p["detail"].get<std::string>().rfind("the manifest's signature", 0), 0u) << c.name << ": " << r.body.substr(0, 400);
  }
  EXPECT_EQ(d.get("/healthz").status, 200);
  EXPECT_EQ(d.get_json("/v1/results")["items"].size(), 0u);
}

}  // namespace
}  // namespace adh::test
