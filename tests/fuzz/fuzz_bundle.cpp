// The bundle reader (POST /v1/import, `adhpackd import`) on any input, two ways: the bytes as the
// results.jsonl of a bundle whose manifest matches them (so every record line reaches the record
// reader), and the bytes as an import body in the wire form. Either the bundle is refused with a
// BundleError or every record it yields is an object with the fields import relies on; nothing
// else may escape (a record nested 120 000 deep crashed the daemon).
#include "tests/fuzz/fuzz_support.hpp"

#include "bundle/bundle.hpp"

namespace {
using nlohmann::json;

void check_accepted(const adh::bundle::Bundle& b) {
  for (const auto& r : b.records)
    if (!r.is_object() || !r.contains("spec") || !r["spec"].is_object() || !r.contains("result") || !r["result"].is_object())
      adh::fuzz::violated("an accepted record lacks its spec or result", r.dump());
}

void read_wire(const json& body) {
  try {
    check_accepted(adh::bundle::from_wire(body));
  } catch (const adh::bundle::BundleError&) {
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string records(adh::fuzz::text(data, size));
  const json manifest{{"format", adh::bundle::kFormat},
                      {"version", adh::bundle::kVersion},
                      {"files", {{{"path", adh::bundle::kRecordsFile},
                                  {"bytes", records.size()},
                                  {"sha256", adh::bundle::sha256_hex(records)}}}}};
  read_wire({{"manifest", manifest}, {"files", {{adh::bundle::kRecordsFile, adh::bundle::base64_encode(records)}}}});
  if (const auto doc = adh::fuzz::json_body(data, size)) read_wire(*doc);
  return 0;
}
