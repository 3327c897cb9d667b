#pragma once
// Physical constants and small numeric helpers. SI units throughout the engine (docs/physics.md (1)).
#include <cmath>
#include <numbers>

namespace adh {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kGravity_m_s2 = 9.81;  // g, docs/physics.md (4.4)

// 6^(1/3) appears throughout the JKR law, docs/physics.md (2.1)-(2.2).
inline const double kCbrt6 = std::cbrt(6.0);
inline const double kInvCbrt6 = 1.0 / kCbrt6;  // so the contact loop multiplies instead of dividing

inline constexpr double sphere_volume(double radius) { return 4.0 / 3.0 * kPi * radius * radius * radius; }

}  // namespace adh
