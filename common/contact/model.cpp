#include "contact/model.hpp"

#include "contact/role_list.hpp"

#include <cmath>
#include <stdexcept>

namespace adh::contact {

namespace {

// a_orig / a_r for the limits of the tangential roles under reduction: the JKR contact radius
// scales with a0 ∝ (w R² / E)^(1/3), so a_orig = a_r · a0 / a0_r = a_r λ^(1/5) at γ_r = γ λ^(2/5);
// without adhesion, the Hertz radius at the same force, a ∝ (F R / E)^(1/3): a_orig = a_r λ^(1/3).
double original_contact_radius_scale(const Material& mat, const PairCoefficients& reduced, double lambda) {
  if (lambda == 1.0) return 1.0;
  if (mat.work_of_adhesion_J_m2 > 0.0) {
    PairGeometry original = reduced.geometry;
    original.modulus_Pa /= lambda;
    original.shear_modulus_Pa /= lambda;
    return jkr_scales(original, mat.work_of_adhesion_J_m2).zero_load_radius_m / reduced.jkr.s.zero_load_radius_m;
  }
  return std::cbrt(lambda);
}

// The adhesive scales of the law the flags choose, docs/physics.md (2.1), (2.11).
AdhesiveScales adhesive_scales(const PairCoefficients& c, const ModelFlags& f) {
  if (!f.adhesion) return {};
  if (f.normal == roles::Dmt::kName) {
    return {c.dmt.pull_off_force_N, c.dmt.zero_load_radius_m, 0.0, c.dmt.rest_overlap_m};
  }
  const JkrScales& s = c.jkr.s;
  return {s.pull_off_force_N, s.zero_load_radius_m, s.critical_overlap_m,
          2.0 / 3.0 * kCbrt6 * s.critical_overlap_m};  // A = 1, (2.2): a0² / (3R)
}

PairCoefficients coefficients(const Material& mat, PairGeometry g, double lambda, const ModelFlags& f) {
  PairCoefficients c;
  const bool dmt = f.adhesion && f.normal == roles::Dmt::kName;
  const double original_pull_off = (dmt ? 2.0 : 1.5) * kPi * mat.work_of_adhesion_J_m2 * g.radius_m;
  g.modulus_Pa *= lambda;
  g.shear_modulus_Pa *= lambda;
  c.geometry = g;
  const double reduced_w = mat.work_of_adhesion_J_m2 * std::pow(lambda, 0.4);
  c.jkr.s = jkr_scales(g, reduced_w);
  c.hertz = HertzNormal::from(g);
  c.dmt = DmtNormal::from(g, mat.work_of_adhesion_J_m2);
  c.adhesive = adhesive_scales(c, f);
  c.damping = NormalDamping::from(tsuji_alpha(mat.restitution), g.mass_kg, g.modulus_Pa, mat.damping_form);
  c.sliding = {g.shear_modulus_Pa, mat.friction_coefficient};
  // Rolling's stiffness 4 F_C (a/a0)^(3/2) with the F_C and a0 of the normal law in use: for DMT an
  // assumption (the law is JKR's, Dominik & Tielens), stated in docs/physics.md (2.11).
  c.rolling = {original_pull_off, dmt ? c.dmt.zero_load_radius_m : c.jkr.s.zero_load_radius_m,
               mat.critical_rolling_angle_rad, g.radius_m, mat.rolling_damping};
  c.rolling.derive();
  c.limit_pull_off_N = original_pull_off;
  c.twisting.limit_radius_scale = original_contact_radius_scale(mat, c, lambda);
  return c;
}

}  // namespace

ContactModel compose(const Material& mat, const ModelFlags& requested, double radius_m,
                     const StiffnessReduction& reduction) {
  mat.validate();
  if (!(radius_m > 0.0) || !std::isfinite(radius_m)) throw std::invalid_argument("particle radius must be positive");
  if (!(reduction.lambda > 0.0 && reduction.lambda <= 1.0)) {
    throw std::invalid_argument("fidelity.stiffness_reduction must be in (0, 1]");
  }
  ContactModel m;
  m.flags = requested;
  if (!NormalSlot::has_name(m.flags.normal)) {
    throw std::invalid_argument("model.normal must be one of " + NormalSlot::names() + ", not \"" + m.flags.normal + "\"");
  }
  if (!m.flags.adhesion) m.flags.normal = roles::Hertz::kName;
  if (m.flags.adhesion && m.flags.normal == roles::Hertz::kName) m.flags.adhesion = false;
  if (m.flags.adhesion && mat.work_of_adhesion_J_m2 == 0.0) {
    m.flags.adhesion = false;
    m.flags.normal = roles::Hertz::kName;
    m.notes += "adhesion requested with w = 0: Hertz normal force used. ";
  }
  if (m.flags.normal == roles::Dmt::kName && reduction.lambda != 1.0) {
    throw std::invalid_argument("fidelity.stiffness_reduction must be 1 with model.normal \"dmt\": the reduction's "
                                "w λ^(2/5) scaling keeps JKR's sticking, not DMT's; use the standard or reference preset");
  }
  if (m.flags.rolling && !m.flags.adhesion) {
    m.flags.rolling = false;
    m.notes += "rolling resistance dropped: its stiffness 4 F_C (a/a0)^1.5 vanishes without adhesion. ";
  }
  const double mass = mat.density_kg_m3 * sphere_volume(radius_m);
  m.sphere = coefficients(mat, sphere_sphere(mat, radius_m, mass), reduction.lambda, m.flags);
  m.floor = coefficients(mat, sphere_floor(mat, radius_m, mass), reduction.lambda, m.flags);
  return m;
}

}  // namespace adh::contact
