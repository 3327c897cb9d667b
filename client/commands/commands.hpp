#pragma once
// One file per subcommand (CLI11 house style): an options struct, a setup function that
// registers the subcommand and its --help example, and a run function that returns the exit code.
#include "client/context.hpp"

#include <CLI/CLI.hpp>

#include <memory>

namespace adh::client {

void setup_submit(CLI::App& app, Context& ctx);
void setup_sweep(CLI::App& app, Context& ctx);
void setup_status(CLI::App& app, Context& ctx);
void setup_wait(CLI::App& app, Context& ctx);
void setup_list(CLI::App& app, Context& ctx);
void setup_results(CLI::App& app, Context& ctx);
void setup_eos(CLI::App& app, Context& ctx);
void setup_mlp(CLI::App& app, Context& ctx);
void setup_phase_diagram(CLI::App& app, Context& ctx);
void setup_cancel(CLI::App& app, Context& ctx);
void setup_download(CLI::App& app, Context& ctx);
void setup_health(CLI::App& app, Context& ctx);
void setup_plot(CLI::App& app, Context& ctx);
void setup_export(CLI::App& app, Context& ctx);
void setup_import(CLI::App& app, Context& ctx);

// "Example:" footers shown by every subcommand's --help.
inline std::string example(const std::string& lines) { return "\nExample:\n" + lines + "\n"; }

// Job and sweep ids: positive integers, with a plain message for anything else.
inline CLI::Validator id_check() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        if (s.empty() || s.size() > 18 || s.find_first_not_of("0123456789") != std::string::npos || s == "0" || s[0] == '0')
          return "'" + s + "' is not an id (a positive integer)";
        return {};
      },
      "ID");
}

// What submit and sweep share: wait for the work, run again despite a duplicate, quiet, timeout.
struct SubmitFlags {
  bool wait = false, force = false, quiet = false;
  double wait_timeout_s = 0;
};

inline void add_submit_flags(CLI::App* sub, SubmitFlags& f, const std::string& wait_help, const std::string& force_help) {
  sub->add_flag("--wait,-w", f.wait, wait_help);
  sub->add_flag("--force", f.force, force_help);
  sub->add_flag("--quiet,-q", f.quiet, "no progress output while waiting");
  sub->add_option("--wait-timeout", f.wait_timeout_s, "give up waiting after this many seconds (0: never)");
}

// --mine / --by NAME: only the work of one submitter (the daemon records a token's name).
struct SubmitterFilter {
  bool mine = false;
  std::string by;
};
inline void add_submitter_flags(CLI::App* sub, SubmitterFilter& f, const std::string& what) {
  auto* mine = sub->add_flag("--mine", f.mine, "only " + what + " submitted with this client's token");
  sub->add_option("--by", f.by, "only " + what + " submitted by NAME (a token name, shared-token, anonymous)")
      ->excludes(mine);
}
// The submitter to filter on: empty for everyone, this token's name for --mine.
inline std::string submitter_of(const SubmitterFilter& f, const Context& ctx) { return f.mine ? ctx.whoami() : f.by; }

// Registers `run` as what happens after parsing when this subcommand is chosen.
template <class Options, class Run>
void on_run(CLI::App* sub, Context& ctx, std::shared_ptr<Options> opt, Run run) {
  sub->callback([&ctx, opt, run] { ctx.run = [&ctx, opt, run] { return run(*opt, ctx); }; });
}

}  // namespace adh::client
