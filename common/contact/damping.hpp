#pragma once
// Normal damping from a restitution coefficient, docs/physics.md (2.4):
// F_nd = -η_N (v_ij·n), η_N = α √(m* k_N), k_N = (4/3) E a, α from Tsuji's fit of e.
#include <cmath>

#include "contact/material.hpp"
#include "contact/role_kit.hpp"

namespace adh::contact {

// Tsuji et al.'s polynomial α(e); valid for 0 < e ≤ 1 (α(1) ≈ 0 to 1e-4).
inline double tsuji_alpha(double e) {
  const double c[] = {1.2728, -4.2783, 11.087, -22.348, 27.467, -18.022, 4.8218};
  double alpha = 0.0;
  for (int k = 6; k >= 0; --k) alpha = alpha * e + c[k];
  return std::max(alpha, 0.0);
}

// Tsuji's polynomial reproduces the requested e only with η_N = α √(2 m* k_N): integrating the
// Hertz-Tsuji impact with η_N = α √(m* k_N), as the model first had it, gives e = 0.617 for a
// requested 0.5, and the α that does give e is √2 times the polynomial's at every e in [0.1, 0.9]
// (ratio² = 2.00 ± 0.01; docs/physics-notes.md). The factor 2 is kept here so that
// material.restitution means what it says; the tests measure e against the request.
inline constexpr double kTsujiMassStiffnessFactor = 2.0;

// The factor under the root for each damping form (material.hpp): 2 calibrated, 1 Marshall's literal.
inline double mass_stiffness_factor(DampingForm form) {
  return form == DampingForm::marshall ? 1.0 : kTsujiMassStiffnessFactor;
}

// η_N = α √(2 m* k_N) with k_N = (4/3) E a, docs/physics.md (2.4), is α √(2 m* (4/3) E) · √a: the factor in
// front of √a is derived once, and the engine hands in √a from the normal role (no root per contact).
struct NormalDamping {
  double alpha = 0;                // α
  double eta_per_sqrt_radius = 0;  // α √(2 m* (4/3) E), E effective (possibly reduced), m* the pair's

  static NormalDamping from(double alpha, double mass_kg, double modulus_Pa,
                            DampingForm form = DampingForm::calibrated) {
    return {alpha, alpha * std::sqrt(mass_stiffness_factor(form) * mass_kg * 4.0 / 3.0 * modulus_Pa)};
  }

  // η_N for a contact of radius a, from √a; shared with the tangential roles (η_T = η_N).
  template <class S>
  S coefficient_from_sqrt_radius(S sqrt_contact_radius) const {
    return eta_per_sqrt_radius * sqrt_contact_radius;
  }
};

namespace roles {
// The damping slot: η_N of the contact, which the tangential roles share as η_T.
struct Damping {
  static constexpr const char* kName = "damping";
  static bool chosen(const ModelFlags& f) { return f.damping; }
  template <class Pair, class S>
  static S eta(const Pair& c, const NormalEvalOf<S>& ne) {
    return c.damping.coefficient_from_sqrt_radius(ne.sqrt_contact_radius);
  }
};
}  // namespace roles

}  // namespace adh::contact
