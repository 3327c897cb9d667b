#pragma once
// The JobSpec boundary: raw JSON from a user -> validated, defaults-filled canonical JSON.
// Validation runs the JSON Schema in schemas/v1/job_spec.schema.json (embedded at build time)
// and then the cross-field physics rules; every error names the field by JSON pointer.
#include "api/field_error.hpp"

#include <nlohmann/json_fwd.hpp>

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace adh::api {

class SpecError : public std::runtime_error {
 public:
  explicit SpecError(std::vector<FieldError> errors);
  SpecError(std::string pointer, std::string message) : SpecError(std::vector<FieldError>{{std::move(pointer), std::move(message)}}) {}
  const std::vector<FieldError>& errors() const noexcept { return errors_; }

 private:
  std::vector<FieldError> errors_;
};

// An inlet deposition's arrival flux when the spec gives none: the stream's solid fraction
// φ_in = rate V0 / (U0 L²) (docs/reproduction.md, "Arrival rate").
inline constexpr double kDefaultInletVolumeFraction = 0.01;

// Validates a job spec and returns it with every default filled in (the canonical form).
// Throws SpecError listing every bad field.
nlohmann::json normalize_job_spec(const nlohmann::json& raw);

// Deterministic serialisation: sorted keys, no whitespace, shortest round-trip numbers.
std::string canonical_dump(const nlohmann::json& value);

// SHA-256 (hex) of the canonical spec and the code version: two specs with the same hash
// would produce the same result.
std::string spec_hash(const nlohmann::json& canonical_spec, std::string_view code_version);

// Version string compiled into the binaries (project version + git describe).
std::string_view code_version();

// The raw text of the embedded JSON Schemas, for /openapi.json and for tools.
std::string_view job_spec_schema_text();

}  // namespace adh::api
