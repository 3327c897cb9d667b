// What the daemon reads from a request line and headers before any route: the target (path,
// percent-decoding, query parameters typed by every query schema), pagination cursors, ids,
// and the header parsers (media type, Host, Origin, Authorization). None may throw, and every
// problem built from what they report must serialise to JSON (the input may be any bytes).
#include "tests/fuzz/fuzz_support.hpp"

#include "server/http/query.hpp"
#include "server/http/request_policy.hpp"
#include "server/http/schemas.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const adh::http::SchemaSet schemas;
  static const adh::http::HostPolicy policy;
  const std::string_view in = adh::fuzz::text(data, size);
  const auto t = adh::http::parse_target(in);
  for (const auto& seg : t.segments) (void)adh::http::parse_id(seg);
  if (t.ok) {
    for (const char* name : {"jobs_query", "results_query", "eos_query", "mlp_query", "phase_diagram_query", "theory_query"}) {
      std::vector<adh::http::FieldError> errs;
      (void)schemas.query_object(name, t.params, errs);
      const auto p = adh::http::problem(400, "invalid-query", "Invalid query parameters", std::string(in), errs);
      if (!nlohmann::json::accept(p.body)) adh::fuzz::violated("a query problem is not JSON", p.body);
    }
    for (const auto& [k, v] : t.params) (void)adh::http::decode_cursor(v, "jobs", k);
  }
  (void)adh::http::is_json_media_type(in);
  (void)adh::http::host_allowed(in, policy);
  (void)adh::http::origin_allowed(in, "localhost:8080", policy);
  if (auto b = adh::http::bearer_credentials(in); b && b->empty()) adh::fuzz::violated("empty bearer token accepted");
  return 0;
}
