#pragma once
// Four contacts evaluated at once. The force loop runs the contact roles' formulas on `Lanes`, a
// pack of four doubles (std::experimental::simd, one AVX2 register where the machine has one),
// and `LaneVec3`, three such packs (x, y and z of four contacts). The same formula source serves
// one contact (double, Vec3) and four: branches become `select` and `any`, and the math functions
// are found by argument-dependent lookup (std::sqrt for a double, the pack's own for Lanes).
// docs/performance.md says what it buys and why.
#include <cstddef>
#include <experimental/simd>
#include <utility>

#include "core/vec.hpp"

namespace adh {

using Lanes = std::experimental::fixed_size_simd<double, 4>;
using LaneMask = Lanes::mask_type;
inline constexpr std::size_t kLanes = Lanes::size();

inline Lanes load_lanes(const double* p) { return Lanes(p, std::experimental::element_aligned); }
inline void store_lanes(const Lanes& v, double* p) { v.copy_to(p, std::experimental::element_aligned); }

// x, y and z of four vectors.
struct LaneVec3 {
  Lanes x, y, z;

  static LaneVec3 Zero() { return {Lanes(0.0), Lanes(0.0), Lanes(0.0)}; }
  Lanes dot(const LaneVec3& o) const { return x * o.x + y * o.y + z * o.z; }
  Lanes squaredNorm() const { return dot(*this); }
  LaneVec3 cross(const LaneVec3& o) const { return {y * o.z - z * o.y, z * o.x - x * o.z, x * o.y - y * o.x}; }

  LaneVec3& operator+=(const LaneVec3& o) {
    x += o.x, y += o.y, z += o.z;
    return *this;
  }
  LaneVec3& operator-=(const LaneVec3& o) {
    x -= o.x, y -= o.y, z -= o.z;
    return *this;
  }
  LaneVec3& operator*=(const Lanes& s) {
    x *= s, y *= s, z *= s;
    return *this;
  }
};

inline LaneVec3 operator+(const LaneVec3& a, const LaneVec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline LaneVec3 operator-(const LaneVec3& a, const LaneVec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline LaneVec3 operator-(const LaneVec3& a) { return {-a.x, -a.y, -a.z}; }
inline LaneVec3 operator*(const Lanes& s, const LaneVec3& a) { return {s * a.x, s * a.y, s * a.z}; }
inline LaneVec3 operator*(const LaneVec3& a, const Lanes& s) { return {a.x * s, a.y * s, a.z * s}; }

// The number type of a vector type: double for Vec3, Lanes for LaneVec3.
template <class V>
using ScalarOf = decltype(std::declval<const V&>().squaredNorm());

// Branches of a formula written once for one contact and for four: `any` is whether the branch
// is taken anywhere, `select(m, a, b)` is a where m holds, b elsewhere.
inline bool any(bool m) { return m; }
inline bool any(const LaneMask& m) { return std::experimental::any_of(m); }
inline double select(bool m, double a, double b) { return m ? a : b; }
inline Vec3 select(bool m, const Vec3& a, const Vec3& b) { return m ? a : b; }
inline Lanes select(const LaneMask& m, const Lanes& a, Lanes b) {
#if defined(__clang__)
  // Clang 14 compiles libstdc++'s where() assignment to nothing (every lane keeps its old value),
  // so under clang (the sanitizer and fuzzing build) the lanes are chosen one by one.
  return Lanes([&](auto l) { return m[l] ? a[l] : b[l]; });
#else
  std::experimental::where(m, b) = a;
  return b;
#endif
}
inline LaneVec3 select(const LaneMask& m, const LaneVec3& a, const LaneVec3& b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}

}  // namespace adh
