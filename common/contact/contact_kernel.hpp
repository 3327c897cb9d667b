#pragma once
// The per-contact evaluator: one small template over one policy type per slot of the role list
// (role_list.hpp), instantiated per combination of roles, so a role that is off (Off<Role>)
// costs nothing (HOOMD's evaluator pattern). Stateless apart from the history it is handed.
// Laws: docs/physics.md (2.2)-(2.8).
#include <cstddef>
#include <tuple>

#include "contact/history.hpp"
#include "contact/model.hpp"
#include "contact/role_list.hpp"

namespace adh::contact {

// Each hook, the kernel's and the load roles' `apply`, is always inlined into its caller, so one
// contact compiles to one body, as the five-bool kernel's single function did. Left to its
// heuristics GCC kept `Sliding::apply` out of line wherever the kernel is called outside the
// flattened force loop (the per-contact benchmarks): the ContactState then went through the stack,
// and the sliding spring was stored before the call and loaded again inside it, on the chain from
// one step's spring to the next (14-21 % slower, docs/performance.md).
template <class Normal, class Damping, class... Loads>
struct ContactEvaluator {
  // Whether any load role takes the sliding law's stiffness and limit (ContactState).
  static constexpr bool kNeedsSlidingLimit = (Loads::kNeedsSlidingLimit || ... || false);
  static constexpr std::size_t kVectorSprings = (std::size_t(Loads::kVectorSpring) + ... + 0);

  // Applies the hysteresis rule (2.3) to the contact, then returns true and fills `load` if it
  // exists after this step.
  [[gnu::always_inline]] static bool evaluate(const PairCoefficients& c, ContactRecord& r, const PairKinematics& k,
                                              double dt, PairLoad& load) {
    ContactHistory& h = r.history;
    if (!keeps_contact(c, r.bonded, h, k.overlap_m)) return false;
    const NormalEval ne = normal(c, h, k.overlap_m);
    carry_springs(h, k.normal);
    apply(c, h, k, ne, dt, load);
    return true;
  }

  // The hysteresis rule (2.3) on a contact's flag and history: true if it exists at overlap δ
  // after this step. A contact made or broken starts from a fresh history.
  [[gnu::always_inline]] static bool keeps_contact(const PairCoefficients& c, bool& bonded, ContactHistory& h,
                                                   double delta) {
    if (!bonded) {
      if (!Normal::makes_contact(c, delta)) return false;
      h.reset();
      bonded = true;
    } else if (Normal::breaks_contact(c, delta)) {
      h.reset();
      bonded = false;
      return false;
    }
    return true;
  }

  // The normal role at overlap δ of a contact that exists.
  template <class H, class S>
  [[gnu::always_inline]] static NormalEvalOf<S> normal(const PairCoefficients& c, H& h, S delta) {
    return Normal::evaluate(c, h, delta);
  }

  // Turns the load roles' stored vector springs into the plane normal to n, keeping their
  // lengths (2.8); two of them (sliding and rolling) share one division and one root. The springs
  // are gathered as references, not through an array of pointers: with the pointers GCC kept the
  // spring's last component in memory from one contact evaluation to the next.
  template <class H, class V>
  [[gnu::always_inline]] static void carry_springs(H& h, const V& n) {
    if constexpr (kVectorSprings > 0) {
      std::apply([&n](auto&... xi) { project_springs(n, xi...); }, std::tuple_cat(spring_of<Loads>(h)...));
    }
  }

  // A load role's vector spring as a one-element tuple of a reference, none for a role without one.
  template <class Load, class H>
  [[gnu::always_inline]] static auto spring_of(H& h) {
    if constexpr (Load::kVectorSpring) return std::tie(*Load::vector_spring(h));
    else return std::tuple<>();
  }
  template <class V, class... Springs>
  [[gnu::always_inline]] static void project_springs(const V& n, Springs&... xi) {
    if constexpr (sizeof...(Springs) == 2) project_keep_length(xi..., n);
    else (project_keep_length(xi, n), ...);
  }

  // The load of a contact that exists, from its normal role's result `ne` at k.overlap_m, with
  // its springs already carried to n: the normal force with its damping, then each load role's
  // share in the list's order.
  // One contact (Vec3, ContactHistory) or four (LaneVec3, LaneSprings): the same source.
  template <class V, class H>
  [[gnu::always_inline]] static void apply(const PairCoefficients& c, H& h, const PairKinematicsOf<V>& k,
                                           const NormalEvalOf<ScalarOf<V>>& ne, double dt, PairLoadOf<V>& load) {
    using S = ScalarOf<V>;
    const V& n = k.normal;
    const S a = ne.contact_radius_m;
    const S vn = k.velocity_m_s.dot(n);
    const S eta = Damping::eta(c, ne);  // η_N = η_T, (2.4)-(2.5)

    load = PairLoadOf<V>{};
    load.normal_elastic_N = ne.force_N;
    load.contact_radius_m = a;
    load.force_i = (ne.force_N - eta * vn) * n;

    if constexpr (sizeof...(Loads) > 0) {
      ContactStateOf<V, H> state{k, h, ne, vn, eta, dt};
      if constexpr (kNeedsSlidingLimit) {
        state.tangential_stiffness_N_m = c.sliding.stiffness(a);
        state.sliding_limit_N = c.sliding.limit(ne.force_N, c.limit_pull_off_N);
      }
      (Loads::apply(c, state, load), ...);
    }
  }
};

}  // namespace adh::contact
