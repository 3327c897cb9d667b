#pragma once
// Two spheres held at the JKR zero-load overlap by kinematic constraints, for driving one
// tangential role at a time and reading what the contact exerts on sphere 1.
#include <cmath>

#include "contact/model.hpp"
#include "core/units.hpp"
#include "scene/simulation.hpp"

namespace adh::test {

struct DrivenPair {
  static constexpr double kRadius = 5e-6;
  contact::ContactModel model;
  double dt_s = 1e-10;

  explicit DrivenPair(contact::ModelFlags roles) {
    contact::Material mat;  // MODEL.md (8)
    model = contact::compose(mat, roles, kRadius);
  }
  double zero_load_overlap() const { return 2.0 / 3.0 * kCbrt6 * model.sphere.jkr.s.critical_overlap_m; }

  scene::Simulation make() const {
    scene::SimulationSetup s;
    s.model = model;
    s.time_step_s = dt_s;
    s.floor = false;
    Particles p;
    p.add(Vec3(0, 0, 0), Vec3::Zero(), kRadius, 2500);
    p.add(Vec3(2 * kRadius - zero_load_overlap(), 0, 0), Vec3::Zero(), kRadius, 2500);
    p.driven[0] = p.driven[1] = 1;
    return scene::Simulation(s, p);
  }
};

inline contact::ModelFlags only(bool sliding, bool twisting, bool rolling) {
  return {true, false, sliding, twisting, rolling};
}

}  // namespace adh::test
