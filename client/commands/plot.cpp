// adhpack plot eos|ad|phase -o FILE.svg: hand-written SVG plots of what the server stores.
//   ad:    phi(Ad) and Z(Ad) of the stored deposition runs, one series per radius (means over runs of equal Ad)
//   eos:   the EOS phi(Z) (adhesive and frictional branches), the stored runs and the MLP point
//   phase: the phase diagram (branches, RCP line, RLP/RCP/MLP landmarks, stored runs)
#include "client/commands/commands.hpp"
#include "client/output.hpp"
#include "client/svg.hpp"

#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

namespace adh::client {
namespace {
using nlohmann::json;

struct PlotOptions {
  std::string kind, out;
  TheoryFlags theory;  // no --phi-mlp: neither plotted curve depends on it
  std::optional<double> radius_um;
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

// A run's fidelity: its preset and the revision of the preset table it ran with (results stored
// before revisions were recorded have none), since one name has had more than one definition.
struct Fidelity {
  std::string preset, revision;
  auto operator<=>(const Fidelity&) const = default;
  std::string label(bool with_revision) const {
    const std::string name = preset.empty() ? std::string("fidelity unknown") : preset;
    if (!with_revision) return name;
    return name + (revision.empty() ? " (presets before revisions were recorded)" : " (presets of " + revision + ")");
  }
  std::string id() const {  // letters, digits and '-'
    std::string out = preset.empty() ? std::string("unknown") : preset;
    out += "-" + (revision.empty() ? std::string("norev") : revision);
    for (auto& ch : out)
      if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '-';
    return out;
  }
};

Fidelity fidelity_of(const json& item) {
  Fidelity f;
  if (item.contains("fidelity") && item["fidelity"].is_string()) f.preset = item["fidelity"].get<std::string>();
  const json* res = item.contains("result") && item["result"].is_object() ? &item["result"] : nullptr;
  if (res && res->contains("preset_revision") && (*res)["preset_revision"].is_string())
    f.revision = (*res)["preset_revision"].get<std::string>();
  return f;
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
  // One series per radius and fidelity (runs of different radii are different experiments, runs of
  // two presets, or of two definitions of one preset name, are never averaged into one point), each
  // point the mean over the runs of equal Ad; the title counts the runs drawn (with Ad and φ or Z).
  struct Slot {
    std::vector<double> phi, z;
  };
  using Curve = std::pair<double, Fidelity>;  // radius (unknown: -1), fidelity
  std::map<Curve, std::map<double, Slot>> by_curve;  // -> Ad -> runs
  std::size_t drawn = 0;
  double ad_lo = 0, ad_hi = 0;
  for (const auto& r : items) {
    if (!r["ad"].is_number() || !(r["phi"].is_number() || r["z_mean"].is_number())) continue;
    const double ad = r["ad"].get<double>();
    const double radius = r["radius_um"].is_number() ? r["radius_um"].get<double>() : -1.0;
    Slot& slot = by_curve[{radius, fidelity_of(r)}][ad];
    if (r["phi"].is_number()) slot.phi.push_back(r["phi"].get<double>());
    if (r["z_mean"].is_number()) slot.z.push_back(r["z_mean"].get<double>());
    ad_lo = drawn == 0 ? ad : std::min(ad_lo, ad);
    ad_hi = drawn == 0 ? ad : std::max(ad_hi, ad);
    ++drawn;
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  const bool log_x = drawn > 0 && ad_lo > 0 && ad_hi / ad_lo > 20;
  svg::Panel a{"packing fraction", log_x ? "adhesion number Ad (log)" : "adhesion number Ad", "packing fraction \xcf\x86", log_x, {}};
  svg::Panel b{"coordination number", a.x_label, "mean coordination Z", log_x, {}};
  const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"};
  std::size_t k = 0;
  std::set<double> ads, radii;
  std::set<Fidelity> fidelities;
  std::map<std::string, std::set<std::string>> revisions;  // preset name -> revisions drawn
  for (const auto& [curve, _] : by_curve) {
    radii.insert(curve.first);
    fidelities.insert(curve.second);
    revisions[curve.second.preset].insert(curve.second.revision);
  }
  for (const auto& [curve, by_ad] : by_curve) {
    const auto& [radius, fidelity] = curve;
    std::vector<std::pair<double, double>> phi, z;
    for (const auto& [ad, v] : by_ad) {
      ads.insert(ad);
      if (!v.phi.empty()) phi.emplace_back(ad, mean(v.phi));
      if (!v.z.empty()) z.emplace_back(ad, mean(v.z));
    }
    // Series ids are letters, digits and '-': r_p = 2.5 µm is "r2p5".
    std::string rid = radius < 0 ? std::string("unknown") : fmt_num(radius, 6);
    for (auto& ch : rid)
      if (ch == '.') ch = 'p';
    std::string rlabel = radius < 0 ? std::string("radius unknown") : "r_p = " + fmt_num(radius, 6) + " \xc2\xb5m";
    std::string sid = "r" + rid;
    if (fidelities.size() > 1) {  // name the fidelity once there is more than one to tell apart
      rlabel += ", " + fidelity.label(revisions[fidelity.preset].size() > 1);
      sid += "-" + fidelity.id();
    }
    const std::string color = colors[k++ % (sizeof colors / sizeof *colors)];
    a.series.push_back(make("phi-" + sid, "\xcf\x86(Ad), " + rlabel, phi, true, true, color));
    b.series.push_back(make("z-" + sid, "Z(Ad), " + rlabel, z, true, true, color));
  }
  n = ads.size();
  std::string title = "adhpack: \xcf\x86(Ad) and Z(Ad) of " + std::to_string(drawn) + " stored deposition run" + (drawn == 1 ? "" : "s");
  if (radii.size() > 1) title += ", " + std::to_string(radii.size()) + " radii";
  if (fidelities.size() > 1) title += ", " + std::to_string(fidelities.size()) + " fidelities";
  return svg::render(title, {a, b});
}

std::string plot_eos(const PlotOptions& o, const Context& ctx, std::size_t& n) {
  Query q;
  o.theory.add_to(q);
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
  o.theory.add_to(q);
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
  auto [sub, opt] = add_command<PlotOptions>(app, ctx, "plot", "Write an SVG plot: eos (EOS + stored runs + MLP), ad (phi(Ad), Z(Ad)), phase", run_plot);
  sub->add_option("KIND", opt->kind, "eos, ad or phase")->required()->check(CLI::IsMember({"eos", "ad", "phase"}));
  sub->add_option("-o,--output", opt->out, "SVG file to write")->required();
  add_theory_flags(sub, opt->theory, false);  // used by the eos and phase plots
  sub->add_option("--radius-um", opt->radius_um, "only runs of this radius (ad)")->check(CLI::PositiveNumber);
  sub->add_option("--fidelity", opt->fidelity, "only runs of this fidelity (ad)")->check(CLI::IsMember({"draft", "standard", "reference"}));
  sub->footer(example("  adhpack plot ad -o phi_z_vs_ad.svg\n  adhpack plot eos -o eos.svg\n  adhpack plot phase -o phase.svg"));
}

}  // namespace adh::client
