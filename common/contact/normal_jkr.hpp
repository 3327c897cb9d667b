#pragma once
// JKR elastic-adhesive normal force with Marshall's hysteresis, docs/physics.md (2.1)-(2.3).
// Stateless: the contact radius follows from the overlap alone on the stable branch.
#include <cmath>

#include "contact/material.hpp"
#include "contact/role_kit.hpp"
#include "core/units.hpp"

namespace adh::contact {

// JKR scales of one pair type, docs/physics.md (2.1).
struct JkrScales {
  double pull_off_force_N = 0;     // F_C = 1.5 π w R
  double zero_load_radius_m = 0;   // a0 = (9 π γ R² / E)^(1/3), γ = w/2
  double critical_overlap_m = 0;   // δ_C = a0² / (2·6^(1/3) R)
  double sqrt_zero_load_radius = 0;  // √a0
  double inv_critical_overlap = 0;   // 1/δ_C, so the contact loop multiplies instead of dividing
};

JkrScales jkr_scales(const PairGeometry& g, double work_of_adhesion_J_m2);

// A = a/a0 on the stable branch from δ/δ_C ∈ [-1, ∞), closed-form quartic root (Ferrari).
double jkr_contact_ratio(double overlap_ratio);
// The same by Newton iteration on s = √A (a reference for the closed form; slower).
double jkr_contact_ratio_newton(double overlap_ratio);

// docs/physics.md (2.2): F/F_C and δ/δ_C as functions of A.
inline double jkr_force_ratio(double A) { return 4.0 * A * A * A - 4.0 * A * std::sqrt(A); }
inline double jkr_overlap_ratio(double A) { return kCbrt6 * (2.0 * A * A - 4.0 / 3.0 * std::sqrt(A)); }

// The warm iteration's bounds: it runs only above kJkrHalleyFloor (above separation's
// s = 6^(-1/3) = 0.5503), and stops once a Halley step is below kJkrLastStep of s (a Newton
// step, taken where Halley's would be unsafe, below kJkrLastNewtonStep).
inline constexpr double kJkrHalleyFloor = 0.6;
inline constexpr double kJkrLastStep = 4e-6;
inline constexpr double kJkrLastNewtonStep = 3e-8;

// s = √A warm-started from the previous step's root: overlaps change little per step, so Halley's
// iteration on f(s) = 2s⁴ - (4/3)s - q (f' = 8s³ - 4/3, f'' = 24s²; cubic convergence, one
// division an iteration like Newton's) reaches round-off in one iteration for a bed at rest and
// in two or three during an impact, without the cube root of the closed form. After a step h the
// error is below C h³ with C < 140 for s > 0.6, so a step below 4e-6 s leaves the root within
// 1e-14 s and the loop stops there rather than spending a division to confirm it (far from the
// root near the floor Halley's factor can vanish; there a Newton step is taken). Near separation
// (s < 0.6, where f' → 0) and on a cold start (hint 0) it falls back to the closed form. The hint
// is updated to the new root.
//
// With `s_trend`, the root's change over the last step, the iteration starts from the hint moved
// on by that change (the overlap of a contact moves smoothly from step to step): in a deposition
// three contacts in four took two iterations from the hint alone and take one from the
// extrapolated start. The trend is updated too, and zero where the closed form was used.
inline double jkr_sqrt_contact_ratio_warm(double overlap_ratio, double& s_hint, double& s_trend) {
  if (s_hint > kJkrHalleyFloor) {
    const double q = std::max(overlap_ratio, -1.0) * kInvCbrt6;
    const double start = s_hint + s_trend;
    double s = start > kJkrHalleyFloor ? start : s_hint;
    for (int it = 0; it < 4; ++it) {
      const double s2 = s * s;
      const double f = 2.0 * s2 * s2 - 4.0 / 3.0 * s - q;
      const double fp = 8.0 * s2 * s - 4.0 / 3.0;
      const double fp2 = fp * fp, halley = fp2 - 12.0 * s2 * f;  // f'² - f f''/2
      // Halley's step is Newton's f/f' over (1 - f f''/(2f'²)); far from the root near the floor
      // that factor goes to zero or below, and Newton's step is the safe one.
      const bool use_halley = halley > 0.5 * fp2;
      const double step = use_halley ? f * fp / halley : f / fp;
      s -= step;
      if (!(s > kJkrHalleyFloor)) break;  // left the range where the iteration is safe (or NaN)
      // After a Newton step the error is below 11 h², so it has to be smaller to stop.
      if (std::abs(step) <= (use_halley ? kJkrLastStep : kJkrLastNewtonStep) * s) {
        s_trend = s - s_hint;
        s_hint = s;
        return s;
      }
    }
  }
  s_trend = 0.0;
  s_hint = std::sqrt(jkr_contact_ratio(overlap_ratio));
  return s_hint;
}

// Four contacts' roots at once: each lane takes the turns the one-contact iteration above takes
// and stops where it would (one division a turn for all four); a lane that leaves the safe range
// or does not settle in four turns takes the closed form, as there.
inline Lanes jkr_sqrt_contact_ratio_warm(const Lanes& overlap_ratio, Lanes& s_hint, Lanes& s_trend) {
  const Lanes q = std::experimental::max(overlap_ratio, Lanes(-1.0)) * kInvCbrt6;
  const Lanes start = s_hint + s_trend;
  Lanes s = select(start > kJkrHalleyFloor, start, s_hint);
  LaneMask running = s_hint > kJkrHalleyFloor, settled(false);
  for (int it = 0; it < 4 && any(running); ++it) {
    const Lanes s2 = s * s;
    const Lanes f = 2.0 * s2 * s2 - 4.0 / 3.0 * s - q;
    const Lanes fp = 8.0 * s2 * s - 4.0 / 3.0;
    const Lanes fp2 = fp * fp, halley = fp2 - 12.0 * s2 * f;
    const LaneMask use_halley = halley > 0.5 * fp2;
    // f f' / halley or f / f': one division (f times 1 is f).
    const Lanes step = f * select(use_halley, fp, Lanes(1.0)) / select(use_halley, halley, fp);
    s = select(running, Lanes(s - step), s);
    const LaneMask in_range = s > kJkrHalleyFloor;
    const Lanes last = select(use_halley, Lanes(kJkrLastStep), Lanes(kJkrLastNewtonStep));
    const LaneMask now = running && in_range && std::experimental::abs(step) <= last * s;
    settled = settled || now;
    running = running && in_range && !now;
  }
  s_trend = select(settled, Lanes(s - s_hint), s_trend);
  s_hint = select(settled, s, s_hint);
  if (!std::experimental::all_of(settled)) {
    for (std::size_t l = 0; l < kLanes; ++l) {
      if (settled[l]) continue;
      s_trend[l] = 0.0;
      s_hint[l] = std::sqrt(jkr_contact_ratio(overlap_ratio[l]));
    }
  }
  return s_hint;
}

inline double jkr_sqrt_contact_ratio_warm(double overlap_ratio, double& s_hint) {
  double trend = 0.0;
  return jkr_sqrt_contact_ratio_warm(overlap_ratio, s_hint, trend);
}

inline double jkr_contact_ratio_warm(double overlap_ratio, double& s_hint) {
  const double s = jkr_sqrt_contact_ratio_warm(overlap_ratio, s_hint);
  return s * s;
}

// The JKR role. Contact is made at δ ≥ 0 (the force jumps to -8/9 F_C) and kept while
// δ ≥ -δ_C: Marshall's rule, not LAMMPS's break at maximum tension, docs/physics.md (2.3).
struct JkrNormal {
  JkrScales s;

