#pragma once
// Starts the real `adhpackd serve` on a free loopback port with a temporary data directory,
// waits for /readyz, and stops it (SIGTERM, or SIGKILL for crash tests).
#include "tests/server/daemon/http_client.hpp"
#include "tests/support/process.hpp"
#include "tests/support/scratch.hpp"
#include "tests/support/specs.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <initializer_list>
#include <memory>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#ifndef ADHPACKD_PATH
#error "ADHPACKD_PATH must name the adhpackd binary"
#endif

namespace adh::test {

class Daemon {
 public:
  explicit Daemon(std::filesystem::path data, std::vector<std::string> extra = {})
      : data_(std::move(data)), extra_(std::move(extra)) {}
  ~Daemon() { stop(SIGKILL); }

  void start(int workers = 2) {
    port_ = free_port();
    std::vector<std::string> args{ADHPACKD_PATH, "serve", "--listen", "127.0.0.1:" + std::to_string(port_),
                                  "--data", data_.string(), "--workers", std::to_string(workers),
                                  "--drain-timeout", "1", "--log-level", "warn"};
    args.insert(args.end(), extra_.begin(), extra_.end());
    const auto log = data_ / "daemon.log";
    std::filesystem::create_directories(data_);
    pid_ = spawn_logged(std::move(args), log);
    wait_until_ready(pid_, log, [this] { return http_request(port_, "GET", "/readyz").status == 200; },
                     std::chrono::milliseconds(50));
  }

  // Returns the exit status (or -1 if it was not running).
  int stop(int sig = SIGTERM) { return stop_process(pid_, sig); }
  bool running() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }

  unsigned short port() const { return port_; }
  const std::filesystem::path& data() const { return data_; }

  HttpResult get(const std::string& target) const { return http_request(port_, "GET", target); }
  HttpResult post(const std::string& target, const nlohmann::json& body) const {
    return http_request(port_, "POST", target, body.dump());
  }
  HttpResult del(const std::string& target) const { return http_request(port_, "DELETE", target); }
  nlohmann::json get_json(const std::string& target) const { return nlohmann::json::parse(get(target).body); }

  // Polls a job until it reaches one of the terminal states.
  nlohmann::json wait_job(std::int64_t id, std::chrono::seconds timeout = std::chrono::seconds(120)) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    nlohmann::json j;
    while (std::chrono::steady_clock::now() < deadline) {
      j = get_json("/v1/jobs/" + std::to_string(id));
      const auto s = j.value("state", "");
      if (s == "succeeded" || s == "failed" || s == "cancelled") return j;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    throw std::runtime_error("job " + std::to_string(id) + " did not finish: " + j.dump());
  }
  nlohmann::json wait_state(std::int64_t id, const std::string& state,
                            std::chrono::seconds timeout = std::chrono::seconds(60)) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    nlohmann::json j;
    while (std::chrono::steady_clock::now() < deadline) {
      j = get_json("/v1/jobs/" + std::to_string(id));
      if (j.value("state", "") == state) return j;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    throw std::runtime_error("job " + std::to_string(id) + " never reached " + state + ": " + j.dump());
  }

 private:
  std::filesystem::path data_;
  std::vector<std::string> extra_;
  unsigned short port_ = 0;
  pid_t pid_ = -1;
};

// A test with a scratch directory (dir_) and the daemons it starts: TearDown stops the daemons,
// then removes the directory, or keeps it and says where when the test failed.
class DaemonFixture : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name()); }
  void TearDown() override {
    daemons_.clear();
    remove_unless_kept(dir_, HasFailure());
  }
  Daemon& start_on(const std::filesystem::path& data, int workers = 2, std::vector<std::string> extra = {}) {
    daemons_.push_back(std::make_unique<Daemon>(data, std::move(extra)));
    daemons_.back()->start(workers);
    return *daemons_.back();
  }
  // POSTs a job spec and returns the job's id; the status must be one of `expect` (202 queued,
  // 200 an identical spec that already ran).
  static std::int64_t submit_to(const Daemon& d, const nlohmann::json& spec, std::initializer_list<int> expect = {202},
                                const std::string& query = "") {
    auto r = d.post("/v1/jobs" + query, spec);
    EXPECT_NE(std::find(expect.begin(), expect.end(), r.status), expect.end()) << r.status << " " << r.body;
    return nlohmann::json::parse(r.body).at("id").get<std::int64_t>();
  }
  std::filesystem::path dir_;
  std::vector<std::unique_ptr<Daemon>> daemons_;
};

}  // namespace adh::test
