// A ledger damaged on disk while the daemon was stopped (issue 37 item 12), on a real daemon and a
// real SQLite file:
// - a damaged page: the daemon refuses to start (exit 2) and says to restore a backup, naming the
//   command; it used to start ready and answer 500s;
// - text damaged inside stored JSON (SQLite does not checksum content, so quick_check passes): the
//   routes that read it answer a 500 problem that names the damaged job, in valid JSON; /v1/results
//   used to answer 200 with the damaged text spliced into invalid JSON.
#include "tests/server/daemon/daemon_fixture.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

namespace adh::test {
namespace {
using nlohmann::json;
namespace fs = std::filesystem;

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
void write_all(const fs::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes; }

class CorruptionTest : public DaemonFixture {
 protected:
  // A ledger with one finished collision, the daemon stopped (the WAL checkpointed into the file).
  fs::path ledger_with_a_result() {
    const auto data = dir_ / "data";
    auto& d = start_on(data, 1);
    const auto id = submit_to(d, collision_spec(3));
    EXPECT_EQ(d.wait_job(id)["state"], "succeeded");
    EXPECT_EQ(d.stop(SIGTERM), 0);
    return data;
  }
};

TEST_F(CorruptionTest, DamagedTextInsideStoredJsonIsAProblemNotInvalidJson) {
  const auto data = ledger_with_a_result();
  const auto db = data / "adhpack.sqlite";
  std::string bytes = read_all(db);
  const std::string good = "\"scene\":\"collision\"", bad = "\"scene\":\"collision!";
  std::size_t n = 0;
  for (auto at = bytes.find(good); at != std::string::npos; at = bytes.find(good, at + 1), ++n) bytes.replace(at, good.size(), bad);
  ASSERT_GT(n, 0u) << "the stored text was not found";
  write_all(db, bytes);

  auto& d = start_on(data, 1);  // quick_check cannot see damage inside a text value
  const auto r = d.get("/v1/results");
  EXPECT_EQ(r.status, 500) << r.body.substr(0, 300);
  ASSERT_TRUE(json::accept(r.body)) << "an answer spliced from damaged text: " << r.body.substr(0, 300);
  EXPECT_EQ(json::parse(r.body)["type"], "https://adhpack.dev/problems/ledger-damaged") << r.body;
  EXPECT_NE(r.body.find("job 1"), std::string::npos) << r.body;
  const auto job = d.get("/v1/jobs/1");
  EXPECT_EQ(job.status, 500);
  EXPECT_TRUE(json::accept(job.body));
  EXPECT_EQ(d.get("/healthz").status, 200);
}

TEST_F(CorruptionTest, ADamagedPageIsRefusedAtStartWithTheRestoreCommand) {
  const auto data = ledger_with_a_result();
  const auto db = data / "adhpack.sqlite";
  std::string bytes = read_all(db);
  ASSERT_GT(bytes.size(), 3 * 4096u);
  for (std::size_t i = 4096; i < 2 * 4096; ++i) bytes[i] = static_cast<char>(0xA5);  // page 2, header and all
  write_all(db, bytes);
  const auto r = run(ADHPACKD_PATH, {"serve", "--listen", "127.0.0.1:" + std::to_string(free_port()), "--data", data.string()},
                     {}, 60);
  EXPECT_EQ(r.code, 2) << r.err;
  const std::string said = r.out + r.err;
  EXPECT_NE(said.find("is damaged"), std::string::npos) << said;
  EXPECT_NE(said.find("adhpackd restore BACKUP --data"), std::string::npos) << said;
}

}  // namespace
}  // namespace adh::test
