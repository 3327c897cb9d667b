// adhpack phase-diagram: GET /v1/phase-diagram -- branches, landmarks (RLP, RCP, MLP), stored runs.
#include "client/commands/commands.hpp"
#include "client/output.hpp"

#include <iostream>

namespace adh::client {
namespace {
using nlohmann::json;

struct PhaseOptions {
  TheoryFlags theory;
  std::optional<long long> points;
};

int run_phase(const PhaseOptions& o, Context& ctx) {
  Query q;
  o.theory.add_to(q).add("points", o.points);
  json d = ctx.get("/v1/phase-diagram" + q.str());
  if (ctx.format() == Format::json) return print_json(d), kExitOk;
  Table t{{"series", "z", "phi", "b", "job_id", "ad"}, {}};
  if (ctx.format() == Format::csv) {
    for (auto it = d["branches"].begin(); it != d["branches"].end(); ++it)
      for (const auto& p : it.value()) t.rows.push_back({it.key(), cell_at(p, "/z"), cell_at(p, "/phi"), cell_at(p, "/b"), "", ""});
  }
  for (auto it = d["landmarks"].begin(); it != d["landmarks"].end(); ++it)
    t.rows.push_back({it.key(), cell_at(it.value(), "/z"), cell_at(it.value(), "/phi"), "", "", ""});
  for (const auto& s : d.value("stored", json::array()))
    t.rows.push_back({"stored", cell_at(s, "/z"), cell_at(s, "/phi"), "", cell_at(s, "/job_id"), cell_at(s, "/ad")});
  if (ctx.format() == Format::csv) return print_csv(t), kExitOk;
  std::cout << "phase diagram (b_mlp = " << cell_at(d, "/parameters/b_mlp") << ", c3 = " << cell_at(d, "/parameters/c3") << ")\n";
  std::cout << "branches:";
  for (auto it = d["branches"].begin(); it != d["branches"].end(); ++it) std::cout << " " << it.key() << " (" << it.value().size() << " points)";
  std::cout << "  -- see --json or --csv, or `adhpack plot phase`\n\n";
  print_table(t, Format::table);
  if (d.value("stored_excluded", 0) > 0) note(cell_at(d, "/stored_excluded") + " stored run(s) lie outside the EOS domain and are left out");
  return kExitOk;
}
}  // namespace

void setup_phase_diagram(CLI::App& app, Context& ctx) {
  auto [sub, opt] = add_command<PhaseOptions>(app, ctx, "phase-diagram", "The phi-Z phase diagram: branches, RLP/RCP/MLP and stored runs", run_phase);
  add_theory_flags(sub, opt->theory, true);
  sub->add_option("--points", opt->points, "points on the adhesive branch")->check(CLI::Range(2, 2001));
  sub->footer(example("  adhpack phase-diagram\n  adhpack phase-diagram --csv > phase.csv"));
}

}  // namespace adh::client
