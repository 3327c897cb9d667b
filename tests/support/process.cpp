#include "tests/support/process.hpp"

#include <utility>  // Boost 1.74 asio/awaitable.hpp uses std::exchange without it

#include <boost/asio.hpp>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <stdexcept>
#include <thread>

namespace adh::test {
namespace {
int exit_status(int st) { return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st); }

// Reads both pipes to their end (or the deadline); false if the deadline came first.
bool drain(int out_fd, int err_fd, RunResult& r, std::chrono::steady_clock::time_point deadline) {
  pollfd fds[2] = {{out_fd, POLLIN, 0}, {err_fd, POLLIN, 0}};
  int open_fds = 2;
  while (open_fds > 0 && std::chrono::steady_clock::now() < deadline) {
    if (poll(fds, 2, 200) <= 0) continue;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP))) continue;
      char buf[4096];
      const ssize_t n = read(fds[i].fd, buf, sizeof buf);
      if (n <= 0) {
        close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      } else {
        (i == 0 ? r.out : r.err).append(buf, static_cast<std::size_t>(n));
      }
    }
  }
  for (auto& f : fds)
    if (f.fd >= 0) close(f.fd);
  return open_fds == 0;
}
}  // namespace

void exec_or_exit(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  execv(argv[0], argv.data());
  _exit(127);
}

RunResult run(const std::string& exe, const std::vector<std::string>& args, const std::map<std::string, std::string>& env,
              int timeout_s) {
  int out[2], err[2];
  if (pipe(out) != 0 || pipe(err) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    dup2(out[1], 1);
    dup2(err[1], 2);
    close(out[0]), close(err[0]), close(out[1]), close(err[1]);
    dup2(open("/dev/null", O_RDONLY), 0);
    for (const char* k : {"ADHPACK_URL", "ADHPACK_TOKEN", "ADHPACK_CA_FILE"}) unsetenv(k);
    for (const auto& [k, v] : env) setenv(k.c_str(), v.c_str(), 1);
    std::vector<std::string> a{exe};
    a.insert(a.end(), args.begin(), args.end());
    exec_or_exit(std::move(a));
  }
  close(out[1]), close(err[1]);
  RunResult r;
  if (!drain(out[0], err[0], r, std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s))) kill(pid, SIGKILL);
  int st = 0;
  waitpid(pid, &st, 0);
  r.code = exit_status(st);
  return r;
}

pid_t spawn_logged(std::vector<std::string> args, const std::filesystem::path& log) {
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    if (FILE* f = std::fopen(log.c_str(), "a")) {
      dup2(fileno(f), 1);
      dup2(fileno(f), 2);
    }
    exec_or_exit(std::move(args));
  }
  return pid;
}

void wait_until_ready(pid_t& pid, const std::filesystem::path& log, const std::function<bool()>& ready,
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

int stop_process(pid_t& pid, int sig) {
  if (pid <= 0) return -1;
  kill(pid, sig);
  int st = 0;
  waitpid(pid, &st, 0);
  pid = -1;
  return st;
}

unsigned short free_port() {
  namespace net = boost::asio;
  net::io_context ioc;
  net::ip::tcp::acceptor a(ioc, net::ip::tcp::endpoint(net::ip::make_address("127.0.0.1"), 0));
  return a.local_endpoint().port();
}

}  // namespace adh::test
