#pragma once
// DMT normal force (Derjaguin, Muller & Toporov 1975), docs/physics.md (2.11): the Hertz force less
// a constant adhesive pull 2π w R while the surfaces touch, F = (4/3) E √R δ^(3/2) − 2π w R,
// a = √(R δ). The limit of stiff, small spheres (Tabor parameter ≪ 1), where the adhesive stress
// acts outside the contact and does not deform it, so there is no neck: contact exists only while
// δ > 0, as in LAMMPS's `pair granular ... dmt`.
#include <cmath>

#include "contact/material.hpp"
#include "contact/role_kit.hpp"
#include "core/units.hpp"

namespace adh::contact {

struct DmtNormal {
  double radius_m = 0;
  double stiffness_N_m32 = 0;   // (4/3) E √R
  double pull_off_force_N = 0;  // F_C = 2π w R: the force that separates the spheres
  double zero_load_radius_m = 0;  // a0 = (3π w R² / (2E))^(1/3), where the Hertz force balances the pull
  double rest_overlap_m = 0;      // δ0 = a0² / R, the overlap of a contact at zero load

  static DmtNormal from(const PairGeometry& g, double work_of_adhesion_J_m2) {
    DmtNormal d;
    const double R = g.radius_m;
    d.radius_m = R;
    d.stiffness_N_m32 = 4.0 / 3.0 * g.modulus_Pa * std::sqrt(R);
    d.pull_off_force_N = 2.0 * kPi * work_of_adhesion_J_m2 * R;
    d.zero_load_radius_m = std::cbrt(1.5 * kPi * work_of_adhesion_J_m2 * R * R / g.modulus_Pa);
    d.rest_overlap_m = d.zero_load_radius_m * d.zero_load_radius_m / R;
    return d;
  }
  bool makes_contact(double overlap_m) const { return overlap_m > 0.0; }
  bool breaks_contact(double overlap_m) const { return overlap_m <= 0.0; }
  template <class S>
  NormalEvalOf<S> evaluate(S overlap_m) const {
    using std::max;
    using std::sqrt;
    const S root = sqrt(max(overlap_m, S(0.0)));
    const S a = std::sqrt(radius_m) * root;
    return {stiffness_N_m32 * overlap_m * root - pull_off_force_N, a, sqrt(a)};
  }
};

namespace roles {
// The normal slot's adhesive choice for the DMT limit: no history, no neck.
struct Dmt {
  static constexpr const char* kName = "dmt";
  static bool chosen(const ModelFlags& f) { return f.adhesion && f.normal == kName; }
  template <class Pair>
  static bool makes_contact(const Pair& c, double overlap_m) {
    return c.dmt.makes_contact(overlap_m);
  }
  template <class Pair>
  static bool breaks_contact(const Pair& c, double overlap_m) {
    return c.dmt.breaks_contact(overlap_m);
  }
  template <class Pair, class H, class S>
  static NormalEvalOf<S> evaluate(const Pair& c, H&, S overlap_m) {
    return c.dmt.evaluate(overlap_m);
  }
};
}  // namespace roles

}  // namespace adh::contact
