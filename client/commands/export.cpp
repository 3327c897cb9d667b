// adhpack export DEST [filters] [--snapshots]: the results the filters select, with everything
// needed to trust and reuse them elsewhere (canonical spec, spec hash, code version, seed, label,
// submitter, host, times, the full result, optionally the H5MD snapshots), as a results bundle:
// a directory with a manifest of SHA-256 checksums that `adhpack import` / `adhpackd import` merge.
#include "bundle/bundle.hpp"
#include "client/commands/commands.hpp"
#include "client/output.hpp"

namespace adh::client {
namespace {
using nlohmann::json;

struct ExportOptions {
  std::string dest;
  ResultFilterFlags filter;
  bool snapshots = false;
  int limit = static_cast<int>(bundle::kMaxRecords);
};

std::vector<std::int64_t> selected_ids(const ExportOptions& o, Context& ctx) {
  Query q;
  std::vector<std::int64_t> ids;
  for (const auto& r : ctx.get_pages("/v1/results", o.filter.add_to(q), o.limit).items)
    ids.push_back(r.at("job_id").get<std::int64_t>());
  return ids;
}

json value_or_null(const json& doc, const char* pointer) {
  const json::json_pointer p(pointer);
  return doc.contains(p) ? doc.at(p) : json();
}

int run_export(const ExportOptions& o, Context& ctx) {
  const auto ids = selected_ids(o, ctx);
  std::vector<json> records;
  std::map<std::string, std::string> snapshots;
  for (const auto id : ids) {
    const std::string sid = std::to_string(id);
    const json job = ctx.get("/v1/jobs/" + sid);
    const json res = ctx.get("/v1/results/" + sid);
    json record{{"spec", job.at("spec")},
                {"spec_hash", job.at("spec_hash")},
                {"code_version", job.at("code_version")},
                {"seed", job.at("seed")},
                {"scene", job.at("scene")},
                {"label", value_or_null(job, "/label")},
                {"submitter", value_or_null(job, "/submitter")},  // present once the ledger records one
                {"host", value_or_null(res, "/result/provenance/host")},
                {"created_at", job.at("created_at")},
                {"finished_at", job.at("finished_at")},
                {"origin_job_id", id},
                {"result", res.at("result")},
                {"snapshot", nullptr}};
    // A run this ledger imported keeps the host and submitter it had where it ran.
    if (job.contains("origin") && job["origin"].is_object()) {
      for (const char* k : {"host", "submitter"})
        if (record[k].is_null() && job["origin"].contains(k)) record[k] = job["origin"][k];
    }
    if (o.snapshots && res.value("has_snapshot", false)) {
      HttpResponse r = ctx.download("/v1/results/" + sid + "/snapshot");
      const std::string path = std::string(bundle::kSnapshotDir) + "/" + sid + ".h5";
      record["snapshot"] = path;
      snapshots[path] = std::move(r.body);
    }
    records.push_back(std::move(record));
  }
  try {
    bundle::write_bundle(o.dest, {std::string("adhpack ") + ADH_CODE_VERSION, ctx.url}, records, snapshots);
  } catch (const bundle::BundleError& e) {
    throw CliError(kExitError, std::string("cannot write the bundle: ") + e.what());
  }
  const json summary{{"bundle", o.dest}, {"records", records.size()}, {"snapshots", snapshots.size()}};
  if (ctx.format() == Format::json) print_json(summary);
  else print_fields(summary, ctx.format());
  note("exported " + std::to_string(records.size()) + " result(s) to " + o.dest + "; merge it elsewhere with `adhpack import " +
       o.dest + "`");
  return kExitOk;
}
}  // namespace

void setup_export(CLI::App& app, Context& ctx) {
  auto [sub, opt] = add_command<ExportOptions>(app, ctx, "export", "Write stored results (with spec, hash, code version, provenance) as a bundle", run_export);
  sub->add_option("DEST", opt->dest, "a new directory for the bundle")->required();
  add_result_filter_flags(sub, opt->filter);
  sub->add_flag("--snapshots", opt->snapshots, "include the H5MD snapshots of depositions");
  sub->add_option("--limit", opt->limit, "at most this many results")
      ->check(CLI::Range(1, static_cast<int>(bundle::kMaxRecords)))
      ->capture_default_str();
  sub->footer(example("  adhpack export silica-5um --label 'silica 5 um' --snapshots\n"
                      "  adhpack --url http://other-lab:8080 export their-runs --scene deposition"));
}

}  // namespace adh::client
