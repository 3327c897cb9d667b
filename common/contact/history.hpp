#pragma once
// Per-contact history, MODEL.md (2.8): displacements, not forces, so that the stiffnesses can
// follow a(δ) from step to step.
#include "core/vec.hpp"

namespace adh::contact {

struct ContactHistory {
  bool bonded = false;
  Vec3 sliding_m = Vec3::Zero();  // ξ_s
  Vec3 rolling_m = Vec3::Zero();  // ξ_R
  double twist_rad = 0.0;         // θ_t
  double jkr_root = 0.0;          // √(a/a0) of the last step: warm start of the JKR inversion

  void reset() { *this = ContactHistory{}; }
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

}  // namespace adh::contact
