#pragma once
// When a deposition's φ and Z can be read off its bed at all, docs/physics.md (5.1): the spheres
// must have formed a bed (a slab of a few chains, φ far below the loosest packing, is no packing),
// and the slab must hold enough spheres that their count alone does not move Z by more than the
// preset's stated bound. Judged after the run on the bed, predicted before it from the count and the
// box. The count also gives a single run's statistical error of φ, calibrated on the campaign's seed
// pairs (kPhiScatterLoose, kPhiScatterDense).
#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>

#include "analysis/packing.hpp"
#include "scene/fidelity.hpp"

namespace adh::scene {

inline constexpr double kLoosestPackingPhi = 0.125;  // the maximal loose packing (Z = 2, φ = 1/8)
inline constexpr double kMinBedPhi = 0.05;           // below this the slab holds chains, not a bed
inline constexpr double kAssumedZSpread = 1.0;       // the spread of z over a loose bed, for the prediction
// The seed-to-seed SD of φ over φ/√n_slab, measured on 86 seed pairs of the campaign (1000 spheres,
// 420-790 in the slab): 1.03 and 0.88 (rms) for beds below φ 0.25 and 0.25-0.4, 0.18 above 0.4.
inline constexpr double kPhiScatterLoose = 1.0;
inline constexpr double kPhiScatterDense = 0.25;
inline constexpr double kDensePhi = 0.4;

struct Measurability {
  bool valid = true;
  std::string reason;
  double phi_count_error = 0;  // the seed scatter of φ the slab's count predicts: c(φ) φ / √n
  double z_count_error = 0;    // the spread of z over the slab / √n
};

// The measured bed against the bounds (the preset's, also when knobs were set by hand).
Measurability judge_measured_bed(const analysis::PackingResult& bed, const ErrorBound& bound);

// Before the run: whether even the loosest bed these spheres can form (φ = 1/8) leaves enough of
// them in the slab for Z; {"valid", "reason", "loosest_bed_height_radii", "max_slab_spheres",
// "slab_spheres_needed"}.
nlohmann::json predicted_measurability_json(std::size_t count, double box_side_radii, const ErrorBound& bound);

}  // namespace adh::scene
