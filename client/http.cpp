#include "client/http.hpp"

#include "common/api/ascii.hpp"

#include <utility>  // Boost 1.74 asio/awaitable.hpp uses std::exchange without it

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include <cctype>

namespace adh::client {
namespace net = boost::asio;
namespace beast = boost::beast;
namespace bhttp = beast::http;

std::string Url::str() const { return scheme + "://" + host + ":" + port + base; }

Url parse_url(const std::string& text) {
  Url u;
  const auto sep = text.find("://");
  if (sep == std::string::npos) throw std::invalid_argument("'" + text + "' is not a URL (expected http://HOST:PORT)");
  u.scheme = text.substr(0, sep);
  u.scheme = api::ascii_lower(u.scheme);
  if (u.scheme == "https")
    throw std::invalid_argument("https is not supported by this client; reach adhpackd over http (e.g. through an SSH tunnel)");
  if (u.scheme != "http") throw std::invalid_argument("unsupported URL scheme '" + u.scheme + "' (expected http)");
  std::string rest = text.substr(sep + 3);
  const auto slash = rest.find('/');
  std::string authority = rest.substr(0, slash);
  u.base = slash == std::string::npos ? "" : rest.substr(slash);
  while (!u.base.empty() && u.base.back() == '/') u.base.pop_back();
  if (authority.empty()) throw std::invalid_argument("'" + text + "' has no host");
  if (authority.front() == '[') {  // [IPv6]:port
    const auto close = authority.find(']');
    if (close == std::string::npos) throw std::invalid_argument("'" + text + "': unterminated IPv6 address");
    u.host = authority.substr(1, close - 1);
    if (close + 1 < authority.size()) {
      if (authority[close + 1] != ':') throw std::invalid_argument("'" + text + "': bad port");
      u.port = authority.substr(close + 2);
    }
  } else {
    const auto colon = authority.rfind(':');
    u.host = authority.substr(0, colon);
    if (colon != std::string::npos) u.port = authority.substr(colon + 1);
  }
  if (u.port.empty()) u.port = "80";
  for (char c : u.port)
    if (!std::isdigit(static_cast<unsigned char>(c))) throw std::invalid_argument("'" + text + "': port must be a number");
  if (u.host.empty()) throw std::invalid_argument("'" + text + "' has no host");
  return u;
}

std::string HttpResponse::header(const std::string& name) const {
  auto it = headers.find(name);
  return it == headers.end() ? std::string() : it->second;
}

std::string url_encode(const std::string& s) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : s) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') out += static_cast<char>(c);
    else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

HttpResponse HttpClient::request(const std::string& method, const std::string& target, const std::string& body,
                                 const std::string& content_type, std::size_t body_limit) const {
  return do_request(method, target, body, content_type, t_.request, body_limit);
}

HttpResponse HttpClient::request_with_timeout(const std::string& method, const std::string& target,
                                              std::chrono::milliseconds request_timeout, std::size_t body_limit) const {
  return do_request(method, target, "", "", std::max(request_timeout, t_.request), body_limit);
}

namespace {
std::string seconds(std::chrono::milliseconds ms) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", static_cast<double>(ms.count()) / 1000.0);
  return buf;
}
}  // namespace

HttpResponse HttpClient::do_request(const std::string& method, const std::string& target, const std::string& body,
                                    const std::string& content_type, std::chrono::milliseconds request_timeout,
                                    std::size_t body_limit) const {
  const std::string where = url_.str();
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  beast::error_code ec;

  // Resolve and connect under the connect timeout (async so the deadline applies to both).
  net::ip::tcp::resolver resolver(ioc);
  net::ip::tcp::resolver::results_type endpoints;
  bool resolved = false;
  resolver.async_resolve(url_.host, url_.port, [&](beast::error_code e, net::ip::tcp::resolver::results_type r) {
    ec = e;
    endpoints = std::move(r);
    resolved = true;
  });
  ioc.run_for(t_.connect);
  if (!resolved) {
    resolver.cancel();
    throw TransportError("cannot reach adhpackd at " + where + ": resolving '" + url_.host + "' timed out after " +
                         seconds(t_.connect));
  }
  if (ec) throw TransportError("cannot reach adhpackd at " + where + ": cannot resolve '" + url_.host + "': " + ec.message());
  ioc.restart();
  stream.expires_after(t_.connect);
  stream.async_connect(endpoints, [&](beast::error_code e, const net::ip::tcp::endpoint&) { ec = e; });
  ioc.run();
  if (ec == beast::error::timeout)
    throw TransportError("cannot reach adhpackd at " + where + ": connecting timed out after " + seconds(t_.connect));
  if (ec)
    throw TransportError("cannot reach adhpackd at " + where + ": " + ec.message() +
                         " (is `adhpackd serve` running there? set --url or ADHPACK_URL)");

  bhttp::request<bhttp::string_body> req(bhttp::string_to_verb(method), url_.base + target, 11);
  req.set(bhttp::field::host, url_.host + ":" + url_.port);
  req.set(bhttp::field::user_agent, "adhpack/" ADH_CODE_VERSION);
  req.set(bhttp::field::accept, "application/json, application/problem+json, text/csv, */*");
  if (!token_.empty()) req.set(bhttp::field::authorization, "Bearer " + token_);
  if (!body.empty()) {
    req.set(bhttp::field::content_type, content_type);
    req.body() = body;
  }
  req.keep_alive(false);
  req.prepare_payload();

  beast::flat_buffer buf;
  bhttp::response_parser<bhttp::string_body> parser;
  parser.body_limit(body_limit);
  parser.header_limit(64 * 1024);
  if (method == "HEAD") parser.skip(true);
  stream.expires_after(request_timeout);
  ioc.restart();
  bhttp::async_write(stream, req, [&](beast::error_code e, std::size_t) {
    ec = e;
    if (e) return;
    bhttp::async_read(stream, buf, parser, [&](beast::error_code e2, std::size_t) { ec = e2; });
  });
  ioc.run();
  if (ec == beast::error::timeout)
    throw TransportError("adhpackd at " + where + " did not answer " + method + " " + target + " within " +
                         seconds(request_timeout) + " (raise --timeout if the server is busy)");
  if (ec == bhttp::error::body_limit)
    throw TransportError("the reply to " + method + " " + target + " is larger than the client accepts (" +
                         std::to_string(body_limit >> 20) + " MiB)");
  if (ec == bhttp::error::end_of_stream || ec == net::error::eof || ec == net::error::connection_reset)
    throw TransportError("adhpackd at " + where + " closed the connection without a complete reply to " + method +
                         " " + target);
  if (ec && ec.category() == bhttp::make_error_code(bhttp::error::bad_version).category())
    throw TransportError("malformed HTTP reply from " + where + " (is that an adhpackd server?): " + ec.message());
  if (ec) throw TransportError("request " + method + " " + target + " to " + where + " failed: " + ec.message());

  auto& res = parser.get();
  HttpResponse out;
  out.status = res.result_int();
  for (const auto& f : res) {
    out.headers[api::ascii_lower(std::string(f.name_string()))] = std::string(f.value());
  }
  out.body = std::move(res.body());
  stream.socket().shutdown(net::ip::tcp::socket::shutdown_both, ec);
  return out;
}

}  // namespace adh::client
