// The sweep expander on any JSON document: a 422 problem, or between 1 and kMaxSweepJobs
// normalised specs. Nothing else may escape it (an exception here was a 500).
#include "tests/fuzz/fuzz_support.hpp"

#include "common/api/job_spec.hpp"
#include "server/http/sweep.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const adh::http::SchemaSet schemas;
  const auto doc = adh::fuzz::json_body(data, size);
  if (!doc) return 0;
  const auto out = adh::http::expand_sweep(*doc, schemas, [](const nlohmann::json& s) { return adh::api::normalize_job_spec(s); });
  if (out.error) {
    if (out.error->status != 422) adh::fuzz::violated("a refused sweep is not 422", out.error->body);
    if (!nlohmann::json::accept(out.error->body)) adh::fuzz::violated("the problem is not JSON", out.error->body);
    return 0;
  }
  if (out.specs.empty() || out.specs.size() > adh::server::limits::kMaxSweepJobs)
    adh::fuzz::violated("expansion size out of bounds", std::to_string(out.specs.size()));
  return 0;
}
