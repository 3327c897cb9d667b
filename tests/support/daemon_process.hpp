#pragma once
// Starting a real `adhpackd serve` for a test: a free loopback port, fork/exec with the output in
// a log file, and a wait until the caller's readiness probe answers (or the child exits).
// Shared by the daemon tests (tests/server) and the client tests (tests/client).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/asio.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace adh::test {

inline unsigned short free_port() {
  namespace net = boost::asio;
  net::io_context ioc;
  net::ip::tcp::acceptor a(ioc, net::ip::tcp::endpoint(net::ip::make_address("127.0.0.1"), 0));
  return a.local_endpoint().port();
}

// Forks and execs args[0] with args, stdout and stderr appended to `log`; returns the child's pid.
inline pid_t spawn_logged(std::vector<std::string> args, const std::filesystem::path& log) {
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    if (FILE* f = std::fopen(log.c_str(), "a")) {
      dup2(fileno(f), 1);
      dup2(fileno(f), 2);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// Polls `ready` until it returns true; throws if the child exits first (pid set to -1) or after 20 s.
inline void wait_until_ready(pid_t& pid, const std::filesystem::path& log, const std::function<bool()>& ready,
                             std::chrono::milliseconds poll) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      pid = -1;
      throw std::runtime_error("adhpackd exited at start; see " + log.string());
    }
    try {
      if (ready()) return;
    } catch (const std::exception&) {
    }
    std::this_thread::sleep_for(poll);
  }
  throw std::runtime_error("adhpackd did not become ready; see " + log.string());
}

}  // namespace adh::test
