#include "server/http/server.hpp"

#include "api/ascii.hpp"
#include "server/config/limits.hpp"
#include "server/http/problem.hpp"
#include "server/thread_name.hpp"

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <openssl/err.h>
#include <openssl/ssl.h>
#include <openssl/x509.h>
#include <unistd.h>
#include <spdlog/spdlog.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace adh::http {
namespace beast = boost::beast;
namespace bhttp = boost::beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;
namespace lim = adh::server::limits;

namespace {

// Open connections, in total and per remote address: one client that opens sockets and sends
// nothing (slowloris) can hold kMaxConnectionsPerClient of them, not all kMaxConnections.
class ConnectionTable {
 public:
  explicit ConnectionTable(ConnectionLimits limits) : limits_(limits) {}
  enum class Admit { ok, per_client, total };
  Admit admit(const net::ip::address& a) {
    std::lock_guard lk(mu_);
    if (total_ >= limits_.total) return Admit::total;
    auto it = per_client_.find(a);
    if (it != per_client_.end() && it->second >= limits_.per_client) return Admit::per_client;
    ++per_client_[a];
    ++total_;
    return Admit::ok;
  }
  void release(const net::ip::address& a) {
    std::lock_guard lk(mu_);
    if (auto it = per_client_.find(a); it != per_client_.end() && --it->second == 0) per_client_.erase(it);
    --total_;
  }
  const ConnectionLimits& limits() const { return limits_; }

 private:
  const ConnectionLimits limits_;
  std::mutex mu_;
  std::map<net::ip::address, int> per_client_;
  int total_ = 0;
};

// A session's place in the table, given back when the session ends (it may outlive the server).
struct ConnectionSlot {
  ConnectionSlot(std::shared_ptr<ConnectionTable> t, net::ip::address a) : table(std::move(t)), client(a) {}
  ~ConnectionSlot() { table->release(client); }
  std::shared_ptr<ConnectionTable> table;
  net::ip::address client;
  ConnectionSlot(const ConnectionSlot&) = delete;
  ConnectionSlot& operator=(const ConnectionSlot&) = delete;
};

// One line per kAcceptLogInterval, so a flood of refusals cannot flood the log too.
class LogThrottle {
 public:
  bool due() {
    const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
    auto last = last_.load();
    const auto gap = std::chrono::duration_cast<std::chrono::steady_clock::duration>(lim::kAcceptLogInterval).count();
    return (last == 0 || now - last >= gap) && last_.compare_exchange_strong(last, now);
  }

 private:
  std::atomic<std::chrono::steady_clock::rep> last_{0};
};

Response with_retry(Response r) {
  r.headers.emplace_back("Retry-After", "5");
  return r;
}

// An import body streaming to disk: it holds one of kMaxConcurrentUploads places, and its file,
// under the data directory's uploads/, is removed when the last owner lets go of it.
class UploadFile {
 public:
  static std::shared_ptr<UploadFile> claim(AppContext& ctx) {
    if (ctx.uploads.fetch_add(1) >= lim::kMaxConcurrentUploads) {
      --ctx.uploads;
      return nullptr;
    }
    static std::atomic<std::uint64_t> serial{0};
    const auto dir = upload_directory(ctx);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);  // a failure shows when the file is opened
    const auto name = "import-" + std::to_string(::getpid()) + "-" + std::to_string(++serial) + ".json";
    return std::shared_ptr<UploadFile>(new UploadFile(ctx, dir / name));
  }
  ~UploadFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
    --ctx_.uploads;
  }
  const std::filesystem::path& path() const { return path_; }
  UploadFile(const UploadFile&) = delete;
  UploadFile& operator=(const UploadFile&) = delete;

 private:
  UploadFile(AppContext& ctx, std::filesystem::path p) : ctx_(ctx), path_(std::move(p)) {}
  AppContext& ctx_;
  std::filesystem::path path_;
};

