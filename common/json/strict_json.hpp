#pragma once
// Every JSON document that reaches the daemon from outside the process (request bodies, bundle
// records and manifests, config files, job-spec files, the Slurm executor's spool files) is read
// here, in one pass through nlohmann's SAX interface, which is iterative: the nesting depth is
// checked as each object or array opens (so a 120 000-level array stops at level kMaxJsonDepth,
// before anything recursive, such as dump() or the destructor, ever sees it), and the same pass
// reports numbers outside the range of a double and duplicate object keys, each at its JSON pointer.
// nlohmann's own json::parse builds the document recursively and has no depth limit: never use it
// on text a user, a bundle or another host wrote.
#include "api/field_error.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace adh::json_io {

inline constexpr std::size_t kMaxJsonDepth = 64;     // objects and arrays, outermost included
inline constexpr std::size_t kMaxFieldErrors = 100;  // faults listed per document

// One reference token of an RFC 6901 JSON pointer: '~' becomes "~0", '/' becomes "~1".
std::string json_pointer_escape(std::string_view token);

enum class JsonFault { none, syntax, too_deep, non_finite, duplicate_key };

struct StrictJson {
  nlohmann::json doc;                    // valid only when fault == none
  JsonFault fault = JsonFault::none;     // the first kind of fault met
  std::vector<api::FieldError> errors;   // pointer and reason of each fault
};

// Parses `text` (or the stream, read to its end) as one JSON document nested at most `max_depth`
// objects/arrays deep.
StrictJson parse_strict_json(std::string_view text, std::size_t max_depth = kMaxJsonDepth);
StrictJson parse_strict_json(std::istream& in, std::size_t max_depth = kMaxJsonDepth);

// What went wrong in a document read by read_json, with where it came from.
class JsonReadError : public std::runtime_error {
 public:
  JsonReadError(const std::string& what, JsonFault fault) : std::runtime_error(what), fault_(fault) {}
  JsonFault fault() const { return fault_; }

 private:
  JsonFault fault_;
};

// The document, or JsonReadError whose message starts with `source` ("config file x.json",
// "results.jsonl line 3") and names the first fault and its JSON pointer.
nlohmann::json read_json(std::string_view text, const std::string& source, std::size_t max_depth = kMaxJsonDepth);

}  // namespace adh::json_io
