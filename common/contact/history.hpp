#pragma once
// Per-contact history, docs/physics.md (2.8): displacements, not forces, so that the stiffnesses can
// follow a(δ) from step to step.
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
// so a contact that turns as a whole carries its stored displacement with it (2.8).
inline void project_keep_length(Vec3& xi, const Vec3& n) {
  const double len2 = xi.squaredNorm();
  if (len2 == 0.0) return;
  xi -= xi.dot(n) * n;
  const double proj2 = xi.squaredNorm();
  if (proj2 > 0.0) xi *= std::sqrt(len2 / proj2);
}

// Both tangential springs of a contact rotated at once, the same result as two calls of
// project_keep_length to round-off: the two length ratios share one division and their square
// roots one two-lane instruction (roots and divisions are what a contact's time goes to).
inline void project_keep_length(Vec3& a, Vec3& b, const Vec3& n) {
  const double len2_a = a.squaredNorm(), len2_b = b.squaredNorm();
  a -= a.dot(n) * n;
  b -= b.dot(n) * n;
  const double proj2_a = a.squaredNorm(), proj2_b = b.squaredNorm();
  const double product = proj2_a * proj2_b;
  // A spring at rest or along n, or lengths whose product would leave the normal range: one by one.
  if (!(product > 1e-280 && product < 1e280)) {
    if (proj2_a > 0.0) a *= std::sqrt(len2_a / proj2_a);
    if (proj2_b > 0.0) b *= std::sqrt(len2_b / proj2_b);
    return;
  }
  const double inv = 1.0 / product;
  const Eigen::Array2d scale = (Eigen::Array2d(len2_a * proj2_b, len2_b * proj2_a) * inv).sqrt();
  a *= scale[0];
  b *= scale[1];
}

}  // namespace adh::contact
