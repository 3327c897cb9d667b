#include "eos/fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <stdexcept>

#include "eos/numerics.hpp"
#include "eos/phase_diagram.hpp"
#include "eos/validate.hpp"

namespace adh::eos {
namespace {

void validate_points(const std::vector<DataPoint>& pts) {
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const std::string at = "points[" + std::to_string(i) + "].";
    detail::require_in((at + "z").c_str(), pts[i].z, kZMin, kZMax);
    if (!(pts[i].phi > 0.0 && pts[i].phi < 1.0))
      throw std::invalid_argument(at + "phi must be in (0, 1), got " + detail::fmt(pts[i].phi));
    if (!(pts[i].ad >= 0.0 && std::isfinite(pts[i].ad)))
      throw std::invalid_argument(at + "ad must be finite and >= 0, got " + detail::fmt(pts[i].ad));
  }
}

// Only interior points depend on c3: b(2) and b(6) are pinned.
bool constrains_c3(const DataPoint& p) { return p.z > kZMin && p.z < kZMax; }

double sum_sq(const std::vector<DataPoint>& pts, double b_mlp, double c3,
              const QuadratureOptions& quad) {
  const AdhesiveBranchParams params{b_mlp, c3};
  double s = 0.0;
  for (const auto& p : pts) {
    const double r = adhesive_point(p.z, params, quad).phi - p.phi;
    s += r * r;
  }
  return s;
}

// Σ (∂φ_i/∂c3)², central differences (φ is solved to ~1e-15, so h = 1e-4 c3 is ample).
double jacobian_sq(const std::vector<DataPoint>& pts, double b_mlp, double c3,
                   const QuadratureOptions& quad) {
  const double h = 1e-4 * c3;
  const double up = std::min(c3 + h, 10.0), dn = c3 - h;
  double s = 0.0;
  for (const auto& p : pts) {
    const double d = (adhesive_point(p.z, {b_mlp, up}, quad).phi -
                      adhesive_point(p.z, {b_mlp, dn}, quad).phi) / (up - dn);
    s += d * d;
  }
  return s;
}

std::string num(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

double distance_to_mlp(const DataPoint& p, double phi_mlp) {
  const double dz = (p.z - kZMin) / (kZMax - kZMin);
  const double dphi = (p.phi - phi_mlp) / (rcp_phi() - phi_mlp);
  return std::hypot(dz, dphi);
}

// Kendall τ-a between x and y; tied pairs count as neither concordant nor discordant.
}  // namespace

void C3FitOptions::validate() const {
  detail::require_in("b_mlp", b_mlp, 0.0, 3.0);
  detail::require_in_open_lo("c3_min", c3_min, 0.0, 10.0);
  detail::require_in("c3_max", c3_max, c3_min, 10.0);
  if (!(c3_max > c3_min)) throw std::invalid_argument("c3_max must be greater than c3_min");
  detail::require_int_in("scan_points", scan_points, 5, 1001);
}

C3Fit fit_c3(const std::vector<DataPoint>& points, const C3FitOptions& opt,
             const QuadratureOptions& quad) {
  opt.validate();
  quad.validate();
  if (points.empty()) throw std::invalid_argument("points must not be empty");
  validate_points(points);
  if (std::none_of(points.begin(), points.end(), constrains_c3))
    throw std::invalid_argument("points: no point with 2 < z < 6, so c3 is not determined");

  // The misfit need not be unimodal in c3; a log-spaced scan picks the basin, Brent polishes it.
  auto s = [&](double c3) { return sum_sq(points, opt.b_mlp, c3, quad); };
  const int kScan = opt.scan_points;
  std::vector<double> grid(kScan), val(kScan);
  const double r = std::log(opt.c3_max / opt.c3_min);
  for (int i = 0; i < kScan; ++i) {
    grid[i] = (i == kScan - 1) ? opt.c3_max : opt.c3_min * std::exp(r * i / (kScan - 1));
    val[i] = s(grid[i]);
  }
  const int best = static_cast<int>(std::min_element(val.begin(), val.end()) - val.begin());
  const double lo = grid[std::max(best - 1, 0)], hi = grid[std::min(best + 1, kScan - 1)];
  const double c3 = detail::brent_minimize(s, lo, hi, 1e-10 * grid[best]);

  C3Fit fit;
  fit.c3 = c3;
  fit.b_mlp = opt.b_mlp;
  fit.n_points = static_cast<int>(points.size());
  const double ssr = s(c3);
  fit.residual_rms = std::sqrt(ssr / points.size());
  fit.phi_at_z2 = adhesive_point(kZMin, {opt.b_mlp, c3}, quad).phi;
  const double span = opt.c3_max - opt.c3_min;
  fit.at_bound = (c3 - opt.c3_min) < 1e-6 * span || (opt.c3_max - c3) < 1e-6 * span;
  const double jj = jacobian_sq(points, opt.b_mlp, c3, quad);
  if (points.size() >= 2 && jj > 0.0)
    fit.c3_stderr = std::sqrt(ssr / (points.size() - 1.0) / jj);
  return fit;
}

void MlpCheckOptions::validate() const {
  theory.validate();
  if (!(phi_mlp > 0.0 && phi_mlp < 1.0))
    throw std::invalid_argument("phi_mlp must be in (0, 1), got " + detail::fmt(phi_mlp));
  detail::require_in_open_lo("c3_paper", c3_paper, 0.0, 10.0);
  detail::require_in("ad_min", ad_min, 0.0, 1e300);
  detail::require_int_in("min_points_fit", min_points_fit, 2, 1000000);
  detail::require_int_in("min_points_extrapolation", min_points_extrapolation, 4, 1000000);
  detail::require_in_open_lo("max_band_width", max_band_width, 0.0, 1.0);
  detail::require_in_open_lo("theory_tolerance", theory_tolerance, 0.0, 1.0);
  detail::require_in_open_lo("reach_distance", reach_distance, 0.0, 2.0);
  detail::require_in_open_lo("z_sigma", z_sigma, 0.0, 10.0);
  detail::require_in_open_lo("c3_max_rel_stderr", c3_max_rel_stderr, 0.0, 100.0);
}

namespace {

void check_theory(MlpCheck& m, const MlpCheckOptions& o, const QuadratureOptions& quad) {
  m.b_mlp = o.theory.b_mlp;
  m.theory_phi_at_z2 = adhesive_point(kZMin, o.theory, quad).phi;
  m.theory_minus_target = m.theory_phi_at_z2 - o.phi_mlp;
  m.b_mlp_exact = calibrate_b_mlp(o.phi_mlp, quad).b_mlp;
  m.established_theory_mlp = std::abs(m.theory_minus_target) <= o.theory_tolerance;
  m.verdicts.push_back(
      "Theory: with b(2) = " + num("%.4g", m.b_mlp) + " the equation of state gives phi(2) = " +
      num("%.6f", m.theory_phi_at_z2) + ", " + num("%+.2e", m.theory_minus_target) +
      " from the MLP target " + num("%.6g", o.phi_mlp) +
      (m.established_theory_mlp ? " (within " : " (outside ") + num("%.0e", o.theory_tolerance) +
      "); b(2) = " + num("%.6f", m.b_mlp_exact) +
      " gives it exactly. This is a property of the theory with b(2) chosen for it, not a test "
      "of the data.");
}

void check_fit(MlpCheck& m, const std::vector<DataPoint>& adh, const MlpCheckOptions& o,
               const QuadratureOptions& quad) {
  const auto n_inner = std::count_if(adh.begin(), adh.end(), constrains_c3);
  if (static_cast<int>(adh.size()) < o.min_points_fit || n_inner == 0) {
    m.verdicts.push_back("Fit: only " + std::to_string(adh.size()) + " runs with Ad > " +
                         num("%g", o.ad_min) + " (" + std::to_string(n_inner) +
                         " with 2 < Z < 6); at least " + std::to_string(o.min_points_fit) +
                         " are needed, so c3 was not fitted and nothing is established about it.");
    return;
  }
  m.fit = fit_c3(adh, {o.theory.b_mlp, 0.05, 10.0}, quad);
  const C3Fit& f = *m.fit;
  std::string s = "Fit: c3 = " + num("%.4g", f.c3) +
                  (f.c3_stderr ? " +/- " + num("%.2g", *f.c3_stderr) : std::string(" (no error)")) +
                  " from " + std::to_string(f.n_points) + " runs, residual RMS " +
                  num("%.3g", f.residual_rms) + " in phi; the paper's value is " +
                  num("%g", o.c3_paper) + ".";
  if (f.at_bound) s += " The minimum lies on the search bound, so c3 is not bracketed.";
  if (f.c3_stderr) {
    // Below 1e-6 relative a c3 difference is the optimiser's resolution, not physics, so
    // near-exact data must not turn rounding into "many sigma".
    const double sigma = std::max(*f.c3_stderr, 1e-6 * o.c3_paper);
    m.c3_deviation_sigma = (f.c3 - o.c3_paper) / sigma;
    const bool precise = sigma <= o.c3_max_rel_stderr * o.c3_paper;
    const bool within = std::abs(*m.c3_deviation_sigma) <= o.z_sigma;
    m.established_c3_consistent = precise && within && !f.at_bound;
    m.established_c3_differs = !within && !f.at_bound;
    // A deviation beyond z_sigma refutes whatever the error's size; only agreement needs precision.
    if (!within) s += " Differs from the paper's value by " + num("%.1f", *m.c3_deviation_sigma) + " sigma.";
    else if (!precise) s += " Within " + num("%.3g", o.z_sigma) + " sigma of it, but the error is too large to confirm it.";
    else s += " Consistent with the paper within " + num("%.3g", o.z_sigma) + " sigma.";
  }
  s += " The fitted curve's phi(2) = " + num("%.6f", f.phi_at_z2) +
       " is set by b(2) alone and so does not test MLP.";
  m.verdicts.push_back(s);
}

void check_nearest(MlpCheck& m, const std::vector<DataPoint>& data, const MlpCheckOptions& o) {
  if (data.empty()) {
    m.verdicts.push_back("Data: no runs given, so nothing about the data is established.");
    return;
  }
  NearestPoint best{};
  best.distance = 1e300;
  for (std::size_t i = 0; i < data.size(); ++i) {
    const double d = distance_to_mlp(data[i], o.phi_mlp);
    if (d < best.distance) best = {static_cast<int>(i), data[i].z, data[i].phi, data[i].ad, d};
  }
  m.nearest = best;
  m.established_reaches_mlp = best.distance <= o.reach_distance;
  m.verdicts.push_back("Data: the run nearest to MLP (2, " + num("%.4g", o.phi_mlp) + ") has Z = " +
                       num("%.3f", best.z) + ", phi = " + num("%.4f", best.phi) + ", Ad = " +
                       num("%.3g", best.ad) + ", normalised distance " + num("%.3f", best.distance) +
                       (m.established_reaches_mlp ? " (reaches MLP within " : " (does not reach MLP; threshold ") +
                       num("%.3g", o.reach_distance) + ").");
}

// 95 % quantile of F(1, ν): exact at the tabulated ν, linear in 1/ν between them.
double f_quantile_95(double nu) {
  static constexpr double kNu[] = {1, 2, 3, 4, 5, 6, 8, 10, 15, 20, 30, 60, 120};
  static constexpr double kF[] = {161.45, 18.51, 10.13, 7.71, 6.61, 5.99, 5.32, 4.96, 4.54, 4.35, 4.17, 4.00, 3.92};
  constexpr int n = sizeof kNu / sizeof kNu[0];
  if (nu >= kNu[n - 1]) return 3.92 + (3.84 - 3.92) * (1.0 - kNu[n - 1] / nu);
  for (int i = 1; i < n; ++i) {
    if (nu <= kNu[i]) {
      const double t = (1.0 / nu - 1.0 / kNu[i - 1]) / (1.0 / kNu[i] - 1.0 / kNu[i - 1]);
      return kF[i - 1] + t * (kF[i] - kF[i - 1]);
    }
  }
  return 3.84;
}

MlpExtrapolation extrapolate_mlp(const std::vector<DataPoint>& pts, const MlpCheckOptions& o,
                                 const QuadratureOptions& quad) {
  // The profile SSR(b) on a grid of b(2), c3 refitted at each; the best b polished by Brent.
  // 16 values of b(2), c3 refitted at each from a 15-point scan (the misfit is smooth in c3 here),
  // the best polished by Brent and the band's ends bisected to 3e-6 in b(2).
  constexpr int kGrid = 16, kScan = 15, kBisections = 20;
  constexpr double kBMax = 2.999;  // b(2) = 3 exactly can round past the solver's [0, 3] in b(Z)
  auto profile = [&](double b) {
    const C3Fit f = fit_c3(pts, {b, 0.05, 10.0, kScan}, quad);
    return std::pair{f.residual_rms * f.residual_rms * static_cast<double>(pts.size()), f.c3};
  };
  std::vector<double> grid(kGrid), ssr(kGrid);
  for (int i = 0; i < kGrid; ++i) {
    grid[i] = kBMax * i / (kGrid - 1);
    ssr[i] = profile(grid[i]).first;
  }
  const int best = static_cast<int>(std::min_element(ssr.begin(), ssr.end()) - ssr.begin());
  const double b_best = detail::brent_minimize([&](double b) { return profile(b).first; }, grid[std::max(best - 1, 0)],
                                               grid[std::min(best + 1, kGrid - 1)], 1e-8);
  const auto [ssr_min, c3_best] = profile(b_best);
  const double n = static_cast<double>(pts.size());
  const double limit = ssr_min * (1.0 + f_quantile_95(n - 2.0) / (n - 2.0)) + 1e-30;
  // The band's ends: where the profile crosses the limit on either side of the best b(2).
  auto crossing = [&](double inside, double outside) {
    if (profile(outside).first <= limit) return outside;
    for (int k = 0; k < kBisections; ++k) {
      const double mid = 0.5 * (inside + outside);
      (profile(mid).first <= limit ? inside : outside) = mid;
    }
    return inside;
  };
  const double b_lo = crossing(b_best, 0.0), b_hi = crossing(b_best, kBMax);
  MlpExtrapolation e;
  e.b_mlp = b_best;
  e.c3 = c3_best;
  e.n_points = static_cast<int>(pts.size());
  e.phi_at_z2 = adhesive_point(kZMin, {b_best, c3_best}, quad).phi;
  e.phi_high = adhesive_point(kZMin, {b_lo, c3_best}, quad).phi;
  e.phi_low = adhesive_point(kZMin, {b_hi, c3_best}, quad).phi;
  e.bounded = b_lo > 0.0 && b_hi < kBMax;
  e.contains_mlp = o.phi_mlp >= e.phi_low - o.theory_tolerance && o.phi_mlp <= e.phi_high + o.theory_tolerance;
  return e;
}

void check_extrapolation(MlpCheck& m, const std::vector<DataPoint>& adh, const MlpCheckOptions& o,
                         const QuadratureOptions& quad) {
  const auto n_inner = std::count_if(adh.begin(), adh.end(), constrains_c3);
  if (static_cast<int>(adh.size()) < o.min_points_extrapolation || n_inner < 2) {
    m.verdicts.push_back("Extrapolation: " + std::to_string(adh.size()) + " runs with Ad > " + num("%g", o.ad_min) +
                         "; at least " + std::to_string(o.min_points_extrapolation) +
                         " (two with 2 < Z < 6) are needed to fit b(2) and c3 together, so phi(2) was not "
                         "extrapolated from the data.");
    return;
  }
  m.extrapolation = extrapolate_mlp(adh, o, quad);
  const MlpExtrapolation& e = *m.extrapolation;
  const bool precise = e.phi_high - e.phi_low <= o.max_band_width;
  m.established_extrapolation_contains_mlp = e.bounded && precise && e.contains_mlp;
  m.established_extrapolation_excludes_mlp = !e.contains_mlp;
  std::string s = "Extrapolation: with b(2) and c3 both fitted to the " + std::to_string(e.n_points) +
                  " runs (b(2) = " + num("%.3g", e.b_mlp) + ", c3 = " + num("%.3g", e.c3) +
                  "), the data give phi(2) = " + num("%.4f", e.phi_at_z2) + ", 95 % band [" +
                  num("%.4f", e.phi_low) + ", " + num("%.4f", e.phi_high) + "]" +
                  (e.bounded ? "" : " (open: b(2) is not constrained on one side, it reaches the end of [0, 3])") + "; MLP's " +
                  num("%.4g", o.phi_mlp) + (e.contains_mlp ? " lies inside it" : " lies outside it");
  if (e.contains_mlp && (!e.bounded || !precise))
    s += ", but the band is " + std::string(e.bounded ? "wider than " + num("%.3g", o.max_band_width) : "open") +
         ", so the data do not constrain phi(2) enough to establish it.";
  else s += e.contains_mlp ? ": consistent with the MLP." : ": the data do not extrapolate to the MLP.";
  m.verdicts.push_back(s);
}

}  // namespace

MlpCheck check_mlp(const std::vector<DataPoint>& data, const MlpCheckOptions& o,
                   const QuadratureOptions& quad) {
  o.validate();
  quad.validate();
  validate_points(data);
  MlpCheck m;
  m.phi_mlp = o.phi_mlp;
  m.c3_paper = o.c3_paper;
  m.n_points = static_cast<int>(data.size());
  std::vector<DataPoint> adh;
  std::copy_if(data.begin(), data.end(), std::back_inserter(adh),
               [&](const DataPoint& p) { return p.ad > o.ad_min; });
  m.n_adhesive = static_cast<int>(adh.size());
  check_theory(m, o, quad);
  check_fit(m, adh, o, quad);
  check_nearest(m, data, o);
  if (o.extrapolate) check_extrapolation(m, adh, o, quad);
  return m;
}

}  // namespace adh::eos
