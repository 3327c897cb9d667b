#include "api/schema.hpp"

#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validation_results.hpp>
#include <valijson/validator.hpp>

#include <sstream>
#include <string>
#include <utility>

namespace adh::api {

using nlohmann::json;

namespace {

// valijson's words for the two errors it reports at the parent object of the field concerned.
constexpr std::string_view kUnknownMarker = "constraints: '";  // "... or 'additionalProperties' constraints: 'x'."
constexpr std::string_view kMissingMarker = "Missing required property '";

// valijson's context is ["<root>", "[particles]", "[radius_um]"]: the field's path, unescaped.
std::vector<std::string> field_path(const std::vector<std::string>& context) {
  std::vector<std::string> path;
  for (const std::string& part : context) {
    if (part.size() < 2 || part.front() != '[' || part.back() != ']') continue;
    path.push_back(part.substr(1, part.size() - 2));
  }
  return path;
}

std::string to_pointer(const std::vector<std::string>& path) {
  std::string pointer;
  for (const auto& token : path) pointer += "/" + json_pointer_escape(token);
  return pointer;
}

// The schema node that describes the field at `path`, or nullptr where the schema says nothing.
const json* schema_node(const json& schema, const std::vector<std::string>& path) {
  const json* node = &schema;
  for (const auto& token : path) {
    if (!node->contains("properties") || !(*node)["properties"].contains(token)) return nullptr;
    node = &(*node)["properties"][token];
  }
  return node;
}

// The schema's own range words for a field, so every message states the allowed range.
std::string allowed_range(const json& schema, const std::vector<std::string>& path) {
  const json* node = schema_node(schema, path);
  if (node == nullptr) return "";
  std::ostringstream out;
  if (node->contains("enum")) out << "one of " << (*node)["enum"].dump();
  const bool has_lo = node->contains("minimum") || node->contains("exclusiveMinimum");
  const bool has_hi = node->contains("maximum");
  if (has_lo || has_hi) {
    out << (node->contains("exclusiveMinimum") ? "(" : "[");
    if (node->contains("exclusiveMinimum")) out << (*node)["exclusiveMinimum"].dump();
    else if (node->contains("minimum")) out << (*node)["minimum"].dump();
    else out << "-inf";
    out << ", " << (has_hi ? (*node)["maximum"].dump() : "inf") << "]";
  }
  if (node->contains("type")) {
    const json& type = (*node)["type"];
    out << (out.tellp() > 0 ? " " : "") << "(" << (type.is_string() ? type.get<std::string>() : type.dump()) << ")";
  }
  return out.str();
}

// The properties the schema allows in the object at `path`, for an unknown field's message; none
// named where the object's shape is chosen by a subschema (allOf, if/then, oneOf, $ref: the result
// schema's one shape per scene), whose own properties are not the node's.
std::string allowed_fields(const json& schema, const std::vector<std::string>& path) {
  const json* node = schema_node(schema, path);
  std::string names;
  for (const char* composed : {"allOf", "anyOf", "oneOf", "if", "$ref"})
    if (node != nullptr && node->contains(composed)) return names;
  if (node != nullptr && node->contains("properties")) {
    for (const auto& [key, _] : (*node)["properties"].items()) names += (names.empty() ? "" : ", ") + key;
  }
  return names;
}

// The property name valijson quotes after `marker`, or "" when the description has no such marker.
std::string quoted_property(const std::string& description, std::string_view marker) {
  const auto at = description.find(marker);
  if (at == std::string::npos) return "";
  const auto start = at + marker.size();
  const auto end = description.rfind('\'');
  return end == std::string::npos || end <= start ? "" : description.substr(start, end - start);
}

// One valijson error as a FieldError at the field it concerns (path is extended for a missing or
// an unknown property, which valijson reports at the parent object).
FieldError field_error(const json& schema, std::vector<std::string> path, const std::string& description) {
  if (description.find("additionalProperties") != std::string::npos) {
    if (std::string name = quoted_property(description, kUnknownMarker); !name.empty()) {
      const std::string names = allowed_fields(schema, path);
      path.push_back(std::move(name));
      return {to_pointer(path), "unknown field" + (names.empty() ? std::string() : "; allowed here: " + names)};
    }
  }
  if (std::string name = quoted_property(description, kMissingMarker); !name.empty()) {
    path.push_back(std::move(name));
    const std::string range = allowed_range(schema, path);
    return {to_pointer(path), "required field is missing" + (range.empty() ? "" : "; allowed: " + range)};
  }
  const std::string range = allowed_range(schema, path);
  return {to_pointer(path), description + (range.empty() ? "" : "; allowed: " + range)};
}

// `inner` is `outer` or a field inside it.
bool within(const std::string& inner, const std::string& outer) {
  return inner.compare(0, outer.size(), outer) == 0 && (inner.size() == outer.size() || inner[outer.size()] == '/');
}

}  // namespace


struct CompiledSchema::Impl {
  json document;
  valijson::Schema schema;
};

CompiledSchema::CompiledSchema(json document) : impl_(std::make_unique<Impl>()) {
  impl_->document = std::move(document);
  valijson::SchemaParser parser;
  valijson::adapters::NlohmannJsonAdapter adapter(impl_->document);
  parser.populateSchema(adapter, impl_->schema);
}

CompiledSchema::~CompiledSchema() = default;
CompiledSchema::CompiledSchema(CompiledSchema&&) noexcept = default;
CompiledSchema& CompiledSchema::operator=(CompiledSchema&&) noexcept = default;

const json& CompiledSchema::document() const { return impl_->document; }

std::vector<FieldError> CompiledSchema::validate(const json& doc, std::string_view pointer_prefix) const {
  valijson::Validator validator;
  valijson::ValidationResults results;
  valijson::adapters::NlohmannJsonAdapter target(doc);
  std::vector<FieldError> errors;
  if (validator.validate(impl_->schema, target, &results)) return errors;
  valijson::ValidationResults::Error e;
  while (results.popError(e)) {
    FieldError error = field_error(impl_->document, field_path(e.context), e.description);
    error.pointer.insert(0, pointer_prefix);
    // valijson reports the leaf error first, then one for each enclosing level ("Failed to
    // validate against schema associated with property name ..."): keep the most specific.
    bool covered = false;
    for (const auto& kept : errors) covered = covered || within(kept.pointer, error.pointer);
    if (!covered) errors.push_back(std::move(error));
  }
  return errors;
}

}  // namespace adh::api
