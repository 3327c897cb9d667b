// The engine as a library of its own: this program links adh_engine and nothing of the service
// (no JSON, no schema, no HDF5; CMakeLists.txt checks the link interface) and runs a head-on
// elastic collision of two 5 µm spheres, checked against Hertz theory, docs/physics.md (2.2).
#include <gtest/gtest.h>

#include <cmath>

#include "contact/model.hpp"
#include "core/particles.hpp"
#include "scene/simulation.hpp"

namespace adh::test {
namespace {

TEST(EngineAlone, ElasticHeadOnCollisionMatchesHertz) {
  constexpr double r = 5e-6, v = 1.0;  // radius (m) and approach speed (m/s)
  const contact::Material mat;          // docs/physics.md (8)
  const double m = mat.density_kg_m3 * 4.0 / 3.0 * M_PI * r * r * r;
  const double m_eff = m / 2, r_eff = r / 2;
  const double e_eff = mat.youngs_modulus_Pa / (2 * (1 - mat.poisson_ratio * mat.poisson_ratio));
  // Hertz (Johnson): contact time 2.868 (m*² / (R E² v))^(1/5), largest overlap (15 m* v² / (16 √R E))^(2/5).
  const double contact_time_s = 2.868 * std::pow(m_eff * m_eff / (r_eff * e_eff * e_eff * v), 0.2);
  const double max_overlap_m = std::pow(15 * m_eff * v * v / (16 * std::sqrt(r_eff) * e_eff), 0.4);

  scene::SimulationSetup setup;
  setup.model = contact::compose(mat, {false, false, false, false, false}, r);  // Hertz alone
  setup.time_step_s = contact_time_s / 400;
  setup.floor = false;
  Particles p;
  const double gap = 20 * v * setup.time_step_s;  // twenty steps of free approach
  p.add(Vec3(-r - gap / 2, 0, 0), Vec3(v / 2, 0, 0), r, mat.density_kg_m3);
  p.add(Vec3(r + gap / 2, 0, 0), Vec3(-v / 2, 0, 0), r, mat.density_kg_m3);
  scene::Simulation sim(setup, p);
  const double e0 = sim.kinetic_energy_J();

  int steps_in_contact = 0;
  double deepest_m = 0;
  for (int s = 0; s < 1000 && sim.ok(); ++s) {
    sim.step();
    const double overlap = 2 * r - (sim.particles().position_m[1] - sim.particles().position_m[0]).norm();
    if (overlap > 0) ++steps_in_contact;
    deepest_m = std::max(deepest_m, overlap);
  }
  ASSERT_TRUE(sim.ok()) << sim.failure();
  const double separation_speed = sim.particles().velocity_m_s[1].x() - sim.particles().velocity_m_s[0].x();
  EXPECT_NEAR(separation_speed / v, 1.0, 1e-3);  // elastic: the spheres part as fast as they met
  EXPECT_NEAR(sim.kinetic_energy_J() / e0, 1.0, 1e-3);
  EXPECT_NEAR(steps_in_contact * setup.time_step_s / contact_time_s, 1.0, 0.01);  // 400 steps: 0.25 % a step
  EXPECT_NEAR(deepest_m / max_overlap_m, 1.0, 0.01);
}

}  // namespace
}  // namespace adh::test
