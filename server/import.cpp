#include "server/import.hpp"

#include "api/job_spec.hpp"
#include "snapshot/snapshot.hpp"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cerrno>
#include <cstring>
#include <fstream>

namespace adh::server {
using nlohmann::json;

json ImportSummary::to_json() const {
  return {{"records", records}, {"imported", imported}, {"existing", existing}, {"snapshots", snapshots}, {"jobs", jobs}};
}

namespace {
// A snapshot from a bundle is read whole before it is stored: a readable H5MD file of the record's
// own spheres (its spec's particle count), every dataset holding the bytes it declares. A 9 KB file
// declaring 30 M spheres made /packing answer 510 MB; 33 of 40 fuzzed files answered 500 there.
void check_snapshot(const std::string& bytes, const json& spec, const std::filesystem::path& scratch_dir,
                    const std::string& where) {
  static std::atomic<std::uint64_t> serial{0};
  const auto path = scratch_dir / (".import-check-" + std::to_string(::getpid()) + "-" + std::to_string(++serial) + ".h5");
  struct Remove {
    std::filesystem::path p;
    ~Remove() {
      std::error_code ec;
      std::filesystem::remove(p, ec);
    }
  } remove{path};
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out.flush())
      throw std::runtime_error("cannot write " + path.string() + " to check an imported snapshot: " + std::strerror(errno));
  }
  snapshot::Snapshot snap;
  try {
    snap = snapshot::read_h5md(path.string());
  } catch (const std::runtime_error& e) {
    std::string why = e.what();
    if (const auto at = why.find("': "); at != std::string::npos) why = why.substr(at + 3);  // not our scratch path
    throw bundle::BundleError(where + "its snapshot is not a readable H5MD snapshot: " + why);
  }
  const json* count = spec.contains("particles") ? &spec["particles"]["count"] : nullptr;
  if (!count || !count->is_number_unsigned() || snap.position_m.size() != count->get<std::size_t>())
    throw bundle::BundleError(where + "its snapshot holds " + std::to_string(snap.position_m.size()) +
                              " spheres, not the spec's particles.count " + (count ? count->dump() : std::string("(none)")));
}

// The result fields the daemon reads back (listings, the MLP check, sweep statistics, the viewer)
// must have the types its own runs give them: an imported "settled": "yes" made /v1/mlp answer 500
// for everyone. Fields it does not read are kept as they are.
void check_result_types(const json& result, const std::string& where) {
  if (!result.is_object()) throw bundle::BundleError(where + "its result is not an object");
  auto bad = [&](const char* key, const char* type) {
    throw bundle::BundleError(where + "result field '" + key + "' must be " + type + ", not " + result[key].dump().substr(0, 40));
  };
  for (const char* key : {"settled", "analysis_valid", "fidelity_knobs_from_preset", "stuck"})
    if (result.contains(key) && !result[key].is_boolean()) bad(key, "true or false");
  for (const char* key : {"phi", "z_mean", "phi_voronoi", "z_mean_no_rattlers", "ad", "ad_effective", "gravity_effect",
                          "phi_fidelity_bound", "z_fidelity_bound", "radius_um", "work_of_adhesion_mJ_m2", "sim_time_s",
                          "wall_time_s", "slab_z_min_m", "slab_z_max_m", "restitution", "tabor_parameter", "a0_over_R"})
    if (result.contains(key) && !result[key].is_null() &&
        !(result[key].is_number() && std::isfinite(result[key].get<double>())))
      bad(key, "a finite number or null");
  for (const char* key : {"preset_revision", "settled_by", "analysis_reason", "fidelity_knobs"})
    if (result.contains(key) && !result[key].is_null() && !result[key].is_string()) bad(key, "a string or null");
  if (result.contains("voronoi_cdf") && !result["voronoi_cdf"].is_object()) bad("voronoi_cdf", "an object");
}

// Who vouches for a bundle: its signer's trusted name in this ledger, if any.
struct Provenance {
  json signed_by;           // the trusted key's name, or null
  json signer_fingerprint;  // the verified signer's fingerprint (trusted or not), or null when unsigned
  bool trusted() const { return signed_by.is_string(); }
};

