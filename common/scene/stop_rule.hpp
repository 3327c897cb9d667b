#pragma once
// The deposition's stop rule (docs/physics.md (4.5)): when the structure rule may watch the bed, and
// the energy rule's bound for a bed held together by its weight alone.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "contact/normal_hertz.hpp"
#include "core/vec.hpp"

namespace adh::scene {

struct StructureWatchable {
  bool watchable = false;
  std::size_t flyers = 0;  // spheres outside the bed (not joined to the floor by bonded contacts)
};

// The rule watches a bed that holds every sphere, or all but at most `max_flyers` spheres in flight
// whose centres are all above the bed's top (the height below which 95 % of centres lie). What is
// measured lies in the slab 5 r_p below that top, so such flyers cannot change it until they land,
// and a landing on the top is outside the slab. Without this, one cluster drifting above a bed at
// rest (1 µm, Ad 0.1: four spheres at 0.1 m/s, 5 r_p over the surface, for 0.8 ms) kept a finished
// bed from ever being judged. A sphere outside the bed below that top (a contact that opened inside
// a bed still moving) means the bed is not one network yet, and the rule waits.
inline StructureWatchable structure_watchable(std::span<const std::uint8_t> in_bed, std::span<const Vec3> position_m,
                                              double bed_top_m, std::size_t max_flyers) {
  StructureWatchable w;
  for (std::size_t i = 0; i < in_bed.size(); ++i) {
    if (in_bed[i]) continue;
    if (++w.flyers > max_flyers || position_m[i].z() < bed_top_m) return {false, w.flyers};
  }
  w.watchable = true;
  return w;
}

// How far, as a fraction of the overlap a sphere's weight presses into a contact, a bed without
// adhesion may still vibrate when the energy rule calls it at rest.
inline constexpr double kWeightRestAmplitudeFraction = 0.3;

// The energy rule's bound, per sphere, for a bed without adhesion under gravity (docs/physics.md
// (4.5)). Its contacts exist only while they overlap, and the overlap a sphere's weight m g presses
// into one, δ_w = (m g / K)^(2/3) (Hertz, F = K δ^(3/2)), is tiny: 2e-7 r_p for 5 µm spheres. A bed
// whose spheres still move by more than that opens and closes its contacts as it rings, and Z counted
// from overlaps is a moment of that chatter: a frictionless bed stopped at 1e-7 of its arrivals'
// energy, moving by ~9 δ_w, counted Z = 5.3, and the same bed at rest below this bound counts 6.0.
// The contact's angular frequency at δ_w is ω = √(k / m*) with k = dF/dδ = (3/2) K √δ_w, a sphere
// of speed v moves by v / ω, so the bound is ½ m (ε ω δ_w)².
inline double weight_rest_energy_J(const contact::HertzNormal& hertz, double pair_mass_kg, double sphere_mass_kg,
                                   double gravity_m_s2, double amplitude_fraction = kWeightRestAmplitudeFraction) {
  const double weight_overlap_m = std::cbrt(std::pow(sphere_mass_kg * gravity_m_s2 / hertz.stiffness_N_m32, 2));
  const double stiffness_N_m = 1.5 * hertz.stiffness_N_m32 * std::sqrt(weight_overlap_m);
  const double speed_m_s = amplitude_fraction * std::sqrt(stiffness_N_m / pair_mass_kg) * weight_overlap_m;
  return 0.5 * sphere_mass_kg * speed_m_s * speed_m_s;
}

}  // namespace adh::scene
