#pragma once
// What a contact role is handed, and the pieces roles are composed from. A role is a small type
// of static functions (the policy) over the coefficients `compose` derived for it: the kernel
// (contact_kernel.hpp) is instantiated with one policy per slot of the role list (role_list.hpp),
// `Off<Role>` where a role is absent, so an absent role's code is not in the loop at all.
#include "contact/history.hpp"
#include "core/vec.hpp"

namespace adh::contact {

// The roles a scene asks for (the spec's `model` switches). The normal slot's choice is made from
// them too: JKR with adhesion, Hertz without.
struct ModelFlags {
  bool adhesion = true;
  bool damping = true;
  bool sliding = true;
  bool twisting = true;
  bool rolling = true;
  friend bool operator==(const ModelFlags&, const ModelFlags&) = default;
};

// The normal role's result at one overlap.
struct NormalEval {
  double force_N;              // F_ne, repulsive positive
  double contact_radius_m;     // a
  double sqrt_contact_radius;  // √a (m^1/2), for the a^(1/2) and a^(3/2) laws of damping and rolling
};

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

// What a load role (after the normal and the damping slots) sees of a contact that exists this
// step. The tangential stiffness and the sliding limit are the sliding law's (docs/physics.md
// (2.5)); they are computed once per contact, and only where a role in the kernel declares
// kNeedsSlidingLimit (twisting takes them even with sliding off).
struct ContactState {
  const PairKinematics& k;
  ContactHistory& h;
  const NormalEval& ne;
  double normal_speed_m_s;     // v_n = (v_i - v_j)·n
  double eta;                  // η_N = η_T of the damping slot (0 with it off)
  double dt_s;
  double tangential_stiffness_N_m = 0;  // k_T = 8 G a
  double sliding_limit_N = 0;           // μ_f |F_ne + 2 F_C|
};

// A role that is off: chosen exactly when its role is not, and does nothing. Every hook a slot
// may call is here, so any slot can be switched off.
template <class Role>
struct Off {
  static constexpr const char* kName = "off";
  static constexpr bool kNeedsSlidingLimit = false;
  static constexpr bool kVectorSpring = false;
  static bool chosen(const ModelFlags& f) { return !Role::chosen(f); }
  template <class Pair>
  static double eta(const Pair&, const NormalEval&) {
    return 0.0;
  }
  static Vec3* vector_spring(ContactHistory&) { return nullptr; }
  template <class Pair>
  static void apply(const Pair&, const ContactState&, PairLoad&) {}
};

}  // namespace adh::contact
