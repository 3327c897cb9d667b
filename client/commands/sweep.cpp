// adhpack sweep SWEEP.json [--wait]: POST /v1/sweeps (base spec × Ad values × radii × replicas).
#include "api/sweep_points.hpp"
#include "client/commands/commands.hpp"
#include "client/confirm.hpp"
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
  CLI::App* show = nullptr;  // `adhpack sweep show ID`
  std::int64_t show_id = 0;
  bool dry_run = false;
};

// POST /v1/sweeps?dry_run=true: each point's cost and what the stored runs expect of it; nothing queued.
int print_sweep_estimate(const json& req, Context& ctx) {
  const json d = ctx.post("/v1/sweeps?dry_run=true", req);
  if (ctx.format() == Format::json) return print_json(d), kExitOk;
  Table t{{"ad", "radius_um", "replicas", "wall_each", "expected_phi", "expected_z"}, {}};
  for (const auto& p : d.value("points", json::array())) {
    const json& spec = p["spec"];
    const json& pr = p["prediction"];
    const bool known = pr.value("available", false);
    auto predicted = [&](const char* k) {
      return known ? fmt_num(pr[k]["mean"].get<double>(), 3) + " +- " + fmt_num(pr[k]["sd"].get<double>(), 2) : std::string("-");
    };
    t.rows.push_back({cell_at(spec, "/deposition/adhesion_number"), cell_at(spec, "/particles/radius_um"), cell(p["replicas"]),
                      human_duration(p["wall_time_s"].get<double>()), predicted("phi"), predicted("z_mean")});
  }
  print_table(t, ctx.format());
  const json& e = d["estimate"];
  note(cell(d["jobs"]) + " jobs, expected " + human_duration(e["wall_time_s"].get<double>()) + " of run time in all (at most " +
       human_duration(e["max_wall_time_s"].get<double>()) + "); dry run: nothing was queued");
  const json points = d.value("points", json::array());
  if (!points.empty() && !points[0]["prediction"].value("available", false))
    note("no prediction: " + points[0]["prediction"].value("reason", std::string("?")));
  return kExitOk;
}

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
  // One replica has no standard error over seeds: said as "n = 1", not left blank.
  auto stat = [&](const json& p, const char* ptr) {
    const std::string v = cell_at(p, ptr);
    return v.empty() && cell_at(p, "/replicas") == "1" && f != Format::csv ? std::string("n = 1") : v;
  };
  for (const auto& p : points)
    t.rows.push_back({cell_at(p, "/ad"), cell_at(p, "/radius_um"), cell_at(p, "/replicas"), cell_at(p, "/phi/mean"),
                      stat(p, "/phi/statistical_error"), cell_at(p, "/phi/fidelity_bound"), cell_at(p, "/z_mean/mean"),
                      stat(p, "/z_mean/statistical_error"), cell_at(p, "/z_mean/fidelity_bound")});
  print_table(t, f);
}

// adhpack sweep show ID: a stored sweep's points (mean and standard error per point) without
// submitting it again (`sweep --wait` a second time made a new sweep).
int run_sweep_show(const SweepOptions& o, Context& ctx) {
  const json sw = ctx.get("/v1/sweeps/" + std::to_string(o.show_id));
  const json points = sorted_points(sw.value("points", json::array()));
  if (ctx.format() == Format::json) return print_json({{"id", o.show_id}, {"points", points}, {"jobs", sw.value("jobs", json::array())}}), kExitOk;
  if (points.empty()) note("sweep " + std::to_string(o.show_id) + " has no finished point with phi and Z yet");
  else print_points(points, ctx.format());
  return kExitOk;
}

int run_sweep(const SweepOptions& o, Context& ctx) {
  if (o.show && o.show->parsed()) return run_sweep_show(o, ctx);
  if (o.file.empty()) throw CliError(kExitUsage, "adhpack sweep needs a SWEEP file to submit, or `adhpack sweep show ID`");
  const json req = read_json_file(o.file);
  if (o.dry_run) return print_sweep_estimate(req, ctx);
  confirm_sweep_cost(ctx, req, o.flags.confirm_above_s, o.flags.yes, o.file == "-");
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
      Table t{{"sweep", "job", "state", "new"}, {}};
      for (const auto& j : sw.at("jobs"))
        t.rows.push_back({std::to_string(sid), cell_at(j, "/id"), cell_at(j, "/state"),
                          j.value("created", false) ? "yes" : "no (an identical spec ran)"});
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
  sub->add_option("SWEEP", opt->file, "sweep request file (schemas/v1/sweep_request.schema.json), or -");
  opt->show = sub->add_subcommand("show", "A stored sweep's points: phi and Z per point, standard errors over its replicas");
  opt->show->add_option("ID", opt->show_id, "the sweep's id (adhpack sweep prints it)")->required()->check(CLI::PositiveNumber);
  add_submit_flags(sub, opt->flags, "wait for every job, then print phi and Z per job", "run again the jobs whose identical spec already ran");
  sub->add_flag("--dry-run", opt->dry_run, "print each point's expected wall time and predicted phi and Z; queue nothing");
  sub->footer(example(
      "  adhpack sweep examples/demo-sweep.json --wait\n"
      "  adhpack sweep big-sweep.json --yes   (no question: above 1 h of run time in all it asks, or refuses\n"
      "                                        without a terminal)\n"
      "  adhpack sweep show 3 --csv > points.csv   (a stored sweep's points, submitting nothing)\n"
      "  adhpack sweep big-sweep.json --dry-run   (what each point would cost and is expected to give)\n"
      "  # demo-sweep.json: {\"base\": {\"scene\": \"deposition\", ...}, \"axes\": {\"adhesion_number\": [0.5, 5, 50]}}"));
}

}  // namespace adh::client
