// adhpack plot eos|ad|phase -o FILE.svg: hand-written SVG plots of what the server stores.
//   ad:    phi(Ad) and Z(Ad) of the stored deposition runs (means over runs of equal Ad)
//   eos:   the EOS phi(Z) (adhesive and frictional branches), the stored runs and the MLP point
//   phase: the phase diagram (branches, RCP line, RLP/RCP/MLP landmarks, stored runs)
#include "client/commands/commands.hpp"
#include "client/output.hpp"
#include "client/svg.hpp"

#include <filesystem>
#include <fstream>
#include <map>

namespace adh::client {
namespace {
using nlohmann::json;

struct PlotOptions {
  std::string kind, out;
  std::optional<double> c3, b_mlp, radius_um;
  std::string fidelity;
};

std::vector<std::pair<double, double>> zphi(const json& arr, bool phi_first = false) {
  std::vector<std::pair<double, double>> v;
  for (const auto& p : arr) {
    if (!p.contains("z") || !p.contains("phi") || !p["z"].is_number() || !p["phi"].is_number()) continue;
    const double z = p["z"].get<double>(), phi = p["phi"].get<double>();
    v.emplace_back(phi_first ? phi : z, phi_first ? z : phi);
  }
  return v;
}

svg::Series make(std::string name, std::string label, std::vector<std::pair<double, double>> pts, bool line, bool markers,
                 std::string color) {
  svg::Series s;
  s.name = std::move(name), s.label = std::move(label), s.points = std::move(pts);
  s.line = line, s.markers = markers, s.color = std::move(color);
  return s;
}

std::string plot_ad(const PlotOptions& o, const Context& ctx, std::size_t& n) {
  json items = json::array();
  std::string cursor;
  do {
    Query q;
    q.add("scene", std::string("deposition")).add("radius_um", o.radius_um).add("fidelity", o.fidelity);
    q.add("limit", std::optional<long long>(1000)).add("cursor", cursor);
    json page = ctx.get("/v1/results" + q.str());
    for (auto& j : page.at("items")) items.push_back(std::move(j));
    cursor = page["next_cursor"].is_string() ? page["next_cursor"].get<std::string>() : "";
  } while (!cursor.empty());
  std::map<double, std::pair<std::vector<double>, std::vector<double>>> by_ad;
  for (const auto& r : items) {
    if (!r["ad"].is_number()) continue;
    auto& slot = by_ad[r["ad"].get<double>()];
    if (r["phi"].is_number()) slot.first.push_back(r["phi"].get<double>());
    if (r["z_mean"].is_number()) slot.second.push_back(r["z_mean"].get<double>());
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  std::vector<std::pair<double, double>> phi, z;
  for (const auto& [ad, v] : by_ad) {
    if (!v.first.empty()) phi.emplace_back(ad, mean(v.first));
    if (!v.second.empty()) z.emplace_back(ad, mean(v.second));
  }
  n = by_ad.size();
  const bool log_x = !by_ad.empty() && by_ad.begin()->first > 0 && by_ad.rbegin()->first / by_ad.begin()->first > 20;
  svg::Panel a{"packing fraction", log_x ? "adhesion number Ad (log)" : "adhesion number Ad", "packing fraction \xcf\x86", log_x,
               {make("phi", "\xcf\x86(Ad), stored runs", phi, true, true, "#1f77b4")}};
  svg::Panel b{"coordination number", a.x_label, "mean coordination Z", log_x,
               {make("z", "Z(Ad), stored runs", z, true, true, "#d62728")}};
  return svg::render("adhpack: \xcf\x86(Ad) and Z(Ad) of " + std::to_string(items.size()) + " stored deposition runs", {a, b});
}

std::string plot_eos(const PlotOptions& o, const Context& ctx, std::size_t& n) {
  Query q;
  q.add("c3", o.c3).add("b_mlp", o.b_mlp);
  const json adh = ctx.get("/v1/eos" + (Query(q).add("points", std::optional<long long>(201))).str());
  const json fric = ctx.get("/v1/eos?branch=frictional&points=101");
  const json pd = ctx.get("/v1/phase-diagram" + q.str());
  std::vector<std::pair<double, double>> mlp;
  if (pd.contains("/landmarks/mlp"_json_pointer)) mlp = zphi(json::array({pd["landmarks"]["mlp"]}));
  const auto stored = zphi(pd.value("stored", json::array()));
  n = stored.size();
  svg::Panel p{"equation of state", "mean coordination number Z", "packing fraction \xcf\x86", false,
               {make("eos-adhesive", "EOS, adhesive branch", zphi(adh.at("points")), true, false, "#1f77b4"),
                make("eos-frictional", "EOS, frictional branch", zphi(fric.at("points")), true, false, "#7f7f7f"),
                make("stored", "stored runs", stored, false, true, "#ff7f0e"),
                make("mlp", "MLP point", mlp, false, true, "#2ca02c")}};
  p.series[3].marker_radius = 6;
  return svg::render("adhpack: EOS \xcf\x86(Z) with " + std::to_string(stored.size()) + " stored runs and the MLP", {p});
}

std::string plot_phase(const PlotOptions& o, const Context& ctx, std::size_t& n) {
  Query q;
  q.add("c3", o.c3).add("b_mlp", o.b_mlp);
  const json d = ctx.get("/v1/phase-diagram" + q.str());
  svg::Panel p{"phase diagram", "packing fraction \xcf\x86", "mean coordination number Z", false, {}};
  const char* colors[] = {"#1f77b4", "#7f7f7f", "#9467bd"};
  int c = 0;
  for (const char* b : {"adhesive", "frictional", "rcp_line"})
    if (d["branches"].contains(b))
      p.series.push_back(make(std::string("branch-") + b, std::string(b) + (std::string(b) == "rcp_line" ? "" : " branch"),
                              zphi(d["branches"][b], true), true, false, colors[c++]));
  const char* lcolors[] = {"#8c564b", "#e377c2", "#2ca02c"};
  c = 0;
  for (const char* l : {"rlp", "rcp", "mlp"}) {
    std::vector<std::pair<double, double>> pt;
    if (d["landmarks"].contains(l)) pt = zphi(json::array({d["landmarks"][l]}), true);
    std::string label = l;
    for (auto& ch : label) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    p.series.push_back(make(l, label, pt, false, true, lcolors[c++]));
    p.series.back().marker_radius = 6;
  }
  const auto stored = zphi(d.value("stored", json::array()), true);
  n = stored.size();
  p.series.push_back(make("stored", "stored runs", stored, false, true, "#ff7f0e"));
  return svg::render("adhpack: \xcf\x86-Z phase diagram", {p});
}

int run_plot(const PlotOptions& o, Context& ctx) {
  std::size_t n = 0;
  const std::string doc = o.kind == "ad" ? plot_ad(o, ctx, n) : o.kind == "eos" ? plot_eos(o, ctx, n) : plot_phase(o, ctx, n);
  const std::string tmp = o.out + ".part";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw CliError(kExitError, "cannot write " + tmp);
    f << doc;
    if (!f) throw CliError(kExitError, "writing " + tmp + " failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, o.out, ec);
  if (ec) throw CliError(kExitError, "cannot move " + tmp + " to " + o.out + ": " + ec.message());
  note("wrote " + o.out + " (" + o.kind + " plot, " + std::to_string(n) + (o.kind == "ad" ? " Ad values" : " stored points") + ")");
  return kExitOk;
}
}  // namespace

void setup_plot(CLI::App& app, Context& ctx) {
  auto opt = std::make_shared<PlotOptions>();
  auto* sub = app.add_subcommand("plot", "Write an SVG plot: eos (EOS + stored runs + MLP), ad (phi(Ad), Z(Ad)), phase");
  sub->add_option("KIND", opt->kind, "eos, ad or phase")->required()->check(CLI::IsMember({"eos", "ad", "phase"}));
  sub->add_option("-o,--output", opt->out, "SVG file to write")->required();
  sub->add_option("--c3", opt->c3, "c3 of the theory curve (eos, phase)");
  sub->add_option("--b-mlp", opt->b_mlp, "gap at Z = 2 (eos, phase)");
  sub->add_option("--radius-um", opt->radius_um, "only runs of this radius (ad)")->check(CLI::PositiveNumber);
  sub->add_option("--fidelity", opt->fidelity, "only runs of this fidelity (ad)")->check(CLI::IsMember({"draft", "standard", "reference"}));
  sub->footer(example("  adhpack plot ad -o phi_z_vs_ad.svg\n  adhpack plot eos -o eos.svg\n  adhpack plot phase -o phase.svg"));
  on_run(sub, ctx, opt, run_plot);
}

}  // namespace adh::client
