// adhpack list [--state S] [--sweep ID] [--label TEXT] [--mine | --by NAME]: GET /v1/jobs, following next_cursor up to --limit.
#include "client/commands/commands.hpp"
#include "client/output.hpp"
#include "client/progress.hpp"

namespace adh::client {
namespace {
using nlohmann::json;

struct ListOptions {
  std::string state;
  std::optional<long long> sweep_id;
  std::string label;
  SubmitterFilter who;
  int limit = 100;
};

int run_list(const ListOptions& o, Context& ctx) {
  const std::string submitter = submitter_of(o.who, ctx);
  Query q;
  q.add("submitter", submitter).add("state", o.state).add("sweep_id", o.sweep_id).add("label", o.label);
  const auto [items, more] = ctx.get_pages("/v1/jobs", q, o.limit);
  if (ctx.format() == Format::json) return print_json(items), kExitOk;
  Table t{{"id", "state", "scene", "sweep", "label", "created", "submitter", "progress", "expected", "error"}, {}};
  for (const auto& j : items) {
    std::string prog;
    if (j.contains("progress") && j["progress"].is_object())
      prog = fmt_num(100.0 * j["progress"].value("fraction", 0.0), 3) + "%";
    t.rows.push_back({cell_at(j, "/id"), cell_at(j, "/state"), cell_at(j, "/scene"), cell_at(j, "/sweep_id"),
                      cell_at(j, "/label"), cell_at(j, "/created_at"), cell_at(j, "/submitter"), prog,
                      expected_text(j), cell_at(j, "/error")});
  }
  print_table(t, ctx.format());
  note_if_cut(more, "jobs", o.limit);
  return kExitOk;
}
}  // namespace

void setup_list(CLI::App& app, Context& ctx) {
  auto [sub, opt] = add_command<ListOptions>(app, ctx, "list", "List jobs, oldest first (the server lists them in id order)", run_list);
  sub->add_option("--state", opt->state, "only jobs in this state")
      ->check(CLI::IsMember({"queued", "running", "succeeded", "failed", "cancelled"}));
  sub->add_option("--sweep", opt->sweep_id, "only jobs of this sweep")->check(id_check());
  sub->add_option("--label", opt->label, "only jobs with exactly this label (the spec's or the sweep's)");
  add_submitter_flags(sub, opt->who, "jobs");
  sub->add_option("--limit", opt->limit, "at most this many jobs")->check(CLI::Range(1, 1000000))->capture_default_str();
  sub->footer(example("  adhpack list --state running\n  adhpack list --sweep 3 --csv\n  adhpack list --label 'silica 5 um'"));
}

}  // namespace adh::client
