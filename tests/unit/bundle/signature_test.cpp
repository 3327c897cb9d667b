// Signed bundles (common/bundle/signature.hpp): the canonical bytes, a sign/verify round trip on
// disk and on the wire, a manifest changed by one hex digit of one file's SHA-256, another key's
// signature, and a table of hostile signature members, each refused as a SignatureError that
// names the member (never another exception, never a crash).
#include "bundle/bundle.hpp"
#include "bundle/signature.hpp"
#include "tests/support/scratch.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <functional>

namespace adh::bundle {
namespace {
using nlohmann::json;
namespace fs = std::filesystem;

std::string unhex(const std::string& hex) {
  std::string out;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2) out += static_cast<char>(std::stoi(hex.substr(i, 2), nullptr, 16));
  return out;
}

json one_record() {
  return {{"spec", {{"scene", "collision"}}},
          {"spec_hash", std::string(64, 'a')},
          {"code_version", "test"},
          {"seed", 1},
          {"scene", "collision"},
          {"result", {{"restitution", 0.5}}},
          {"created_at", "2026-12-01T00:00:00.000Z"},
          {"finished_at", "2026-12-01T00:00:01.000Z"},
          {"snapshot", nullptr}};
}

// A signed bundle of one record and one snapshot, written and read back.
struct SignedBundle {
  adh::test::TempDir dir{"bundle-signature"};
  SigningKey key = SigningKey::generate();
  fs::path path = dir.path / "b";
  SignedBundle() {
    json r = one_record();
    r["snapshot"] = "snapshots/1.h5";
    write_bundle(path, {"test", "test"}, {r}, {{"snapshots/1.h5", std::string("\x89HDF not really", 15)}}, &key);
  }
  json manifest() const { return json::parse(adh::test::slurp(path / kManifestFile)); }
  void write_manifest(const json& m) const { std::ofstream(path / kManifestFile, std::ios::trunc) << m.dump(2); }
};

TEST(BundleSignature, TheCanonicalFormIsCompactSortedAndLeavesTheSignatureOut) {
  const json m = json::parse(R"({"b": 1, "a": "x\n\u00e9\u0001", "signature": {"algorithm": "ed25519"}, "c": [2.5, -0.0, 1e300]})");
  EXPECT_EQ(canonical_manifest(m), "{\"a\":\"x\\n\xc3\xa9\\u0001\",\"b\":1,\"c\":[2.5,-0.0,1e+300]}");
  EXPECT_EQ(signed_message(m), std::string(kSignatureContext) + canonical_manifest(m));
  // Its own text reads back to the same canonical form (what a verifier recomputes).
  EXPECT_EQ(canonical_manifest(json::parse(canonical_manifest(m))), canonical_manifest(m));
  EXPECT_THROW(canonical_manifest(json::array()), BundleError);
  EXPECT_THROW(canonical_manifest(json{{"host", std::string("\xff\xfe")}}), BundleError);
}

// RFC 8032 section 7.1, TEST 1 (the empty message): OpenSSL's Ed25519 is the standard one.
TEST(BundleSignature, VerifiesRfc8032TestVectorOne) {
  const std::string pub = unhex("d75a980182b10ab7d54bfed3c964073a0ee172f3daa62325af021a68f707511a");
  const std::string sig = unhex(
      "e5564300c360ac729086e2cc806e828a84877f1eb8e5d974d873e065224901555fb8821590a33bacc61e39701cf9b46bd25bf5f0595bbe24655141438e7a100b");
  EXPECT_TRUE(ed25519_verify(pub, "", sig));
  EXPECT_FALSE(ed25519_verify(pub, "x", sig));
  EXPECT_FALSE(ed25519_verify(pub.substr(1), "", sig));
  EXPECT_FALSE(ed25519_verify(pub, "", sig.substr(1)));
}

TEST(BundleSignature, AKeyReadsBackFromItsPemAndNamesItselfByFingerprint) {
  const SigningKey k = SigningKey::generate();
  const std::string pem = k.private_pem();
  EXPECT_NE(pem.find("-----BEGIN PRIVATE KEY-----"), std::string::npos);
  const SigningKey back = SigningKey::from_pem(pem);
  EXPECT_EQ(back.public_key_raw(), k.public_key_raw());
  EXPECT_EQ(k.public_key_raw().size(), kPublicKeyBytes);
  EXPECT_EQ(decode_public_key(k.public_key_base64()), k.public_key_raw());
  const std::string fp = key_fingerprint(k.public_key_raw());
  EXPECT_EQ(fp.size(), 16u);
  EXPECT_EQ(fp, sha256_hex(k.public_key_raw()).substr(0, 16));
  EXPECT_NE(fp, key_fingerprint(SigningKey::generate().public_key_raw()));
  EXPECT_THROW(SigningKey::from_pem("not a key"), BundleError);
  EXPECT_THROW(SigningKey::from_pem(""), BundleError);
}

TEST(BundleSignature, ASignedBundleVerifiesOnDiskAndOnTheWireWhateverTheManifestsLayout) {
  SignedBundle s;
  const Bundle b = read_bundle(s.path);
  ASSERT_TRUE(b.signer);
  EXPECT_EQ(b.signer->public_key, s.key.public_key_base64());
  EXPECT_EQ(b.signer->fingerprint, key_fingerprint(s.key.public_key_raw()));
  EXPECT_EQ(b.manifest[kSignatureMember]["algorithm"], "ed25519");
  EXPECT_EQ(b.manifest[kSignatureMember]["public_key"], s.key.public_key_base64());

  const Bundle wired = from_wire(json::parse(to_wire(b).dump()));
  ASSERT_TRUE(wired.signer);
  EXPECT_EQ(wired.signer->fingerprint, b.signer->fingerprint);

  // The same manifest laid out otherwise (members reordered in the text, other indentation).
  const std::string relaid = s.manifest().dump(7);
  std::ofstream(s.path / kManifestFile, std::ios::trunc) << relaid;
  EXPECT_TRUE(read_bundle(s.path).signer);

  // Unsigned: no signer, and read as before.
  adh::test::TempDir dir("bundle-unsigned");
  write_bundle(dir.path / "u", {"test", "test"}, {one_record()}, {});
  const Bundle u = read_bundle(dir.path / "u");
  EXPECT_FALSE(u.signer);
  EXPECT_FALSE(u.manifest.contains(kSignatureMember));
}

TEST(BundleSignature, OneHexDigitOfAFileHashChangedFailsVerification) {
  SignedBundle s;
  json m = s.manifest();
  std::string& hash = m["files"][0]["sha256"].get_ref<std::string&>();
  hash[10] = hash[10] == '0' ? '1' : '0';
  try {
    (void)verify_manifest_signature(m);
    ADD_FAILURE() << "a changed manifest verified";
  } catch (const SignatureError& e) {
    EXPECT_EQ(e.pointer(), "/signature");
    EXPECT_NE(std::string(e.what()).find("does not verify"), std::string::npos) << e.what();
  }
  // On disk it is refused as a signature that fails, before the file's checksum is looked at.
  s.write_manifest(m);
  try {
    (void)read_bundle(s.path);
    ADD_FAILURE() << "a changed signed bundle was read";
  } catch (const SignatureError& e) {
    EXPECT_NE(std::string(e.what()).find("the manifest's signature does not verify"), std::string::npos) << e.what();
  }
  // Any other member changed, added or removed fails too.
  for (const auto& edit : std::vector<std::function<void(json&)>>{
           [](json& j) { j["records"] = 2; },
           [](json& j) { j["host"] = "elsewhere"; },
           [](json& j) { j["extra"] = true; },
           [](json& j) { j.erase("source"); },
           [](json& j) { j["files"][0]["bytes"] = j["files"][0]["bytes"].get<std::uint64_t>() + 1; }}) {
    json e = s.manifest();
    edit(e);
    EXPECT_THROW((void)verify_manifest_signature(e), SignatureError) << e.dump();
  }
}

TEST(BundleSignature, AnotherKeysNameOnTheSignatureFailsVerification) {
  SignedBundle s;
  json m = s.manifest();
  m[kSignatureMember]["public_key"] = SigningKey::generate().public_key_base64();
  EXPECT_THROW((void)verify_manifest_signature(m), SignatureError);
  // Re-signed by another key, it verifies as that key's (whether that key is trusted is the importer's question).
  const SigningKey other = SigningKey::generate();
  sign_manifest(m, other);
  const auto signer = verify_manifest_signature(m);
  ASSERT_TRUE(signer);
  EXPECT_EQ(signer->fingerprint, key_fingerprint(other.public_key_raw()));
}

TEST(BundleSignature, HostileSignatureMembersAreRefusedNamingTheMember) {
  SignedBundle s;
  const json genuine = s.manifest();
  const Bundle base = read_bundle(s.path);
  const std::string pub = genuine[kSignatureMember]["public_key"];
  const std::string sig = genuine[kSignatureMember]["signature"];
  std::string bad_bits = pub;  // the last character before the padding, with padding bits set
  bad_bits[bad_bits.size() - 2] = bad_bits[bad_bits.size() - 2] == 'B' ? 'C' : 'B';
  struct Case {
    const char* name;
    std::function<void(json&)> edit;
    const char* pointer;
  };
  const std::vector<Case> cases{
      {"null", [](json& j) { j = nullptr; }, "/signature"},
      {"a string", [&](json& j) { j = sig; }, "/signature"},
      {"a number", [](json& j) { j = 7; }, "/signature"},
      {"an array", [&](json& j) { j = json::array({"ed25519", pub, sig}); }, "/signature"},
      {"empty object", [](json& j) { j = json::object(); }, "/signature/algorithm"},
      {"extra member", [](json& j) { j["comment"] = "hi"; }, "/signature"},
      {"no public key", [](json& j) { j.erase("public_key"); }, "/signature/public_key"},
      {"algorithm of another type", [](json& j) { j["algorithm"] = 25519; }, "/signature/algorithm"},
      {"another algorithm", [](json& j) { j["algorithm"] = "rsa-sha256"; }, "/signature/algorithm"},
      {"upper-case algorithm", [](json& j) { j["algorithm"] = "ED25519"; }, "/signature/algorithm"},
      {"public key an object", [](json& j) { j["public_key"] = json::object(); }, "/signature/public_key"},
      {"public key 31 bytes", [&](json& j) { j["public_key"] = base64_encode(std::string(31, 'k')); }, "/signature/public_key"},
      {"public key 33 bytes", [&](json& j) { j["public_key"] = base64_encode(std::string(33, 'k')); }, "/signature/public_key"},
      {"public key empty", [](json& j) { j["public_key"] = ""; }, "/signature/public_key"},
      {"public key garbage", [](json& j) { j["public_key"] = "!!!!not*base64$$$$$$$$$$$$$$$$$$$$$$$$$$$$"; }, "/signature/public_key"},
      {"public key with a newline", [&](json& j) { j["public_key"] = pub.substr(0, 20) + "\n" + pub.substr(20); }, "/signature/public_key"},
      {"public key with padding bits", [&](json& j) { j["public_key"] = bad_bits; }, "/signature/public_key"},
      {"public key unpadded", [&](json& j) { j["public_key"] = pub.substr(0, pub.size() - 1); }, "/signature/public_key"},
      {"public key with NUL", [&](json& j) { j["public_key"] = pub.substr(0, 4) + std::string(1, '\0') + pub.substr(5); }, "/signature/public_key"},
      {"signature 63 bytes", [](json& j) { j["signature"] = base64_encode(std::string(63, 's')); }, "/signature/signature"},
      {"signature a megabyte", [](json& j) { j["signature"] = base64_encode(std::string(1 << 20, 's')); }, "/signature/signature"},
      {"signature garbage", [](json& j) { j["signature"] = "====" + std::string(84, '='); }, "/signature/signature"},
      {"signature of zeros", [](json& j) { j["signature"] = base64_encode(std::string(64, '\0')); }, "/signature"},
      {"signature false", [](json& j) { j["signature"] = false; }, "/signature/signature"},
  };
  for (const auto& c : cases) {
    json m = genuine;
    c.edit(m[kSignatureMember]);
    try {
      (void)verify_manifest_signature(m);
      ADD_FAILURE() << c.name << ": accepted";
    } catch (const SignatureError& e) {
      EXPECT_EQ(e.pointer(), c.pointer) << c.name << ": " << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("the manifest's signature", 0), 0u) << c.name << ": " << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << c.name << ": " << e.what() << " is not a SignatureError";
    }
    // The same through the wire form (what POST /v1/import reads).
    Bundle b = base;
    b.manifest = m;
    EXPECT_THROW((void)from_wire(to_wire(b)), SignatureError) << c.name;
  }
  // A manifest with text that is not UTF-8 cannot be checked: refused, not a type error.
  json m = genuine;
  m["host"] = std::string("lab\xff");
  EXPECT_THROW((void)verify_manifest_signature(m), SignatureError);
  // The genuine one still verifies.
  EXPECT_TRUE(verify_manifest_signature(genuine));
}

}  // namespace
}  // namespace adh::bundle
