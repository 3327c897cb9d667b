#pragma once
// Particle store as a structure of arrays: the force loop reads positions and velocities of
// many particles in a row, and SoA keeps those reads contiguous.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "core/vec.hpp"

namespace adh {

struct Particles {
  std::vector<Vec3> position_m;
  std::vector<Vec3> velocity_m_s;
  std::vector<Vec3> spin_rad_s;   // angular velocity Ω
  std::vector<Vec3> force_N;
  std::vector<Vec3> torque_Nm;
  std::vector<double> radius_m;
  std::vector<double> mass_kg;
  std::vector<double> inertia_kg_m2;  // I = (2/5) m r², docs/physics.md (3)
  // A driven particle keeps its velocity and spin (kinematic constraint); forces on it are
  // still computed, so validation scenes can read what a contact exerts.
  std::vector<std::uint8_t> driven;

  std::size_t size() const noexcept { return position_m.size(); }

  // The engine is monodisperse: the contact model derives its pair coefficients once, at one radius
  // and one mass (contact/model.hpp `compose`), so a sphere of another size or density would be
  // simulated with the first one's contact law. Refused, loudly, until a polydisperse model makes it right.
  void add(const Vec3& position, const Vec3& velocity, double radius, double density) {
    const double volume = 4.0 / 3.0 * 3.14159265358979323846 * radius * radius * radius;
    const double mass = density * volume;
    if (!radius_m.empty() && (radius != radius_m.front() || mass != mass_kg.front())) {
      throw std::invalid_argument("Particles::add: every sphere must have the first one's radius and density (the "
                                  "engine is monodisperse; its contact coefficients are derived at one radius)");
    }
    position_m.push_back(position);
    velocity_m_s.push_back(velocity);
    spin_rad_s.push_back(Vec3::Zero());
    force_N.push_back(Vec3::Zero());
    torque_Nm.push_back(Vec3::Zero());
    radius_m.push_back(radius);
    mass_kg.push_back(mass);
    inertia_kg_m2.push_back(0.4 * mass * radius * radius);
    driven.push_back(0);
  }
};

}  // namespace adh
