#pragma once
// Running the built binaries from a test: one program to its end with its output captured
// (`run`), or a server in the background with its output in a log file (`spawn_logged`, then
// `wait_until_ready`), and a free loopback port for it. Shared by the daemon tests
// (tests/server) and the client tests (tests/client).
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace adh::test {

struct RunResult {
  int code = -1;  // the exit status; 128 + the signal if it was killed
  std::string out, err;
};

// Runs `exe args...` with stdin from /dev/null and the environment cleaned of ADHPACK_* (plus
// `env`), stdout and stderr captured; a run past `timeout_s` is killed.
RunResult run(const std::string& exe, const std::vector<std::string>& args,
              const std::map<std::string, std::string>& env = {}, int timeout_s = 120);

// In a forked child: execs args[0] with args, or exits 127.
[[noreturn]] void exec_or_exit(std::vector<std::string> args);

// Forks and execs args[0] with args, stdout and stderr appended to `log`; returns the child's pid.
pid_t spawn_logged(std::vector<std::string> args, const std::filesystem::path& log);

// Polls `ready` until it returns true; throws if the child exits first (pid set to -1) or after 20 s.
void wait_until_ready(pid_t& pid, const std::filesystem::path& log, const std::function<bool()>& ready,
                      std::chrono::milliseconds poll);

// Signals `pid` (if it runs), waits for it and returns its wait status; pid is -1 afterwards.
// -1 if it was not running.
int stop_process(pid_t& pid, int sig);

// A loopback port nobody listens on now.
unsigned short free_port();

}  // namespace adh::test
