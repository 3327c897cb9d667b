// adhpack sweep SWEEP.json [--wait]: POST /v1/sweeps (base spec × Ad values × radii × replicas).
#include "api/sweep_points.hpp"
#include "client/commands/commands.hpp"
#include "client/output.hpp"
#include "client/progress.hpp"

#include <algorithm>
#include <limits>

namespace adh::client {
namespace {
using nlohmann::json;

struct SweepOptions {
  std::string file;
  SubmitFlags flags;
};

// One row per sweep point: φ and Z over its replicas, the standard error over seeds and the
// preset's fidelity bound (GET /v1/sweeps/{id}, `points`); "-" where there is none.
// Points in numeric order of (Ad, radius, w); a missing value sorts first.
json sorted_points(json points) {
  if (!points.is_array()) return json::array();
  api::sort_sweep_points(points);
  return points;
}

void print_points(const json& points, Format f) {
  Table t{{"ad", "radius_um", "replicas", "phi", "phi_stat_err", "phi_fidelity_bound", "z_mean", "z_stat_err",
           "z_fidelity_bound"},
          {}};
  for (const auto& p : points)
    t.rows.push_back({cell_at(p, "/ad"), cell_at(p, "/radius_um"), cell_at(p, "/replicas"), cell_at(p, "/phi/mean"),
                      cell_at(p, "/phi/statistical_error"), cell_at(p, "/phi/fidelity_bound"), cell_at(p, "/z_mean/mean"),
                      cell_at(p, "/z_mean/statistical_error"), cell_at(p, "/z_mean/fidelity_bound")});
  print_table(t, f);
}

int run_sweep(const SweepOptions& o, Context& ctx) {
  const json req = read_json_file(o.file);
  const json sw = ctx.post(std::string("/v1/sweeps") + (o.flags.force ? "?force=true" : ""), req);
  const std::int64_t sid = sw.at("id").get<std::int64_t>();
  std::vector<std::int64_t> ids;
  for (const auto& j : sw.at("jobs")) ids.push_back(j.at("id").get<std::int64_t>());
  note("sweep " + std::to_string(sid) + ": " + std::to_string(ids.size()) + " jobs (" + cell_at(sw, "/created") +
       " new, " + cell_at(sw, "/existing") + " already stored)");
  if (!o.flags.wait) {
    if (ctx.format() == Format::json) {
      print_json(sw);
    } else {
      Table t{{"sweep", "job", "state", "created"}, {}};
      for (const auto& j : sw.at("jobs"))
        t.rows.push_back({std::to_string(sid), cell_at(j, "/id"), cell_at(j, "/state"), cell_at(j, "/created")});
      print_table(t, ctx.format());
    }
    return kExitOk;
  }
  const WaitResult w = wait_for_jobs(ctx, ids, o.flags.wait_timeout_s, o.flags.quiet);
  if (w.interrupted || w.timed_out) return wait_exit_code(w);
  const json points = sorted_points(ctx.get("/v1/sweeps/" + std::to_string(sid)).value("points", json::array()));
  if (ctx.format() == Format::json) {
    print_json({{"id", sid}, {"jobs", w.jobs}, {"points", points}});
  } else {
    print_job_summaries(w.jobs, ctx.format());
    if (!points.empty()) {
      note("per point, over its replicas:");
      print_points(points, ctx.format());
    }
  }
  return wait_exit_code(w);
}
}  // namespace

void setup_sweep(CLI::App& app, Context& ctx) {
  auto [sub, opt] = add_command<SweepOptions>(app, ctx, "sweep", "Submit a sweep: a base spec over Ad values, radii and replicas", run_sweep);
  sub->add_option("SWEEP", opt->file, "sweep request file (schemas/v1/sweep_request.schema.json), or -")->required();
  add_submit_flags(sub, opt->flags, "wait for every job, then print phi and Z per job", "run again the jobs whose identical spec already ran");
  sub->footer(example(
      "  adhpack sweep examples/demo-sweep.json --wait\n"
      "  # demo-sweep.json: {\"base\": {\"scene\": \"deposition\", ...}, \"axes\": {\"adhesion_number\": [0.5, 5, 50]}}"));
}

}  // namespace adh::client
