// adhpack eos [--branch B --points N]: the equation of state phi(Z) beside the stored runs.
#include "client/commands/commands.hpp"
#include "client/output.hpp"

#include <iostream>

namespace adh::client {
namespace {
using nlohmann::json;

struct EosOptions {
  std::string branch = "adhesive";
  std::optional<long long> points;
  std::optional<double> z_min, z_max;
  TheoryFlags theory;  // no --phi-mlp: the curve does not depend on it
  bool no_stored = false;
};

// phi of the curve at z (linear between its points); nullopt outside it.
std::optional<double> phi_at(const json& pts, double z) {
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const double z0 = pts[i - 1].at("z").get<double>(), z1 = pts[i].at("z").get<double>();
    if (z >= std::min(z0, z1) && z <= std::max(z0, z1)) {
      const double p0 = pts[i - 1].at("phi").get<double>(), p1 = pts[i].at("phi").get<double>();
      return z1 == z0 ? p0 : p0 + (p1 - p0) * (z - z0) / (z1 - z0);
    }
  }
  return std::nullopt;
}

int run_eos(const EosOptions& o, Context& ctx) {
  Query q;
  q.add("branch", o.branch).add("points", o.points).add("z_min", o.z_min).add("z_max", o.z_max);
  o.theory.add_to(q);
  json e = ctx.get("/v1/eos" + q.str());
  const json& pts = e.at("points");
  json stored = json::array();
  if (!o.no_stored) {
    Query pq;
    if (o.branch == "adhesive") o.theory.add_to(pq);
    json pd = ctx.get("/v1/phase-diagram" + pq.str());
    for (const auto& s : pd.value("stored", json::array())) {
      json row = s;
      const auto th = phi_at(pts, s.at("z").get<double>());
      row["phi_eos"] = th ? json(*th) : json(nullptr);
      row["delta_phi"] = th ? json(s.at("phi").get<double>() - *th) : json(nullptr);
      stored.push_back(row);
    }
  }
  if (ctx.format() == Format::json) {
    e["stored"] = stored;
    return print_json(e), kExitOk;
  }
  if (ctx.format() == Format::csv) {  // one table: the curve's rows, then the stored runs'
    Table t{{"series", "z", "phi", "b", "job_id", "ad", "phi_eos", "delta_phi"}, {}};
    for (const auto& p : pts) t.rows.push_back({"eos-" + o.branch, cell_at(p, "/z"), cell_at(p, "/phi"), cell_at(p, "/b"), "", "", "", ""});
    for (const auto& s : stored)
      t.rows.push_back({"stored", cell_at(s, "/z"), cell_at(s, "/phi"), "", cell_at(s, "/job_id"), cell_at(s, "/ad"),
                        cell_at(s, "/phi_eos"), cell_at(s, "/delta_phi")});
    return print_csv(t), kExitOk;
  }
  std::string params;
  for (auto it = e["parameters"].begin(); it != e["parameters"].end(); ++it)
    params += (params.empty() ? "" : ", ") + it.key() + " = " + cell(it.value());
  std::cout << "EOS, " << o.branch << " branch" << (params.empty() ? "" : " (" + params + ")") << ":\n";
  Table t{{"z", "phi", "b"}, {}};
  for (const auto& p : pts) t.rows.push_back({cell_at(p, "/z"), cell_at(p, "/phi"), cell_at(p, "/b")});
  print_table(t, Format::table);
  if (o.no_stored) return kExitOk;
  std::cout << "\nstored deposition runs (Z in the EOS domain):\n";
  Table s{{"job", "ad", "z", "phi", "phi_eos", "delta_phi"}, {}};
  for (const auto& r : stored)
    s.rows.push_back({cell_at(r, "/job_id"), cell_at(r, "/ad"), cell_at(r, "/z"), cell_at(r, "/phi"), cell_at(r, "/phi_eos"),
                      cell_at(r, "/delta_phi")});
  print_table(s, Format::table);
  return kExitOk;
}
}  // namespace

void setup_eos(CLI::App& app, Context& ctx) {
  auto [sub, opt] = add_command<EosOptions>(app, ctx, "eos", "The equation of state phi(Z), with the stored runs beside it", run_eos);
  sub->add_option("--branch", opt->branch, "adhesive or frictional")->check(CLI::IsMember({"adhesive", "frictional"}))->capture_default_str();
  sub->add_option("--points", opt->points, "points on the curve")->check(CLI::Range(2, 2001));
  sub->add_option("--z-min", opt->z_min, "smallest Z");
  sub->add_option("--z-max", opt->z_max, "largest Z");
  add_theory_flags(sub, opt->theory, false);
  sub->add_flag("--no-stored", opt->no_stored, "only the curve");
  sub->footer(example("  adhpack eos --points 9\n  adhpack eos --branch frictional --csv"));
}

}  // namespace adh::client
