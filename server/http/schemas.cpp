#include "server/http/schemas.hpp"

#include "server/http/query.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace adh::http {

SchemaSet::SchemaSet() {
  for (const auto& [file, text] : embedded_schemas()) {
    constexpr std::string_view suffix = ".schema.json";
    if (file.size() <= suffix.size() || file.compare(file.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    schemas_.emplace(file.substr(0, file.size() - suffix.size()), api::CompiledSchema(nlohmann::json::parse(text)));
  }
}

SchemaSet::~SchemaSet() = default;

const api::CompiledSchema& SchemaSet::schema(const std::string& name) const {
  auto it = schemas_.find(name);
  if (it == schemas_.end()) throw std::logic_error("no embedded schema " + name);
  return it->second;
}

std::vector<FieldError> SchemaSet::validate(const std::string& name, const nlohmann::json& doc,
                                            const std::string& prefix) const {
  return schema(name).validate(doc, prefix);
}

nlohmann::json SchemaSet::query_object(const std::string& name,
                                       const std::multimap<std::string, std::string>& params,
                                       std::vector<FieldError>& errors) const {
  const auto& props = schema(name).document().value("properties", nlohmann::json::object());
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [key, value] : params) {
    const std::string pointer = "/query/" + json_pointer_escape(key);
    if (!is_valid_utf8(key) || !is_valid_utf8(value)) {
      errors.push_back({pointer, "parameter is not valid UTF-8"});
      continue;
    }
    if (out.contains(key)) {
      errors.push_back({pointer, "parameter given more than once"});
      continue;
    }
    const std::string type = props.contains(key) ? props[key].value("type", "string") : "string";
    if (type == "number" || type == "integer") {
      double v = 0;
      const char* b = value.data();
      const char* e = b + value.size();
      auto [ptr, ec] = std::from_chars(b, e, v);
      if (ec != std::errc() || ptr != e || !std::isfinite(v)) {
        errors.push_back({pointer, "'" + value + "' is not a finite number"});
        continue;
      }
      if (type == "integer") {
        if (v != std::floor(v) || std::fabs(v) > 9.0e15) {
          errors.push_back({pointer, "'" + value + "' is not an integer"});
          continue;
        }
        out[key] = static_cast<std::int64_t>(v);
      } else {
        out[key] = v;
      }
    } else if (type == "boolean") {
      if (value == "true" || value == "1") out[key] = true;
      else if (value == "false" || value == "0") out[key] = false;
      else errors.push_back({pointer, "'" + value + "' is not true or false"});
    } else {
      out[key] = value;
    }
  }
  if (errors.empty()) {
    for (auto& e : validate(name, out)) {
      e.pointer = "/query" + e.pointer;
      errors.push_back(std::move(e));
    }
  }
  return out;
}

}  // namespace adh::http
