#pragma once
// JKR elastic-adhesive normal force with Marshall's hysteresis, MODEL.md (2.1)-(2.3).
// Stateless: the contact radius follows from the overlap alone on the stable branch.
#include <cmath>

#include "contact/material.hpp"
#include "core/units.hpp"

namespace adh::contact {

// JKR scales of one pair type, MODEL.md (2.1).
struct JkrScales {
  double pull_off_force_N = 0;     // F_C = 1.5 π w R
  double zero_load_radius_m = 0;   // a0 = (9 π γ R² / E)^(1/3), γ = w/2
  double critical_overlap_m = 0;   // δ_C = a0² / (2·6^(1/3) R)
};

JkrScales jkr_scales(const PairGeometry& g, double work_of_adhesion_J_m2);

// A = a/a0 on the stable branch from δ/δ_C ∈ [-1, ∞), closed-form quartic root (Ferrari).
double jkr_contact_ratio(double overlap_ratio);
// The same by Newton iteration on s = √A (a reference for the closed form; slower).
double jkr_contact_ratio_newton(double overlap_ratio);

// MODEL.md (2.2): F/F_C and δ/δ_C as functions of A.
inline double jkr_force_ratio(double A) { return 4.0 * A * A * A - 4.0 * A * std::sqrt(A); }
inline double jkr_overlap_ratio(double A) { return kCbrt6 * (2.0 * A * A - 4.0 / 3.0 * std::sqrt(A)); }

struct NormalEval {
  double force_N;           // F_ne, repulsive positive
  double contact_radius_m;  // a
};

// The JKR role. Contact is made at δ ≥ 0 (the force jumps to -8/9 F_C) and kept while
// δ ≥ -δ_C: Marshall's rule, not LAMMPS's break at maximum tension, MODEL.md (2.3).
struct JkrNormal {
  JkrScales s;

  bool makes_contact(double overlap_m) const { return overlap_m >= 0.0; }
  bool breaks_contact(double overlap_m) const { return overlap_m < -s.critical_overlap_m; }
  NormalEval evaluate(double overlap_m) const {
    const double A = jkr_contact_ratio(overlap_m / s.critical_overlap_m);
    return {s.pull_off_force_N * jkr_force_ratio(A), A * s.zero_load_radius_m};
  }
};

}  // namespace adh::contact
