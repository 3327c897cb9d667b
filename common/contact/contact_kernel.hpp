#pragma once
// The per-contact evaluator: one small template, instantiated per combination of roles, so a
// role that is off costs nothing (HOOMD's evaluator pattern). Stateless apart from the history
// it is handed. Laws: docs/physics.md (2.2)-(2.8).
#include "contact/history.hpp"
#include "contact/model.hpp"

namespace adh::contact {

// Relative kinematics of a contact, i seen from j (n points from j to i), docs/physics.md (1).
struct PairKinematics {
  Vec3 normal;            // n
  double overlap_m;       // δ = r_i + r_j - d
  Vec3 velocity_m_s;      // v_i - v_j
  Vec3 spin_lever_m_s;    // l_i Ω_i + l_j Ω_j (its cross product with n enters the slip)
  Vec3 spin_rel_rad_s;    // Ω_i - Ω_j
  double lever_i_m;       // l_i = r_i - δ/2: centre to the contact plane (r_i - δ on the floor)
  double lever_j_m;       // l_j (0 for the floor)
};

struct PairLoad {
  Vec3 force_i = Vec3::Zero();   // on i; j gets the opposite
  Vec3 torque_i = Vec3::Zero();
  Vec3 torque_j = Vec3::Zero();
  double normal_elastic_N = 0;   // F_ne (diagnostics)
  double contact_radius_m = 0;   // a
};

template <bool kAdhesion, bool kDamping, bool kSliding, bool kTwisting, bool kRolling>
struct ContactEvaluator {
  // Applies the hysteresis rule (2.3) to h, then returns true and fills `load` if the contact
  // exists after this step.
  static bool evaluate(const PairCoefficients& c, ContactHistory& h, const PairKinematics& k, double dt,
                       PairLoad& load) {
    if (!keeps_contact(c, h, k.overlap_m)) return false;
    const NormalEval ne = normal(c, h, k.overlap_m);
    carry_springs(h, k.normal);
    apply(c, h, k, ne, dt, load);
    return true;
  }

  // The hysteresis rule (2.3) on h: true if the contact exists at overlap δ after this step.
  static bool keeps_contact(const PairCoefficients& c, ContactHistory& h, double delta) {
    if (!h.bonded) {
      if (!makes_contact(c, delta)) return false;
      h.reset();
      h.bonded = true;
    } else if (breaks_contact(c, delta)) {
      h.reset();
      return false;
    }
    return true;
  }

  // The normal role at overlap δ of a contact that exists (JKR warm-started from h's root).
  static NormalEval normal(const PairCoefficients& c, ContactHistory& h, double delta) {
    return kAdhesion ? c.jkr.evaluate(delta, h.jkr_root, h.jkr_root_trend) : c.hertz.evaluate(delta);
  }

  // Turns the stored tangential springs into the plane normal to n, keeping their lengths (2.8).
  static void carry_springs(ContactHistory& h, const Vec3& n) {
    if constexpr (kSliding && kRolling) project_keep_length(h.sliding_m, h.rolling_m, n);
    else if constexpr (kSliding) project_keep_length(h.sliding_m, n);
    else if constexpr (kRolling) project_keep_length(h.rolling_m, n);
  }

  // The load of a contact that exists, from its normal role's result `ne` at k.overlap_m, with
  // its springs already carried to n.
  static void apply(const PairCoefficients& c, ContactHistory& h, const PairKinematics& k, const NormalEval& ne,
                    double dt, PairLoad& load) {
    const Vec3& n = k.normal;
    const double a = ne.contact_radius_m;
    const double vn = k.velocity_m_s.dot(n);
    const double eta = kDamping ? c.damping.coefficient_from_sqrt_radius(ne.sqrt_contact_radius) : 0.0;  // η_N = η_T, (2.4)-(2.5)

    load = PairLoad{};
    load.normal_elastic_N = ne.force_N;
    load.contact_radius_m = a;
    load.force_i = (ne.force_N - eta * vn) * n;

    if constexpr (kSliding || kTwisting) {
      const double k_t = c.sliding.stiffness(a);
      const double slide_limit = c.sliding.limit(ne.force_N, c.limit_pull_off_N);
      if constexpr (kSliding) {
        const Vec3 slip = k.velocity_m_s - vn * n - k.spin_lever_m_s.cross(n);
        const Vec3 fs = c.sliding.force(h.sliding_m, slip, k_t, eta, slide_limit, dt);
        load.force_i += fs;
        const Vec3 arm = n.cross(fs);
        load.torque_i -= k.lever_i_m * arm;
        load.torque_j -= k.lever_j_m * arm;
      }
      if constexpr (kTwisting) {
        const double twist_rate = k.spin_rel_rad_s.dot(n);
        const double mt = c.twisting.moment(h.twist_rad, twist_rate, k_t, eta, a, slide_limit, dt);
        load.torque_i += mt * n;
        load.torque_j -= mt * n;
      }
    }
    if constexpr (kRolling) {
      const Vec3 v_roll = c.rolling.radius_m * k.spin_rel_rad_s.cross(n);
      const Vec3 mr = c.rolling.moment_at_stiffness(h.rolling_m, v_roll, c.rolling.stiffness_from_sqrt_radius(ne.sqrt_contact_radius), eta, dt);
      const Vec3 torque = n.cross(mr);
      load.torque_i += torque;
      load.torque_j -= torque;
    }
  }

  static bool makes_contact(const PairCoefficients& c, double delta) {
    return kAdhesion ? c.jkr.makes_contact(delta) : c.hertz.makes_contact(delta);
  }
  static bool breaks_contact(const PairCoefficients& c, double delta) {
    return kAdhesion ? c.jkr.breaks_contact(delta) : c.hertz.breaks_contact(delta);
  }
};

}  // namespace adh::contact
