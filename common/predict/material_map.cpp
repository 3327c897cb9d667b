#include "predict/material_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "api/job_spec.hpp"
#include "scene/fidelity.hpp"
#include "scene/regime.hpp"
#include "scene/scene_params.hpp"
#include "scene/scenes.hpp"

namespace adh::predict {
namespace {
using nlohmann::json;

std::string g3(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

double number(const json& doc, const char* key, double fallback) {
  return doc.contains(key) && doc[key].is_number() ? doc[key].get<double>() : fallback;
}

Eigen::RowVector2d row(const MapPoint& p) { return {p.log10_ad, p.log10_a0_over_r}; }

// Runs at most kMaxFitPoints apart as the surfaces condition on them: beyond that, runs are
// pooled in the cells of a lattice over the coordinates (each cell its runs' mean position and
// outputs, seed noise over its count), the lattice made finer until no more than that many cells
// are occupied. A cell is a small fraction of any fitted length scale (the stored maps' are
// 0.1-2 decades), so pooling costs little accuracy and keeps a refit and a predict cheap at 10^4 runs.
struct Pooled {
  Eigen::MatrixXd x;
  Eigen::VectorXd phi, z, count;
};
Pooled pool_runs(const std::vector<MapRun>& runs) {
  const auto n = static_cast<Eigen::Index>(runs.size());
  Pooled p;
  if (runs.size() <= kMaxFitPoints) {
    p.x.resize(n, 2), p.phi.resize(n), p.z.resize(n), p.count = Eigen::VectorXd::Ones(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& r = runs[static_cast<std::size_t>(i)];
      p.x.row(i) = row(r.at), p.phi[i] = r.phi, p.z[i] = r.z;
    }
    return p;
  }
  double lo_a = runs[0].at.log10_ad, hi_a = lo_a, lo_b = runs[0].at.log10_a0_over_r, hi_b = lo_b;
  for (const auto& r : runs) {
    lo_a = std::min(lo_a, r.at.log10_ad), hi_a = std::max(hi_a, r.at.log10_ad);
    lo_b = std::min(lo_b, r.at.log10_a0_over_r), hi_b = std::max(hi_b, r.at.log10_a0_over_r);
  }
  struct Cell {
    double a = 0, b = 0, phi = 0, z = 0, n = 0;
  };
  std::map<std::pair<long, long>, Cell> cells;
  for (double size = std::max({hi_a - lo_a, hi_b - lo_b, 1e-3}) / 4;; size /= 1.5) {
    std::map<std::pair<long, long>, Cell> finer;
    for (const auto& r : runs) {
      Cell& c = finer[{std::lround((r.at.log10_ad - lo_a) / size), std::lround((r.at.log10_a0_over_r - lo_b) / size)}];
      c.a += r.at.log10_ad, c.b += r.at.log10_a0_over_r, c.phi += r.phi, c.z += r.z, c.n += 1;
    }
    if (finer.size() > kMaxFitPoints && !cells.empty()) break;
    cells = std::move(finer);
    if (cells.size() * 2 > kMaxFitPoints) break;  // the next lattice would likely overshoot
  }
  const auto m = static_cast<Eigen::Index>(cells.size());
  p.x.resize(m, 2), p.phi.resize(m), p.z.resize(m), p.count.resize(m);
  Eigen::Index i = 0;
  for (const auto& [_, c] : cells) {
    p.x.row(i) << c.a / c.n, c.b / c.n;
    p.phi[i] = c.phi / c.n, p.z[i] = c.z / c.n, p.count[i] = c.n;
    ++i;
  }
  return p;
}

GpData output_data(const Pooled& p, bool phi, double noise_var) {
  return {p.x, phi ? p.phi : p.z, noise_var * p.count.cwiseInverse()};
}

OutputPrediction from(const GpPrediction& p) { return {p.mean, p.sd, p.latent_sd}; }

void note_outside(std::vector<std::string>& out, const char* name, double v, double lo, double hi) {
  if (v < lo - kRangeTolerance || v > hi + kRangeTolerance)
    out.push_back(std::string(name) + " " + g3(v) + " is outside the stored runs' range [" + g3(lo) + ", " + g3(hi) + "]");
}

}  // namespace

std::string fidelity_group(const std::string& name, const json& s) {
  const std::string revision = s.contains("preset_revision") && s["preset_revision"].is_string()
                                   ? s["preset_revision"].get<std::string>() : "";
  if (name.empty() || revision == scene::kPresetRevision) return name;
  if (!revision.empty()) return name + ", presets of " + revision;
  std::string bound;
  if (s.contains("phi_fidelity_bound") && s["phi_fidelity_bound"].is_number())
    bound = " (phi bound " + g3(s["phi_fidelity_bound"].get<double>()) + ")";
  return name + ", presets before revisions were recorded" + bound;
}

std::string map_group(const json& spec, const std::string& fidelity) {
  const json& m = spec.at("material");
  const json& d = spec.at("deposition");
  const json& roles = spec.at("model");
  std::string off;
  for (const char* r : {"adhesion", "damping", "sliding", "twisting", "rolling", "gravity"})
    if (!roles.value(r, true)) off += std::string(off.empty() ? "" : ", ") + r;
  // Older results have no damping_form: they ran the calibrated form, the only one there was.
  const std::string damping_form = roles.value("damping_form", std::string("calibrated"));
  std::string form = damping_form == "calibrated" ? "" : ", damping form " + damping_form;
  // A law other than JKR is a map of its own (its a0/R is another law's); older results have no model.normal.
  if (roles.contains("normal") && roles["normal"].is_string() && roles["normal"] == "dmt") form += ", normal law dmt";
  return fidelity + "; mu " + g3(number(m, "friction_coefficient", 0.3)) + ", e " + g3(number(m, "restitution", 0.5)) +
         ", theta_c " + g3(number(m, "critical_rolling_angle_rad", 0.01)) + ", rolling damping " +
         g3(number(m, "rolling_damping", 1.0)) + ", " + (off.empty() ? "every role on" : "off: " + off) + form + "; " +
         d.value("insertion", std::string("inlet")) + ", N " + std::to_string(spec.at("particles").value("count", 0)) +
         ", L " + g3(number(d, "box_side_radii", 20)) + " r_p, H " + g3(number(d, "inlet_height_radii", 10)) + " r_p";
}

std::optional<std::string> map_exclusion(const json& spec, const json& s) {
  if (spec.value("scene", std::string()) != "deposition") return "not a deposition";
  if (!s.contains("phi") || !s["phi"].is_number() || !s.contains("z_mean") || !s["z_mean"].is_number())
    return "no phi or Z (the analysis was not valid)";
  if (s.value("analysis_valid", true) == false) return "a thin or tenuous bed (phi and Z not measurable within their bound)";
  if (!s.value("settled", false)) return "not settled (phi and Z of a bed not at rest)";
  if (!s.contains("gravity_effect") || !s["gravity_effect"].is_number()) return "no measured gravity effect (an older run)";
  if (s["gravity_effect"].get<double>() > kMapGravityEffectLimit) return "gravity effect above 3 % (its Ad is not the Ad of impact)";
  const json& model = spec.value("model", json::object());
  if (model.is_object() && model.value("normal", std::string("jkr")) == "dmt")
    return "DMT contacts: no fidelity bound measured for them (docs/physics.md (2.11))";
  if (s.contains("phi_fidelity_bound") && s["phi_fidelity_bound"].is_null()) return "fidelity knobs set by hand";
  if (!spec.at("model").value("adhesion", true) || number(s, "work_of_adhesion_mJ_m2", 1) <= 0) return "no adhesion (no Ad)";
  if (number(s, "ad", 0) <= 0) return "no adhesion number";
  return std::nullopt;
}

std::optional<MapRun> map_run(std::int64_t job_id, const json& stored_spec, const json& result, std::string* why) {
  auto refuse = [&](std::string reason) -> std::optional<MapRun> {
    if (why) *why = std::move(reason);
    return std::nullopt;
  };
  json spec;
  try {
    spec = api::normalize_job_spec(stored_spec);  // an imported spec is checked as a submitted one
  } catch (const std::exception&) {
    return refuse("a stored spec that no longer validates");
  }
  if (auto e = map_exclusion(spec, result)) return refuse(*e);
  scene::ContactRegime regime;
  try {
    regime = scene::material_regime(scene::read_scene_params(spec));
  } catch (const std::exception&) {
    return refuse("a stored spec whose material cannot be read");
  }
  if (regime.tabor_parameter < scene::kJkrMinTabor) return refuse("Tabor parameter below 1 (outside the JKR regime)");
  const double ad = result.contains("ad_effective") && result["ad_effective"].is_number() ? result["ad_effective"].get<double>()
                                                                                           : result["ad"].get<double>();
  if (!(ad > 0) || !(regime.a0_over_R > 0)) return refuse("no adhesion number or contact radius");
  MapRun r;
  r.job_id = job_id;
  r.group = map_group(spec, fidelity_group(spec["fidelity"].value("preset", std::string()), result));
  json key = spec;
  key.erase("seed");
  r.replicate_key = key.dump();
  r.at = {std::log10(ad), std::log10(regime.a0_over_R)};
  r.phi = result["phi"].get<double>();
  r.z = result["z_mean"].get<double>();
  return r;
}

SpecCoordinates spec_coordinates(const json& spec) {
  SpecCoordinates c;
  if (spec.value("scene", std::string()) != "deposition") {
    c.outside.push_back("only a deposition forms a packing: scene is " + spec.value("scene", std::string()));
    return c;
  }
  const scene::Preflight pre = scene::preflight(spec);
  c.group = map_group(spec, spec.at("fidelity").value("preset", std::string()));
  if (!pre.params.fidelity.knobs_from_preset)
    c.outside.push_back("fidelity knobs set by hand: the map holds runs at a preset's own knobs");
  const scene::ContactRegime regime = scene::material_regime(pre.params);
  if (regime.tabor_parameter <= 0 || regime.a0_over_R <= 0) {
    c.outside.push_back("no adhesion: the map's coordinate Ad needs it");
    return c;
  }
  const scene::DepositionPlan plan = scene::plan_deposition(spec, pre);
  c.ad_nominal = scene::adhesion_number(pre.params, plan.velocity_m_s);
  c.gravity_effect = plan.gravity_effect_predicted;
  c.ad = c.ad_nominal / ((1 + c.gravity_effect) * (1 + c.gravity_effect));
  c.a0_over_r = regime.a0_over_R;
  c.tabor = regime.tabor_parameter;
  c.at = {std::log10(c.ad), std::log10(c.a0_over_r)};
  if (c.tabor < scene::kJkrMinTabor)
    c.outside.push_back("Tabor parameter " + g3(c.tabor) + " < 1: outside the JKR regime the stored runs were run in");
  if (c.gravity_effect > kMapGravityEffectLimit)
    c.outside.push_back("gravity speeds the impact by " + g3(100 * c.gravity_effect) +
                        " %: the map holds runs below 3 %, where Ad is the Ad of impact");
  return c;
}

SeedScatter seed_scatter(const std::vector<MapRun>& runs) {
  std::map<std::string, std::vector<const MapRun*>> sets;
  for (const auto& r : runs) sets[r.group + "\n" + r.replicate_key].push_back(&r);
  SeedScatter s;
  double ss_phi = 0, ss_z = 0;
  for (const auto& [_, set] : sets) {
    if (set.size() < 2) continue;
    double mp = 0, mz = 0;
    for (const auto* r : set) mp += r->phi, mz += r->z;
    mp /= static_cast<double>(set.size()), mz /= static_cast<double>(set.size());
    for (const auto* r : set) ss_phi += (r->phi - mp) * (r->phi - mp), ss_z += (r->z - mz) * (r->z - mz);
    s.degrees_of_freedom += static_cast<int>(set.size()) - 1;
    ++s.replicate_sets;
  }
  if (s.degrees_of_freedom > 0) s.phi_var = ss_phi / s.degrees_of_freedom, s.z_var = ss_z / s.degrees_of_freedom;
  return s;
}

GroupModel fit_group(std::string group, std::vector<MapRun> runs, const SeedScatter& scatter, std::string basis,
                     const GroupModel* previous) {
  GroupModel m;
  m.group = std::move(group);
  m.runs = std::move(runs);
  m.scatter = scatter;
  m.scatter_basis = std::move(basis);
  if (m.runs.empty()) return m;
  m.lo = m.hi = m.runs.front().at;
  for (const auto& r : m.runs) {
    m.lo.log10_ad = std::min(m.lo.log10_ad, r.at.log10_ad), m.hi.log10_ad = std::max(m.hi.log10_ad, r.at.log10_ad);
    m.lo.log10_a0_over_r = std::min(m.lo.log10_a0_over_r, r.at.log10_a0_over_r);
    m.hi.log10_a0_over_r = std::max(m.hi.log10_a0_over_r, r.at.log10_a0_over_r);
  }
  const Pooled pooled = pool_runs(m.runs);
  m.pooled = pooled.x.rows() < static_cast<Eigen::Index>(m.runs.size());
  GpFitOptions o;
  if (previous && previous->phi) o.start = previous->phi->hyper();
  m.phi = GaussianProcess::fit(output_data(pooled, true, scatter.phi_var), o);
  o.start = previous && previous->z ? std::optional<GpHyper>(previous->z->hyper()) : std::nullopt;
  m.z = GaussianProcess::fit(output_data(pooled, false, scatter.z_var), o);
  return m;
}

MapPrediction predict_at(const GroupModel& m, const MapPoint& at, std::size_t nearest) {
  MapPrediction p;
  const Eigen::Vector2d x(at.log10_ad, at.log10_a0_over_r);
  p.phi = from(m.phi->predict(x, m.scatter.phi_var));
  p.z = from(m.z->predict(x, m.scatter.z_var));
  note_outside(p.outside, "log10 Ad", at.log10_ad, m.lo.log10_ad, m.hi.log10_ad);
  note_outside(p.outside, "log10 a0/R", at.log10_a0_over_r, m.lo.log10_a0_over_r, m.hi.log10_a0_over_r);
  const Eigen::VectorXd& l = m.phi->hyper().length_scale;
  std::vector<std::pair<const MapRun*, double>> d;
  d.reserve(m.runs.size());
  for (const auto& r : m.runs)
    d.emplace_back(&r, std::hypot((r.at.log10_ad - at.log10_ad) / l[0], (r.at.log10_a0_over_r - at.log10_a0_over_r) / l[1]));
  const std::size_t k = std::min(nearest, d.size());
  std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end(),
                    [](const auto& a, const auto& b) { return a.second < b.second; });
  p.nearest.assign(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k));
  return p;
}

