// https between the real `adhpack` and a real `adhpackd serve --tls-cert --tls-key`, with a CA
// and a server certificate the test makes with the openssl command: verified against the test
// CA (--ca-file and the config file's ca_file), refused without it (the system's store does not
// know it), refused under a host name the certificate does not carry, no fallback to plain HTTP
// either way, and the daemon's refusal to start on an unreadable or mismatched certificate and
// key. The same daemon serves named tokens, so `results --mine` / `--by` run over TLS too.
#include "tests/client/cli/cli_helpers.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <fstream>

namespace adh::cli_test {
namespace {
using nlohmann::json;

// `openssl ...` in `dir`; false (and the command on stderr) if it fails.
bool openssl(const fs::path& dir, const std::string& args) {
  const std::string cmd = "cd '" + dir.string() + "' && openssl " + args + " >>openssl.log 2>&1";
  if (std::system(cmd.c_str()) == 0) return true;
  std::cerr << "failed: " << cmd << "\n";
  return false;
}

// A CA, a server certificate it signed for 127.0.0.1 (IP SAN only: "localhost" is not on it),
// and a second key that belongs to no certificate. P-256 keys: quick to make.
bool make_certificates(const fs::path& dir) {
  std::ofstream(dir / "server.ext") << "subjectAltName=IP:127.0.0.1\nbasicConstraints=CA:FALSE\n"
                                       "keyUsage=digitalSignature\nextendedKeyUsage=serverAuth\n";
  return openssl(dir, "req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -keyout ca.key -out ca.pem "
                      "-days 2 -subj '/CN=adhpack test CA' -addext basicConstraints=critical,CA:TRUE "
                      "-addext keyUsage=critical,keyCertSign") &&
         openssl(dir, "req -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -keyout server.key -out server.csr "
                      "-subj '/CN=adhpackd test'") &&
         openssl(dir, "x509 -req -in server.csr -CA ca.pem -CAkey ca.key -CAcreateserial -out server.pem -days 2 "
                      "-extfile server.ext") &&
         openssl(dir, "genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out other.key");
}

class TlsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (std::system("openssl version >/dev/null 2>&1") != 0) return;  // SetUp skips, saying why
    dir_ = new fs::path(temp_dir("tls"));
    ASSERT_TRUE(make_certificates(*dir_)) << "see " << (*dir_ / "openssl.log");
    port_ = free_port();
    const auto log = *dir_ / "daemon.log";
    pid_ = spawn_logged({ADHPACKD_PATH, "serve", "--listen", "127.0.0.1:" + std::to_string(port_), "--data",
                         (*dir_ / "data").string(), "--workers", "1", "--drain-timeout", "1", "--log-level", "warn",
                         "--tls-cert", (*dir_ / "server.pem").string(), "--tls-key", (*dir_ / "server.key").string()},
                        log);
    wait_until_ready(pid_, log, [] { return run(ADHPACK_PATH, {"--url", url(), "--ca-file", ca(), "--timeout", "2", "health"}).code == 0; },
                     std::chrono::milliseconds(100));
  }
  static void TearDownTestSuite() {
    adh::test::stop_process(pid_, SIGTERM);
    if (dir_) {
      std::error_code ec;
      fs::remove_all(*dir_, ec);
      delete dir_;
      dir_ = nullptr;
    }
  }
  void SetUp() override {
    if (!dir_) GTEST_SKIP() << "the openssl command is not installed (deploy/install-deps.sh installs it)";
  }
  static std::string url(const std::string& host = "127.0.0.1") { return "https://" + host + ":" + std::to_string(port_); }
  static std::string ca() { return (*dir_ / "ca.pem").string(); }
  // adhpack with an empty config directory, so no user's config file is read.
  static RunResult cli(std::vector<std::string> args, std::map<std::string, std::string> env = {}) {
    return adhpack_in(*dir_, args, std::move(env));
  }
  static std::string write(const std::string& name, const json& j) { return write_json(*dir_, name, j); }
  static std::string add_token(const std::string& name) {
    auto r = run(ADHPACKD_PATH, {"token", "--data", (*dir_ / "data").string(), "add", name});
    EXPECT_EQ(r.code, 0) << r.err;
    return r.out.substr(0, r.out.find('\n'));
  }

