#include "server/http/problem.hpp"

#include <nlohmann/json.hpp>

namespace adh::http {

// Titles and details echo what the client sent (a path, a header, a query value) and that may
// be invalid UTF-8: dump() would throw on it and turn a 4xx into a 500. Replace such bytes with
// U+FFFD instead.
std::string safe_dump(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

Response problem(int status, std::string slug, std::string title, std::string detail,
                 const std::vector<FieldError>& errors) {
  nlohmann::json body{{"type", "https://adhpack.dev/problems/" + slug},
                      {"title", std::move(title)},
                      {"status", status},
                      {"detail", std::move(detail)},
                      {"errors", nlohmann::json::array()}};
  for (const auto& e : errors) body["errors"].push_back({{"pointer", e.pointer}, {"message", e.message}});
  Response r;
  r.status = status;
  r.content_type = "application/problem+json";
  r.body = safe_dump(body);
  return r;
}

}  // namespace adh::http
