#pragma once
// The Beast listener and sessions (after Boost.Beast's advanced server): HTTP/1.1 keep-alive,
// per-request read timeout, body and header limits, file bodies for snapshots, SSE for progress.
#include "server/http/handler.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace boost::asio {
class io_context;
}

namespace adh::http {

class Server {
 public:
  // Binds host:port (port 0 picks a free one); throws std::system_error if it cannot.
  Server(boost::asio::io_context& ioc, AppContext& ctx, const std::string& host, std::uint16_t port);
  ~Server();
  void start();
  void stop_accepting();
  std::uint16_t port() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace adh::http
