#pragma once
// RFC 9457 problem details. Every error the daemon answers is one of these, with the JSON pointer
// of each bad field in `errors`.
#include "api/field_error.hpp"
#include "server/http/message.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace adh::http {

using api::FieldError;

// The compact JSON text of j; invalid UTF-8 in its strings becomes U+FFFD instead of throwing.
std::string safe_dump(const nlohmann::json& j);

// `type` is a short slug; the body carries "https://adhpack.dev/problems/<slug>".
Response problem(int status, std::string slug, std::string title, std::string detail,
                 const std::vector<FieldError>& errors = {});

}  // namespace adh::http
