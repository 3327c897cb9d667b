#include "server/http/schemas.hpp"

#include "server/http/query.hpp"

#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validation_results.hpp>
#include <valijson/validator.hpp>

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace adh::http {

struct SchemaSet::Compiled {
  nlohmann::json doc;
  valijson::Schema schema;
};

std::string json_pointer_escape(std::string_view token) {
  std::string out;
  for (char c : token) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

SchemaSet::SchemaSet() {
  for (const auto& [file, text] : embedded_schemas()) {
    constexpr std::string_view suffix = ".schema.json";
    if (file.size() <= suffix.size() || file.compare(file.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    auto c = std::make_unique<Compiled>();
    c->doc = nlohmann::json::parse(text);
    valijson::SchemaParser parser;
    valijson::adapters::NlohmannJsonAdapter adapter(c->doc);
    parser.populateSchema(adapter, c->schema);
    schemas_.emplace(file.substr(0, file.size() - suffix.size()), std::move(c));
  }
}

SchemaSet::~SchemaSet() = default;

std::vector<FieldError> SchemaSet::validate(const std::string& name, const nlohmann::json& doc,
                                            const std::string& prefix) const {
  auto it = schemas_.find(name);
  if (it == schemas_.end()) throw std::logic_error("no embedded schema " + name);
  valijson::Validator validator;
  valijson::ValidationResults results;
  valijson::adapters::NlohmannJsonAdapter target(doc);
  std::vector<FieldError> out;
  if (validator.validate(it->second->schema, target, &results)) return out;
  valijson::ValidationResults::Error e;
  while (results.popError(e)) {
    std::string pointer = prefix;
    for (const auto& part : e.context) {
      if (part == "<root>") continue;
      std::string_view t(part);
      if (t.size() >= 2 && t.front() == '[' && t.back() == ']') t = t.substr(1, t.size() - 2);
      pointer += "/" + json_pointer_escape(t);
    }
    // valijson reports an unknown or a missing property on its parent object; point at the
    // property itself.
    for (std::string_view marker : {"constraints: '", "Missing required property '"}) {
      const auto p = e.description.find(marker);
      if (p == std::string::npos) continue;
      const auto start = p + marker.size();
      const auto end = e.description.rfind('\'');
      if (end == std::string::npos || end <= start) continue;
      const std::string name = e.description.substr(start, end - start);
      pointer += "/" + json_pointer_escape(name);
      e.description = (marker[0] == 'M' ? "required field '" : "unknown field '") + name + "'" +
                      (marker[0] == 'M' ? " is missing" : "");
      break;
    }
    // valijson reports the leaf error and then each enclosing level; keep the most specific.
    bool covered = false;
    for (const auto& o : out)
      if (o.pointer.rfind(pointer, 0) == 0) covered = true;
    if (!covered) out.push_back({pointer, e.description});
  }
  return out;
}

nlohmann::json SchemaSet::query_object(const std::string& name,
                                       const std::multimap<std::string, std::string>& params,
                                       std::vector<FieldError>& errors) const {
  auto it = schemas_.find(name);
  if (it == schemas_.end()) throw std::logic_error("no embedded schema " + name);
  const auto& props = it->second->doc.value("properties", nlohmann::json::object());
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
