#pragma once
// Test helpers for the client: the real daemon with a token file, started and awaited through
// `adhpack health` (tests/support runs the binaries), a tiny XML reader for the SVG plots, and
// fake servers that misbehave.
#include <utility>  // Boost 1.74 asio/awaitable.hpp uses std::exchange without it

#include <boost/asio.hpp>
#include <nlohmann/json.hpp>

#include "tests/support/process.hpp"
#include "tests/support/scratch.hpp"
#include "tests/support/specs.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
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

#if !defined(ADHPACK_PATH) || !defined(ADHPACKD_PATH)
#error "ADHPACK_PATH and ADHPACKD_PATH must name the adhpack and adhpackd binaries"
#endif

namespace adh::cli_test {
namespace fs = std::filesystem;
using adh::test::free_port;
using adh::test::remove_unless_kept;
using adh::test::run;
using adh::test::RunResult;
using adh::test::slurp;
using adh::test::spawn_logged;
using adh::test::temp_dir;
using adh::test::wait_until_ready;
namespace net = boost::asio;

// `adhpack ARGS...` with XDG_CONFIG_HOME under `dir` unless `env` names one, so no user's config
// file is read.
inline RunResult adhpack_in(const fs::path& dir, const std::vector<std::string>& args,
                            std::map<std::string, std::string> env = {}) {
  if (!env.count("XDG_CONFIG_HOME")) env["XDG_CONFIG_HOME"] = (dir / "xdg").string();
  return run(ADHPACK_PATH, args, env);
}

// `adhpack ARGS...` on a terminal of its own (a pseudo-terminal `columns` wide: stdin, stdout and
// stderr all the terminal), `input` typed into it at the start (the terminal holds it until the
// program reads a line). `out` is everything the terminal showed (the typed input's echo, CR LF
// line ends, escape sequences); `err` is empty. Killed after `timeout_s`.
inline RunResult adhpack_on_a_terminal(const fs::path& dir, const std::vector<std::string>& args,
                                       std::map<std::string, std::string> env, const std::string& input,
                                       int timeout_s = 120, unsigned short columns = 100) {
  if (!env.count("XDG_CONFIG_HOME")) env["XDG_CONFIG_HOME"] = (dir / "xdg").string();
  struct winsize ws {};
  ws.ws_row = 40;
  ws.ws_col = columns;
  int master = -1;
  const pid_t pid = ::forkpty(&master, nullptr, nullptr, &ws);
  if (pid < 0) throw std::runtime_error("forkpty failed");
  if (pid == 0) {
    for (const char* k : {"ADHPACK_URL", "ADHPACK_TOKEN", "ADHPACK_CA_FILE"}) ::unsetenv(k);
    for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
    std::vector<std::string> argv{ADHPACK_PATH};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    ::execv(cargv[0], cargv.data());
    ::_exit(127);
  }
  if (!input.empty()) (void)!::write(master, input.data(), input.size());
  RunResult r;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  char buf[4096];
  for (;;) {
    pollfd p{master, POLLIN, 0};
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      ::kill(pid, SIGKILL);
      break;
    }
    if (::poll(&p, 1, static_cast<int>(std::min<long long>(left, 200))) <= 0) continue;
    const ssize_t n = ::read(master, buf, sizeof buf);
    if (n <= 0) break;  // EIO once the program and the terminal's last writer are gone
    r.out.append(buf, static_cast<std::size_t>(n));
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(master);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

// Writes `j` (indented) to dir/name and returns the file's path.
inline std::string write_json(const fs::path& dir, const std::string& name, const nlohmann::json& j) {
  const auto p = dir / name;
  std::ofstream(p) << j.dump(2);
  return p.string();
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
  void stop() { adh::test::stop_process(pid_, SIGTERM); }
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
