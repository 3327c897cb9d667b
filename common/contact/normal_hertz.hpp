#pragma once
// Hertz normal force for a scene without adhesion: F = (4/3) E √R δ^(3/2), a = √(R δ).
// Contact exists only while δ > 0 (no neck, no hysteresis).
#include <cmath>

#include "contact/material.hpp"
#include "contact/normal_jkr.hpp"

namespace adh::contact {

struct HertzNormal {
  double radius_m = 0;
  double stiffness_N_m32 = 0;  // (4/3) E √R

  static HertzNormal from(const PairGeometry& g) {
    return {g.radius_m, 4.0 / 3.0 * g.modulus_Pa * std::sqrt(g.radius_m)};
  }
  bool makes_contact(double overlap_m) const { return overlap_m > 0.0; }
  bool breaks_contact(double overlap_m) const { return overlap_m <= 0.0; }
  template <class S>
  NormalEvalOf<S> evaluate(S overlap_m) const {
    using std::max;
    using std::sqrt;
    const S root = sqrt(max(overlap_m, S(0.0)));
    const S a = std::sqrt(radius_m) * root;
    return {stiffness_N_m32 * overlap_m * root, a, sqrt(a)};
  }
};

namespace roles {
// The normal slot's choice without adhesion.
struct Hertz {
  static constexpr const char* kName = "hertz";
  static bool chosen(const ModelFlags& f) { return !f.adhesion || f.normal == kName; }
  template <class Pair>
  static bool makes_contact(const Pair& c, double overlap_m) {
    return c.hertz.makes_contact(overlap_m);
  }
  template <class Pair>
  static bool breaks_contact(const Pair& c, double overlap_m) {
    return c.hertz.breaks_contact(overlap_m);
  }
  template <class Pair, class H, class S>
  static NormalEvalOf<S> evaluate(const Pair& c, H&, S overlap_m) {
    return c.hertz.evaluate(overlap_m);
  }
};
}  // namespace roles

}  // namespace adh::contact
