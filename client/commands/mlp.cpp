// adhpack mlp: GET /v1/mlp -- does the data reach the maximal loose packing (phi 1/8, Z 2)?
#include "client/commands/commands.hpp"
#include "client/output.hpp"

#include <iostream>

namespace adh::client {
namespace {
using nlohmann::json;

struct MlpOptions {
  std::optional<double> c3, b_mlp, phi_mlp, ad_min, c3_paper;
};

int run_mlp(const MlpOptions& o, Context& ctx) {
  Query q;
  q.add("c3", o.c3).add("b_mlp", o.b_mlp).add("phi_mlp", o.phi_mlp).add("ad_min", o.ad_min).add("c3_paper", o.c3_paper);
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
  auto opt = std::make_shared<MlpOptions>();
  auto* sub = app.add_subcommand("mlp", "Check the stored runs against the maximal loose packing point");
  sub->add_option("--c3", opt->c3, "c3 of the theory curve");
  sub->add_option("--b-mlp", opt->b_mlp, "gap b at Z = 2");
  sub->add_option("--phi-mlp", opt->phi_mlp, "target packing fraction (default 1/8)");
  sub->add_option("--ad-min", opt->ad_min, "runs with Ad > this form the adhesive branch");
  sub->add_option("--c3-paper", opt->c3_paper, "c3 to compare the fit with");
  sub->footer(example("  adhpack mlp\n  adhpack mlp --ad-min 5 --json | jq .verdicts"));
  on_run(sub, ctx, opt, run_mlp);
}

}  // namespace adh::client
