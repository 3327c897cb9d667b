#pragma once
// Test helpers for the client: start the real daemon (the approach of tests/server/daemon/,
// copied so the client tests do not depend on the server tests' files), run the built
// `adhpack` binary capturing stdout, stderr and the exit code, a tiny XML reader for the
// SVG plots, and fake servers that misbehave.
#include <utility>  // Boost 1.74 asio/awaitable.hpp uses std::exchange without it

#include <boost/asio.hpp>

#include "tests/support/daemon_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace adh::cli_test {
namespace fs = std::filesystem;
using adh::test::free_port;
using adh::test::spawn_logged;
using adh::test::wait_until_ready;
namespace net = boost::asio;

inline fs::path temp_dir(const std::string& tag) {
  std::random_device rd;
  auto p = fs::temp_directory_path() / ("adhpack-cli-test-" + tag + "-" + std::to_string(getpid()) + "-" + std::to_string(rd()));
  fs::create_directories(p);
  return p;
}

struct RunResult {
  int code = -1;
  std::string out, err;
};

// Runs `exe args...` with the environment cleaned of ADHPACK_* (plus `env`), stdin from /dev/null.
inline RunResult run(const std::string& exe, const std::vector<std::string>& args,
                     const std::map<std::string, std::string>& env = {}, int timeout_s = 120) {
  int out[2], err[2];
  if (pipe(out) != 0 || pipe(err) != 0) throw std::runtime_error("pipe failed");
  pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    dup2(out[1], 1);
    dup2(err[1], 2);
    close(out[0]), close(err[0]), close(out[1]), close(err[1]);
    int devnull = open("/dev/null", O_RDONLY);
    dup2(devnull, 0);
    unsetenv("ADHPACK_URL");
    unsetenv("ADHPACK_TOKEN");
    unsetenv("ADHPACK_CA_FILE");
    for (const auto& [k, v] : env) setenv(k.c_str(), v.c_str(), 1);
    std::vector<std::string> a{exe};
    a.insert(a.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(out[1]), close(err[1]);
  RunResult r;
  pollfd fds[2] = {{out[0], POLLIN, 0}, {err[0], POLLIN, 0}};
  int open_fds = 2;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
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
  if (open_fds > 0) kill(pid, SIGKILL);
  int st = 0;
  waitpid(pid, &st, 0);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return r;
}

class Daemon {
 public:
  Daemon(fs::path data, std::string token) : data_(std::move(data)), token_(std::move(token)) {}
  ~Daemon() { stop(); }
  // The token file is private to its owner (0600) unless `token_perms` says otherwise.
  void start(int workers = 2, fs::perms token_perms = fs::perms::owner_read | fs::perms::owner_write) {
    port_ = free_port();
    fs::create_directories(data_);
    const auto token_file = data_ / "token";
    std::ofstream(token_file) << token_ << "\n";
    fs::permissions(token_file, token_perms, fs::perm_options::replace);
    std::vector<std::string> args{ADHPACKD_PATH, "serve", "--listen", "127.0.0.1:" + std::to_string(port_), "--data",
                                  (data_ / "store").string(), "--workers", std::to_string(workers), "--token-file",
                                  token_file.string(), "--drain-timeout", "1", "--log-level", "warn"};
    const auto log = data_ / "daemon.log";
    pid_ = spawn_logged(std::move(args), log);
    wait_until_ready(pid_, log, [this] { return run(ADHPACK_PATH, {"--url", url(), "--timeout", "2", "health"}).code == 0; },
                     std::chrono::milliseconds(100));
  }
  void stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    int st = 0;
    waitpid(pid_, &st, 0);
    pid_ = -1;
  }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  const fs::path& data() const { return data_; }

 private:
  fs::path data_;
  std::string token_;
  unsigned short port_ = 0;
  pid_t pid_ = -1;
};

// A server that accepts connections and answers each with `reply` (or nothing, if empty, until
// the test ends) -- for the malformed-reply and timeout paths.
class FakeServer {
 public:
  explicit FakeServer(std::string reply) : reply_(std::move(reply)), acceptor_(ioc_) {
    acceptor_.open(net::ip::tcp::v4());
    acceptor_.bind(net::ip::tcp::endpoint(net::ip::make_address("127.0.0.1"), 0));
    acceptor_.listen();
    port_ = acceptor_.local_endpoint().port();
    thread_ = std::thread([this] { loop(); });
  }
  ~FakeServer() {
    stop_ = true;
    boost::system::error_code ec;
    // Wake accept() with a connection of our own.
    net::io_context ioc;
    net::ip::tcp::socket s(ioc);
    s.connect(net::ip::tcp::endpoint(net::ip::make_address("127.0.0.1"), port_), ec);
    thread_.join();
  }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }

 private:
  void loop() {
    std::vector<net::ip::tcp::socket> held;
    while (!stop_) {
      boost::system::error_code ec;
      net::ip::tcp::socket s(ioc_);
      acceptor_.accept(s, ec);
      if (ec || stop_) break;
      char buf[4096];
      s.read_some(net::buffer(buf), ec);
      if (reply_.empty()) {
        held.push_back(std::move(s));  // never answer
        continue;
      }
      net::write(s, net::buffer(reply_), ec);
      s.shutdown(net::ip::tcp::socket::shutdown_both, ec);
    }
  }
  std::string reply_;
  net::io_context ioc_;
  net::ip::tcp::acceptor acceptor_;
  unsigned short port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// Minimal well-formedness checking XML reader: elements with attributes, text, comments,
