#pragma once
// Two spheres held at the JKR zero-load overlap by kinematic constraints, for driving one
// tangential role at a time and reading what the contact exerts on sphere 1.
#include <cmath>
#include <utility>

#include "contact/model.hpp"
#include "core/box.hpp"
#include "core/units.hpp"
#include "scene/simulation.hpp"

namespace adh::test {

struct DrivenPair {
  static constexpr double kRadius = 5e-6;
  contact::ContactModel model;
  double dt_s = 1e-10;

  explicit DrivenPair(contact::ModelFlags roles) {
    contact::Material mat;  // docs/physics.md (8)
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

  // A dense stack of side × side × layers spheres, neighbours overlapping by 1.5 × the zero-load
  // overlap, each moving sideways by its column (1e-3 i, -2e-3 j m/s), in a periodic box of 20 r:
  // every sphere in contact, for force-loop comparisons.
  std::pair<scene::SimulationSetup, Particles> stack(int side, int layers) const {
    scene::SimulationSetup setup;
    setup.model = model;
    setup.time_step_s = 1e-10;
    setup.box = Box{10 * 2 * kRadius};
    Particles p;
    const double spacing = 2 * kRadius - zero_load_overlap() * 1.5;
    for (int k = 0; k < layers; ++k)
      for (int j = 0; j < side; ++j)
        for (int i = 0; i < side; ++i)
          p.add(Vec3((i + 0.5) * spacing, (j + 0.5) * spacing, kRadius + k * spacing), Vec3(1e-3 * i, -2e-3 * j, 0),
                kRadius, 2500);
    return {setup, p};
  }
};

inline contact::ModelFlags only(bool sliding, bool twisting, bool rolling) {
  return {true, false, sliding, twisting, rolling};
}

}  // namespace adh::test