// One connection: Stream is beast::tcp_stream (http) or beast::ssl_stream over it (https).
template <class Stream>
class Session : public std::enable_shared_from_this<Session<Stream>> {
  static constexpr bool kTls = !std::is_same_v<Stream, beast::tcp_stream>;
  using std::enable_shared_from_this<Session<Stream>>::shared_from_this;

 public:
  template <class... TlsContext>
  Session(tcp::socket&& s, AppContext& ctx, net::io_context& pool, std::unique_ptr<ConnectionSlot> slot,
          TlsContext&... tls)
      : stream_(std::move(s), tls...), ctx_(ctx), pool_(pool), slot_(std::move(slot)) {}
  ~Session() = default;
  void run() {
    net::dispatch(stream_.get_executor(), beast::bind_front_handler(&Session::start, shared_from_this()));
  }

 private:
  auto& lowest() { return beast::get_lowest_layer(stream_); }

  // https: the handshake first, under its own deadline; a client that speaks plain HTTP to the
  // port fails here and is closed (logged at debug, as a scan would be).
  void start() {
    if constexpr (kTls) {
      lowest().expires_after(lim::kTlsHandshakeTimeout);
      stream_.async_handshake(net::ssl::stream_base::server, [self = shared_from_this()](beast::error_code ec) {
        if (ec) {
          spdlog::debug("TLS handshake failed: {}", ec.message());
          return self->close_socket();
        }
        self->do_read();
      });
    } else {
      do_read();
    }
  }

  // Two deadlines: the headers must be complete kHeaderTimeout after the connection opened (or
  // the last answer was sent: this is also the keep-alive idle limit), then the body has
  // kReadTimeout. A socket that trickles or sends nothing gives its slot back quickly.
  void do_read() {
    parser_.emplace();
    // Beast checks a Content-Length against the limit as the header ends: there it is the
    // largest any route allows, and on_header sets the request's own before any body is read.
    parser_->body_limit(lim::kMaxImportBodyBytes);
    parser_->header_limit(lim::kMaxHeaderBytes);
    lowest().expires_after(lim::kHeaderTimeout);
    bhttp::async_read_header(stream_, buffer_, *parser_,
                             beast::bind_front_handler(&Session::on_header, shared_from_this()));
  }

  template <class Message>
  static bool import_target(const Message& m) {
    if (m.method() != bhttp::verb::post) return false;
    Request r;
    r.target = std::string(m.target());
    to_origin_form(r);
    return r.target == "/v1/import";
  }
  template <class Message>
  static std::size_t body_limit_of(const Message& m) {
    return import_target(m) ? lim::kMaxImportBodyBytes : lim::kMaxBodyBytes;
  }
  static Response payload_too_large(std::size_t limit) {
    return problem(413, "payload-too-large", "Payload too large",
                   "request bodies to this route are limited to " + std::to_string(limit) + " bytes");
  }

  void on_header(beast::error_code ec, std::size_t) {
    if (ec) return on_read(ec, 0);
    const auto& m = parser_->get();
    version_ = m.version();
    // A coding we do not decode would leave its body on the wire to be read as the next request
    // (smuggling): refused, and the connection closed (RFC 9112 6.1).
    if (auto coding = m.find(bhttp::field::transfer_encoding); coding != m.end()) {
      const std::string value = api::ascii_lower(std::string(coding->value()));
      if (value != "chunked")
        return send_problem(problem(501, "transfer-coding-not-implemented", "Transfer coding not implemented",
                                    "Transfer-Encoding '" + std::string(coding->value()) +
                                        "' is not supported: send the body with Content-Length or as chunked alone"));
    }
    if (auto bad = head_problem(m)) return send_problem(std::move(*bad));
    const std::size_t limit = body_limit_of(m);
    if (const auto declared = parser_->content_length(); declared && *declared > limit)
      return send_problem(payload_too_large(limit));
    if (import_target(m)) return admit_upload();
    parser_->body_limit(limit);
    continue_then([self = shared_from_this()] {
      self->lowest().expires_after(lim::kReadTimeout);
      bhttp::async_read(self->stream_, self->buffer_, *self->parser_,
                        beast::bind_front_handler(&Session::on_read, self));
    });
  }

