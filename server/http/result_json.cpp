#include "server/http/result_json.hpp"

#include "bundle/bundle.hpp"
#include "server/http/problem.hpp"

namespace adh::http {
namespace {
using nlohmann::json;

template <class T>
json opt(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}

std::string snapshot_route(std::int64_t job_id) { return "/v1/results/" + std::to_string(job_id) + "/snapshot"; }

// One member, written as safe_dump writes it (the same number and string forms).
void member(std::string& out, const char* key, const json& value) {
  out += '"';
  out += key;
  out += "\":";
  out += safe_dump(value);
  out += ',';
}

// The members in the order of nlohmann's object (std::map: byte order of the keys), the
// summary text at "result", where the tree would put it.
void append_item(std::string& out, const store::ResultRow& r) {
  out += '{';
  member(out, "ad", opt(r.index.ad));
  member(out, "fidelity", opt(r.index.fidelity));
  member(out, "finished_at", bundle::rfc3339(r.finished_at));
  member(out, "has_snapshot", r.snapshot.has_value());
  member(out, "job_id", r.job_id);
  member(out, "label", opt(r.label));
  if (r.snapshot) {
    out += "\"links\":{\"snapshot\":";
    out += safe_dump(snapshot_route(r.job_id));
    out += "},";
  }
  member(out, "phi", opt(r.index.phi));
  member(out, "radius_um", opt(r.index.radius_um));
  out += "\"result\":";
  // Stored text is spliced only once it parses: a ledger damaged on disk answered 200 with
  // invalid JSON. (accept() is nlohmann's iterative parser without a document.)
  if (!nlohmann::json::accept(r.summary_text))
    throw store::DbError("the stored result of job " + std::to_string(r.job_id) +
                             " is not valid JSON: the ledger is damaged; restore the latest backup (adhpackd restore)",
                         store::DbError::kDamagedText);
  out += r.summary_text;
  out += ',';
  member(out, "scene", r.scene);
  member(out, "submitter", r.submitter);
  member(out, "work_of_adhesion_mJ_m2", opt(r.index.work_of_adhesion_mJ_m2));
  member(out, "z_mean", opt(r.index.z_mean));
  out.back() = '}';
}
}  // namespace

json result_json(const store::ResultRow& r, bool full) {
  json o{{"job_id", r.job_id},
         {"scene", r.scene},
         {"ad", opt(r.index.ad)},
         {"radius_um", opt(r.index.radius_um)},
         {"work_of_adhesion_mJ_m2", opt(r.index.work_of_adhesion_mJ_m2)},
         {"fidelity", opt(r.index.fidelity)},
         {"phi", opt(r.index.phi)},
         {"z_mean", opt(r.index.z_mean)},
         {"finished_at", bundle::rfc3339(r.finished_at)},
         {"label", opt(r.label)},
         {"submitter", r.submitter},
         {"has_snapshot", r.snapshot.has_value()}};
  if (r.snapshot) o["links"] = {{"snapshot", snapshot_route(r.job_id)}};
  o["result"] = full ? r.result : r.summary;
  return o;
}

std::string result_page(const std::vector<store::ResultRow>& rows, std::size_t n, const std::optional<std::string>& next) {
  std::string out = "{\"items\":[";
  out.reserve(64 + n * (rows.empty() ? 0 : rows.front().summary_text.size() + 320));
  for (std::size_t i = 0; i < n && i < rows.size(); ++i) {
    if (i > 0) out += ',';
    append_item(out, rows[i]);
  }
  out += "],\"next_cursor\":";
  out += next ? safe_dump(*next) : std::string("null");
  out += '}';
  return out;
}

}  // namespace adh::http
