#pragma once
// A sweep request (schemas/v1/sweep_request.schema.json) expanded into the normalised specs of
// its jobs: base × adhesion numbers × radii × replicas, replica k with seed base.seed + k.
// A pure function of the request, so it is tested and fuzzed without a ledger.
#include "api/job_spec.hpp"
#include "server/http/message.hpp"
#include "server/http/problem.hpp"
#include "server/http/schemas.hpp"

#include <nlohmann/json.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace adh::http {

struct SweepExpansion {
  std::vector<nlohmann::json> specs;  // normalised, in axis order (Ad outermost, replicas innermost)
  std::optional<Response> error;      // 422 naming the field when the request or a job is invalid
};

// `normalize` is the daemon's spec normaliser; it throws adh::api::SpecError for a bad spec.
SweepExpansion expand_sweep(const nlohmann::json& request, const SchemaSet& schemas,
                            const std::function<nlohmann::json(const nlohmann::json&)>& normalize);

// A SpecError's fields as problem errors, each pointer under `prefix`.
std::vector<FieldError> spec_field_errors(const api::SpecError& e, const std::string& prefix);

}  // namespace adh::http