  // A client that sent `Expect: 100-continue` waits for the interim answer before its body
  // (RFC 9110 10.1.1): sent once the request is admitted, never before a refusal.
  template <class Next>
  void continue_then(Next next) {
    const auto& m = parser_->get();
    auto expect = m.find(bhttp::field::expect);
    if (expect == m.end() || api::ascii_lower(std::string(expect->value())) != "100-continue" || m.version() < 11)
      return next();
    static const std::string kContinue = "HTTP/1.1 100 Continue\r\n\r\n";
    lowest().expires_after(lim::kWriteTimeout);
    net::async_write(stream_, net::buffer(kContinue), [self = shared_from_this(), next](beast::error_code ec, std::size_t) {
      if (ec) return self->close();
      next();
    });
  }

  // A bundle import may be far larger than any other body. The handler's checks of the headers
  // (Host, Origin, the token: a ledger read, so on the handler pool) come first; only a caller
  // they admit gets its body read, streamed to a file, never into memory.
  void admit_upload() {
    Request head = request_head(parser_->get());
    net::post(pool_, [self = shared_from_this(), head = std::move(head)]() {
      auto refusal = http::admit_upload(head, self->ctx_);
      net::post(self->stream_.get_executor(), [self, refusal = std::move(refusal)]() mutable {
        self->on_upload_admitted(std::move(refusal));
      });
    });
  }

  void on_upload_admitted(std::optional<Response> refusal) {
    if (refusal) return send_problem(std::move(*refusal));
    upload_ = UploadFile::claim(ctx_);
    if (!upload_)
      return send_problem(with_retry(problem(503, "too-many-uploads", "Too many uploads",
                                             "at most " + std::to_string(lim::kMaxConcurrentUploads) +
                                                 " bundle imports are read at once; try again shortly")));
    upload_parser_.emplace(std::move(*parser_));
    upload_parser_->body_limit(lim::kMaxImportBodyBytes);
    beast::error_code ec;
    upload_parser_->get().body().open(upload_->path().c_str(), beast::file_mode::write_new, ec);
    if (ec) {
      spdlog::error("import: cannot write {}: {}", upload_->path().string(), ec.message());
      upload_.reset();
      return send_problem(with_retry(problem(503, "storage-unavailable", "Storage unavailable",
                                             "the daemon cannot store the request body: " + ec.message())));
    }
    continue_then([self = shared_from_this()] {
      self->lowest().expires_after(lim::kUploadReadTimeout);
      bhttp::async_read(self->stream_, self->buffer_, *self->upload_parser_,
                        beast::bind_front_handler(&Session::on_upload_read, self));
    });
  }

  void on_upload_read(beast::error_code ec, std::size_t) {
    if (read_failed(ec, lim::kMaxImportBodyBytes)) return upload_.reset();
    auto& msg = upload_parser_->get();
    msg.body().close();
    Request req = request_head(msg);
    req.body_file = upload_->path().string();
    upload_parser_.reset();
    dispatch(std::move(req), std::move(upload_));
  }

  void on_read(beast::error_code ec, std::size_t) {
    // A Content-Length over the largest limit fails as the header ends: the start line is read by then.
    if (read_failed(ec, body_limit_of(parser_->get()))) return;
    auto& msg = parser_->get();
    Request req = request_head(msg);
    req.body = std::move(msg.body());
    // A read the response cache answers costs a lookup: answered here, on the I/O thread, with
    // the cached bytes themselves. Two thread hops (to the handler pool and back) were each a
    // wait for a core on a loaded machine.
    if (auto hit = cached_answer(req, ctx_)) return send_shared(std::move(hit));
    dispatch(std::move(req), nullptr);
  }