  static fs::path* dir_;
  static unsigned short port_;
  static pid_t pid_;
};
fs::path* TlsTest::dir_ = nullptr;
unsigned short TlsTest::port_ = 0;
pid_t TlsTest::pid_ = -1;

const json kCollision = {{"scene", "collision"}, {"collision", {{"velocity_m_s", 1.0}}}};

TEST_F(TlsTest, TheClientVerifiesTheDaemonAgainstTheGivenCa) {
  auto h = cli({"--url", url(), "--ca-file", ca(), "--json", "health"});
  ASSERT_EQ(h.code, 0) << h.err;
  EXPECT_TRUE(json::parse(h.out).at("ready").get<bool>());
  // A job over https, waited for to its result; ADHPACK_CA_FILE works as --ca-file does.
  auto s = cli({"--url", url(), "--json", "submit", write("c.json", kCollision), "--wait"}, {{"ADHPACK_CA_FILE", ca()}});
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_TRUE(json::parse(s.out).at("result").contains("restitution")) << s.out;
  // And "ca_file" in the config file.
  const auto xdg = *dir_ / "xdg-ca";
  fs::create_directories(xdg / "adhpack");
  std::ofstream(xdg / "adhpack" / "config.json") << json{{"url", url()}, {"ca_file", ca()}}.dump();
  auto c = cli({"--json", "list"}, {{"XDG_CONFIG_HOME", xdg.string()}});
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_FALSE(json::parse(c.out).empty());
}

TEST_F(TlsTest, WithoutTheCaTheDaemonIsRefusedAndNothingFallsBackToHttp) {
  auto r = cli({"--url", url(), "health"});
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("TLS certificate of 127.0.0.1 is not trusted"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--ca-file"), std::string::npos) << r.err;
  // A CA file that is not PEM is named.
  std::ofstream(*dir_ / "junk.pem") << "not a certificate\n";
  auto j = cli({"--url", url(), "--ca-file", (*dir_ / "junk.pem").string(), "health"});
  EXPECT_EQ(j.code, 1);
  EXPECT_NE(j.err.find("junk.pem"), std::string::npos) << j.err;
  // Plain http to the https port gets no answer it could mistake for the daemon's.
  auto p = cli({"--url", "http://127.0.0.1:" + std::to_string(port_), "--timeout", "5", "health"});
  EXPECT_EQ(p.code, 1) << p.out;
  EXPECT_TRUE(p.out.empty()) << p.out;
}

TEST_F(TlsTest, AHostNameTheCertificateDoesNotCarryIsRefused) {
  // localhost reaches the same daemon, but the certificate names only 127.0.0.1.
  auto r = cli({"--url", url("localhost"), "--ca-file", ca(), "health"});
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.err.find("does not name 'localhost'"), std::string::npos) << r.err;
}

