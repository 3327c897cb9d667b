// Users of one lab daemon (issue 16): named tokens made by `adhpackd token add` while the daemon
// serves, stored as SHA-256 only; every job and sweep records its submitter (a token's name,
// "shared-token" for the --token-file token, "anonymous" without one) and the API filters on
// it; a revoke holds from the next request, without a restart; --read-token-required closes
// reads but not the probes; the admin log names who added and revoked each token.
#include "server/auth/tokens.hpp"
#include "tests/server/daemon/daemon_fixture.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <set>

namespace adh::test {
namespace {
using nlohmann::json;
namespace fs = std::filesystem;

struct CommandResult {
  int code = -1;
  std::string out;
};
// Runs `adhpackd ARGS...` (stderr to `err_log`), returning the exit status and stdout.
CommandResult adhpackd(const std::string& args, const fs::path& err_log) {
  const std::string cmd = std::string(ADHPACKD_PATH) + " " + args + " 2>>" + err_log.string();
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) throw std::runtime_error("popen failed");
  CommandResult r;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) r.out.append(buf, n);
  const int st = ::pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}
std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }
std::map<std::string, std::string> bearer(const std::string& token) { return {{"Authorization", "Bearer " + token}}; }

class AuthTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = temp_dir("auth"); }
  void TearDown() override {
    daemon_.reset();
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  Daemon& start(std::vector<std::string> extra = {}) {
    daemon_ = std::make_unique<Daemon>(dir_ / "data", std::move(extra));
    daemon_->start(1);
    return *daemon_;
  }
  std::string add_token(const std::string& name) {
    auto r = adhpackd("token --data " + (dir_ / "data").string() + " add " + name, dir_ / "token.log");
    EXPECT_EQ(r.code, 0) << r.out;
    return first_line(r.out);
  }
  HttpResult post_as(const std::string& token, const std::string& target, const json& body) {
    return http_request(daemon_->port(), "POST", target, body.dump(), bearer(token));
  }
  HttpResult get_as(const std::string& token, const std::string& target) {
    return http_request(daemon_->port(), "GET", target, "", bearer(token));
  }
  fs::path dir_;
  std::unique_ptr<Daemon> daemon_;
};

