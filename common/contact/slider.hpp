#pragma once
// The spring-dashpot-slider the tangential roles share (docs/physics.md (2.5)-(2.7)): the spring
// integrates its rate, the load is -k ξ - η rate, and a load beyond the limit is capped at it with
// the spring reset to the length that gives the capped load (so unloading starts from the limit).
// Sliding and rolling use the vector form, twisting the scalar one.
#include <cmath>

#include "core/vec.hpp"

namespace adh::contact {

inline Vec3 spring_dashpot_slider(Vec3& xi, const Vec3& rate, double k, double eta, double limit, double dt) {
  xi += rate * dt;
  Vec3 load = -k * xi - eta * rate;
  const double mag2 = load.squaredNorm();
  if (mag2 > limit * limit) {
    load *= limit / std::sqrt(mag2);
    xi = k > 0.0 ? Vec3((load + eta * rate) * (-1.0 / k)) : Vec3::Zero();
  }
  return load;
}

inline double spring_dashpot_slider(double& xi, double rate, double k, double eta, double limit, double dt) {
  xi += rate * dt;
  double load = -k * xi - eta * rate;
  if (std::abs(load) > limit) {
    load = std::copysign(limit, load);
    xi = k > 0.0 ? -(load + eta * rate) / k : 0.0;
  }
  return load;
}

}  // namespace adh::contact
