#pragma once
// The request schemas of schemas/v1 (embedded at build time), each compiled once
// (api::CompiledSchema, which reads valijson's errors the same way for every schema).
// Query strings are validated too: each parameter is converted to the type its schema property
// declares, then the object of parameters is validated like a body.
#include "api/schema.hpp"
#include "server/http/problem.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace adh::http {

// Embedded files: schemas/v1/*.schema.json by file name, and schemas/openapi.json.
const std::map<std::string, std::string_view>& embedded_schemas();
std::string_view embedded_openapi();

class SchemaSet {
 public:
  SchemaSet();  // compiles every embedded schema; throws on a broken schema
  ~SchemaSet();
  // name: file name without ".schema.json", e.g. "sweep_request"; throws std::logic_error for a
  // name no embedded schema has.
  const api::CompiledSchema& schema(const std::string& name) const;
  std::vector<FieldError> validate(const std::string& name, const nlohmann::json& doc,
                                   const std::string& pointer_prefix = "") const;
  // Converts ?a=1&b=x into {"a": 1, "b": "x"} using the schema's property types; conversion
  // errors are reported at "/query/<name>" and parameters the schema does not know are kept
  // as strings (validation then rejects them).
  nlohmann::json query_object(const std::string& name, const std::multimap<std::string, std::string>& params,
                              std::vector<FieldError>& errors) const;

 private:
  std::map<std::string, api::CompiledSchema> schemas_;
};

using api::json_pointer_escape;

}  // namespace adh::http
