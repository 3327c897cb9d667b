#pragma once
// Job specs the daemon and client tests submit, sized by how long they run.
#include <nlohmann/json.hpp>

namespace adh::test {

// A two-sphere collision finishes in milliseconds.
inline nlohmann::json collision_spec(int seed = 1) {
  return {{"scene", "collision"}, {"seed", seed}, {"collision", {{"velocity_m_s", 0.5}}}};
}

// A deposition that ends in about a second and writes a snapshot (20 spheres, capped time).
inline nlohmann::json small_deposition(int seed) {
  return {{"scene", "deposition"},
          {"seed", seed},
          {"particles", {{"count", 20}}},
          {"fidelity", {{"preset", "draft"}}},
          {"deposition",
           {{"adhesion_number", 10}, {"box_side_radii", 5}, {"insertion", "column"}, {"initial_volume_fraction", 0.2},
            {"max_sim_time_s", 2e-4}}}};
}

// A job that outlives any test (a 1000-sphere deposition at full stiffness: hours): tests cancel
// or interrupt it. It reports progress every 500 steps (a fraction of a second).
inline nlohmann::json long_spec(int seed = 1) {
  return {{"scene", "deposition"},
          {"seed", seed},
          {"particles", {{"count", 1000}}},
          {"deposition", {{"adhesion_number", 10}}},
          {"fidelity", {{"preset", "reference"}}}};
}

// A job of about a second (a pull-off of 1e7 steps): long enough to be caught running, short enough
// to finish after a restart.
inline nlohmann::json medium_spec(int seed = 1) {
  return {{"scene", "pull_off"}, {"seed", seed}, {"pull_off", {{"pull_steps", 10000000}}}};
}

}  // namespace adh::test
