// adhpack wait ID...: waits for jobs; a live bar on a terminal, plain lines otherwise.
#include "client/commands/commands.hpp"
#include "client/output.hpp"
#include "client/progress.hpp"

namespace adh::client {
namespace {
struct WaitOptions {
  std::vector<std::int64_t> ids;
  double timeout_s = 0;
  bool quiet = false;
};

int run_wait(const WaitOptions& o, Context& ctx) {
  const WaitResult w = wait_for_jobs(ctx, o.ids, o.timeout_s, o.quiet);
  if (!w.interrupted && !w.timed_out) print_job_summaries(w.jobs, ctx.format());
  return wait_exit_code(w);
}
}  // namespace

void setup_wait(CLI::App& app, Context& ctx) {
  auto [sub, opt] = add_command<WaitOptions>(app, ctx, "wait", "Wait for jobs to finish (exit 3 if one failed or was cancelled)", run_wait);
  sub->add_option("ID", opt->ids, "job ids")->required()->check(id_check());
  sub->add_option("--wait-timeout", opt->timeout_s, "give up after this many seconds (0: never; exit 1)");
  sub->add_flag("--quiet,-q", opt->quiet, "no progress output");
  sub->footer(example("  adhpack wait 12 13 14\n  adhpack wait 12 2> progress.log   # plain progress lines\n"
                      "Ctrl-C stops waiting (exit 130); the jobs keep running."));
}

}  // namespace adh::client
