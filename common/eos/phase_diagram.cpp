#include "eos/phase_diagram.hpp"

#include <numbers>
#include <stdexcept>

#include "eos/validate.hpp"

namespace adh::eos {

double frictional_phi(double z) {
  detail::require_in("z", z, 4.0, kZMax);
  return z / (z + 2.0 * std::numbers::sqrt3);
}

// Z = 6 of the same formula: the frictional branch and the b ≡ 0 theory meet here.
double rcp_phi() { return kZMax / (kZMax + 2.0 * std::numbers::sqrt3); }

PhaseDiagram phase_diagram(const AdhesiveBranchParams& params, int n_adhesive, int n_frictional,
                           double phi_mlp, const QuadratureOptions& quad) {
  detail::require_int_in("n_frictional", n_frictional, 2, 100000);
  if (!(phi_mlp > 0.0 && phi_mlp < 1.0))
    throw std::invalid_argument("phi_mlp must be in (0, 1), got " + detail::fmt(phi_mlp));
  const EosCurve curve = adhesive_curve(params, n_adhesive, kZMin, kZMax, quad);
  PhaseDiagram d;
  d.b_mlp = curve.b_mlp;
  d.c3 = curve.c3;
  d.adhesive = curve.points;
  d.frictional.reserve(n_frictional);
  for (int i = 0; i < n_frictional; ++i) {
    const double z = (i == n_frictional - 1) ? kZMax : 4.0 + 2.0 * i / (n_frictional - 1);
    d.frictional.push_back({z, frictional_phi(z)});
  }
  d.rcp_line = {{4.0, rcp_phi()}, {kZMax, rcp_phi()}};
  d.rlp = {4.0, frictional_phi(4.0)};
  d.rcp = {kZMax, rcp_phi()};
  d.mlp = {kZMin, phi_mlp};
  return d;
}

}  // namespace adh::eos
