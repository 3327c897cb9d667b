// adhpack mlp: GET /v1/mlp -- does the data reach the maximal loose packing (phi 1/8, Z 2)?
#include "client/commands/commands.hpp"
#include "client/output.hpp"

#include <iostream>

namespace adh::client {
namespace {
using nlohmann::json;

struct MlpOptions {
  TheoryFlags theory;
  std::optional<double> ad_min, c3_paper;
};

int run_mlp(const MlpOptions& o, Context& ctx) {
  Query q;
  o.theory.add_to(q).add("ad_min", o.ad_min).add("c3_paper", o.c3_paper);
  json m = ctx.get("/v1/mlp" + q.str());
  if (ctx.format() != Format::table) return print_fields(m, ctx.format()), kExitOk;
  json flat = m;
  flat.erase("verdicts");
  print_fields(flat, ctx.format());
  if (m.contains("verdicts") && m["verdicts"].is_array() && !m["verdicts"].empty()) {
    std::cout << "\nverdicts:\n";
    for (const auto& v : m["verdicts"]) std::cout << "  - " << cell(v) << '\n';
  }
  return kExitOk;
}
}  // namespace

void setup_mlp(CLI::App& app, Context& ctx) {
  auto [sub, opt] = add_command<MlpOptions>(app, ctx, "mlp", "Check the stored runs against the maximal loose packing point", run_mlp);
  add_theory_flags(sub, opt->theory, true);
  sub->add_option("--ad-min", opt->ad_min, "runs with Ad > this form the adhesive branch");
  sub->add_option("--c3-paper", opt->c3_paper, "c3 to compare the fit with");
  sub->footer(example("  adhpack mlp\n  adhpack mlp --ad-min 5 --json | jq .verdicts"));
}

}  // namespace adh::client