  // The end of a read that did not give a request: true when it was answered or closed here.
  bool read_failed(beast::error_code ec, std::size_t body_limit) {
    if constexpr (kTls) {
      // The peer closed without close_notify, or sent something that is not TLS: nothing to answer.
      if (ec == net::ssl::error::stream_truncated || ec.category() == net::error::get_ssl_category()) {
        close_socket();
        return true;
      }
    }
    if (!ec) return false;
    if (ec == bhttp::error::end_of_stream || ec == net::error::eof || ec == beast::error::timeout ||
        ec == net::error::operation_aborted || ec == net::error::connection_reset)
      close();
    else if (ec == bhttp::error::body_limit)
      send_problem(payload_too_large(body_limit));
    else if (ec == boost::system::errc::no_space_on_device)  // a body streamed to a full disk (an import)
      send_problem(with_retry(problem(507, "insufficient-storage", "Insufficient storage",
                                      "the disk holding the data directory is full: the request body could not be stored")));
    else if (ec == bhttp::error::header_limit)
      send_problem(problem(431, "headers-too-large", "Request header fields too large",
                           "request headers are limited to " + std::to_string(lim::kMaxHeaderBytes) + " bytes"));
    else
      send_problem(problem(400, "bad-request", "Bad request", std::string("malformed HTTP: ") + ec.message()));
    return true;
  }

  // What is wrong with a request's start line and headers before any route sees them.
  template <class Message>
  std::optional<Response> head_problem(const Message& msg) {
    // RFC 9112 3.2: an HTTP/1.1 request without Host, or with two, is a 400; the Host check of
    // the handler (DNS rebinding) must not be skipped by leaving the header out.
    const auto hosts = msg.count(bhttp::field::host);
    if ((msg.version() >= 11 && hosts == 0) || hosts > 1)
      return problem(400, "bad-request", "Bad request", "an HTTP/1.1 request needs exactly one Host header");
    if (msg.target().size() > lim::kMaxTargetBytes)
      return problem(414, "uri-too-long", "URI too long",
                     "request targets are limited to " + std::to_string(lim::kMaxTargetBytes) + " bytes");
    // Two credentials are two callers: which one acts would be the parser's choice.
    if (msg.count(bhttp::field::authorization) > 1)
      return problem(400, "bad-request", "Bad request", "a request may carry one Authorization header, not " +
                                                            std::to_string(msg.count(bhttp::field::authorization)));
    return std::nullopt;
  }

  // RFC 9112 3.2.2: an absolute-form target ("http://host:port/path?q") is accepted; its authority
  // replaces the Host header and the rest is the origin-form target the routes know.
  static void to_origin_form(Request& req) {
    const std::string lower = api::ascii_lower(req.target.substr(0, 8));
    const std::size_t scheme = lower.rfind("http://", 0) == 0 ? 7 : lower.rfind("https://", 0) == 0 ? 8 : 0;
    if (scheme == 0) return;
    const std::size_t path = req.target.find_first_of("/?", scheme);
    req.headers["host"] = req.target.substr(scheme, path == std::string::npos ? std::string::npos : path - scheme);
    req.target = path == std::string::npos ? "/" : (req.target[path] == '?' ? "/" : "") + req.target.substr(path);
  }

  template <class Message>
  Request request_head(const Message& msg) {
    keep_alive_ = msg.keep_alive();
    version_ = msg.version();
    Request req;
    req.method = std::string(msg.method_string());
    req.target = std::string(msg.target());
    for (const auto& f : msg) req.headers[api::ascii_lower(std::string(f.name_string()))] = std::string(f.value());
    to_origin_form(req);
    head_ = req.method == "HEAD";
    return req;
  }

