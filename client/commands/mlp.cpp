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

// The check in a few lines a person reads (it printed ~40 internal keys and a blank
// "extrapolation:"); every key is under --json.
void print_mlp_summary(const json& m) {
  auto num = [&](const char* ptr, int digits = 4) {
    const json::json_pointer p(ptr);
    return m.contains(p) && m.at(p).is_number() ? fmt_num(m.at(p).get<double>(), digits) : std::string("-");
  };
  auto yes = [&](const char* ptr) {
    const json::json_pointer p(ptr);
    return m.contains(p) && m.at(p).is_boolean() && m.at(p).get<bool>();
  };
  std::cout << "The maximal loose packing check: " << num("/n_points", 6) << " runs of the adhesive branch, " << num("/n_excluded", 6)
            << " left out (adhpack mlp --json says why)\n";
  std::cout << "  theory        phi(Z = 2) = " << num("/theory_phi_at_z2") << " with b(2) = " << num("/b_mlp")
            << " (target " << num("/phi_mlp") << "): a property of the EOS, not a test of the data\n";
  if (m.contains("fit") && m["fit"].is_object())
    std::cout << "  fit           c3 = " << num("/fit/c3", 3) << " +- " << num("/fit/c3_stderr", 2) << " (paper " << num("/c3_paper", 3)
              << ", " << num("/c3_deviation_sigma", 3) << " sigma from it), residual RMS " << num("/fit/residual_rms", 3)
              << " in phi\n";
  if (m.contains("extrapolation") && m["extrapolation"].is_object())
    std::cout << "  from the runs phi at Z = 2: " << num("/extrapolation/phi_at_z2", 3) << " (band " << num("/extrapolation/phi_band/0", 3)
              << " to " << num("/extrapolation/phi_band/1", 3) << "), which "
              << (yes("/extrapolation/contains_mlp") ? "contains" : "does not contain") << " the MLP\n";
  if (m.contains("nearest") && m["nearest"].is_object())
    std::cout << "  nearest run   job " << num("/nearest/job_id", 8) << ": Ad " << num("/nearest/ad", 3) << ", Z " << num("/nearest/z", 3)
              << ", phi " << num("/nearest/phi", 3) << " (distance " << num("/nearest/distance", 2) << ")\n";
  std::cout << "  in one line   the stored runs " << (yes("/established/reaches_mlp") ? "reach" : "do not reach")
            << " the maximal loose packing\n";
}

int run_mlp(const MlpOptions& o, Context& ctx) {
  Query q;
  o.theory.add_to(q).add("ad_min", o.ad_min).add("c3_paper", o.c3_paper);
  json m = ctx.get("/v1/mlp" + q.str());
  if (ctx.format() != Format::table) return print_fields(m, ctx.format()), kExitOk;
  print_mlp_summary(m);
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
