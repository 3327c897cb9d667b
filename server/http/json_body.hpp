#pragma once
// Request bodies are parsed in one pass through nlohmann's SAX interface, which is iterative:
// the nesting depth is checked as each object or array opens (so a 35 000-level body stops at
// level kMaxJsonDepth, before anything recursive ever sees it), and the same pass reports
// numbers outside the range of a double and duplicate object keys, each at its JSON pointer.
#include "server/http/problem.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace adh::http {

enum class JsonFault { none, syntax, too_deep, non_finite, duplicate_key };

struct StrictJson {
  nlohmann::json doc;                // valid only when fault == none
  JsonFault fault = JsonFault::none;  // the first kind of fault met
  std::vector<FieldError> errors;    // pointer and reason of each fault
};

// Parses `text` as one JSON document nested at most `max_depth` objects/arrays deep.
StrictJson parse_strict_json(std::string_view text, std::size_t max_depth);

}  // namespace adh::http