  // The handler may block on SQLite or spend seconds in the EOS fit: run it on the handler
  // pool so the I/O threads keep serving other connections, then answer on this strand. An
  // upload's file is removed (and its place given back) once the handler is done with it.
  void dispatch(Request req, std::shared_ptr<UploadFile> upload) {
    net::post(pool_, [self = shared_from_this(), req = std::move(req), upload = std::move(upload)]() mutable {
      Response res = handle(req, self->ctx_);
      upload.reset();
      net::post(self->stream_.get_executor(),
                [self, res = std::move(res)]() mutable { self->respond(std::move(res)); });
    });
  }

  void respond(Response res) {
    if (res.sse_job) {
      sse_slot_ = std::move(res.sse_slot);
      sse_caller_ = std::move(res.sse_caller);
      return start_sse(*res.sse_job);
    }
    if (!res.file_path.empty()) return send_file(std::move(res));
    send(std::move(res));
  }

  void send_problem(Response r) {
    keep_alive_ = false;
    linger_ = true;  // the client may still be sending the body we refused
    ctx_.jobs.metrics().count_request(r.status);
    send(std::move(r));
  }

  template <class Body>
  void common_headers(bhttp::response<Body>& m, const Response& r) {
    m.set(bhttp::field::server, "adhpackd");
    m.set(bhttp::field::content_type, r.content_type);
    for (const auto& [k, v] : r.headers) m.set(k, v);
    m.keep_alive(keep_alive_);
    // An HTTP/1.0 client keeps the connection only when told so (the answer stays HTTP/1.1, the
    // highest version below the request's major, RFC 9110 6.2).
    if (version_ == 10 && keep_alive_) m.set(bhttp::field::connection, "keep-alive");
  }

  void send(Response r) {
    auto m = std::make_shared<bhttp::response<bhttp::string_body>>(static_cast<bhttp::status>(r.status), 11);
    common_headers(*m, r);
    const auto n = r.body.size();
    if (!head_) m->body() = std::move(r.body);
    m->content_length(n);
    lowest().expires_after(lim::kWriteTimeout);
    bhttp::async_write(stream_, *m, [self = shared_from_this(), m](beast::error_code ec, std::size_t) {
      self->after_write(ec, m->need_eof());
    });
  }

  // A cached answer, shared by every request it answers: Beast writes straight from the cache's
  // bytes (a span body), which `r` keeps alive until the write completes.
  void send_shared(std::shared_ptr<const Response> r) {
    auto m = std::make_shared<bhttp::response<bhttp::span_body<const char>>>(static_cast<bhttp::status>(r->status), 11);
    common_headers(*m, *r);
    if (!head_) m->body() = {r->body.data(), r->body.size()};
    m->content_length(r->body.size());
    lowest().expires_after(lim::kWriteTimeout);
    bhttp::async_write(stream_, *m, [self = shared_from_this(), m, r](beast::error_code ec, std::size_t) {
      self->after_write(ec, m->need_eof());
    });
  }

  void send_file(Response r) {
    bhttp::file_body::value_type body;
    beast::error_code ec;
    body.open(r.file_path.c_str(), beast::file_mode::scan, ec);
    if (ec) return send(problem(404, "not-found", "Not found", "the file could not be opened"));
    const auto size = body.size();
    lowest().expires_after(lim::kWriteTimeout);
    if (head_) {
      auto h = std::make_shared<bhttp::response<bhttp::empty_body>>(bhttp::status::ok, 11);
      common_headers(*h, r);
      h->content_length(size);
      bhttp::async_write(stream_, *h, [self = shared_from_this(), h](beast::error_code e, std::size_t) {
        self->after_write(e, h->need_eof());
      });
      return;
    }
    auto m = std::make_shared<bhttp::response<bhttp::file_body>>(std::piecewise_construct, std::make_tuple(std::move(body)),
                                                                  std::make_tuple(bhttp::status::ok, 11));
    common_headers(*m, r);
    m->content_length(size);
    bhttp::async_write(stream_, *m, [self = shared_from_this(), m](beast::error_code e, std::size_t) {
      self->after_write(e, m->need_eof());
    });
  }