TEST_F(TlsTest, ResultsMineAndByOverHttps) {
  const std::string alice = add_token("alice"), bob = add_token("bob");
  const std::map<std::string, std::string> as_alice{{"ADHPACK_TOKEN", alice}, {"ADHPACK_CA_FILE", ca()}},
      as_bob{{"ADHPACK_TOKEN", bob}, {"ADHPACK_CA_FILE", ca()}};
  for (const auto& [file, seed, env] : {std::tuple{"a.json", 101, as_alice}, std::tuple{"b1.json", 201, as_bob},
                                       std::tuple{"b2.json", 202, as_bob}}) {
    auto r = cli({"--url", url(), "submit", write(file, {{"scene", "collision"}, {"seed", seed}, {"collision", {{"velocity_m_s", 1.0}}}}), "--wait"}, env);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  auto mine = cli({"--url", url(), "--json", "results", "--mine"}, as_alice);
  ASSERT_EQ(mine.code, 0) << mine.err;
  const json a = json::parse(mine.out);
  ASSERT_EQ(a.size(), 1u) << a.dump();
  EXPECT_EQ(a[0].at("submitter"), "alice");
  auto by = cli({"--url", url(), "--json", "results", "--by", "bob"}, as_alice);
  ASSERT_EQ(by.code, 0) << by.err;
  const json b = json::parse(by.out);
  ASSERT_EQ(b.size(), 2u) << b.dump();
  for (const auto& r : b) EXPECT_EQ(r.at("submitter"), "bob");
  // The table shows whose each run is; list filters the same way.
  auto table = cli({"--url", url(), "results", "--by", "bob"}, as_alice);
  EXPECT_NE(table.out.find("SUBMITTER"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("bob"), std::string::npos) << table.out;
  auto jobs = cli({"--url", url(), "--json", "list", "--mine"}, as_bob);
  ASSERT_EQ(jobs.code, 0) << jobs.err;
  EXPECT_EQ(json::parse(jobs.out).size(), 2u);
  // --mine and --by together is a usage error.
  EXPECT_EQ(cli({"--url", url(), "results", "--mine", "--by", "bob"}, as_alice).code, 2);
}

// The daemon refuses to start, exit 2, naming the file, rather than serve without TLS.
TEST(TlsStartup, UnreadableOrMismatchedCertificateAndKeyAreRefused) {
  if (std::system("openssl version >/dev/null 2>&1") != 0) GTEST_SKIP() << "the openssl command is not installed";
  const auto dir = temp_dir("tls-start");
  ASSERT_TRUE(make_certificates(dir));
  auto serve = [&](std::vector<std::string> tls) {
    std::vector<std::string> args{"serve", "--listen", "127.0.0.1:" + std::to_string(free_port()), "--data",
                                  (dir / "data").string()};
    args.insert(args.end(), tls.begin(), tls.end());
    auto r = run(ADHPACKD_PATH, args, {}, 30);
    r.err += r.out;  // the daemon logs to stdout
    return r;
  };
  const std::string cert = (dir / "server.pem").string(), key = (dir / "server.key").string();
  auto mismatched = serve({"--tls-cert", cert, "--tls-key", (dir / "other.key").string()});
  EXPECT_EQ(mismatched.code, 2);
  EXPECT_NE(mismatched.err.find("does not belong to the certificate"), std::string::npos) << mismatched.err;
  auto missing = serve({"--tls-cert", (dir / "nope.pem").string(), "--tls-key", key});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("cannot read the TLS certificate file"), std::string::npos) << missing.err;
  auto swapped = serve({"--tls-cert", key, "--tls-key", cert});
  EXPECT_EQ(swapped.code, 2);
  EXPECT_NE(swapped.err.find("holds no PEM certificate"), std::string::npos) << swapped.err;
  auto half = serve({"--tls-cert", cert});
  EXPECT_EQ(half.code, 2);
  EXPECT_NE(half.err.find("--tls-cert needs --tls-key"), std::string::npos) << half.err;
  if (geteuid() != 0) {  // root reads any file
    fs::permissions(dir / "server.key", fs::perms::none, fs::perm_options::replace);
    auto unreadable = serve({"--tls-cert", cert, "--tls-key", key});
    EXPECT_EQ(unreadable.code, 2);
    EXPECT_NE(unreadable.err.find("cannot read the TLS key file"), std::string::npos) << unreadable.err;
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
}

// An https:// URL aimed at a plain-http daemon fails in the handshake, and says so.
TEST(TlsStartup, HttpsToAPlainDaemonSaysItIsNotServingHttps) {
  FakeServer plain("HTTP/1.1 200 OK\r\nServer: adhpackd\r\nContent-Type: application/json\r\nContent-Length: 2\r\n\r\n{}");
  auto url = plain.url();
  url.replace(0, 4, "https");
  auto r = run(ADHPACK_PATH, {"--url", url, "--timeout", "5", "health"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("TLS handshake with"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("serving https"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace adh::cli_test
