#pragma once
// Material and particle parameters as the user gives them (docs/physics.md (8) defaults), and the
// effective pair quantities of docs/physics.md (1) derived from them once per pair type.
#include <string>

namespace adh::contact {

// How the normal dashpot η_N is built from Tsuji's α(e), docs/physics.md (2.4). `calibrated` (the
// default) is α √(2 m* k_N), the form whose impacts rebound at the requested e; `marshall` is
// α √(m* k_N) as Marshall (2009) writes it, which rebounds at e 0.62 for a requested 0.5. The paper
// does not say which it used, so the second is kept as a knob to bound that unknown.
enum class DampingForm { calibrated, marshall };

struct Material {
  double density_kg_m3 = 2500.0;
  double youngs_modulus_Pa = 1e10;
  double poisson_ratio = 0.33;
  double work_of_adhesion_J_m2 = 0.030;  // w = 2γ
  double friction_coefficient = 0.3;     // μ_f
  double critical_rolling_angle_rad = 0.01;  // Θ_crit
  double restitution = 0.5;              // e, sets the normal damping (2.4)
  double rolling_damping = 1.0;          // η_R / (η_N R) [project], docs/physics.md (2.7); see docs/physics-notes.md
  DampingForm damping_form = DampingForm::calibrated;  // the spec's model.damping_form

  double shear_modulus_Pa() const { return youngs_modulus_Pa / (2.0 * (1.0 + poisson_ratio)); }
  // Throws std::invalid_argument naming the field and its allowed range.
  void validate() const;
};

// Effective quantities of one pair type (sphere-sphere or sphere-floor), docs/physics.md (1), (2.9).
struct PairGeometry {
  double radius_m;        // R
  double mass_kg;         // m*
  double modulus_Pa;      // E (effective)
  double shear_modulus_Pa;  // G (effective)
};

// Two equal spheres of radius r and mass m of one material.
PairGeometry sphere_sphere(const Material& mat, double radius_m, double mass_kg);
// A sphere on the floor: the floor is a sphere of infinite radius and mass, same material.
PairGeometry sphere_floor(const Material& mat, double radius_m, double mass_kg);

}  // namespace adh::contact
