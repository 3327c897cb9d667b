#include "eos/branch.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "eos/numerics.hpp"
#include "eos/validate.hpp"

namespace adh::eos {
namespace {

using std::numbers::pi;
constexpr double kSqrt3 = std::numbers::sqrt3;
constexpr double kBMax = 3.0;  // largest gap the branch is validated for (b_mlp range)

// Everything about one (Z, b) that does not depend on W̄, computed once per solve.
struct Integrand {
  double a;     // 2 + b: nearest distance of a bulk (non-contact) neighbour centre
  double k;     // Z √3 / 2: contact term coefficient, docs/physics.md (6) P(c, Z)
  double kink;  // c = a/2 = 1 + b/2: below it no bulk sphere can cut the Voronoi cell

  Integrand(double z, double b) : a(2.0 + b), k(z * kSqrt3 / 2.0), kink(1.0 + b / 2.0) {}

  // V_B(c) of docs/physics.md (6), in the factored form (π a³/6)(t−1)²(t²+2t+3)/t with t = 2c/a.
  // It equals (2π/3)[2c³(1−x0⁴) − a³(1−x0)] but does not cancel near the kink, where V_B ~ 4πa(c−a/2)².
  double vb(double c) const {
    const double t = 2.0 * c / a;
    if (t <= 1.0) return 0.0;  // the region {|r| >= a, |r| < 2c cos θ} is empty
    const double d = t - 1.0;
    return pi * a * a * a / 6.0 * d * d * (t * t + 2.0 * t + 3.0) / t;
  }
  double contact_exponent(double c) const { return k * (1.0 - 1.0 / c); }

  // Where V_B/(W̄−V0) >= tail: from V_B >= (2π/3)(2c³ − a³), so the cut is conservative.
  double c_max(double free_volume, double tail) const {
    return std::cbrt((3.0 * tail * free_volume / (2.0 * pi) + a * a * a) / 2.0);
  }
};

class Solver {
 public:
  explicit Solver(const QuadratureOptions& q) : q_(q), gl_(q.order) {}

  EosPoint solve(double z, double b) const {
    const Integrand f(z, b);
    const double inner = inner_integral(f);
    auto residual = [&](double w) { return w - 4.0 * pi * (inner + outer_integral(f, w)); };
    // With b = 0 the root is exactly w0 = 8π/(√3 Z) (docs/eos.md); a gap only loosens the
    // packing, so w0 bounds the root from below and doubling finds the upper bracket.
    const double w0 = 8.0 * pi / (kSqrt3 * z);
    double lo = w0, flo = residual(lo);
    for (int i = 0; flo > 0; ++i) {  // only rounding at b = 0 can get here
      if (i > 60) throw std::runtime_error("eos: no lower bracket for W̄ (solver bug)");
      lo *= 0.5;
      flo = residual(lo);
    }
    double hi = 2.0 * lo, fhi = residual(hi);
    for (int i = 0; fhi <= 0; ++i) {
      if (i > 60) throw std::runtime_error("eos: no upper bracket for W̄ (solver bug)");
      lo = hi;
      flo = fhi;
      hi *= 2.0;
      fhi = residual(hi);
    }
    const double w = detail::brent_root(residual, lo, hi, flo, fhi, 1e-15 * hi);
    return EosPoint{z, kV0 / (kV0 + w), b, kV0 + w};
  }

 private:
  // ∫_1^{kink} c² e^{−k(1−1/c)} dc: V_B vanishes here, so it is independent of W̄.
  double inner_integral(const Integrand& f) const {
    if (f.kink <= 1.0) return 0.0;
    return panels(1.0, f.kink, [&](double c) { return c * c * std::exp(-f.contact_exponent(c)); });
  }

  // ∫_{kink}^{c_max} c² exp(−V_B/(W̄−V0) − k(1−1/c)) dc; smooth (analytic) on this side of the kink.
  double outer_integral(const Integrand& f, double free_volume) const {
    const double lo = std::max(1.0, f.kink);
    const double hi = f.c_max(free_volume, q_.tail_exponent);
    const double inv = 1.0 / free_volume;
    return panels(lo, hi, [&](double c) {
      return c * c * std::exp(-f.vb(c) * inv - f.contact_exponent(c));
    });
  }

  template <class F>
  double panels(double lo, double hi, F&& g) const {
    const double h = (hi - lo) / q_.panels;
    double sum = 0.0;
    for (int p = 0; p < q_.panels; ++p) {
      const double mid = lo + (p + 0.5) * h, half = 0.5 * h;
      double s = 0.0;
      for (std::size_t i = 0; i < gl_.x.size(); ++i) s += gl_.w[i] * g(mid + half * gl_.x[i]);
      sum += s * half;
    }
    return sum;
  }

