// adhpack plot eos|ad|phase -o FILE.svg: hand-written SVG plots of what the server stores.
//   ad:    phi(Ad) and Z(Ad) of the stored deposition runs the filters select (those of `adhpack
//          results`: --label, --w, --sweep, --mine ...), one series per radius and fidelity, each
//          point the mean over the runs of equal Ad with its standard error (n = 1: an open marker)
//   eos:   the EOS phi(Z) (adhesive and frictional branches), the stored runs and the MLP point
//   phase: the phase diagram (branches, RCP line, RLP/RCP/MLP landmarks, stored runs)
#include "client/commands/commands.hpp"
#include "client/output.hpp"
#include "client/stats.hpp"
#include "client/svg.hpp"

#include <cctype>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>

namespace adh::client {
namespace {
using nlohmann::json;

struct PlotOptions {
  std::string kind, out;
  TheoryFlags theory;  // no --phi-mlp: neither plotted curve depends on it
  ResultSelection select;  // plot ad: which stored runs (the scene is always deposition)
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

// What the filters of `plot ad` selected, for the title: "label 'batch 7', sweep 3, by alice".
std::string selection_text(const ResultSelection& s, const Context& ctx) {
  std::vector<std::string> parts;
  const auto& f = s.filter;
  if (!f.label.empty()) parts.push_back("label '" + f.label + "'");
  if (s.sweep) parts.push_back("sweep " + std::to_string(*s.sweep));
  if (s.who.mine || !s.who.by.empty()) parts.push_back("by " + submitter_of(s.who, ctx));
  if (s.w) parts.push_back("w " + fmt_num(*s.w) + " mJ/m\xc2\xb2");
  if (s.w_min || s.w_max)
    parts.push_back("w " + (s.w_min ? fmt_num(*s.w_min) : std::string("0")) + "-" + (s.w_max ? fmt_num(*s.w_max) : std::string("any")) +
                    " mJ/m\xc2\xb2");
  if (f.radius_um) parts.push_back("r_p " + fmt_num(*f.radius_um) + " \xc2\xb5m");
  if (!f.fidelity.empty()) parts.push_back(f.fidelity);
  if (f.ad_min || f.ad_max)
    parts.push_back("Ad " + (f.ad_min ? fmt_num(*f.ad_min) : std::string("0")) + "-" + (f.ad_max ? fmt_num(*f.ad_max) : std::string("any")));
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : ", ") + p;
  return out;
}

// A point's tooltip: "Ad 10: 0.152 +- 0.003 (standard error, n = 4)", or with one run "n = 1: no standard error".
std::string point_title(double ad, const MeanError& m) {
  std::string t = "Ad " + fmt_num(ad) + ": " + fmt_num(m.mean);
  if (m.n >= 2) return t + " \xc2\xb1 " + fmt_num(m.standard_error, 2) + " (standard error, n = " + std::to_string(m.n) + ")";
  return t + " (n = 1: no standard error)";
}

std::string plot_ad(const PlotOptions& o, const Context& ctx, std::size_t& n) {
  ResultSelection sel = o.select;
  sel.filter.scene = "deposition";
  const json items = select_results(sel, ctx, std::numeric_limits<int>::max()).items;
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
  const bool log_x = drawn > 0 && ad_lo > 0 && ad_hi / ad_lo > 20;
  svg::Panel a{"packing fraction", log_x ? "adhesion number Ad (log)" : "adhesion number Ad", "packing fraction \xcf\x86", log_x, {}, {}};
  svg::Panel b{"coordination number", a.x_label, "mean coordination Z", log_x, {}, {}};
  bool any_single = false, any_replicas = false;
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
    // Each point the mean of its runs with the standard error of that mean where there are two
    // or more; one run is drawn open and its tooltip says n = 1.
    struct Column {
      std::vector<std::pair<double, double>> points;
      std::vector<double> errors;
      std::vector<std::size_t> counts;
      std::vector<std::string> titles;
      void add(double ad, const std::vector<double>& runs, bool& single, bool& replicas) {
        if (runs.empty()) return;
        const MeanError m = mean_error(runs);
        points.emplace_back(ad, m.mean);
        errors.push_back(m.n >= 2 ? m.standard_error : 0.0);
        counts.push_back(m.n);
        titles.push_back(point_title(ad, m));
        (m.n >= 2 ? replicas : single) = true;
      }
    } phi, z;
    for (const auto& [ad, v] : by_ad) {
      ads.insert(ad);
      phi.add(ad, v.phi, any_single, any_replicas);
      z.add(ad, v.z, any_single, any_replicas);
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
    auto series = [&](const std::string& name, const std::string& label, Column& c) {
      svg::Series s = make(name, label, std::move(c.points), true, true, color);
      s.errors = std::move(c.errors), s.counts = std::move(c.counts), s.point_titles = std::move(c.titles);
      return s;
    };
    a.series.push_back(series("phi-" + sid, "\xcf\x86(Ad), " + rlabel, phi));
    b.series.push_back(series("z-" + sid, "Z(Ad), " + rlabel, z));
  }
  // What the bars are, once there is a point with replicas or one without.
  std::string note;
  if (any_replicas) note = "error bars: \xc2\xb1 standard error over the runs at one Ad";
  if (any_single) note += std::string(note.empty() ? "" : "; ") + "open markers: one run (n = 1), no error bar";
  a.note = b.note = note;
  n = ads.size();
  std::string title = "adhpack: \xcf\x86(Ad) and Z(Ad) of " + std::to_string(drawn) + " stored deposition run" + (drawn == 1 ? "" : "s");
  if (const std::string which = selection_text(o.select, ctx); !which.empty()) title += " (" + which + ")";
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
               std::vector<svg::Series>{make("eos-adhesive", "EOS, adhesive branch", zphi(adh.at("points")), true, false, "#1f77b4"),
                make("eos-frictional", "EOS, frictional branch", zphi(fric.at("points")), true, false, "#7f7f7f"),
                make("stored", "stored runs", stored, false, true, "#ff7f0e"),
                make("mlp", "MLP point", mlp, false, true, "#2ca02c")},
               {}};
  p.series[3].marker_radius = 6;
  return svg::render("adhpack: EOS \xcf\x86(Z) with " + std::to_string(stored.size()) + " stored runs and the MLP", {p});
}

std::string plot_phase(const PlotOptions& o, const Context& ctx, std::size_t& n) {
  Query q;
  o.theory.add_to(q);
  const json d = ctx.get("/v1/phase-diagram" + q.str());
  svg::Panel p{"phase diagram", "packing fraction \xcf\x86", "mean coordination number Z", false, {}, {}};
  const char* colors[] = {"#1f77b4", "#7f7f7f", "#9467bd"};
  int c = 0;
  // The daemon's branch keys, as the legend names them (it showed the key "rcp_line" itself).
  const std::pair<const char*, const char*> branches[] = {
      {"adhesive", "adhesive branch (EOS)"}, {"frictional", "frictional branch"}, {"rcp_line", "RCP line (random close packing)"}};
  for (const auto& [b, label] : branches)
    if (d["branches"].contains(b))
      p.series.push_back(make(std::string("branch-") + b, label, zphi(d["branches"][b], true), true, false, colors[c++]));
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
  if (o.kind != "ad" && o.select.any())
    throw CliError(kExitUsage, "the result filters (--label, --w, --sweep, --mine ...) select the runs of `plot ad` only",
                   {"the " + o.kind + " plot draws every stored run the daemon places on it"});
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
  add_result_selection_flags(sub, opt->select, /*with_scene=*/false);  // plot ad: the filters of `adhpack results`
  sub->footer(example("  adhpack plot ad -o phi_z_vs_ad.svg\n"
                      "  adhpack plot ad --sweep 3 -o sweep3.svg        (one sweep's runs)\n"
                      "  adhpack plot ad --label 'silica 5 um' --mine --w 30 -o mine.svg\n"
                      "  adhpack plot eos -o eos.svg\n  adhpack plot phase -o phase.svg"));
}

}  // namespace adh::client