// the XML declaration. Throws on anything malformed (unbalanced tags, bad quoting, bare '&').
struct XmlElement {
  std::string name;
  std::map<std::string, std::string> attrs;
  std::vector<XmlElement> children;
  std::string text;
  template <class F>
  void visit(F&& f) const {
    f(*this);
    for (const auto& c : children) c.visit(f);
  }
};

class XmlReader {
 public:
  explicit XmlReader(const std::string& s) : s_(s) {}
  XmlElement parse() {
    skip_ws();
    if (s_.compare(i_, 5, "<?xml") == 0) {
      auto e = s_.find("?>", i_);
      if (e == std::string::npos) fail("unterminated XML declaration");
      i_ = e + 2;
    }
    skip_misc();
    XmlElement root = element();
    skip_misc();
    if (i_ != s_.size()) fail("content after the root element");
    return root;
  }

 private:
  [[noreturn]] void fail(const std::string& why) { throw std::runtime_error("XML: " + why + " at byte " + std::to_string(i_)); }
  void skip_ws() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  void skip_misc() {
    for (;;) {
      skip_ws();
      if (s_.compare(i_, 4, "<!--") == 0) {
        auto e = s_.find("-->", i_);
        if (e == std::string::npos) fail("unterminated comment");
        i_ = e + 3;
      } else {
        return;
      }
    }
  }
  std::string name() {
    const std::size_t b = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '-' || s_[i_] == '_' || s_[i_] == ':' || s_[i_] == '.')) ++i_;
    if (b == i_) fail("expected a name");
    return s_.substr(b, i_ - b);
  }
  void check_text(const std::string& t) {
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] == '<') fail("'<' in text or attribute");
      if (t[k] == '&') {
        auto e = t.find(';', k);
        const std::string ent = e == std::string::npos ? "" : t.substr(k + 1, e - k - 1);
        if (ent != "amp" && ent != "lt" && ent != "gt" && ent != "quot" && ent != "apos" && (ent.empty() || ent[0] != '#'))
          fail("bad entity '&" + ent + "'");
      }
    }
  }
  XmlElement element() {
    if (i_ >= s_.size() || s_[i_] != '<') fail("expected '<'");
    ++i_;
    XmlElement el;
    el.name = name();
    for (;;) {
      skip_ws();
      if (i_ >= s_.size()) fail("unterminated start tag");
      if (s_.compare(i_, 2, "/>") == 0) {
        i_ += 2;
        return el;
      }
      if (s_[i_] == '>') {
        ++i_;
        break;
      }
      const std::string an = name();
      skip_ws();
      if (i_ >= s_.size() || s_[i_] != '=') fail("expected '=' after attribute " + an);
      ++i_;
      skip_ws();
      const char q = i_ < s_.size() ? s_[i_] : 0;
      if (q != '"' && q != '\'') fail("unquoted attribute " + an);
      const auto e = s_.find(q, i_ + 1);
      if (e == std::string::npos) fail("unterminated attribute " + an);
      const std::string v = s_.substr(i_ + 1, e - i_ - 1);
      check_text(v);
      if (el.attrs.count(an)) fail("duplicate attribute " + an);
      el.attrs[an] = v;
      i_ = e + 1;
    }
    for (;;) {
      const auto lt = s_.find('<', i_);
      if (lt == std::string::npos) fail("unterminated element " + el.name);
      const std::string text = s_.substr(i_, lt - i_);
      check_text(text);
      el.text += text;
      i_ = lt;
      if (s_.compare(i_, 4, "<!--") == 0) {
        skip_misc();
        continue;
      }
      if (s_.compare(i_, 2, "</") == 0) {
        i_ += 2;
        if (name() != el.name) fail("mismatched end tag for " + el.name);
        skip_ws();
        if (i_ >= s_.size() || s_[i_] != '>') fail("expected '>'");
        ++i_;
        return el;
      }
      el.children.push_back(element());
    }
  }
  const std::string& s_;
  std::size_t i_ = 0;
};

}  // namespace adh::cli_test