  void after_write(beast::error_code ec, bool eof) {
    if (ec) return close();
    if (linger_) return linger_close();
    if (eof || !keep_alive_) return close();
    do_read();
  }

  // Lingering close (as nginx does): stop sending, then read and drop what the client still
  // sends for a moment, so it gets to read our 4xx instead of a reset on its next write.
  void linger_close() {
    if constexpr (kTls) return close();  // TLS ends with close_notify; the client reads our answer first
    beast::error_code ec;
    lowest().socket().shutdown(tcp::socket::shutdown_send, ec);
    linger_budget_ = lim::kLingerMaxBytes;
    lowest().expires_after(lim::kLingerTimeout);
    linger_read();
  }
  void linger_read() {
    stream_.async_read_some(net::buffer(linger_buf_), [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      if (ec || n >= self->linger_budget_) return self->close();
      self->linger_budget_ -= n;
      self->linger_read();
    });
  }

  // ---- Server-Sent Events: one frame whenever the job's JSON changes, until it is terminal ----
  void start_sse(std::int64_t id) {
    sse_ = true;
    sse_id_ = id;
    sse_started_ = std::chrono::steady_clock::now();
    last_write_ = sse_started_;
    last_auth_ = sse_started_;
    timer_.emplace(stream_.get_executor());
    out_ =
        "HTTP/1.1 200 OK\r\nServer: adhpackd\r\nContent-Type: text/event-stream\r\nCache-Control: no-cache\r\n"
        "Connection: close\r\n\r\n";
    if (head_) return write_raw(true);
    sse_tick();
  }

  void sse_tick() {
    // A token revoked while the stream is open stops it (it kept receiving events for up to 24 h).
    const auto now = std::chrono::steady_clock::now();
    if (now - last_auth_ >= lim::kSseReauthInterval) {
      last_auth_ = now;
      if (stream_refusal(sse_caller_, ctx_)) return close();
    }
    auto ev = job_event(ctx_, sse_id_);
    bool done = !ev || ev->terminal ||
                std::chrono::steady_clock::now() - sse_started_ > lim::kSseMaxDuration || ctx_.draining;
    if (ev && ev->data != last_data_) {
      out_ += "event: " + ev->event + "\nid: " + std::to_string(++seq_) + "\ndata: " + ev->data + "\n\n";
      last_data_ = ev->data;
    } else if (std::chrono::steady_clock::now() - last_write_ > lim::kSseKeepAlive) {
      out_ += ": keep-alive\n\n";
    }
    if (out_.empty()) return sse_wait();
    write_raw(done);
  }

  void write_raw(bool then_close) {
    auto buf = std::make_shared<std::string>(std::move(out_));
    out_.clear();
    lowest().expires_after(lim::kWriteTimeout);
    net::async_write(stream_, net::buffer(*buf), [self = shared_from_this(), buf, then_close](beast::error_code ec, std::size_t) {
      if (ec || then_close) return self->close();
      self->last_write_ = std::chrono::steady_clock::now();
      self->sse_wait();
    });
  }

  void sse_wait() {
    lowest().expires_never();
    timer_->expires_after(lim::kSsePollInterval);
    timer_->async_wait([self = shared_from_this()](beast::error_code ec) {
      if (ec) return self->close();
      self->sse_tick();
    });
  }

  void close() {
    if constexpr (kTls) {
      if (tls_closing_) return close_socket();
      tls_closing_ = true;
      lowest().expires_after(lim::kTlsShutdownTimeout);
      stream_.async_shutdown([self = shared_from_this()](beast::error_code) { self->close_socket(); });
    } else {
      close_socket();
    }
  }
  void close_socket() {
    beast::error_code ec;
    lowest().socket().shutdown(tcp::socket::shutdown_send, ec);
    lowest().socket().close(ec);
  }

