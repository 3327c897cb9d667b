#include "server/http/problem.hpp"

#include <nlohmann/json.hpp>

namespace adh::http {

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
  r.body = body.dump();
  return r;
}

}  // namespace adh::http
