#pragma once
// Edwards-type equation of state of adhesive loose packings, docs/physics.md (6).
// Pure numerics: every input is validated here and a bad one throws std::invalid_argument
// whose message names the field and its allowed range; results are always finite.
// Units: r_p = 1, so V0 = 4π/3 and c is a distance in sphere radii.
#include <numbers>
#include <vector>

namespace adh::eos {

inline constexpr double kV0 = 4.0 * std::numbers::pi / 3.0;
inline constexpr double kZMin = 2.0;  // isostatic limit of adhesive packings (MLP end)
inline constexpr double kZMax = 6.0;  // frictionless isostatic limit (RCP end)

// Parameters of the gap law b(Z) = c1 + c2 e^{-c3 Z}, docs/physics.md (6) "Constraints".
struct AdhesiveBranchParams {
  double b_mlp = 1.47;  // b(2), allowed [0, 3]
  double c3 = 1.0;      // decay rate of the gap with Z, allowed (0, 10]
  void validate() const;
};

// The derived coefficients, fixed once by b(6) = 0 and b(2) = b_mlp.
struct GapCoefficients {
  double c1 = 0;
  double c2 = 0;
  double c3 = 0;
  double b_mlp = 0;
};
GapCoefficients gap_coefficients(const AdhesiveBranchParams& params);

// b(Z); evaluated in a cancellation-free form, so it is exactly 0 at Z = 6 and b_mlp at Z = 2.
double gap(double z, const AdhesiveBranchParams& params);

// Composite Gauss-Legendre rule used for ∫ c² P(c, Z) dc (see docs/eos.md for its convergence).
struct QuadratureOptions {
  int order = 16;              // nodes per panel, allowed [4, 64]
  int panels = 4;              // panels on each side of the kink c = 1 + b/2, allowed [1, 256]
  double tail_exponent = 50;   // cut the tail where V_B/ρ̄⁻¹ ≥ this, allowed [20, 200]
  void validate() const;
};

// One solved state of docs/physics.md (6): wbar = W̄ (mean Voronoi volume), phi = V0 / W̄.
struct EosPoint {
  double z = 0;
  double phi = 0;
  double b = 0;
  double wbar = 0;
};

// Solve W̄ for an explicit gap b in [0, 3] (b ≡ const gives the b ≡ 0 check of docs/physics.md (6)).
EosPoint solve_at_gap(double z, double b, const QuadratureOptions& quad = {});

// The adhesive branch: b = b(Z) from params.
EosPoint adhesive_point(double z, const AdhesiveBranchParams& params = {},
                        const QuadratureOptions& quad = {});

struct EosCurve {
  double b_mlp = 0;
  double c3 = 0;
  double c1 = 0;
  double c2 = 0;
  std::vector<EosPoint> points;  // uniform in Z, both ends included
};
// n_points in [2, 100000]; 2 <= z_min < z_max <= 6.
EosCurve adhesive_curve(const AdhesiveBranchParams& params = {}, int n_points = 200,
                        double z_min = kZMin, double z_max = kZMax,
                        const QuadratureOptions& quad = {});

// Inverse problem: the b_mlp that puts φ(2) at phi_mlp (φ(2) depends on b(2) only, not on c3).
struct MlpCalibration {
  double phi_mlp = 0;     // requested φ(2)
  double b_mlp = 0;       // the gap that gives it
  double phi_at_z2 = 0;   // φ(2) recomputed at that gap
  double wbar = 0;
};
MlpCalibration calibrate_b_mlp(double phi_mlp = 0.125, const QuadratureOptions& quad = {});

// P(c, Z) of docs/physics.md (6) at a solved state (z, b, wbar). c >= 1 is the physical range; for
// c < 1 the fraction is 1 by definition (no Voronoi boundary is nearer than the sphere surface).
double boundary_cdf(double c, const EosPoint& state);

struct CdfPoint {
  double c = 0;
  double p = 0;
};
struct TheoryCdf {
  double z = 0;
  double phi = 0;
  double b = 0;
  double wbar = 0;
  std::vector<CdfPoint> points;
};
// The theory curve beside a measured voronoi_cdf; every c must be finite.
TheoryCdf theory_cdf(double z, const std::vector<double>& c,
                     const AdhesiveBranchParams& params = {}, const QuadratureOptions& quad = {});

}  // namespace adh::eos
