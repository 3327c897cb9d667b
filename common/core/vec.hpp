#pragma once
// The engine's 3-vector is Eigen's fixed-size Vector3d: value semantics, no heap, vectorised.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace adh {
using Vec3 = Eigen::Vector3d;
}  // namespace adh