  bool makes_contact(double overlap_m) const { return overlap_m >= 0.0; }
  bool breaks_contact(double overlap_m) const { return overlap_m < -s.critical_overlap_m; }
  NormalEval evaluate(double overlap_m) const {
    return from_root(std::sqrt(jkr_contact_ratio(overlap_m / s.critical_overlap_m)));
  }
  // The engine's path: from the contact's last root and its trend (ContactHistory::jkr_root).
  // One contact (double) or four (Lanes).
  template <class S>
  NormalEvalOf<S> evaluate(S overlap_m, S& root_hint, S& root_trend) const {
    return from_root(jkr_sqrt_contact_ratio_warm(overlap_m * s.inv_critical_overlap, root_hint, root_trend));
  }
  // docs/physics.md (2.2) from s = √A: F/F_C = 4A³ - 4A s, a = A a0, √a = s √a0, with no root taken.
  template <class S>
  NormalEvalOf<S> from_root(S root) const {
    const S A = root * root;
    return {s.pull_off_force_N * (4.0 * A * A * A - 4.0 * A * root), A * s.zero_load_radius_m,
            root * s.sqrt_zero_load_radius};
  }
};

namespace roles {
// The normal slot's adhesive choice: the force from the contact's warm-started JKR root.
struct Jkr {
  static constexpr const char* kName = "jkr";
  static bool chosen(const ModelFlags& f) { return f.adhesion && f.normal == kName; }
  template <class Pair>
  static bool makes_contact(const Pair& c, double overlap_m) {
    return c.jkr.makes_contact(overlap_m);
  }
  template <class Pair>
  static bool breaks_contact(const Pair& c, double overlap_m) {
    return c.jkr.breaks_contact(overlap_m);
  }
  template <class Pair, class H, class S>
  static NormalEvalOf<S> evaluate(const Pair& c, H& h, S overlap_m) {
    return c.jkr.evaluate(overlap_m, h.jkr_root, h.jkr_root_trend);
  }
};
}  // namespace roles

}  // namespace adh::contact
