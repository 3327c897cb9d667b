#pragma once
// The spring-dashpot-slider the tangential roles share (docs/physics.md (2.5)-(2.7)): the spring
// integrates its rate, the load is -k ξ - η rate, and a load beyond the limit is capped at it with
// the spring reset to the length that gives the capped load (so unloading starts from the limit).
// Sliding and rolling use the vector form, twisting the scalar one.
#include <cmath>

#include "core/lanes.hpp"
#include "core/vec.hpp"

namespace adh::contact {

// Written once for one contact (V = Vec3, S = double) and for four (LaneVec3, Lanes): a branch
// is taken where any lane needs it and its result selected lane by lane (core/lanes.hpp).
template <class V, class S>
[[gnu::always_inline]] inline V spring_dashpot_slider(V& xi, const V& rate, S k, S eta, S limit, double dt) {
  using std::sqrt;
  xi += rate * dt;
  V load = -k * xi - eta * rate;
  const S mag2 = load.squaredNorm();
  const auto slips = mag2 > limit * limit;
  if (any(slips)) {
    const V capped = load * (limit / sqrt(mag2));
    const V held = select(k > 0.0, V((capped + eta * rate) * (-1.0 / k)), V::Zero());
    load = select(slips, capped, load);
    xi = select(slips, held, xi);
  }
  return load;
}

// The scalar form, for a spring about n (twisting).
template <class S>
[[gnu::always_inline]] inline S spring_dashpot_slider_about_n(S& xi, S rate, S k, S eta, S limit, double dt) {
  using std::abs;
  using std::copysign;
  xi += rate * dt;
  S load = -k * xi - eta * rate;
  const auto slips = abs(load) > limit;
  if (any(slips)) {
    const S capped = copysign(limit, load);
    const S held = select(k > 0.0, S(-(capped + eta * rate) / k), S(0.0));
    load = select(slips, capped, load);
    xi = select(slips, held, xi);
  }
  return load;
}

}  // namespace adh::contact
