#pragma once
// Transport-neutral request and response: the handler works on these so it can be tested
// without sockets; the Beast session converts to and from the wire.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace adh::http {

struct Request {
  std::string method;                          // "GET", "POST", ...
  std::string target;                          // path and query, as sent
  std::map<std::string, std::string> headers;  // names lower-cased
  std::string body;
  std::string body_file{};  // a body streamed to this file instead (a bundle import); `body` is then empty
  std::string header(const std::string& lower_name) const {
    auto it = headers.find(lower_name);
    return it == headers.end() ? std::string() : it->second;
  }
};

struct Response {
  int status = 200;
  std::string content_type = "application/json";
  std::vector<std::pair<std::string, std::string>> headers;
  std::string body;
  std::string file_path;                   // if set, the body is this file, streamed
  std::optional<std::int64_t> sse_job;     // if set, the session streams this job's progress as SSE
  std::shared_ptr<void> sse_slot;          // the stream's place under kMaxEventStreams, given back when released
  std::map<std::string, std::string> sse_caller;  // the request's Host and Authorization, checked again while it streams
};

}  // namespace adh::http
