// The job-spec normaliser on any JSON document: it either throws SpecError (422) or returns a
// canonical spec that normalises to itself, hashes, and passes or refuses preflight cleanly.
// Any other exception, a sanitizer report or a broken contract is a crash.
#include "tests/fuzz/fuzz_support.hpp"

#include "common/api/job_spec.hpp"
#include "common/scene/scenes.hpp"

#include <stdexcept>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto doc = adh::fuzz::json_body(data, size);
  if (!doc) return 0;
  nlohmann::json spec;
  try {
    spec = adh::api::normalize_job_spec(*doc);
  } catch (const adh::api::SpecError&) {
    return 0;
  }
  try {
    if (adh::api::normalize_job_spec(spec) != spec) adh::fuzz::violated("the canonical spec is not a fixed point", spec.dump());
  } catch (const adh::api::SpecError& e) {
    adh::fuzz::violated("the canonical spec is refused", e.what());
  }
  if (adh::api::spec_hash(spec, "fuzz").size() != 64) adh::fuzz::violated("spec_hash is not a SHA-256 hex digest");
  try {
    (void)adh::scene::preflight(spec);  // what the daemon runs at submission
  } catch (const adh::api::SpecError&) {
  } catch (const std::invalid_argument&) {  // the handler answers these 400
  }
  return 0;
}
