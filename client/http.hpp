#pragma once
// A small synchronous HTTP/1.1 client (Boost.Beast over Asio) with named timeouts. Every
// failure -- unreachable server, timeout, malformed reply -- becomes a TransportError with a
// message meant for a person; nothing here aborts.
#include <chrono>
#include <map>
#include <stdexcept>
#include <string>

namespace boost::asio {
class io_context;
}

namespace adh::client {

// How long one step may take before the client gives up.
struct Timeouts {
  std::chrono::milliseconds connect{5000};   // resolve + TCP connect
  std::chrono::milliseconds request{30000};  // write the request, read the whole reply
};
inline constexpr std::chrono::milliseconds kDownloadTimeout{600000};

struct Url {
  std::string scheme, host, port, base;  // base: path prefix without a trailing '/'
  std::string str() const;
};
// Parses http(s)://HOST[:PORT][/PREFIX] (port 80 or 443 by default); throws std::invalid_argument
// with a readable reason.
Url parse_url(const std::string& text);

struct HttpResponse {
  int status = 0;
  std::map<std::string, std::string> headers;  // lower-cased names
  std::string body;
  std::string header(const std::string& name) const;
  std::string content_type() const { return header("content-type"); }
};

class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// How an https:// server's certificate is checked: always against its host name, and against
// the system's CA store unless ca_file names the one CA (PEM) to trust instead.
struct TlsOptions {
  std::string ca_file;
};

class HttpClient {
 public:
  HttpClient(Url url, std::string token, Timeouts t, TlsOptions tls = {})
      : url_(std::move(url)), token_(std::move(token)), t_(t), tls_(std::move(tls)) {}
  HttpResponse request(const std::string& method, const std::string& target, const std::string& body = "",
                       const std::string& content_type = "application/json",
                       std::size_t body_limit = 64u << 20) const;
  HttpResponse request_with_timeout(const std::string& method, const std::string& target,
                                    std::chrono::milliseconds request_timeout, std::size_t body_limit) const;
  const Url& url() const { return url_; }

 private:
  HttpResponse do_request(const std::string& method, const std::string& target, const std::string& body,
                          const std::string& content_type, std::chrono::milliseconds request_timeout,
                          std::size_t body_limit) const;
  // Writes the request and reads the reply over a connected stream (TCP, or TLS over TCP).
  template <class Stream>
  HttpResponse exchange(Stream& stream, boost::asio::io_context& ioc, const std::string& method,
                        const std::string& target, const std::string& body, const std::string& content_type,
                        std::chrono::milliseconds request_timeout, std::size_t body_limit) const;
  Url url_;
  std::string token_;
  Timeouts t_;
  TlsOptions tls_;
};

// Percent-encodes a query value.
std::string url_encode(const std::string& s);

}  // namespace adh::client
