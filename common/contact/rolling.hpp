#pragma once
// Rolling spring-dashpot-slider, docs/physics.md (2.7): k_R = 4 F_C (a/a0)^(3/2), M_r = -k_R ξ_R - η_R v_L,
// yield at |ξ_R| = Θ_crit R, i.e. M_r,crit = k_R Θ_crit R. The torque on i is n × M_r
// (= R n × F_eq with F_eq = M_r / R) and the opposite on j.
#include <cmath>

#include "contact/role_kit.hpp"
#include "contact/slider.hpp"
#include "core/vec.hpp"

namespace adh::contact {

struct RollingRole {
  double limit_pull_off_N = 0;      // F_C of the limits (original under stiffness reduction)
  double zero_load_radius_m = 0;    // a0 of the contact law in use
  double critical_angle_rad = 0;    // Θ_crit
  double radius_m = 0;              // R
  double damping_factor = 0;        // η_R / (η_N R) [project], default 0
  double stiffness_per_a32 = 0;     // 4 F_C / a0^(3/2): k_R = this · (√a)³, derived once by compose

  void derive() { stiffness_per_a32 = 4.0 * limit_pull_off_N / (zero_load_radius_m * std::sqrt(zero_load_radius_m)); }
  template <class S>
  S stiffness_from_sqrt_radius(S sqrt_a) const {
    return stiffness_per_a32 * sqrt_a * sqrt_a * sqrt_a;
  }

  double stiffness(double a_m) const {
    const double A = a_m / zero_load_radius_m;
    return 4.0 * limit_pull_off_N * A * std::sqrt(A);
  }

  // Integrates ξ_R by v_L dt and returns M_r (a vector in the tangent plane, N·m).
  Vec3 moment(Vec3& xi, const Vec3& rolling_velocity_m_s, double a_m, double eta_N, double dt) const {
    return moment_at_stiffness(xi, rolling_velocity_m_s, stiffness(a_m), eta_N, dt);
  }
  template <class V, class S>
  V moment_at_stiffness(V& xi, const V& rolling_velocity_m_s, S k, S eta_N, double dt) const {
    return spring_dashpot_slider(xi, rolling_velocity_m_s, k, damping_factor * eta_N * radius_m,
                                 k * critical_angle_rad * radius_m, dt);
  }
};

namespace roles {
// Rolling resistance: a moment in the contact plane, equal and opposite on the two spheres.
struct Rolling {
  static constexpr const char* kName = "rolling";
  static constexpr bool kNeedsSlidingLimit = false;
  static constexpr bool kVectorSpring = true;
  static bool chosen(const ModelFlags& f) { return f.rolling; }
  template <class H>
  static auto* vector_spring(H& h) {
    return &h.rolling_m;
  }
  template <class Pair, class State, class Load>
  [[gnu::always_inline]] static void apply(const Pair& c, const State& s, Load& load) {
    using V = typename State::Vector;
    using S = typename State::Scalar;
    const V& n = s.k.normal;
    const V v_roll = S(c.rolling.radius_m) * s.k.spin_rel_rad_s.cross(n);
    const V mr = c.rolling.moment_at_stiffness(s.h.rolling_m, v_roll,
                                               c.rolling.stiffness_from_sqrt_radius(s.ne.sqrt_contact_radius), s.eta, s.dt_s);
    const V torque = n.cross(mr);
    load.torque_i += torque;
    load.torque_j -= torque;
  }
};
}  // namespace roles

}  // namespace adh::contact
