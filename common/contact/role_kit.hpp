#pragma once
// What a contact role is handed, and the pieces roles are composed from. A role is a small type
// of static functions (the policy) over the coefficients `compose` derived for it: the kernel
// (contact_kernel.hpp) is instantiated with one policy per slot of the role list (role_list.hpp),
// `Off<Role>` where a role is absent, so an absent role's code is not in the loop at all.
#include <string>

#include "contact/history.hpp"
#include "core/lanes.hpp"
#include "core/vec.hpp"

namespace adh::contact {

// The roles a scene asks for (the spec's `model` switches). The normal slot's choice is by name
// (`normal`, matched to the roles' kName), with the older switch `adhesion` kept beside it: without
// adhesion the normal force is Hertz whatever `normal` says; with it, `normal` names the adhesive
// law ("jkr" or "dmt").
struct ModelFlags {
  bool adhesion = true;
  bool damping = true;
  bool sliding = true;
  bool twisting = true;
  bool rolling = true;
  std::string normal = "jkr";
  friend bool operator==(const ModelFlags&, const ModelFlags&) = default;
};

// The types below are templates over the number type S and the vector type V: double and Vec3
// for one contact, Lanes and LaneVec3 for four at once (core/lanes.hpp); the plain names are the
// one-contact types.

// The normal role's result at one overlap.
template <class S>
struct NormalEvalOf {
  using Scalar = S;
  S force_N;              // F_ne, repulsive positive
  S contact_radius_m;     // a
  S sqrt_contact_radius;  // √a (m^1/2), for the a^(1/2) and a^(3/2) laws of damping and rolling
};
using NormalEval = NormalEvalOf<double>;

// Relative kinematics of a contact, i seen from j (n points from j to i), docs/physics.md (1).
template <class V>
struct PairKinematicsOf {
  using Vector = V;
  using Scalar = ScalarOf<V>;
  V normal;               // n
  Scalar overlap_m;       // δ = r_i + r_j - d
  V velocity_m_s;         // v_i - v_j
  V spin_lever_m_s;       // l_i Ω_i + l_j Ω_j (its cross product with n enters the slip)
  V spin_rel_rad_s;       // Ω_i - Ω_j
  Scalar lever_i_m;       // l_i = r_i - δ/2: centre to the contact plane (r_i - δ on the floor)
  Scalar lever_j_m;       // l_j (0 for the floor)
};
using PairKinematics = PairKinematicsOf<Vec3>;

template <class V>
struct PairLoadOf {
  using Scalar = ScalarOf<V>;
  V force_i = V::Zero();   // on i; j gets the opposite
  V torque_i = V::Zero();
  V torque_j = V::Zero();
  Scalar normal_elastic_N = 0.0;   // F_ne (diagnostics)
  Scalar contact_radius_m = 0.0;   // a
};
using PairLoad = PairLoadOf<Vec3>;

// The histories of four contacts (ContactHistory's fields of the same names).
struct LaneHistory {
  LaneVec3 sliding_m;
  LaneVec3 rolling_m;
  Lanes twist_rad;
  Lanes jkr_root;
  Lanes jkr_root_trend;
};

// What a load role (after the normal and the damping slots) sees of a contact that exists this
// step. The tangential stiffness and the sliding limit are the sliding law's (docs/physics.md
// (2.5)); they are computed once per contact, and only where a role in the kernel declares
// kNeedsSlidingLimit (twisting takes them even with sliding off).
// H is the history: ContactHistory for one contact, LaneHistory for four.
template <class V, class H>
struct ContactStateOf {
  using Vector = V;
  using Scalar = ScalarOf<V>;
  const PairKinematicsOf<V>& k;
  H& h;
  const NormalEvalOf<Scalar>& ne;
  Scalar normal_speed_m_s;     // v_n = (v_i - v_j)·n
  Scalar eta;                  // η_N = η_T of the damping slot (0 with it off)
  double dt_s;
  Scalar tangential_stiffness_N_m = 0.0;  // k_T = 8 G a
  Scalar sliding_limit_N = 0.0;           // μ_f |F_ne + 2 F_C|
};
using ContactState = ContactStateOf<Vec3, ContactHistory>;

// A role that is off: chosen exactly when its role is not, and does nothing. Every hook a slot
// may call is here, so any slot can be switched off.
template <class Role>
struct Off {
  static constexpr const char* kName = "off";
  static constexpr bool kNeedsSlidingLimit = false;
  static constexpr bool kVectorSpring = false;
  static bool chosen(const ModelFlags& f) { return !Role::chosen(f); }
  template <class Pair, class S>
  static S eta(const Pair&, const NormalEvalOf<S>&) {
    return S(0.0);
  }
  template <class H>
  static void* vector_spring(H&) {
    return nullptr;
  }
  template <class Pair, class State, class Load>
  static void apply(const Pair&, const State&, Load&) {}
};

}  // namespace adh::contact
