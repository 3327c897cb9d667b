// adhpack submit SPEC.json [--wait]: POST /v1/jobs.
#include "client/commands/commands.hpp"
#include "client/confirm.hpp"
#include "client/output.hpp"
#include "client/progress.hpp"

namespace adh::client {
namespace {
using nlohmann::json;

struct SubmitOptions {
  std::string spec;
  SubmitFlags flags;
  bool dry_run = false;
  std::string label;
};

// A dry run whose expected wall time is above this gets a warning (a day).
constexpr double kLongRunWarningS = 86400.0;

// POST /v1/jobs?dry_run=true: what the run would cost; nothing is queued.
int print_estimate(const json& spec, Context& ctx) {
  const json e = ctx.post("/v1/jobs?dry_run=true", spec);
  const json& est = e.at("estimate");
  const double wall = est.value("wall_time_s", 0.0);
  const bool long_run = wall > kLongRunWarningS;
  const std::string long_run_warning = "warning: this run is expected to take " + fmt_num(wall / 86400.0, 3) +
                                       " days of wall time; consider a lower fidelity preset, fewer spheres or a smaller box";
  if (ctx.format() == Format::json) {
    print_json(e);
    if (long_run) note(long_run_warning);
    return kExitOk;
  }
  json flat = {{"scene", e.value("scene", "")},
               {"time_step_s", e.at("time_step").value("time_step_s", 0.0)},
               {"limited_by", e.at("time_step").value("limited_by", "")},
               {"stiffness_reduction", e.at("model").at("fidelity").value("stiffness_reduction", 1.0)},
               {"expected_steps", est.value("steps", 0.0)},
               {"expected_sim_time_s", est.value("sim_time_s", 0.0)},
               {"expected_wall_time_s", est.value("wall_time_s", 0.0)},
               {"max_wall_time_s", est.value("max_wall_time_s", 0.0)}};
  print_fields(flat, ctx.format());
  // What the lab's stored runs expect of it, beside what it costs (POST /v1/predict has the whole answer).
  const json pr = e.value("prediction", json::object());
  if (pr.value("available", false))
    note("expected phi " + fmt_num(pr["phi"]["mean"].get<double>(), 3) + " +- " + fmt_num(pr["phi"]["sd"].get<double>(), 2) +
         ", Z " + fmt_num(pr["z_mean"]["mean"].get<double>(), 3) + " +- " + fmt_num(pr["z_mean"]["sd"].get<double>(), 2) +
         (pr.value("inside_map", false) ? "" : " (outside the stored runs: adhpack predict says why)") +
         "; the run would take " + human_duration(wall));
  else if (pr.contains("reason"))
    note("no prediction from the stored runs: " + pr["reason"].get<std::string>());
  for (const auto& w : e.value("warnings", json::array())) note("warning: " + w.get<std::string>());
  if (long_run) note(long_run_warning);
  note("dry run: nothing was queued");
  return kExitOk;
}

// The result of a finished job: the stored result document (full) for --json, its scalars otherwise.
int print_result(const Context& ctx, const json& job, Format f) {
  const std::int64_t id = job.at("id").get<std::int64_t>();
  if (job.value("state", "") != "succeeded") {
    std::string msg = "job " + std::to_string(id) + " " + job.value("state", "?");
    if (job.contains("error") && job["error"].is_string()) msg += ": " + job["error"].get<std::string>();
    throw CliError(kExitJobFailed, msg);
  }
  const json r = ctx.get("/v1/results/" + std::to_string(id));
  if (f == Format::json) {
    print_json(r);
    return kExitOk;
  }
  json flat = {{"job_id", r.value("job_id", id)}, {"scene", r.value("scene", "")}};
  for (const char* k : {"ad", "radius_um", "fidelity", "phi", "z_mean"})
    if (r.contains(k) && !r[k].is_null()) flat[k] = r[k];
  if (r.contains("result") && r["result"].is_object())
    for (auto it = r["result"].begin(); it != r["result"].end(); ++it)
      if (it.value().is_primitive() && !flat.contains(it.key())) flat[it.key()] = it.value();
  print_fields(flat, f);
  return kExitOk;
}

int run_submit(const SubmitOptions& o, Context& ctx) {
  json spec = read_json_file(o.spec);
  // A sweep file ({"base": ..., "axes": ...}) given to submit failed with a schema error and no hint.
  if (spec.is_object() && spec.contains("base") && !spec.contains("scene"))
    throw CliError(kExitUsage, o.spec + " is a sweep (it has \"base\"" + (spec.contains("axes") ? std::string(" and \"axes\"") : "") +
                                   "), not a job spec: run it with `adhpack sweep " + o.spec + "`");
  if (!o.label.empty() && spec.is_object()) spec["label"] = o.label;  // the server checks its length
  if (o.dry_run) return print_estimate(spec, ctx);
  confirm_cost(ctx, {spec}, o.flags.confirm_above_s, o.flags.yes, o.spec == "-");
  const json job = ctx.post(std::string("/v1/jobs") + (o.flags.force ? "?force=true" : ""), spec);
  const std::int64_t id = job.at("id").get<std::int64_t>();
  const std::string state = job.value("state", "");
  if (!o.flags.wait) {
    if (ctx.format() == Format::json) print_json(job);
    else print_table({{"id", "state", "scene", "spec_hash"}, {{cell_at(job, "/id"), state, cell_at(job, "/scene"), cell_at(job, "/spec_hash")}}}, ctx.format());
    note(std::string(is_terminal(state) ? "job " + std::to_string(id) + " already ran with this spec (" + state + "); --force runs it again"
                                        : "submitted job " + std::to_string(id) + "; follow it with `adhpack wait " + std::to_string(id) + "`"));
    return kExitOk;
  }
  note("job " + std::to_string(id) + " " + state + (job.contains("created_at") ? "" : ""));
  const WaitResult w = wait_for_jobs(ctx, {id}, o.flags.wait_timeout_s, o.flags.quiet);
  if (w.interrupted || w.timed_out) return wait_exit_code(w);
  return print_result(ctx, w.jobs.front(), ctx.format());
}
}  // namespace

void setup_submit(CLI::App& app, Context& ctx) {
  auto [sub, opt] = add_command<SubmitOptions>(app, ctx, "submit", "Submit one job spec (JSON, see schemas/v1/job_spec.schema.json)", run_submit);
  sub->add_option("SPEC", opt->spec, "job spec file, or - for stdin")->required();
  add_submit_flags(sub, opt->flags, "wait for the job, then print its result", "run again even if an identical spec already ran");
  sub->add_option("--label", opt->label, "free text for the lab, stored with the job (replaces the spec's label)");
  sub->add_flag("--dry-run", opt->dry_run, "print the time step and the expected steps and wall time; queue nothing");
  sub->footer(example(
      "  echo '{\"scene\":\"collision\",\"collision\":{\"velocity_m_s\":1.0}}' > collision.json\n"
      "  adhpack submit collision.json --wait\n"
      "  adhpack submit examples/deposition-draft.json --dry-run\n"
      "  adhpack submit big.json --yes      (no question however long its estimate; above 1 h it asks, or\n"
      "                                      without a terminal refuses)\n"
      "  adhpack sweep examples/demo-sweep.json --wait      (a sweep file goes to `adhpack sweep`)\n"
      "  adhpack submit examples/deposition-draft.json --json | jq .id"));
}

}  // namespace adh::client