std::vector<LooPoint> leave_one_out(const GroupModel& m) {
  if (m.pooled) throw std::invalid_argument("leave-one-out needs a map fitted to its runs one by one, not pooled");
  const auto phi = m.phi->leave_one_out(), z = m.z->leave_one_out();
  std::vector<LooPoint> out;
  for (std::size_t i = 0; i < m.runs.size(); ++i) out.push_back({&m.runs[i], from(phi[i]), from(z[i])});
  return out;
}

std::vector<MapPoint> lattice_over(const MapPoint& lo, const MapPoint& hi, int per_axis) {
  const int g = std::max(per_axis, 2);
  std::vector<MapPoint> out;
  for (int i = 0; i < g; ++i)
    for (int j = 0; j < g; ++j)
      out.push_back({lo.log10_ad + (hi.log10_ad - lo.log10_ad) * i / (g - 1),
                     lo.log10_a0_over_r + (hi.log10_a0_over_r - lo.log10_a0_over_r) * j / (g - 1)});
  return out;
}

std::vector<Suggestion> suggest(const GroupModel& m, const std::vector<MapPoint>& lattice, std::size_t n) {
  if (lattice.empty()) return {};
  Eigen::MatrixXd pts(static_cast<Eigen::Index>(lattice.size()), 2);
  for (std::size_t i = 0; i < lattice.size(); ++i) pts.row(static_cast<Eigen::Index>(i)) = row(lattice[i]);
  struct Output {
    Eigen::MatrixXd cov;  // latent covariance over the lattice, updated as points are chosen
    double noise, prior;
  };
  std::vector<Output> outputs;
  for (const auto* gp : {&*m.phi, &*m.z}) {
    const double s = gp->hyper().signal_sd, tau = gp->hyper().extra_noise_sd;
    outputs.push_back({gp->latent_covariance(pts, pts), tau * tau, s * s});
  }
  outputs[0].noise += m.scatter.phi_var;
  outputs[1].noise += m.scatter.z_var;
  std::vector<Suggestion> out;
  const double cells = static_cast<double>(pts.rows());
  for (std::size_t k = 0; k < n; ++k) {
    // A run at c lowers the latent variance at p by cov(p, c)² / (var(c) + noise): sum it over the lattice.
    Eigen::Index best = -1;
    double best_gain = -1;
    for (Eigen::Index c = 0; c < pts.rows(); ++c) {
      double gain = 0;
      for (const auto& o : outputs) gain += o.cov.col(c).squaredNorm() / (o.cov(c, c) + o.noise) / o.prior;
      if (gain > best_gain) best_gain = gain, best = c;
    }
    for (auto& o : outputs) {
      const Eigen::VectorXd col = o.cov.col(best);
      o.cov -= col * col.transpose() / (col[best] + o.noise);
    }
    out.push_back({{pts(best, 0), pts(best, 1)}, static_cast<std::size_t>(best), best_gain / cells / static_cast<double>(outputs.size())});
  }
  return out;
}

json output_json(const OutputPrediction& p) {
  return {{"mean", p.mean},
          {"sd", p.sd},
          {"latent_sd", p.latent_sd},
          {"interval_68", {p.mean - p.sd, p.mean + p.sd}},
          {"interval_95", {p.mean - 1.96 * p.sd, p.mean + 1.96 * p.sd}}};
}

}  // namespace adh::predict
