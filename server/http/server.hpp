#pragma once
// The Beast listener and sessions (after Boost.Beast's advanced server): HTTP/1.1 keep-alive,
// per-request read timeout, body and header limits, file bodies for snapshots, SSE for progress;
// plain HTTP, or https through Beast's OpenSSL stream when given a certificate and key.
#include "server/config/limits.hpp"
#include "server/http/handler.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

namespace boost::asio {
class io_context;
}

namespace adh::http {

// The certificate and key of an https daemon (PEM files).
struct TlsFiles {
  std::filesystem::path cert, key;
};
// Reads and checks them as the server will use them: throws std::runtime_error naming the file
// that cannot be read or parsed, or saying that the key does not belong to the certificate.
void check_tls_files(const TlsFiles& files);

// Open connections the listener admits, in total and per remote address (more are closed at
// accept): --max-connections and --max-connections-per-client.
struct ConnectionLimits {
  int total = server::limits::kMaxConnections;
  int per_client = server::limits::kMaxConnectionsPerClient;
};

class Server {
 public:
  // Binds host:port (port 0 picks a free one); throws std::system_error if it cannot. With
  // `tls`, every connection is https (TLS 1.2 or newer) and plain HTTP is not answered.
  Server(boost::asio::io_context& ioc, AppContext& ctx, const std::string& host, std::uint16_t port,
         const std::optional<TlsFiles>& tls = std::nullopt, ConnectionLimits limits = {});
  ~Server();
  void start();
  void stop_accepting();
  std::uint16_t port() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace adh::http
