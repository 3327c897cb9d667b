#pragma once
// Sliding spring-dashpot-slider, docs/physics.md (2.5): k_T = 8 G a, η_T = η_N,
// limit F_s,crit = μ_f |F_ne + 2 F_C|. Torque on i: -l_i n × F_s with the lever to the contact
// plane l_i = r_i - δ/2 (docs/physics.md (2.5)), used in the slip velocity too.
#include <cmath>

#include "contact/role_kit.hpp"
#include "contact/slider.hpp"
#include "core/vec.hpp"

namespace adh::contact {

struct SlidingRole {
  double shear_modulus_Pa = 0;  // G (effective)
  double friction_coefficient = 0;

  template <class S>
  S stiffness(S contact_radius_m) const {
    return 8.0 * shear_modulus_Pa * contact_radius_m;
  }
  // |F_ne + 2 F_C| with the pull-off force of the limits (the original one under reduction, (7)).
  template <class S>
  S limit(S normal_elastic_N, double limit_pull_off_N) const {
    using std::abs;
    return friction_coefficient * abs(normal_elastic_N + 2.0 * limit_pull_off_N);
  }

  // Integrates ξ_s by v_s dt, returns F_s on i; on yield caps F_s and resets ξ_s to match it.
  template <class V, class S>
  V force(V& xi, const V& slip_m_s, S k, S eta, S limit_N, double dt) const {
    return spring_dashpot_slider(xi, slip_m_s, k, eta, limit_N, dt);
  }
};

namespace roles {
// Sliding friction: the force in the contact plane and its torques about the two centres.
struct Sliding {
  static constexpr const char* kName = "sliding";
  static constexpr bool kNeedsSlidingLimit = true;
  static constexpr bool kVectorSpring = true;
  static bool chosen(const ModelFlags& f) { return f.sliding; }
  template <class H>
  static auto* vector_spring(H& h) {
    return &h.sliding_m;
  }
  template <class Pair, class State, class Load>
  [[gnu::always_inline]] static void apply(const Pair& c, const State& s, Load& load) {
    using V = typename State::Vector;
    const V& n = s.k.normal;
    const V slip = s.k.velocity_m_s - s.normal_speed_m_s * n - s.k.spin_lever_m_s.cross(n);
    const V fs = c.sliding.force(s.h.sliding_m, slip, s.tangential_stiffness_N_m, s.eta, s.sliding_limit_N, s.dt_s);
    load.force_i += fs;
    const V arm = n.cross(fs);
    load.torque_i -= s.k.lever_i_m * arm;
    load.torque_j -= s.k.lever_j_m * arm;
  }
};
}  // namespace roles

}  // namespace adh::contact