  Stream stream_;
  bool tls_closing_ = false;
  beast::flat_buffer buffer_;
  AppContext& ctx_;
  net::io_context& pool_;  // the handler threads' (Server::Impl)
  std::unique_ptr<ConnectionSlot> slot_;
  std::optional<bhttp::request_parser<bhttp::string_body>> parser_;
  std::optional<bhttp::request_parser<bhttp::file_body>> upload_parser_;  // an import's body, to a file
  std::shared_ptr<UploadFile> upload_;
  bool keep_alive_ = false;
  unsigned version_ = 11;  // the request's HTTP version (10 or 11)
  bool head_ = false;
  bool linger_ = false;
  std::size_t linger_budget_ = 0;
  std::array<char, 8192> linger_buf_{};
  // SSE
  bool sse_ = false;
  std::shared_ptr<void> sse_slot_;                   // its place under kMaxEventStreams
  std::map<std::string, std::string> sse_caller_;    // Host and Authorization, checked every kSseReauthInterval
  std::chrono::steady_clock::time_point last_auth_;
  std::int64_t sse_id_ = 0;
  std::uint64_t seq_ = 0;
  std::optional<net::steady_timer> timer_;
  std::string out_, last_data_;
  std::chrono::steady_clock::time_point sse_started_, last_write_;
};

// The server's TLS context: TLS 1.2 or newer, the certificate chain and its key, checked to match.
std::unique_ptr<net::ssl::context> tls_context(const TlsFiles& files) {
  for (const auto& [what, path] : {std::pair{"certificate", files.cert}, std::pair{"key", files.key}}) {
    std::ifstream in(path);
    if (!in)
      throw std::runtime_error(std::string("cannot read the TLS ") + what + " file " + path.string() + ": " +
                               std::strerror(errno));
  }
  auto ctx = std::make_unique<net::ssl::context>(net::ssl::context::tls_server);
  ctx->set_options(net::ssl::context::default_workarounds | net::ssl::context::no_sslv2 | net::ssl::context::no_sslv3 |
                   net::ssl::context::no_tlsv1 | net::ssl::context::no_tlsv1_1 | net::ssl::context::single_dh_use);
  beast::error_code ec;
  ctx->use_certificate_chain_file(files.cert.string(), ec);
  if (ec)
    throw std::runtime_error("the TLS certificate file " + files.cert.string() + " holds no PEM certificate: " + ec.message());
  const auto mismatch = [&] {
    ERR_clear_error();
    return std::runtime_error("the TLS key " + files.key.string() + " does not belong to the certificate " +
                              files.cert.string());
  };
  ctx->use_private_key_file(files.key.string(), net::ssl::context::pem, ec);
  // OpenSSL checks the key against the certificate as it loads it.
  if (ec && ec.category() == net::error::get_ssl_category() &&
      ERR_GET_REASON(static_cast<unsigned long>(ec.value())) == X509_R_KEY_VALUES_MISMATCH)
    throw mismatch();
  if (ec) throw std::runtime_error("the TLS key file " + files.key.string() + " holds no PEM private key: " + ec.message());
  if (SSL_CTX_check_private_key(ctx->native_handle()) != 1) throw mismatch();
  return ctx;
}

}  // namespace

void check_tls_files(const TlsFiles& files) { (void)tls_context(files); }

struct Server::Impl {
  Impl(net::io_context& io, AppContext& c, const std::optional<TlsFiles>& tls_files, ConnectionLimits limits)
      : ioc(io), ctx(c), acceptor(net::make_strand(io)), backoff(acceptor.get_executor()),
        connections(std::make_shared<ConnectionTable>(limits)) {
    if (tls_files) tls = tls_context(*tls_files);
    for (int i = 0; i < lim::kHandlerThreads; ++i)
      handlers.emplace_back([this, i] {
        server::name_this_thread("adh-http-" + std::to_string(i));
        pool.run();
      });
  }
  // As a thread pool's join: the handlers queued still run, then the threads end.
  ~Impl() {
    pool_work.reset();
    for (auto& t : handlers) t.join();
  }

