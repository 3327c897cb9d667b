#pragma once
// Per-contact history, docs/physics.md (2.8): displacements, not forces, so that the stiffnesses can
// follow a(δ) from step to step.
#include "core/lanes.hpp"
#include "core/vec.hpp"

namespace adh::contact {

// What a contact carries from step to step: its springs and the JKR warm start. Whether it exists
// (the hysteresis rule's state, (2.3)) is kept apart, so that the engine can hold the flags of its
// neighbour pairs in a compact array of their own: the pair loop reads a flag for every pair and
// the history only of pairs in contact, and the history is 72 bytes instead of 80 (a bool beside
// these doubles takes 8); at 1e5 spheres there are 300 000 of them (docs/performance.md).
struct ContactHistory {
  Vec3 sliding_m = Vec3::Zero();  // ξ_s
  Vec3 rolling_m = Vec3::Zero();  // ξ_R
  double twist_rad = 0.0;         // θ_t
  double jkr_root = 0.0;          // √(a/a0) of the last step: warm start of the JKR inversion
  double jkr_root_trend = 0.0;    // its change over the last step (the start is extrapolated)

  void reset() { *this = ContactHistory{}; }
};

// One contact's flag and history together, where there are few (the floor's, one per sphere; a
// single contact evaluated alone).
struct ContactRecord {
  bool bonded = false;
  ContactHistory history;
};

// Rotates a tangential spring into the plane normal to the current n keeping its length,
// so a contact that turns as a whole carries its stored displacement with it (2.8). One spring
// (Vec3) or four (LaneVec3, core/lanes.hpp); a spring at rest stays at rest.
template <class V>
[[gnu::always_inline]] inline void project_keep_length(V& xi, const V& n) {
  using S = ScalarOf<V>;
  using std::sqrt;
  const S len2 = xi.squaredNorm();
  xi -= V(xi.dot(n) * n);
  const S proj2 = xi.squaredNorm();
  const auto turned = proj2 > 0.0;
  if (any(turned)) xi *= select(turned, S(sqrt(len2 / proj2)), S(1.0));
}

// Both tangential springs of a contact rotated at once, the same result as two calls of
// project_keep_length to round-off: the two length ratios share one division (roots and
// divisions are what a contact's time goes to).
template <class V>
[[gnu::always_inline]] inline void project_keep_length(V& a, V& b, const V& n) {
  using S = ScalarOf<V>;
  using std::sqrt;
  const S len2_a = a.squaredNorm(), len2_b = b.squaredNorm();
  a -= V(a.dot(n) * n);
  b -= V(b.dot(n) * n);
  const S proj2_a = a.squaredNorm(), proj2_b = b.squaredNorm();
  const S product = proj2_a * proj2_b;
  const S inv = 1.0 / product;
  S scale_a = sqrt(len2_a * proj2_b * inv), scale_b = sqrt(len2_b * proj2_a * inv);
  // A spring at rest or along n, or lengths whose product would leave the normal range: one by one.
  const auto apart = !(product > 1e-280 && product < 1e280);
  if (any(apart)) {
    const auto turned_a = proj2_a > 0.0, turned_b = proj2_b > 0.0;
    scale_a = select(apart, select(turned_a, S(sqrt(len2_a / proj2_a)), S(1.0)), scale_a);
    scale_b = select(apart, select(turned_b, S(sqrt(len2_b / proj2_b)), S(1.0)), scale_b);
  }
  a *= scale_a;
  b *= scale_b;
}

}  // namespace adh::contact
