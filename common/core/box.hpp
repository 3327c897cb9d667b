#pragma once
// Square box periodic in x and y over [0, L), floor at z = 0, open top (docs/physics.md (2.9), (4)).
#include <cmath>

#include "core/vec.hpp"

namespace adh {

struct Box {
  double side_m = 0.0;  // L; 0 means no periodicity (an unbounded validation scene)

  bool periodic() const noexcept { return side_m > 0.0; }

  double wrap_coordinate(double x) const noexcept {
    if (!periodic() || (x >= 0.0 && x < side_m)) return x;  // the common case, without a division
    x -= side_m * std::floor(x / side_m);
    return x >= side_m ? x - side_m : x;  // floor() may round a tiny negative up to L
  }

  void wrap(Vec3& r) const noexcept {
    r.x() = wrap_coordinate(r.x());
    r.y() = wrap_coordinate(r.y());
  }

  // Minimum-image separation; valid while L exceeds twice the interaction cutoff.
  Vec3 separation(const Vec3& a, const Vec3& b) const noexcept {
    Vec3 d = a - b;
    if (periodic()) {
      d.x() -= side_m * std::nearbyint(d.x() / side_m);
      d.y() -= side_m * std::nearbyint(d.y() / side_m);
    }
    return d;
  }
};

}  // namespace adh
