// adhpack status ID: GET /v1/jobs/ID (or GET /v1/sweeps/ID with --sweep).
#include "client/commands/commands.hpp"
#include "client/output.hpp"

namespace adh::client {
namespace {
using nlohmann::json;

struct StatusOptions {
  std::int64_t id = 0;
  bool sweep = false;
};

int run_status(const StatusOptions& o, Context& ctx) {
  if (o.sweep) {
    json s = ctx.get("/v1/sweeps/" + std::to_string(o.id));
    if (ctx.format() == Format::json) return print_json(s), kExitOk;
    json flat = {{"id", s["id"]}, {"created_at", s["created_at"]}, {"jobs", s["jobs"].size()}, {"counts", s["counts"]}};
    if (s.contains("request") && s["request"].is_object() && s["request"].contains("label")) flat["label"] = s["request"]["label"];
    print_fields(flat, ctx.format());
    return kExitOk;
  }
  json j = ctx.get("/v1/jobs/" + std::to_string(o.id));
  if (ctx.format() == Format::json) return print_json(j), kExitOk;
  json flat = json::object();
  for (const char* k : {"id", "state", "scene", "seed", "sweep_id", "attempts", "created_at", "started_at", "finished_at", "error",
                        "spec_hash", "code_version", "label"})
    if (j.contains(k)) flat[k] = j[k];
  if (j.contains("progress") && j["progress"].is_object()) flat["progress"] = j["progress"];
  if (j.contains("result") && j["result"].is_object()) flat["result"] = j["result"];
  print_fields(flat, ctx.format());
  return kExitOk;
}
}  // namespace

void setup_status(CLI::App& app, Context& ctx) {
  auto [sub, opt] = add_command<StatusOptions>(app, ctx, "status", "Show one job (state, progress, result summary)", run_status);
  sub->add_option("ID", opt->id, "job id (sweep id with --sweep)")->required()->check(id_check());
  sub->add_flag("--sweep", opt->sweep, "ID is a sweep: show its jobs' counts by state");
  sub->footer(example("  adhpack status 12\n  adhpack status 3 --sweep --json"));
}

}  // namespace adh::client
