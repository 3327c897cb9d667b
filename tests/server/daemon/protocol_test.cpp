// HTTP/1.1 framing against the real daemon on loopback (issue 37 item 14; RFC 9110, 9112):
// - a Transfer-Encoding other than chunked (gzip, identity, xchunked) was read as an empty body and
//   the connection kept, so the body ran as the next request (smuggling): 501 and the connection
//   closed, the body never answered;
// - an HTTP/1.0 keep-alive request is answered with "Connection: keep-alive" (it had none, so the
//   client closed);
// - the absolute-form target (GET http://host/path) is accepted, as RFC 9112 3.2.2 says;
// - Expect: 100-continue gets its 100 before the body, and a refusal without one;
// - two Authorization headers are refused (the last one used to win).
#include "tests/server/daemon/daemon_fixture.hpp"

#include <gtest/gtest.h>

namespace adh::test {
namespace {

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

class ProtocolTest : public DaemonFixture {};

TEST_F(ProtocolTest, AnUnsupportedTransferCodingIsRefusedAndTheConnectionClosed) {
  auto& d = start_on(dir_ / "data", 1);
  // The "body" is a whole second request: it must never be answered.
  const std::string smuggled = "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  for (const char* coding : {"gzip", "identity", "xchunked", "gzip, chunked"}) {
    const std::string answer = raw_request(d.port(), "POST /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
                                                     "application/json\r\nTransfer-Encoding: " +
                                                         std::string(coding) + "\r\n\r\n" + smuggled);
    EXPECT_EQ(answer.rfind("HTTP/1.1 501", 0), 0u) << coding << ": " << answer.substr(0, 300);
    EXPECT_NE(answer.find("Connection: close"), std::string::npos) << coding;
    EXPECT_EQ(count_of(answer, "HTTP/1.1 "), 1u) << coding << ": the smuggled request was answered: " << answer;
  }
  // Chunked alone still works.
  const std::string body = R"({"scene":"collision","collision":{"velocity_m_s":0.5}})";
  char size[16];
  std::snprintf(size, sizeof size, "%zx", body.size());
  const std::string chunked = raw_request(d.port(), "POST /v1/jobs?dry_run=true HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
                                                    "application/json\r\nTransfer-Encoding: chunked\r\nConnection: close\r\n\r\n" +
                                                        std::string(size) + "\r\n" + body + "\r\n0\r\n\r\n");
  EXPECT_EQ(chunked.rfind("HTTP/1.1 200", 0), 0u) << chunked.substr(0, 300);
}

TEST_F(ProtocolTest, Http10KeepAliveAbsoluteFormExpectContinueAndOneAuthorization) {
  auto& d = start_on(dir_ / "data", 1);
  // HTTP/1.0 with keep-alive: told so (in HTTP/1.1, RFC 9110 6.2); two requests on one connection.
  const std::string ka = raw_request(d.port(), "GET /healthz HTTP/1.0\r\nConnection: keep-alive\r\n\r\n"
                                               "GET /healthz HTTP/1.0\r\n\r\n");
  EXPECT_EQ(ka.rfind("HTTP/1.1 200", 0), 0u) << ka.substr(0, 300);
  EXPECT_NE(ka.find("Connection: keep-alive"), std::string::npos) << ka.substr(0, 300);
  EXPECT_EQ(count_of(ka, "HTTP/1.1 200"), 2u) << ka;

  // The absolute form names the path after its authority, which stands for Host.
  const std::string absolute = raw_request(d.port(), "GET http://127.0.0.1:" + std::to_string(d.port()) +
                                                         "/healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(absolute.rfind("HTTP/1.1 200", 0), 0u) << absolute.substr(0, 300);
  const std::string foreign = raw_request(d.port(), "GET http://evil.example/healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                                    "Connection: close\r\n\r\n");
  EXPECT_EQ(foreign.rfind("HTTP/1.1 421", 0), 0u) << foreign.substr(0, 300);

  // Expect: 100-continue: the interim answer first, then the final one once the body came.
  const std::string body = R"({"scene":"collision","collision":{"velocity_m_s":0.5}})";
  const std::string cont = raw_request(d.port(), "POST /v1/jobs?dry_run=true HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
                                                 "application/json\r\nExpect: 100-continue\r\nConnection: close\r\n"
                                                 "Content-Length: " +
                                                     std::to_string(body.size()) + "\r\n\r\n" + body);
  EXPECT_EQ(cont.rfind("HTTP/1.1 100 Continue\r\n\r\nHTTP/1.1 200", 0), 0u) << cont.substr(0, 300);
  // ... and no 100 before a refusal (here the body is too large for the route).
  const std::string refused = raw_request(d.port(), "POST /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
                                                    "application/json\r\nExpect: 100-continue\r\nContent-Length: 5000000\r\n\r\n");
  EXPECT_EQ(refused.rfind("HTTP/1.1 413", 0), 0u) << refused.substr(0, 300);

  // Two credentials: refused whichever would have won.
  const std::string two = raw_request(d.port(), "GET /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer a\r\n"
                                                "Authorization: Bearer b\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(two.rfind("HTTP/1.1 400", 0), 0u) << two.substr(0, 300);
  EXPECT_NE(two.find("one Authorization header"), std::string::npos) << two.substr(0, 400);
}

// Cursors are signed with the data directory's key (cursor.key, made once, owner-only), so a page's
// cursor still works after a restart and cannot be made without the key (issue 37 item 8).
TEST_F(ProtocolTest, ACursorOutlivesARestartAndItsKeyIsTheOwners) {
  auto& d = start_on(dir_ / "data", 1);
  for (int seed : {1, 2, 3}) d.wait_job(submit_to(d, collision_spec(seed)));
  const auto page = d.get_json("/v1/jobs?limit=1");
  const std::string cursor = page["next_cursor"].get<std::string>();
  const auto key = dir_ / "data" / "cursor.key";
  ASSERT_TRUE(std::filesystem::exists(key));
  EXPECT_EQ(std::filesystem::status(key).permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  ASSERT_EQ(d.stop(SIGTERM), 0);
  auto& again = start_on(dir_ / "data", 1);
  const auto next = again.get("/v1/jobs?limit=1&cursor=" + cursor);
  EXPECT_EQ(next.status, 200) << next.body;
  std::string forged = cursor;
  forged[forged.size() / 2] = forged[forged.size() / 2] == 'A' ? 'B' : 'A';
  EXPECT_EQ(again.get("/v1/jobs?limit=1&cursor=" + forged).status, 400);
}

}  // namespace
}  // namespace adh::test
