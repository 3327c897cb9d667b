#pragma once
// Starts the real `adhpackd serve` on a free loopback port with a temporary data directory,
// waits for /readyz, and stops it (SIGTERM, or SIGKILL for crash tests).
#include "tests/server/daemon/http_client.hpp"
#include "tests/support/daemon_process.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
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
  int stop(int sig = SIGTERM) {
    if (pid_ <= 0) return -1;
    kill(pid_, sig);
    int st = 0;
    waitpid(pid_, &st, 0);
    pid_ = -1;
    return st;
  }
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

inline std::filesystem::path temp_dir(const std::string& tag) {
  std::random_device rd;
  auto p = std::filesystem::temp_directory_path() /
           ("adhpackd-test-" + tag + "-" + std::to_string(getpid()) + "-" + std::to_string(rd()));
  std::filesystem::create_directories(p);
  return p;
}

// A two-sphere collision finishes in milliseconds.
inline nlohmann::json collision_spec(int seed = 1) {
  return {{"scene", "collision"}, {"seed", seed}, {"collision", {{"velocity_m_s", 0.5}}}};
}
// A job that outlives any test (a 1000-sphere deposition at full stiffness: hours): tests cancel
// or interrupt it. It reports progress every 500 steps (a fraction of a second).
inline nlohmann::json long_spec(int seed = 1) {
  return {{"scene", "deposition"},
          {"seed", seed},
          {"particles", {{"count", 1000}}},
          {"deposition", {{"adhesion_number", 10}}},
          {"fidelity", {{"preset", "reference"}}}};
}

// A job of about a second (a pull-off of 1e7 steps): long enough to be caught running, short enough
// to finish after a restart.
inline nlohmann::json medium_spec(int seed = 1) {
  return {{"scene", "pull_off"}, {"seed", seed}, {"pull_off", {{"pull_steps", 10000000}}}};
}

}  // namespace adh::test
