#pragma once
// When the deposition's stop rule by structure may watch the bed (docs/physics.md (4.5)).
#include <cstddef>
#include <cstdint>
#include <span>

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

}  // namespace adh::scene
