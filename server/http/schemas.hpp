#pragma once
// The request schemas of schemas/v1 (embedded at build time) compiled once with valijson.
// Query strings are validated too: each parameter is converted to the type its schema property
// declares, then the object of parameters is validated like a body.
#include "server/http/problem.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <memory>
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
  // name: file name without ".schema.json", e.g. "sweep_request".
  std::vector<FieldError> validate(const std::string& name, const nlohmann::json& doc,
                                   const std::string& pointer_prefix = "") const;
  // Converts ?a=1&b=x into {"a": 1, "b": "x"} using the schema's property types; conversion
  // errors are reported at "/query/<name>" and parameters the schema does not know are kept
  // as strings (validation then rejects them).
  nlohmann::json query_object(const std::string& name, const std::multimap<std::string, std::string>& params,
                              std::vector<FieldError>& errors) const;

 private:
  struct Compiled;
  std::map<std::string, std::unique_ptr<Compiled>> schemas_;
};

std::string json_pointer_escape(std::string_view token);

}  // namespace adh::http
