#include "scene/fidelity.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace adh::scene {


// [project] choices justified by the trade table of docs/fidelity.md (which has their history):
// `standard` is full stiffness with the adaptive step, because every stiffness reduction shifted Z
// by -0.2 to -0.4 in the fidelity study, at s = 2: the adaptive step's coarsest step (0.4 Δt_R,
// t_H/10, T_eq/10, each under the Verlet bound) is where it spends an insertion at high Ad, and at
// the paper's scale s = 2 kept the reference's φ and Z (Ad 3 and 50, two seeds: |Δφ| ≤ 0.003,
// |ΔZ| ≤ 0.04 in the means) at 12.7× and 4.7× fewer steps.
// `draft` reduces only as far as its speed needs: the adaptive step's coarsest rung at s = 2 twelve
// times the reference's step (at 1 µm full stiffness at Ad 3, λ 0.17 at Ad 50), never below the
// nominal 1e-2. At the paper's scale it kept the reference's φ and Z within 0.008 and 0.063 at 12.9×
// and 11.2× fewer steps, where a fixed reduction shifted Z by −0.24 at Ad 3.
PresetKnobs preset_knobs(const std::string& preset) {
  if (preset == "draft") return {1e-2, 2.0, 1e-6, true, 12.0};
  if (preset == "standard") return {1.0, 2.0, 1e-7, true};
  if (preset == "reference") return {1.0, 1.0, 1e-8, false};
  throw std::invalid_argument("unknown fidelity preset '" + preset + "'");
}

// The largest |Δφ| and |ΔZ| of each preset in docs/fidelity.md's table (12 runs each: r_p = 1 µm at
// Ad 0.3, 3, 30 and 5 µm at Ad 3, 3 seeds), rounded up. They contain the chaotic decorrelation of
// one seed (|Δφ| ≈ the seed scatter even at converged Δt) and, where `draft`'s speed rule reduces
// (Ad 30 at 1 µm: λ 0.28), a shift of Z by about -0.2.
ErrorBound preset_error_bound(const std::string& preset) {
  if (preset == "draft") return {0.02, 0.3};
  if (preset == "standard") return {0.02, 0.25};
  if (preset == "reference") return {0.025, 0.2};
  throw std::invalid_argument("unknown fidelity preset '" + preset + "'");
}

double guarded_reduction(double nominal_lambda, const ContactScale& full) {
  const double for_a0 = std::pow(full.a0_over_R / kPresetMaxA0OverR, 5.0);
  const double max_overlap_over_R = kPresetMaxImpactContactRadiusOverR * kPresetMaxImpactContactRadiusOverR;
  const double for_impact = std::pow(full.impact_overlap_over_R / max_overlap_over_R, 2.5);
  return std::clamp(std::max({nominal_lambda, for_a0, for_impact}), 0.0, 1.0);
}

}  // namespace adh::scene
