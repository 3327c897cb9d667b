#pragma once
// Twisting spring-dashpot-slider, docs/physics.md (2.6): k_Q = k_T a²/2, η_Q = η_T a²/2,
// limit M_t,crit = 3π a F_s,crit / 16 (the paper's value, not LAMMPS's 2a/3). Under stiffness
// reduction the limit takes the original contact radius, a_orig = a · limit_radius_scale (docs/
// physics-notes.md, "Stiffness reduction"): with the reduced a it would be inflated by λ^(-1/5).
#include <cmath>

#include "contact/role_kit.hpp"
#include "contact/slider.hpp"

namespace adh::contact {

struct TwistingRole {
  // a_orig / a at the same state of the contact: a0 / a0_r under adhesion, λ^(1/3) for Hertz (the
  // same force); 1 at full stiffness. Derived once by compose.
  double limit_radius_scale = 1.0;

  // Integrates θ_t by Ω_t dt and returns the twisting moment on i along n.
  template <class S>
  S moment(S& theta, S twist_rate_rad_s, S k_T, S eta_T, S a_m, S sliding_limit_N, double dt) const {
    const S kq = 0.5 * k_T * a_m * a_m;
    const S eq = 0.5 * eta_T * a_m * a_m;
    const S limit = 3.0 * 3.14159265358979323846 * limit_radius_scale * a_m * sliding_limit_N / 16.0;
    return spring_dashpot_slider_about_n(theta, twist_rate_rad_s, kq, eq, limit, dt);
  }
};

namespace roles {
// Twisting resistance: a moment along n, with the sliding law's stiffness and limit.
struct Twisting {
  static constexpr const char* kName = "twisting";
  static constexpr bool kNeedsSlidingLimit = true;
  static constexpr bool kVectorSpring = false;
  static bool chosen(const ModelFlags& f) { return f.twisting; }
  template <class H>
  static void* vector_spring(H&) {
    return nullptr;
  }
  template <class Pair, class State, class Load>
  [[gnu::always_inline]] static void apply(const Pair& c, const State& s, Load& load) {
    using V = typename State::Vector;
    using S = typename State::Scalar;
    const V& n = s.k.normal;
    const S twist_rate = s.k.spin_rel_rad_s.dot(n);
    const S mt = c.twisting.moment(s.h.twist_rad, twist_rate, s.tangential_stiffness_N_m, s.eta,
                                        s.ne.contact_radius_m, s.sliding_limit_N, s.dt_s);
    load.torque_i += mt * n;
    load.torque_j -= mt * n;
  }
};
}  // namespace roles

}  // namespace adh::contact
