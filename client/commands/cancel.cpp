// adhpack cancel ID...: DELETE /v1/jobs/ID (the job, not the waiting: see `wait`).
#include "client/commands/commands.hpp"
#include "client/output.hpp"

namespace adh::client {
namespace {
using nlohmann::json;

struct CancelOptions {
  std::vector<std::int64_t> ids;
};

int run_cancel(const CancelOptions& o, Context& ctx) {
  Table t{{"id", "state", "note"}, {}};
  json out = json::array();
  int rc = kExitOk;
  for (auto id : o.ids) {
    int status = 0;
    try {
      json j = ctx.del("/v1/jobs/" + std::to_string(id), &status);
      out.push_back(j);
      t.rows.push_back({std::to_string(id), cell_at(j, "/state"),
                        status == 202 ? "cancelling: the worker stops at its next check" : "cancelled"});
    } catch (const CliError& e) {
      if (o.ids.size() == 1) throw;
      note("error: job " + std::to_string(id) + ": " + e.what());
      rc = rc == kExitOk ? e.code() : rc;
    }
  }
  if (ctx.format() == Format::json) print_json(o.ids.size() == 1 && !out.empty() ? out[0] : out);
  else print_table(t, ctx.format());
  return rc;
}
}  // namespace

void setup_cancel(CLI::App& app, Context& ctx) {
  auto [sub, opt] = add_command<CancelOptions>(app, ctx, "cancel", "Cancel queued or running jobs (needs the token)", run_cancel);
  sub->add_option("ID", opt->ids, "job ids")->required()->check(id_check());
  sub->footer(example("  adhpack cancel 12\n  adhpack --token \"$(cat ~/.adhpack-token)\" cancel 12 13"));
}

}  // namespace adh::client