  void do_accept() {
    acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
      if (ec == net::error::operation_aborted || !acceptor.is_open()) return;
      if (ec) return accept_failed(ec);
      admit(std::move(socket));
      do_accept();
    });
  }

  // Out of file descriptors (EMFILE/ENFILE) the pending connection stays in the backlog, so an
  // immediate retry fails again at once and would spin a core. Pause, log, retry.
  void accept_failed(const beast::error_code& ec) {
    ctx.jobs.metrics().count_accept_error();
    if (accept_log.due())
      spdlog::error("accept failed: {}; pausing {} ms between attempts until it succeeds", ec.message(),
                    lim::kAcceptBackoff.count());
    backoff.expires_after(lim::kAcceptBackoff);
    backoff.async_wait([this](beast::error_code e) {
      if (e || !acceptor.is_open()) return;
      do_accept();
    });
  }

  void admit(tcp::socket socket) {
    beast::error_code ec;
    const auto peer = socket.remote_endpoint(ec);
    if (ec) return;  // already gone
    switch (connections->admit(peer.address())) {
      case ConnectionTable::Admit::ok: {
        // Each answer goes out as soon as it is written: with Nagle's algorithm the tail of a
        // page larger than one segment waits for the client's (delayed) ACK of the first.
        socket.set_option(tcp::no_delay(true), ec);
        auto slot = std::make_unique<ConnectionSlot>(connections, peer.address());
        if (tls)
          std::make_shared<Session<beast::ssl_stream<beast::tcp_stream>>>(std::move(socket), ctx, pool, std::move(slot), *tls)
              ->run();
        else
          std::make_shared<Session<beast::tcp_stream>>(std::move(socket), ctx, pool, std::move(slot))->run();
        return;
      }
      case ConnectionTable::Admit::per_client:
        ctx.jobs.metrics().count_refused_per_client();
        if (refuse_log.due())
          spdlog::warn("connection from {} refused: it holds {} connections already (--max-connections-per-client)",
                       peer.address().to_string(), connections->limits().per_client);
        break;
      case ConnectionTable::Admit::total:
        ctx.jobs.metrics().count_refused_total();
        if (refuse_log.due())
          spdlog::warn("connection refused: {} connections open (--max-connections)", connections->limits().total);
        break;
    }
    socket.close(ec);
  }

  net::io_context& ioc;
  AppContext& ctx;
  tcp::acceptor acceptor;
  net::steady_timer backoff;  // between failed accepts
  // Request handlers: kHandlerThreads threads (named, so a profile tells them from I/O) run this.
  net::io_context pool{lim::kHandlerThreads};
  std::optional<net::executor_work_guard<net::io_context::executor_type>> pool_work{pool.get_executor()};
  std::vector<std::thread> handlers;
  std::unique_ptr<net::ssl::context> tls;  // https only, when set
  std::shared_ptr<ConnectionTable> connections;
  LogThrottle accept_log, refuse_log;
};

Server::Server(net::io_context& ioc, AppContext& ctx, const std::string& host, std::uint16_t port,
               const std::optional<TlsFiles>& tls, ConnectionLimits limits)
    : impl_(std::make_unique<Impl>(ioc, ctx, tls, limits)) {
  const tcp::endpoint ep(net::ip::make_address(host), port);
  auto& a = impl_->acceptor;
  a.open(ep.protocol());
  a.set_option(net::socket_base::reuse_address(true));
  a.bind(ep);
  a.listen(net::socket_base::max_listen_connections);
}

Server::~Server() = default;

void Server::start() { impl_->do_accept(); }

void Server::stop_accepting() {
  net::post(impl_->acceptor.get_executor(), [this] {
    beast::error_code ec;
    impl_->acceptor.close(ec);
    impl_->backoff.cancel();
  });
}

std::uint16_t Server::port() const { return impl_->acceptor.local_endpoint().port(); }

}  // namespace adh::http
