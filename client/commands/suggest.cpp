// adhpack suggest: GET /v1/suggest -- the next runs that would teach the lab's material map most,
// printed, or submitted as one sweep with --submit.
#include "client/commands/commands.hpp"
#include "client/output.hpp"

#include <iostream>

namespace adh::client {
namespace {
using nlohmann::json;

struct SuggestOptions {
  std::optional<long long> n, count, replicas;
  std::optional<double> ad_min, ad_max, a0_min, a0_max, radius_um, w_mJ, youngs_Pa;
  std::string preset;
  bool submit = false;
  SubmitFlags flags;
};

int run_suggest(const SuggestOptions& o, Context& ctx) {
  Query q;
  q.add("n", o.n).add("ad_min", o.ad_min).add("ad_max", o.ad_max).add("a0_over_R_min", o.a0_min).add("a0_over_R_max", o.a0_max);
  q.add("radius_um", o.radius_um).add("work_of_adhesion_mJ_m2", o.w_mJ).add("youngs_modulus_Pa", o.youngs_Pa).add("count", o.count);
  q.add("replicas", o.replicas);
  if (!o.preset.empty()) q.add("preset", o.preset);
  const json s = ctx.get("/v1/suggest" + q.str());
  if (o.submit) {
    const json sweep = ctx.post("/v1/sweeps" + std::string(o.flags.force ? "?force=true" : ""), s["sweep"]);
    std::cout << "submitted sweep " << cell(sweep["id"]) << " of " << sweep["jobs"].size() << " jobs\n";
    return kExitOk;
  }
  if (ctx.format() == Format::json) return print_json(s), kExitOk;
  Table t{{"adhesion_number", "youngs_modulus_Pa", "ad", "a0/R", "phi", "phi_sd", "z", "z_sd", "teaches"}, {}};
  for (const auto& p : s["points"])
    t.rows.push_back({fmt_num(p["adhesion_number"].get<double>(), 4), fmt_num(p["youngs_modulus_Pa"].get<double>(), 3),
                      fmt_num(p["ad"].get<double>(), 3), fmt_num(p["a0_over_R"].get<double>(), 3),
                      fmt_num(p["predicted"]["phi"]["mean"].get<double>(), 3), fmt_num(p["predicted"]["phi"]["sd"].get<double>(), 2),
                      fmt_num(p["predicted"]["z_mean"]["mean"].get<double>(), 3),
                      fmt_num(p["predicted"]["z_mean"]["sd"].get<double>(), 2), fmt_num(p["variance_reduction"].get<double>(), 2)});
  print_table(t, ctx.format());
  if (ctx.format() == Format::table) {
    note(std::to_string(s.value("candidates", 0)) + " candidate specs in the box; the map group has " +
         cell(s["map"]["runs"]) + " stored runs. TEACHES: the share of the box's uncertainty each run removes");
    const json dropped = s.value("dropped", json::object());  // items() of a temporary would dangle
    for (const auto& [why, n] : dropped.items()) note("  left out " + cell(n) + ": " + why);
    note("run them: adhpack suggest ... --submit (one sweep)");
  }
  return kExitOk;
}
}  // namespace

void setup_suggest(CLI::App& app, Context& ctx) {
  auto [sub, opt] = add_command<SuggestOptions>(app, ctx, "suggest",
                                                "The next runs that would teach the lab's material map most", run_suggest);
  sub->add_option("--n,-n", opt->n, "how many runs (1-50, default 5)");
  sub->add_option("--ad-min", opt->ad_min, "the box: lowest Ad (default: the stored runs' range)");
  sub->add_option("--ad-max", opt->ad_max, "the box: highest Ad");
  sub->add_option("--a0-min", opt->a0_min, "the box: lowest a0/R");
  sub->add_option("--a0-max", opt->a0_max, "the box: highest a0/R");
  sub->add_option("--radius-um", opt->radius_um, "the base material's sphere radius (default 5)");
  sub->add_option("--w", opt->w_mJ, "the base material's work of adhesion in mJ/m^2 (default 30)");
  sub->add_option("--youngs-pa", opt->youngs_Pa, "the base material's Young's modulus (each point sets its own)");
  sub->add_option("--count", opt->count, "spheres per run (default 1000)");
  sub->add_option("--preset", opt->preset, "fidelity preset (default standard)");
  sub->add_option("--replicas", opt->replicas, "seeds per point when submitted (default 2)");
  sub->add_flag("--submit", opt->submit, "submit the suggestions as one sweep");
  sub->add_flag("--force", opt->flags.force, "with --submit: run even points that already ran");
  sub->footer(example("  adhpack suggest --n 4 --radius-um 5 --ad-min 1 --ad-max 300\n  adhpack suggest --n 4 --submit"));
}

}  // namespace adh::client
