#pragma once
// One file per subcommand (CLI11 house style): an options struct, a setup function that
// registers the subcommand and its --help example, and a run function that returns the exit code.
#include "client/context.hpp"
#include "client/cost.hpp"

#include <CLI/CLI.hpp>

#include <memory>
#include <utility>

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
void setup_predict(CLI::App& app, Context& ctx);
void setup_suggest(CLI::App& app, Context& ctx);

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

// What submit and sweep share: wait for the work, run again despite a duplicate, quiet, timeout,
// and the question before a costly submission (client/cost.hpp).
struct SubmitFlags {
  bool wait = false, force = false, quiet = false, yes = false;
  double wait_timeout_s = 0;
  double confirm_above_s = kConfirmAboveS;
};

inline void add_submit_flags(CLI::App* sub, SubmitFlags& f, const std::string& wait_help, const std::string& force_help) {
  sub->add_flag("--wait,-w", f.wait, wait_help);
  sub->add_flag("--force", f.force, force_help);
  sub->add_flag("--quiet,-q", f.quiet, "no progress output while waiting");
  sub->add_option("--wait-timeout", f.wait_timeout_s, "give up waiting after this many seconds (0: never)");
  sub->add_flag("--yes,-y", f.yes, "submit without asking, however long the dry-run estimate");
  sub->add_option("--confirm-above", f.confirm_above_s,
                  "ask first (on a terminal; refuse without one, unless --yes) when the expected wall time is above "
                  "this many seconds")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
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
// --mine is the caller the daemon sees. Without a token that is "anonymous": it listed every
// anonymous run silently, so it is refused with what to do instead.
inline std::string submitter_of(const SubmitterFilter& f, const Context& ctx) {
  if (!f.mine) return f.by;
  const std::string me = ctx.whoami();
  if (me == "anonymous")
    throw CliError(kExitUsage, "--mine needs a token: without one you are 'anonymous', shared by everyone without a token",
                   {"give your token with --token, ADHPACK_TOKEN or the config file, or name a submitter with --by NAME "
                    "(--by anonymous for the runs submitted without a token)"});
  return me;
}

// What results and export select stored results by (GET /v1/results).
struct ResultFilterFlags {
  std::optional<double> ad_min, ad_max, radius_um;
  std::string fidelity, scene, label;
  Query& add_to(Query& q) const {
    q.add("ad_min", ad_min).add("ad_max", ad_max).add("radius_um", radius_um);
    return q.add("fidelity", fidelity).add("scene", scene).add("label", label);
  }
};
inline void add_result_filter_flags(CLI::App* sub, ResultFilterFlags& f, bool with_scene = true) {
  sub->add_option("--ad-min", f.ad_min, "adhesion number Ad >= X")->check(CLI::NonNegativeNumber);
  sub->add_option("--ad-max", f.ad_max, "adhesion number Ad <= Y")->check(CLI::NonNegativeNumber);
  sub->add_option("--radius-um", f.radius_um, "sphere radius in um (exact)")->check(CLI::PositiveNumber);
  sub->add_option("--fidelity", f.fidelity, "fidelity preset")->check(CLI::IsMember({"draft", "standard", "reference"}));
  if (with_scene) sub->add_option("--scene", f.scene, "scene")->check(CLI::IsMember({"collision", "pull_off", "deposition"}));
  sub->add_option("--label", f.label, "only results of jobs with exactly this label");
}

// What `results` and `plot ad` select stored results by: the filters above, the work of adhesion,
// the submitter (--mine, --by) and a sweep (--sweep ID: the results of that sweep's jobs).
// client/commands/selection.cpp.
struct ResultSelection {
  ResultFilterFlags filter;
  std::optional<double> w, w_min, w_max;
  SubmitterFilter who;
  std::optional<std::int64_t> sweep;
  bool any() const;  // a filter was given
};
void add_result_selection_flags(CLI::App* sub, ResultSelection& s, bool with_scene = true);
// GET /v1/results's query for `s` (--mine resolved to this token's name); --sweep is not in it.
Query result_query(const ResultSelection& s, const Context& ctx);
// Every result `s` selects, at most `limit` of them (`more`: there were more). --sweep keeps the
// results of the sweep's jobs (GET /v1/sweeps/ID), read from every page the other filters leave.
Context::Pages select_results(const ResultSelection& s, const Context& ctx, int limit);
// --sweep's job ids (GET /v1/sweeps/ID); empty without --sweep.
std::vector<std::int64_t> sweep_job_ids(const ResultSelection& s, const Context& ctx);

// The parameters of the EOS theory (docs/eos.md) that eos, mlp and phase-diagram pass on to the
// server; those not given are left to the server's defaults.
struct TheoryFlags {
  std::optional<double> c3, b_mlp, phi_mlp;
  Query& add_to(Query& q) const { return q.add("c3", c3).add("b_mlp", b_mlp).add("phi_mlp", phi_mlp); }
};
// --c3 and --b-mlp, and --phi-mlp where the command takes it.
inline void add_theory_flags(CLI::App* sub, TheoryFlags& t, bool with_phi_mlp) {
  sub->add_option("--c3", t.c3, "decay rate c3 of the gap b(Z) (adhesive branch)");
  sub->add_option("--b-mlp", t.b_mlp, "gap b at Z = 2 (adhesive branch)");
  if (with_phi_mlp) sub->add_option("--phi-mlp", t.phi_mlp, "phi of the MLP point (default 1/8)");
}

// Registers subcommand `name` with a fresh Options for its flags and `run(options, ctx)` as what
// happens once it is chosen; returns the subcommand and the options, for the flags.
template <class Options, class Run>
std::pair<CLI::App*, std::shared_ptr<Options>> add_command(CLI::App& app, Context& ctx, const std::string& name,
                                                           const std::string& about, Run run) {
  auto opt = std::make_shared<Options>();
  auto* sub = app.add_subcommand(name, about);
  sub->callback([&ctx, opt, run] { ctx.run = [&ctx, opt, run] { return run(*opt, ctx); }; });
  return {sub, opt};
}

}  // namespace adh::client
