#include "client/http.hpp"

#include "common/api/ascii.hpp"

#include <utility>  // Boost 1.74 asio/awaitable.hpp uses std::exchange without it

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>

#include <openssl/ssl.h>
#include <openssl/x509v3.h>

#include <cctype>
#include <optional>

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
  if (u.scheme != "http" && u.scheme != "https")
    throw std::invalid_argument("unsupported URL scheme '" + u.scheme + "' (expected http or https)");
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
  if (u.port.empty()) u.port = u.scheme == "https" ? "443" : "80";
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
// The TLS client context: TLS 1.2 or newer, the peer's certificate verified against the system's
// CA store or the given CA file. Errors name the file.
net::ssl::context tls_context(const TlsOptions& tls) {
  net::ssl::context ctx(net::ssl::context::tls_client);
  ctx.set_options(net::ssl::context::default_workarounds | net::ssl::context::no_sslv2 | net::ssl::context::no_sslv3 |
                  net::ssl::context::no_tlsv1 | net::ssl::context::no_tlsv1_1);
  ctx.set_verify_mode(net::ssl::verify_peer);
  beast::error_code ec;
  if (tls.ca_file.empty()) ctx.set_default_verify_paths(ec);
  else ctx.load_verify_file(tls.ca_file, ec);
  if (ec)
    throw TransportError(tls.ca_file.empty() ? "cannot load the system's CA certificates: " + ec.message()
                                             : "cannot load the CA file " + tls.ca_file + ": " + ec.message() +
                                                   " (it must hold PEM certificates)");
  return ctx;
}

// Why the handshake failed, for a person: the certificate check's own reason where there is one.
std::string handshake_failure(SSL* ssl, const beast::error_code& ec, const Url& url, const TlsOptions& tls) {
  const long verify = SSL_get_verify_result(ssl);
  if (verify != X509_V_OK) {
    std::string why = "the TLS certificate of " + url.host + " is not trusted: " + X509_verify_cert_error_string(verify);
    if (verify == X509_V_ERR_HOSTNAME_MISMATCH || verify == X509_V_ERR_IP_ADDRESS_MISMATCH)
      return why + " (the certificate does not name '" + url.host + "'; use the name it was made for in --url)";
    return why + (tls.ca_file.empty() ? " (if the lab signs its own certificates, pass its CA with --ca-file or \"ca_file\" in the config file)"
                                      : " (checked against --ca-file " + tls.ca_file + ")");
  }
  return "TLS handshake with " + url.str() + " failed: " + ec.message() +
         " (is the daemon serving https there? a plain-http daemon needs an http:// URL)";
}

std::string seconds_text(std::chrono::milliseconds ms) {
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
  beast::tcp_stream tcp(ioc);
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
                         seconds_text(t_.connect));
  }
  if (ec) throw TransportError("cannot reach adhpackd at " + where + ": cannot resolve '" + url_.host + "': " + ec.message());
  ioc.restart();
  tcp.expires_after(t_.connect);
  tcp.async_connect(endpoints, [&](beast::error_code e, const net::ip::tcp::endpoint&) { ec = e; });
  ioc.run();
  if (ec == beast::error::timeout)
    throw TransportError("cannot reach adhpackd at " + where + ": connecting timed out after " + seconds_text(t_.connect));
  if (ec)
    throw TransportError("cannot reach adhpackd at " + where + ": " + ec.message() +
                         " (is `adhpackd serve` running there? set --url or ADHPACK_URL)");
  if (url_.scheme != "https") return exchange(tcp, ioc, method, target, body, content_type, request_timeout, body_limit);

  // https: the certificate must chain to a trusted CA and name the host of the URL (OpenSSL's
  // own host check, so a mismatch is reported as one). There is no fallback to plain HTTP.
  net::ssl::context ctx = tls_context(tls_);
  beast::ssl_stream<beast::tcp_stream> tls(std::move(tcp), ctx);
  SSL* ssl = tls.native_handle();
  boost::system::error_code addr_ec;
  const auto ip = net::ip::make_address(url_.host, addr_ec);
  if (addr_ec) {
    SSL_set_tlsext_host_name(ssl, url_.host.c_str());  // SNI: names only
    SSL_set_hostflags(ssl, X509_CHECK_FLAG_NO_PARTIAL_WILDCARDS);
    if (SSL_set1_host(ssl, url_.host.c_str()) != 1) throw TransportError("cannot check the host name '" + url_.host + "'");
  } else if (X509_VERIFY_PARAM_set1_ip_asc(SSL_get0_param(ssl), ip.to_string().c_str()) != 1) {
    throw TransportError("cannot check the address '" + url_.host + "'");
  }
  ioc.restart();
  beast::get_lowest_layer(tls).expires_after(t_.connect);
  tls.async_handshake(net::ssl::stream_base::client, [&](beast::error_code e) { ec = e; });
  ioc.run();
  if (ec == beast::error::timeout)
    throw TransportError("TLS handshake with " + where + " timed out after " + seconds_text(t_.connect) +
                         " (is the daemon serving https there?)");
  if (ec) throw TransportError(handshake_failure(ssl, ec, url_, tls_));
  return exchange(tls, ioc, method, target, body, content_type, request_timeout, body_limit);
}

template <class Stream>
HttpResponse HttpClient::exchange(Stream& stream, net::io_context& ioc, const std::string& method,
                                  const std::string& target, const std::string& body, const std::string& content_type,
                                  std::chrono::milliseconds request_timeout, std::size_t body_limit) const {
  const std::string where = url_.str();
  beast::error_code ec;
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
  beast::get_lowest_layer(stream).expires_after(request_timeout);
  ioc.restart();
  bhttp::async_write(stream, req, [&](beast::error_code e, std::size_t) {
    ec = e;
    if (e) return;
    bhttp::async_read(stream, buf, parser, [&](beast::error_code e2, std::size_t) { ec = e2; });
  });
  ioc.run();
  if (ec == beast::error::timeout)
    throw TransportError("adhpackd at " + where + " did not answer " + method + " " + target + " within " +
                         seconds_text(request_timeout) + " (raise --timeout if the server is busy)");
  if (ec == bhttp::error::body_limit)
    throw TransportError("the reply to " + method + " " + target + " is larger than the client accepts (" +
                         std::to_string(body_limit >> 20) + " MiB)");
  if (ec == bhttp::error::end_of_stream || ec == net::error::eof || ec == net::error::connection_reset)
    throw TransportError("adhpackd at " + where + " closed the connection without a complete reply to " + method +
                         " " + target +
                         (url_.scheme == "http" ? " (if the daemon serves https, use an https:// URL)" : ""));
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
  beast::get_lowest_layer(stream).socket().shutdown(net::ip::tcp::socket::shutdown_both, ec);
  return out;
}

}  // namespace adh::client
