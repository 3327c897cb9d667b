#pragma once
// The DEM engine proper: particles, the periodic box with its floor, the Verlet list, the
// contact history and the velocity-Verlet integrator with rotation, MODEL.md (2)-(3).
// Scenes build one of these and step it; it knows nothing about JSON or scenes.
#include <cstdint>
#include <string>
#include <vector>

#include "contact/history.hpp"
#include "contact/model.hpp"
#include "core/box.hpp"
#include "core/neighbor_list.hpp"
#include "core/particles.hpp"
#include "core/thread_team.hpp"

namespace adh::scene {

struct SimulationSetup {
  contact::ContactModel model;
  double time_step_s = 0;
  Vec3 gravity_m_s2 = Vec3::Zero();
  Box box;                        // side 0: unbounded in x, y
  bool floor = true;              // sphere-floor contact at z = 0, MODEL.md (2.9)
  double ceiling_m = 0;           // > 0: a sphere above this height has escaped (run fails)
  // > 0: a reflecting lid at this height [project]. At Fr ≫ 1 gravity cannot bring back a sphere
  // that rebounds off the bed at low Ad, so the deposition closes its column with a lid that
  // reverses v_z without loss; the result counts the reflections.
  double lid_m = 0;
  double max_overlap_ratio = 0.25;  // δ / r_p beyond which the run fails (time step too large)
  double skin_ratio = 0.2;        // Verlet skin / r_p
  int threads = 1;                // force-loop threads; results are bit-identical per count
};

// One force-loop member's share of the work and its private output (simulation.cpp).
struct ForceShare {
  std::size_t pair_begin, pair_end, sphere_begin, sphere_end;
  Vec3* force;
  Vec3* torque;
  std::string* failure;
};

struct BondedPair {
  std::uint32_t i, j;
};

class Simulation {
 public:
  Simulation(SimulationSetup setup, Particles particles);

  // One velocity-Verlet step; a no-op once the run has failed.
  void step();
  void run(std::uint64_t steps) {
    for (std::uint64_t s = 0; s < steps && ok(); ++s) step();
  }

  bool ok() const noexcept { return failure_.empty(); }
  const std::string& failure() const noexcept { return failure_; }

  Particles& particles() noexcept { return particles_; }
  const Particles& particles() const noexcept { return particles_; }
  const SimulationSetup& setup() const noexcept { return setup_; }
  double time_s() const noexcept { return time_s_; }
  std::uint64_t steps() const noexcept { return steps_; }
  std::uint64_t neighbor_builds() const noexcept { return neighbors_.builds(); }
  std::uint64_t lid_reflections() const noexcept { return lid_reflections_; }

  double kinetic_energy_J() const;
  std::vector<BondedPair> bonded_pairs() const;
  std::size_t bonded_floor_contacts() const;
  const std::vector<contact::ContactHistory>& floor_history() const noexcept { return floor_history_; }

  // Recomputes forces for the current state without moving anything (after editing particles).
  void refresh_forces();

  // Implementation detail of the templated force loop (contact_loop.cpp).
  struct Access;

 private:
  void rebuild_neighbors();
  void compute_forces();
  void check_state();

  SimulationSetup setup_;
  Particles particles_;
  NeighborList neighbors_;
  std::vector<contact::ContactHistory> pair_history_;  // aligned with neighbors_.pairs()
  std::vector<contact::ContactHistory> floor_history_; // one per particle
  ThreadTeam team_;
  std::vector<std::vector<Vec3>> member_force_, member_torque_;  // members 1..T-1
  std::vector<std::string> member_failure_;
  using ForceLoop = void (*)(Simulation&, const ForceShare&);
  ForceLoop force_loop_ = nullptr;
  double time_s_ = 0;
  std::uint64_t steps_ = 0;
  std::uint64_t lid_reflections_ = 0;
  std::string failure_;
};

}  // namespace adh::scene
