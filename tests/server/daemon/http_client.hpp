#pragma once
// A small blocking HTTP/1.1 client for the daemon tests (Beast), plus raw-bytes access for
// malformed requests a well-behaved client cannot send.
#include <utility>  // Boost 1.74 asio/awaitable.hpp uses std::exchange without it

#include "common/api/ascii.hpp"

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include <map>
#include <string>

namespace adh::test {

struct HttpResult {
  int status = 0;
  std::map<std::string, std::string> headers;  // lower-cased names
  std::string body;
  std::string header(const std::string& n) const {
    auto it = headers.find(n);
    return it == headers.end() ? std::string() : it->second;
  }
};

inline HttpResult http_request(unsigned short port, const std::string& method, const std::string& target,
                               const std::string& body = "",
                               const std::map<std::string, std::string>& headers = {}) {
  namespace net = boost::asio;
  namespace bhttp = boost::beast::http;
  net::io_context ioc;
  boost::beast::tcp_stream stream(ioc);
  stream.expires_after(std::chrono::seconds(30));
  stream.connect(net::ip::tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  bhttp::request<bhttp::string_body> req(bhttp::string_to_verb(method), target, 11);
  req.set(bhttp::field::host, "127.0.0.1");
  bool ct = false;
  for (const auto& [k, v] : headers) {
    req.set(k, v);
    ct = ct || k == "Content-Type";
  }
  if (!body.empty() && !ct) req.set(bhttp::field::content_type, "application/json");
  req.body() = body;
  req.prepare_payload();
  bhttp::write(stream, req);
  boost::beast::flat_buffer buf;
  bhttp::response_parser<bhttp::string_body> parser;
  parser.body_limit(512u << 20);
  if (method == "HEAD") parser.skip(true);
  bhttp::read(stream, buf, parser);
  auto& res = parser.get();
  HttpResult out;
  out.status = res.result_int();
  for (const auto& f : res) {
    out.headers[adh::api::ascii_lower(std::string(f.name_string()))] = std::string(f.value());
  }
  out.body = res.body();
  boost::beast::error_code ec;
  stream.socket().shutdown(net::ip::tcp::socket::shutdown_both, ec);
  return out;
}

// GET from a chosen local address (any of 127/8 reaches a loopback daemon): to the daemon
// that is another client. status 0: the connection was closed unanswered.
inline HttpResult http_get_from(const std::string& source, unsigned short port, const std::string& target) {
  namespace net = boost::asio;
  namespace bhttp = boost::beast::http;
  net::io_context ioc;
  boost::beast::tcp_stream stream(ioc);
  stream.expires_after(std::chrono::seconds(30));
  stream.socket().open(net::ip::tcp::v4());
  stream.socket().bind(net::ip::tcp::endpoint(net::ip::make_address(source), 0));
  stream.connect(net::ip::tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  bhttp::request<bhttp::empty_body> req(bhttp::verb::get, target, 11);
  req.set(bhttp::field::host, "127.0.0.1");
  boost::beast::error_code ec;
  bhttp::write(stream, req, ec);
  boost::beast::flat_buffer buf;
  bhttp::response<bhttp::string_body> res;
  if (!ec) bhttp::read(stream, buf, res, ec);
  HttpResult out;
  if (ec) return out;
  out.status = res.result_int();
  out.body = res.body();
  return out;
}

// Sends bytes as they are and returns everything the server sends back until it closes
// (or 10 s pass).
inline std::string raw_request(unsigned short port, const std::string& bytes) {
  namespace net = boost::asio;
  net::io_context ioc;
  boost::beast::tcp_stream stream(ioc);
  stream.expires_after(std::chrono::seconds(10));
  stream.connect(net::ip::tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  boost::beast::error_code ec;
  net::write(stream.socket(), net::buffer(bytes), ec);
  std::string out;
  char buf[4096];
  for (;;) {
    std::size_t n = stream.socket().read_some(net::buffer(buf), ec);
    out.append(buf, n);
    if (ec) break;
  }
  return out;
}

}  // namespace adh::test