TEST(TokenFormat, RandomTokensOf256BitsAndTheirSha256) {
  // FIPS 180-2's first test vector.
  EXPECT_EQ(auth::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  std::set<std::string> seen;
  for (int i = 0; i < 64; ++i) {
    const auto t = auth::new_token();
    ASSERT_EQ(t.size(), 4u + 2 * auth::kTokenBytes);
    EXPECT_EQ(t.rfind("adh_", 0), 0u);
    EXPECT_EQ(t.find_first_not_of("0123456789abcdef", 4), std::string::npos) << t;
    seen.insert(t);
  }
  EXPECT_EQ(seen.size(), 64u);  // 64 draws of 256 bits never repeat
  EXPECT_TRUE(auth::constant_time_equal("abcd", "abcd"));
  EXPECT_FALSE(auth::constant_time_equal("abcd", "abce"));
  EXPECT_FALSE(auth::constant_time_equal("abcd", "abc"));
  EXPECT_TRUE(auth::token_name_problem("alice.b-2_x").empty());
  for (const char* bad : {"", "al ice", "a/b", "shared-token", "anonymous", "unrecorded"})
    EXPECT_FALSE(auth::token_name_problem(bad).empty()) << bad;
  EXPECT_FALSE(auth::token_name_problem(std::string(auth::kMaxTokenNameLength + 1, 'a')).empty());
}

TEST_F(AuthTest, NamedTokensRecordSubmittersAndARevokeHoldsWithoutARestart) {
  auto& d = start();
  // No token yet: writes are open and recorded as anonymous.
  auto anon = d.post("/v1/jobs", collision_spec(1));
  ASSERT_EQ(anon.status, 202) << anon.body;
  EXPECT_EQ(json::parse(anon.body).at("submitter"), "anonymous");

  // Tokens made while the daemon serves; each printed once.
  const std::string alice = add_token("alice"), bob = add_token("bob");
  ASSERT_EQ(alice.size(), 68u) << alice;
  ASSERT_NE(alice, bob);
  // The first named token closes anonymous writes at once (reads stay open).
  EXPECT_EQ(d.post("/v1/jobs", collision_spec(2)).status, 401);
  EXPECT_EQ(d.get("/v1/jobs").status, 200);

  auto a = post_as(alice, "/v1/jobs", collision_spec(3));
  ASSERT_EQ(a.status, 202) << a.body;
  const auto alice_job = json::parse(a.body);
  EXPECT_EQ(alice_job.at("submitter"), "alice");
  const json sweep = {{"base", collision_spec(10)}, {"axes", {{"replicas", 2}}}};
  auto b = post_as(bob, "/v1/sweeps", sweep);
  ASSERT_EQ(b.status, 202) << b.body;
  const json bob_sweep = json::parse(b.body);
  const auto sweep_id = bob_sweep.at("id").get<std::int64_t>();
  EXPECT_EQ(d.get_json("/v1/sweeps/" + std::to_string(sweep_id)).at("submitter"), "bob");
  std::vector<std::int64_t> bob_jobs;
  for (const auto& j : bob_sweep.at("jobs")) bob_jobs.push_back(j.at("id").get<std::int64_t>());
  ASSERT_EQ(bob_jobs.size(), 2u);
  for (auto id : bob_jobs) EXPECT_EQ(d.wait_job(id).at("submitter"), "bob");
  d.wait_job(alice_job.at("id").get<std::int64_t>());
  d.wait_job(json::parse(anon.body).at("id").get<std::int64_t>());

  // Filters: jobs and results by submitter; each item says whose it is.
  auto mine = d.get_json("/v1/results?submitter=alice");
  ASSERT_EQ(mine.at("items").size(), 1u) << mine.dump();
  EXPECT_EQ(mine["items"][0].at("job_id"), alice_job.at("id"));
  EXPECT_EQ(mine["items"][0].at("submitter"), "alice");
  EXPECT_EQ(d.get_json("/v1/results/" + std::to_string(bob_jobs[0])).at("submitter"), "bob");
  auto bobs = d.get_json("/v1/jobs?submitter=bob");
  ASSERT_EQ(bobs.at("items").size(), 2u);
  for (const auto& j : bobs["items"]) EXPECT_EQ(j.at("submitter"), "bob");
  EXPECT_EQ(d.get_json("/v1/jobs?submitter=anonymous").at("items").size(), 1u);
  EXPECT_TRUE(d.get_json("/v1/results?submitter=nobody").at("items").empty());
  auto csv = d.get("/v1/results?format=csv&submitter=bob");
  EXPECT_NE(csv.body.find(",submitter\r\n"), std::string::npos) << csv.body;
  EXPECT_NE(csv.body.find(",bob\r\n"), std::string::npos) << csv.body;
  EXPECT_EQ(d.get("/v1/results?submitter=a%20b").status, 400);  // not a token name
  auto who = json::parse(get_as(alice, "/v1/whoami").body);
  EXPECT_EQ(who.at("name"), "alice");
  EXPECT_EQ(who.at("authenticated"), true);
  EXPECT_EQ(d.get_json("/v1/whoami").at("name"), "anonymous");

  // The ledger holds no token, only its hash.
  {
    std::ifstream db(d.data() / "adhpack.sqlite", std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(db), {}};
    EXPECT_EQ(bytes.find(alice.substr(4)), std::string::npos);
  }

  // Revoked while serving: refused from the next request on, reads included; bob is unaffected.
  auto rv = adhpackd("token --data " + d.data().string() + " revoke alice", dir_ / "token.log");
  EXPECT_EQ(rv.code, 0);
  auto refused = post_as(alice, "/v1/jobs", collision_spec(4));
  EXPECT_EQ(refused.status, 401);
  EXPECT_NE(refused.body.find("revoked"), std::string::npos) << refused.body;
  EXPECT_EQ(get_as(alice, "/v1/jobs").status, 401);
  EXPECT_EQ(post_as(bob, "/v1/jobs", collision_spec(5)).status, 202);
  EXPECT_EQ(adhpackd("token --data " + d.data().string() + " revoke alice", dir_ / "token.log").code, 1);
  EXPECT_EQ(adhpackd("token --data " + d.data().string() + " add bob", dir_ / "token.log").code, 1);  // bob's is live
  EXPECT_EQ(adhpackd("token --data " + d.data().string() + " add 'no good'", dir_ / "token.log").code, 2);

  // list and log: who has a live token, and who added and revoked which.
  const auto list = adhpackd("token --data " + d.data().string() + " list", dir_ / "token.log").out;
  EXPECT_NE(list.find("alice\trevoked\t"), std::string::npos) << list;
  EXPECT_NE(list.find("bob\tlive\t"), std::string::npos) << list;
  EXPECT_EQ(list.find(bob.substr(4)), std::string::npos);  // never shown again
  const auto log = adhpackd("token --data " + d.data().string() + " log", dir_ / "token.log").out;
  const auto add_a = log.find("\ttoken add\talice"), add_b = log.find("\ttoken add\tbob"),
             rev_a = log.find("\ttoken revoke\talice");
  ASSERT_NE(add_a, std::string::npos) << log;
  ASSERT_NE(add_b, std::string::npos) << log;
  ASSERT_NE(rev_a, std::string::npos) << log;
  EXPECT_LT(add_a, add_b);
  EXPECT_LT(add_b, rev_a);
}

TEST_F(AuthTest, TheSharedTokenFileStillWorksBesideNamedTokens) {
  const auto file = dir_ / "token";
  std::ofstream(file) << "the-old-shared-token\n";
  fs::permissions(file, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
  auto& d = start({"--token-file", file.string()});
  auto s = post_as("the-old-shared-token", "/v1/jobs", collision_spec(1));
  ASSERT_EQ(s.status, 202) << s.body;
  EXPECT_EQ(json::parse(s.body).at("submitter"), "shared-token");
  const std::string carol = add_token("carol");
  auto c = post_as(carol, "/v1/jobs", collision_spec(2));
  ASSERT_EQ(c.status, 202) << c.body;
  EXPECT_EQ(json::parse(c.body).at("submitter"), "carol");
  EXPECT_EQ(post_as("not-a-token", "/v1/jobs", collision_spec(3)).status, 401);
  EXPECT_EQ(d.post("/v1/jobs", collision_spec(3)).status, 401);
}

TEST_F(AuthTest, ReadTokenRequiredClosesReadsButNotTheProbes) {
  const auto file = dir_ / "token";
  std::ofstream(file) << "shared\n";
  fs::permissions(file, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
  auto& d = start({"--token-file", file.string(), "--read-token-required"});
  EXPECT_EQ(d.get("/healthz").status, 200);
  EXPECT_EQ(d.get("/readyz").status, 200);
  // The dashboard's page holds no data: a browser loads it without a token (200, or 404 where
  // this build has no dashboard files), never 401.
  const auto page = d.get("/");
  EXPECT_TRUE(page.status == 200 || page.status == 404) << page.status << " " << page.body;
  for (const char* target : {"/v1/jobs", "/v1/results", "/v1/eos", "/metrics", "/openapi.json", "/v1/whoami"}) {
    auto r = d.get(target);
    EXPECT_EQ(r.status, 401) << target;
    EXPECT_EQ(r.header("www-authenticate"), "Bearer realm=\"adhpackd\"") << target;
  }
  EXPECT_EQ(get_as("shared", "/v1/jobs").status, 200);
  const std::string dana = add_token("dana");
  EXPECT_EQ(get_as(dana, "/v1/results").status, 200);
  EXPECT_EQ(get_as("wrong", "/v1/results").status, 401);
}

// The response cache of the read routes is keyed by the Authorization header, and the caller is
// checked before it is consulted: one token's cached page is never another's, nor anyone's
// without a token, nor a revoked token's. The cache's counters (/metrics) show which request
// was a hit.
TEST_F(AuthTest, CachedPagesAreKeptPerTokenAndNeverServedPastTheTokenCheck) {
  auto& d = start({"--read-token-required"});
  const std::string alice = add_token("alice"), bob = add_token("bob");
  const auto id = json::parse(post_as(alice, "/v1/jobs", collision_spec(7)).body).at("id").get<std::int64_t>();
  for (int i = 0; i < 2400 && json::parse(get_as(alice, "/v1/jobs/" + std::to_string(id)).body).value("state", "") != "succeeded"; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // wait_job reads without a token
  auto counter = [&](const std::string& name) {
    const std::string text = get_as(bob, "/metrics").body, key = "adhpack_response_cache_" + name + "_total ";
    const auto at = text.find("\n" + key);
    return at == std::string::npos ? -1.0 : std::stod(text.substr(at + 1 + key.size()));
  };
  const std::string page = "/v1/results?limit=10";
  const auto first = get_as(alice, page);
  ASSERT_EQ(first.status, 200) << first.body;
  const double hits0 = counter("hits"), misses0 = counter("misses");
  ASSERT_GE(hits0, 0);
  EXPECT_EQ(get_as(alice, page).body, first.body);
  EXPECT_EQ(counter("hits"), hits0 + 1);  // alice's second request: her cached page
  EXPECT_EQ(get_as(bob, page).status, 200);
  EXPECT_EQ(counter("hits"), hits0 + 1);  // bob's first: computed for him, not alice's
  EXPECT_EQ(counter("misses"), misses0 + 1);
  EXPECT_EQ(d.get(page).status, 401);  // no token
  EXPECT_EQ(get_as("wrong", page).status, 401);
  ASSERT_EQ(adhpackd("token --data " + d.data().string() + " revoke alice", dir_ / "token.log").code, 0);
  EXPECT_EQ(get_as(alice, page).status, 401);  // her page is still cached; she is not served it
  EXPECT_EQ(counter("hits"), hits0 + 1);
}

TEST_F(AuthTest, ReadTokenRequiredFromTheConfigFile) {
  const auto cfg = dir_ / "adhpackd.json";
  std::ofstream(cfg) << json{{"read_token_required", true}}.dump();
  auto& d = start({"--config", cfg.string()});
  EXPECT_EQ(d.get("/v1/jobs").status, 401);
  const std::string erin = add_token("erin");
  EXPECT_EQ(get_as(erin, "/v1/jobs").status, 200);
}

TEST_F(AuthTest, TokenCommandRefusesADirectoryWithoutALedger) {
  auto r = adhpackd("token --data " + (dir_ / "typo").string() + " add alice", dir_ / "token.log");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(r.out.empty());
  EXPECT_FALSE(fs::exists(dir_ / "typo" / "adhpack.sqlite"));
  std::ifstream log(dir_ / "token.log");
  const std::string text{std::istreambuf_iterator<char>(log), {}};
  EXPECT_NE(text.find("no ledger at"), std::string::npos) << text;
}

}  // namespace
}  // namespace adh::test
