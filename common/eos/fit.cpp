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
double kendall_tau(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double sx = (x[i] < x[j]) - (x[i] > x[j]);
      const double sy = (y[i] < y[j]) - (y[i] > y[j]);
      s += sx * sy;
    }
  return s / (0.5 * n * (n - 1.0));
}

}  // namespace

void C3FitOptions::validate() const {
  detail::require_in("b_mlp", b_mlp, 0.0, 3.0);
  detail::require_in_open_lo("c3_min", c3_min, 0.0, 10.0);
  detail::require_in("c3_max", c3_max, c3_min, 10.0);
  if (!(c3_max > c3_min)) throw std::invalid_argument("c3_max must be greater than c3_min");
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
  constexpr int kScan = 41;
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
  detail::require_int_in("min_points_trend", min_points_trend, 3, 1000000);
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

void check_trend(MlpCheck& m, const std::vector<DataPoint>& adh, const MlpCheckOptions& o) {
  if (adh.size() < 3) {
    m.verdicts.push_back("Trend: fewer than 3 runs with Ad > " + num("%g", o.ad_min) +
                         "; no trend with Ad can be stated.");
    return;
  }
  std::vector<double> ad, dist;
  for (const auto& p : adh) {
    ad.push_back(p.ad);
    dist.push_back(distance_to_mlp(p, o.phi_mlp));
  }
  const double n = static_cast<double>(adh.size());
  const double tau = kendall_tau(ad, dist);
  const double zs = 3.0 * tau * std::sqrt(n * (n - 1.0)) / std::sqrt(2.0 * (2.0 * n + 5.0));
  m.trend_kendall_tau = tau;
  m.trend_z_score = zs;
  m.heads_toward_mlp = tau < 0.0;
  const bool enough = static_cast<int>(adh.size()) >= o.min_points_trend;
  m.established_trend_toward_mlp = enough && zs <= -o.z_sigma;
  std::string s = "Trend: Kendall tau between Ad and distance to MLP is " + num("%.3f", tau) +
                  " (z = " + num("%.2f", zs) + ", " + std::to_string(adh.size()) + " runs); ";
  s += m.heads_toward_mlp ? "the data move toward MLP as Ad grows" : "the data do not move toward MLP as Ad grows";
  if (!enough)
    s += ", but " + std::to_string(adh.size()) + " runs are fewer than the " +
         std::to_string(o.min_points_trend) + " needed, so the trend is not established.";
  else if (m.established_trend_toward_mlp)
    s += ", significant at " + num("%.3g", o.z_sigma) + " sigma.";
  else
    s += ", not significant at " + num("%.3g", o.z_sigma) + " sigma.";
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
  check_trend(m, adh, o);
  return m;
}

}  // namespace adh::eos