  QuadratureOptions q_;
  detail::GaussLegendre gl_;
};

void validate_z(double z) { detail::require_in("z", z, kZMin, kZMax); }

}  // namespace

void AdhesiveBranchParams::validate() const {
  detail::require_in("b_mlp", b_mlp, 0.0, kBMax);
  detail::require_in_open_lo("c3", c3, 0.0, 10.0);
}

void QuadratureOptions::validate() const {
  detail::require_int_in("order", order, 4, 64);
  detail::require_int_in("panels", panels, 1, 256);
  detail::require_in("tail_exponent", tail_exponent, 20.0, 200.0);
}

GapCoefficients gap_coefficients(const AdhesiveBranchParams& params) {
  params.validate();
  // b(6) = 0 and b(2) = b_mlp give c2 = b_mlp / (e^{−2c3} − e^{−6c3}), c1 = −c2 e^{−6c3}.
  const double denom = -std::expm1(-4.0 * params.c3);
  const double c2 = params.b_mlp * std::exp(2.0 * params.c3) / denom;
  const double c1 = -params.b_mlp * std::exp(-4.0 * params.c3) / denom;
  return GapCoefficients{c1, c2, params.c3, params.b_mlp};
}

double gap(double z, const AdhesiveBranchParams& params) {
  params.validate();
  validate_z(z);
  // c1 + c2 e^{−c3 Z} rewritten as b_mlp e^{−c3(Z−2)} (1 − e^{−c3(6−Z)}) / (1 − e^{−4c3}):
  // no large c2 against c1 cancellation at large c3, and exact pinned ends.
  const double c3 = params.c3;
  return params.b_mlp * std::exp(-c3 * (z - 2.0)) * std::expm1(-c3 * (6.0 - z)) /
         std::expm1(-4.0 * c3);
}

EosPoint solve_at_gap(double z, double b, const QuadratureOptions& quad) {
  validate_z(z);
  detail::require_in("b", b, 0.0, kBMax);
  quad.validate();
  return Solver(quad).solve(z, b);
}

EosPoint adhesive_point(double z, const AdhesiveBranchParams& params, const QuadratureOptions& quad) {
  return solve_at_gap(z, gap(z, params), quad);
}

EosCurve adhesive_curve(const AdhesiveBranchParams& params, int n_points, double z_min, double z_max,
                        const QuadratureOptions& quad) {
  const GapCoefficients coeff = gap_coefficients(params);
  quad.validate();
  detail::require_int_in("n_points", n_points, 2, 100000);
  validate_z(z_min);
  detail::require_in("z_max", z_max, z_min, kZMax);
  if (!(z_max > z_min)) throw std::invalid_argument("z_max must be greater than z_min");
  EosCurve curve{coeff.b_mlp, coeff.c3, coeff.c1, coeff.c2, {}};
  curve.points.reserve(n_points);
  const Solver solver(quad);  // one node table for the whole curve
  for (int i = 0; i < n_points; ++i) {
    // Endpoints set exactly so the pinned b(2), b(6) are hit without rounding.
    const double z = (i == n_points - 1) ? z_max : z_min + (z_max - z_min) * i / (n_points - 1);
    curve.points.push_back(solver.solve(z, gap(z, params)));
  }
  return curve;
}

MlpCalibration calibrate_b_mlp(double phi_mlp, const QuadratureOptions& quad) {
  quad.validate();
  const Solver solver(quad);
  // φ(2) falls monotonically with the gap, so [0, 3] brackets every attainable target.
  const double phi_hi = solver.solve(kZMin, 0.0).phi;
  const double phi_lo = solver.solve(kZMin, kBMax).phi;
  detail::require_in("phi_mlp", phi_mlp, phi_lo, phi_hi);
  auto miss = [&](double b) { return solver.solve(kZMin, b).phi - phi_mlp; };
  const double b = detail::brent_root(miss, 0.0, kBMax, phi_hi - phi_mlp, phi_lo - phi_mlp, 1e-14);
  const EosPoint at = solver.solve(kZMin, b);
  return MlpCalibration{phi_mlp, b, at.phi, at.wbar};
}

double boundary_cdf(double c, const EosPoint& state) {
  detail::require_finite("c", c);
  validate_z(state.z);
  detail::require_in("b", state.b, 0.0, kBMax);
  if (!(state.wbar > kV0) || !std::isfinite(state.wbar))
    throw std::invalid_argument("wbar must be finite and greater than V0 = 4π/3, got " +
                                detail::fmt(state.wbar));
  if (c <= 1.0) return 1.0;  // docs/physics.md (6) holds for c >= 1; below, the contact term would exceed 1
  const Integrand f(state.z, state.b);
  return std::exp(-f.vb(c) / (state.wbar - kV0) - f.contact_exponent(c));
}

TheoryCdf theory_cdf(double z, const std::vector<double>& c, const AdhesiveBranchParams& params,
                     const QuadratureOptions& quad) {
  for (double ci : c) detail::require_finite("c", ci);
  const EosPoint s = adhesive_point(z, params, quad);
  TheoryCdf out{s.z, s.phi, s.b, s.wbar, {}};
  out.points.reserve(c.size());
  for (double ci : c) out.points.push_back(CdfPoint{ci, boundary_cdf(ci, s)});
  return out;
}

}  // namespace adh::eos
