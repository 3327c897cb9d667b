// adhpack predict SPEC.json: POST /v1/predict -- what the lab's stored runs expect of a spec.
#include "client/commands/commands.hpp"
#include "client/output.hpp"

#include <iostream>

namespace adh::client {
namespace {
using nlohmann::json;

struct PredictOptions {
  std::string spec;
};

std::string interval(const json& o, const char* which) {
  return fmt_num(o[which][0].get<double>(), 3) + " to " + fmt_num(o[which][1].get<double>(), 3);
}

void print_prediction(const json& p) {
  const json& phi = p["phi"];
  const json& z = p["z_mean"];
  const json& c = p["coordinates"];
  const json& m = p["map"];
  std::cout << "phi  " << fmt_num(phi["mean"].get<double>(), 3) << " +- " << fmt_num(phi["sd"].get<double>(), 2) << "   (68 %: "
            << interval(phi, "interval_68") << ", 95 %: " << interval(phi, "interval_95") << ")\n";
  std::cout << "Z    " << fmt_num(z["mean"].get<double>(), 3) << " +- " << fmt_num(z["sd"].get<double>(), 2) << "   (68 %: "
            << interval(z, "interval_68") << ", 95 %: " << interval(z, "interval_95") << ")\n";
  std::cout << "at   Ad " << fmt_num(c["ad"].get<double>(), 3) << " (nominal " << fmt_num(c["ad_nominal"].get<double>(), 3)
            << "), a0/R " << fmt_num(c["a0_over_R"].get<double>(), 3) << ", Tabor parameter " << fmt_num(c["tabor_parameter"].get<double>(), 3)
            << "\n";
  std::cout << "from " << m["runs"].get<int>() << " stored runs of the map group \"" << m["group"].get<std::string>()
            << "\"; seed scatter " << fmt_num(m["seed_scatter"]["phi_sd"].get<double>(), 2) << " in phi ("
            << m["seed_scatter"]["basis"].get<std::string>() << ")\n";
  if (p["inside_map"].get<bool>()) {
    std::cout << "inside the map: the stored runs surround this spec\n";
  } else {
    std::cout << "OUTSIDE the map, read with care:\n";
    for (const auto& r : p["outside_reasons"]) std::cout << "  - " << r.get<std::string>() << "\n";
  }
  Table t{{"job", "ad", "a0/R", "phi", "z", "distance"}, {}};
  for (const auto& n : p["nearest"])
    t.rows.push_back({cell(n["job_id"]), fmt_num(n["ad"].get<double>(), 3), fmt_num(n["a0_over_R"].get<double>(), 3),
                      fmt_num(n["phi"].get<double>(), 3), fmt_num(n["z_mean"].get<double>(), 3),
                      fmt_num(n["distance_length_scales"].get<double>(), 2)});
  if (!t.rows.empty()) {
    std::cout << "\nnearest stored runs (distance in the map's length scales):\n";
    print_table(t, Format::table);
  }
}

int run_predict(const PredictOptions& o, Context& ctx) {
  const json spec = read_json_file(o.spec);
  const json p = ctx.post("/v1/predict", spec);
  if (ctx.format() == Format::json) return print_json(p), kExitOk;
  if (ctx.format() == Format::csv) {
    print_fields({{"phi", p["phi"]["mean"]}, {"phi_sd", p["phi"]["sd"]}, {"z_mean", p["z_mean"]["mean"]},
                  {"z_mean_sd", p["z_mean"]["sd"]}, {"inside_map", p["inside_map"]}, {"ad", p["coordinates"]["ad"]},
                  {"a0_over_R", p["coordinates"]["a0_over_R"]}, {"runs", p["map"]["runs"]}},
                 Format::csv);
    return kExitOk;
  }
  print_prediction(p);
  return kExitOk;
}
}  // namespace

void setup_predict(CLI::App& app, Context& ctx) {
  auto [sub, opt] = add_command<PredictOptions>(app, ctx, "predict",
                                                "Predict phi and Z of a deposition from the lab's stored runs (runs nothing)", run_predict);
  sub->add_option("spec", opt->spec, "job spec file (JSON; - for stdin)")->required();
  sub->footer(example("  adhpack predict examples/silica-5um.json\n  adhpack predict spec.json --json | jq .phi"));
}

}  // namespace adh::client
