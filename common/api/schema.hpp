#pragma once
// A JSON Schema compiled once with valijson, and the project's one reading of valijson's errors:
// the job spec (job_spec.cpp) and the daemon's request and query schemas (server/http/schemas.cpp)
// both validate through it, so the same bad input gets the same pointer and message on every path.
// valijson stays behind this header.
#include "api/field_error.hpp"
#include "json/strict_json.hpp"

#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace adh::api {

using json_io::json_pointer_escape;

class CompiledSchema {
 public:
  explicit CompiledSchema(nlohmann::json document);  // throws on a schema valijson cannot read
  ~CompiledSchema();
  CompiledSchema(CompiledSchema&&) noexcept;
  CompiledSchema& operator=(CompiledSchema&&) noexcept;

  const nlohmann::json& document() const;

  // Every violation in `doc`, most specific first, one per field: each at the pointer of the field
  // itself (a missing or an unknown property at that property, not its parent object), with the
  // schema's allowed range or the allowed properties in the message. `pointer_prefix` is put in
  // front of every pointer (a document nested in a larger one, e.g. "/base").
  std::vector<FieldError> validate(const nlohmann::json& doc, std::string_view pointer_prefix = "") const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace adh::api