store::ImportedRun imported_run(const bundle::Bundle& b, const json& r, std::size_t index, const std::string& imported_by,
                                const Provenance& p) {
  const std::string where = "record " + std::to_string(index + 1) + ": ";
  store::ImportedRun run;
  run.job.spec = r["spec"];
  run.job.spec_hash = r["spec_hash"].get<std::string>();
  run.job.code_version = r["code_version"].get<std::string>();
  run.job.seed = r["seed"].get<std::int64_t>();
  run.job.scene = r["scene"].get<std::string>();
  if (r.contains("label") && r["label"].is_string()) run.job.label = r["label"].get<std::string>();
  // Its submitter where it ran (the origin says where that was), or unrecorded.
  run.job.submitter = r.contains("submitter") && r["submitter"].is_string() ? r["submitter"].get<std::string>()
                                                                          : store::kUnrecordedSubmitter;
  // The hash is what deduplication trusts: it must be the one of this spec and code version.
  if (api::spec_hash(run.job.spec, run.job.code_version) != run.job.spec_hash)
    throw bundle::BundleError(where + "spec_hash does not match its spec and code version (the record was edited)");
  // A spec is validated as a submission is (a count of 1e12 or a radius of -5 was imported). It is
  // kept as its daemon stored it: the canonical form of an older code version lacks fields added since.
  try {
    (void)api::normalize_job_spec(run.job.spec);
  } catch (const api::SpecError& e) {
    const auto& f = e.errors().front();
    throw bundle::BundleError(where + "its spec fails the job schema at " + (f.pointer.empty() ? "/" : f.pointer) + ": " + f.message);
  }
  check_result_types(r["result"], where);
  if (run.job.spec.value("scene", std::string()) != run.job.scene)
    throw bundle::BundleError(where + "its scene differs from its spec's");
  run.result = r["result"];
  run.created_at = bundle::parse_rfc3339(r["created_at"].get<std::string>());
  run.finished_at = bundle::parse_rfc3339(r["finished_at"].get<std::string>());
  run.origin = {{"host", r.value("host", json())},
                {"job_id", r.value("origin_job_id", json())},
                {"submitter", r.value("submitter", json())},
                {"bundle_host", b.manifest.value("host", json())},
                {"bundle_created_at", b.manifest.value("created_at", json())},
                {"exported_by", b.manifest.value("exported_by", json())},
                {"source", b.manifest.value("source", json())},
                {"imported_at", bundle::rfc3339(store::now_unix())},
                {"imported_by", imported_by},
                // Signed by a key this ledger trusts (docs/security.md): the lab that key names vouches
                // for the bundle as it was signed. Trusted or not, an imported result is kept and
                // shown, never used in place of a run of this daemon.
                {"trusted", p.trusted()},
                {"signed_by", p.signed_by},
                {"signer_fingerprint", p.signer_fingerprint}};
  if (r.contains("snapshot") && r["snapshot"].is_string()) run.snapshot = b.files.at(r["snapshot"].get<std::string>());
  return run;
}
}  // namespace

ImportSummary import_bundle(store::Store& store, const bundle::Bundle& b, const std::filesystem::path& snapshot_dir,
                            const std::string& imported_by) {
  // The signature itself was verified when the bundle was read (bundle::verify_manifest_signature);
  // whether its key is one of the keys trusted here is read now, so a key trusted or untrusted
  // while the daemon serves counts from the next import on.
  Provenance p;
  if (b.signer) {
    p.signer_fingerprint = b.signer->fingerprint;
    if (auto name = store.trusted_key_name(b.signer->public_key)) p.signed_by = *name;
  }
  std::vector<store::ImportedRun> runs;
  runs.reserve(b.records.size());
  for (std::size_t i = 0; i < b.records.size(); ++i) {
    runs.push_back(imported_run(b, b.records[i], i, imported_by, p));
    if (runs.back().snapshot)
      check_snapshot(*runs.back().snapshot, runs.back().job.spec, snapshot_dir, "record " + std::to_string(i + 1) + ": ");
  }
  const auto outcomes = store.import_runs(runs, snapshot_dir);
  ImportSummary s;
  s.records = runs.size();
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    (outcomes[i].created ? s.imported : s.existing)++;
    if (outcomes[i].created && runs[i].snapshot) ++s.snapshots;
    s.jobs.push_back({{"id", outcomes[i].id}, {"spec_hash", runs[i].job.spec_hash}, {"created", outcomes[i].created}});
  }
  return s;
}

}  // namespace adh::server
