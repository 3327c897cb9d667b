#include "contact/material.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace adh::contact {

namespace {
void require_range(const char* field, double value, double lo, double hi, bool lo_open = false) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
  if (!ok) {
    std::ostringstream msg;
    msg << field << " must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << "], got " << value;
    throw std::invalid_argument(msg.str());
  }
}
}  // namespace

void Material::validate() const {
  require_range("material.density_kg_m3", density_kg_m3, 0.0, 1e5, true);
  require_range("material.youngs_modulus_Pa", youngs_modulus_Pa, 0.0, 1e13, true);
  require_range("material.poisson_ratio", poisson_ratio, 0.0, 0.5);
  require_range("material.work_of_adhesion (J/m2)", work_of_adhesion_J_m2, 0.0, 10.0);
  require_range("material.friction_coefficient", friction_coefficient, 0.0, 10.0);
  require_range("material.critical_rolling_angle_rad", critical_rolling_angle_rad, 0.0, 1.0, true);
  require_range("material.restitution", restitution, 0.0, 1.0, true);
  require_range("material.rolling_damping", rolling_damping, 0.0, 10.0);
}

PairGeometry sphere_sphere(const Material& mat, double radius_m, double mass_kg) {
  const double nu = mat.poisson_ratio;
  const double compliance = 2.0 * (1.0 - nu * nu) / mat.youngs_modulus_Pa;  // 1/E, docs/physics.md (1)
  const double shear_compliance = 2.0 * (2.0 - nu) / mat.shear_modulus_Pa();
  return {radius_m / 2.0, mass_kg / 2.0, 1.0 / compliance, 1.0 / shear_compliance};
}

PairGeometry sphere_floor(const Material& mat, double radius_m, double mass_kg) {
  PairGeometry g = sphere_sphere(mat, radius_m, mass_kg);
  g.radius_m = radius_m;  // R = r_p r_floor/(r_p + r_floor) -> r_p, docs/physics.md (2.9)
  g.mass_kg = mass_kg;
  return g;
}

}  // namespace adh::contact
