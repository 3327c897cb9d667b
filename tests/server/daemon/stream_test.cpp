// Event streams under load and after a revoke (issue 37 item 5), against the real daemon:
// - the stream cap is taken in one step: 160 streams opened at once from five client addresses
//   (32 each, the per-client limit) admit at most kMaxEventStreams = 128 (a check-then-count let
//   129 and 135 in), and every other one gets its 503;
// - a token revoked while its stream is open stops the stream within kSseReauthInterval (it kept
//   receiving events for up to the stream's 24 h life).
#include "tests/server/daemon/daemon_fixture.hpp"

#include "server/config/limits.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace adh::test {
namespace {
namespace lim = adh::server::limits;

// A connection from `source` (any of 127/8) that asks for a job's events and reads the status line.
struct StreamClient {
  int fd = -1;
  std::string status;
  StreamClient(const std::string& source, unsigned short port, std::int64_t id, const std::string& token = "") {
    fd = ::socket(AF_INET, SOCK_STREAM, 0);
    timeval timeout{20, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    sockaddr_in from{};
    from.sin_family = AF_INET;
    ::inet_pton(AF_INET, source.c_str(), &from.sin_addr);
    ::bind(fd, reinterpret_cast<sockaddr*>(&from), sizeof from);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(port);
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to) != 0) return;
    const std::string request = "GET /v1/jobs/" + std::to_string(id) + "/events HTTP/1.1\r\nHost: localhost\r\n" +
                                (token.empty() ? std::string() : "Authorization: Bearer " + token + "\r\n") + "\r\n";
    ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
    char buf[64];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n > 12) status = std::string(buf, 12);
  }
  // Reads until the daemon closes the stream or `limit` passes; true if it closed.
  bool closed_within(std::chrono::seconds limit) const {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    char buf[4096];
    while (std::chrono::steady_clock::now() < deadline) {
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n == 0) return true;
      if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) return true;
    }
    return false;
  }
  ~StreamClient() {
    if (fd >= 0) ::close(fd);
  }
  StreamClient(const StreamClient&) = delete;
  StreamClient& operator=(const StreamClient&) = delete;
};

class StreamTest : public DaemonFixture {};

TEST_F(StreamTest, TheStreamCapHoldsWhenManyOpenAtOnce) {
  auto& d = start_on(dir_ / "data", 1);
  const auto running = submit_to(d, long_spec(31));
  d.wait_state(running, "running");
  const auto queued = submit_to(d, long_spec(32));  // its stream stays open: it never finishes here
  constexpr int kAddresses = 5, kPerAddress = 32;
  std::vector<std::unique_ptr<StreamClient>> clients(kAddresses * kPerAddress);
  std::vector<std::thread> threads;
  std::atomic<bool> go{false};
  for (int a = 0; a < kAddresses; ++a)
    threads.emplace_back([&, a] {
      while (!go) std::this_thread::yield();
      for (int k = 0; k < kPerAddress; ++k)
        clients[a * kPerAddress + k] = std::make_unique<StreamClient>("127.0.0." + std::to_string(2 + a), d.port(), queued);
    });
  go = true;
  for (auto& t : threads) t.join();
  int admitted = 0, refused = 0;
  for (const auto& c : clients) {
    if (c->status == "HTTP/1.1 200") ++admitted;
    if (c->status == "HTTP/1.1 503") ++refused;
  }
  EXPECT_LE(admitted, lim::kMaxEventStreams);
  EXPECT_GE(admitted, lim::kMaxEventStreams - 8) << "the cap should not refuse far below itself";
  EXPECT_EQ(admitted + refused, kAddresses * kPerAddress);
  clients.clear();  // the places come back: a new stream is admitted
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  std::string status;
  while (status != "HTTP/1.1 200" && std::chrono::steady_clock::now() < deadline) {
    StreamClient again("127.0.0.9", d.port(), queued);
    status = again.status;
    if (status != "HTTP/1.1 200") std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  EXPECT_EQ(status, "HTTP/1.1 200");
  d.del("/v1/jobs/" + std::to_string(running));
  d.del("/v1/jobs/" + std::to_string(queued));
}

TEST_F(StreamTest, ARevokedTokensOpenStreamStops) {
  const auto data = dir_ / "data";
  auto& d = start_on(data, 1);
  const auto added = run(ADHPACKD_PATH, {"token", "--data", data.string(), "add", "alice"});  // beside the daemon
  ASSERT_EQ(added.code, 0) << added.err;
  const std::string token = added.out.substr(0, added.out.find('\n'));
  const auto id = nlohmann::json::parse(http_request(d.port(), "POST", "/v1/jobs", long_spec(33).dump(),
                                                     {{"Authorization", "Bearer " + token}})
                                            .body)["id"]
                      .get<std::int64_t>();
  StreamClient stream("127.0.0.1", d.port(), id, token);
  ASSERT_EQ(stream.status, "HTTP/1.1 200");
  EXPECT_FALSE(stream.closed_within(std::chrono::seconds(2))) << "the stream is open while the token is live";
  const auto revoked = run(ADHPACKD_PATH, {"token", "--data", data.string(), "revoke", "alice"});
  ASSERT_EQ(revoked.code, 0) << revoked.err;
  EXPECT_TRUE(stream.closed_within(lim::kSseReauthInterval + std::chrono::seconds(5)))
      << "the revoked token's stream was still open";
  d.del("/v1/jobs/" + std::to_string(id));
}

}  // namespace
}  // namespace adh::test
