#pragma once
// A contact model composed of the roles a scene asks for. The flags pick one instantiation of
// the templated kernel (contact_kernel.hpp) once per scene, so a role that is off is compiled
// out of the inner loop instead of being tested per contact.
#include <string>

#include "contact/damping.hpp"
#include "contact/material.hpp"
#include "contact/normal_dmt.hpp"
#include "contact/normal_hertz.hpp"
#include "contact/normal_jkr.hpp"
#include "contact/role_kit.hpp"
#include "contact/rolling.hpp"
#include "contact/sliding.hpp"
#include "contact/twisting.hpp"

namespace adh::contact {

// Speed/accuracy knob of docs/physics.md (7): E_r = λ E and γ_r = γ λ^(2/5); the tangential limits and
// the rolling stiffness keep the original pull-off force.
struct StiffnessReduction {
  double lambda = 1.0;
};

// The adhesive scales of the normal law in use, whatever it is (zero without adhesion): what the
// time-step rule, the validity guards, the rest rule and the results read, so none of them needs
// to know which law the spec chose.
struct AdhesiveScales {
  double pull_off_force_N = 0;    // F_C: JKR 1.5 π w R, DMT 2π w R
  double zero_load_radius_m = 0;  // a0 at zero load
  double neck_stretch_m = 0;      // how far past touching a bonded contact holds: JKR δ_C, DMT 0
  double rest_overlap_m = 0;      // the overlap of a contact at zero load: JKR a0²/(3R), DMT a0²/R
};

// Everything the kernel needs for one pair type, derived once.
struct PairCoefficients {
  PairGeometry geometry;      // with the (possibly reduced) modulus
  JkrNormal jkr;
  HertzNormal hertz;
  DmtNormal dmt;
  AdhesiveScales adhesive;    // of the chosen normal law (compose)
  NormalDamping damping;
  SlidingRole sliding;
  TwistingRole twisting;
  RollingRole rolling;
  double limit_pull_off_N = 0;  // original F_C of the law in use, docs/physics.md (7)

  // Largest centre-distance stretch a bonded contact can reach: δ_C of a JKR neck, else 0.
  double max_neck_stretch_m(bool adhesion) const { return adhesion ? adhesive.neck_stretch_m : 0.0; }
};

struct ContactModel {
  ModelFlags flags;             // the effective roles (see compose)
  PairCoefficients sphere;      // sphere-sphere
  PairCoefficients floor;       // sphere-floor, docs/physics.md (2.9)
  std::string notes;            // roles dropped by the cross-role rules, for provenance
};

// Builds the model for equal spheres of one material. Cross-role rules are applied once here:
// adhesion with w = 0 is Hertz, and rolling resistance, whose stiffness scales with F_C, is
// dropped without adhesion (it would be identically zero); the stiffness reduction, whose surface-
// energy scaling keeps JKR's sticking, is refused for DMT. Throws std::invalid_argument.
ContactModel compose(const Material& mat, const ModelFlags& requested, double radius_m,
                     const StiffnessReduction& reduction = {});

}  // namespace adh::contact
