#include "contact/normal_jkr.hpp"

#include <algorithm>
#include <cmath>

namespace adh::contact {

JkrScales jkr_scales(const PairGeometry& g, double w) {
  JkrScales s;
  const double R = g.radius_m;
  s.pull_off_force_N = 1.5 * kPi * w * R;
  s.zero_load_radius_m = std::cbrt(9.0 * kPi * (0.5 * w) * R * R / g.modulus_Pa);
  s.critical_overlap_m = s.zero_load_radius_m * s.zero_load_radius_m / (2.0 * kCbrt6 * R);
  s.inv_critical_overlap = 1.0 / s.critical_overlap_m;
  s.sqrt_zero_load_radius = std::sqrt(s.zero_load_radius_m);
  return s;
}

// With s = √A and q = (δ/δ_C)/6^(1/3), (2.2) reads s⁴ - (2/3)s - q/2 = 0. Ferrari: adding
// 2ms² + m² makes both sides squares when m solves the resolvent cubic m³ + (q/2)m - 1/18 = 0,
// which has a single real root for q > -6^(-1/3), i.e. on the whole branch above separation.
// The cubic root uses the cancellation-free form of Cardano's formula for either sign of q/2.
double jkr_contact_ratio(double overlap_ratio) {
  const double q = std::max(overlap_ratio, -1.0) / kCbrt6;
  const double P = 0.5 * q, Q = -1.0 / 18.0;
  const double disc = std::max(0.25 * Q * Q + P * P * P / 27.0, 0.0);
  const double u = std::cbrt(-0.5 * Q + std::sqrt(disc));
  const double m = P >= 0.0 ? -Q / (u * u + P / 3.0 + P * P / (9.0 * u * u)) : u - P / (3.0 * u);
  const double r = std::sqrt(2.0 * m);
  const double s = 0.5 * (r + std::sqrt(std::max(4.0 / (3.0 * r) - 2.0 * m, 0.0)));
  return s * s;
}

// Newton from an upper bound of the root converges monotonically: f(s) = 2s⁴ - (4/3)s - q
// is convex for s > 0, and the root is below max(1, (1.5 q)^(1/4)).
double jkr_contact_ratio_newton(double overlap_ratio) {
  const double q = std::max(overlap_ratio, -1.0) / kCbrt6;
  double s = std::max(1.0, std::pow(1.5 * std::max(q, 0.0), 0.25));
  for (int it = 0; it < 200; ++it) {
    const double f = 2.0 * s * s * s * s - 4.0 / 3.0 * s - q;
    const double df = 8.0 * s * s * s - 4.0 / 3.0;
    if (df <= 0.0) break;  // at separation the root is double
    const double next = s - f / df;
    if (!(next < s)) break;
    s = next;
  }
  return s * s;
}

}  // namespace adh::contact
