// Simulation::save_state / restore_state: the engine's part of a restart file (EngineState).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "scene/simulation.hpp"

namespace adh::scene {
namespace {

[[noreturn]] void refuse(const std::string& what) { throw std::invalid_argument("restart state: " + what); }

void expect_length(const char* what, std::size_t got, std::size_t want) {
  if (got != want) refuse(std::string(what) + " holds " + std::to_string(got) + " entries, expected " + std::to_string(want));
}

bool finite(const Vec3& v) { return v.allFinite(); }
bool finite(const contact::ContactHistory& h) {
  return h.sliding_m.allFinite() && h.rolling_m.allFinite() && std::isfinite(h.twist_rad) && std::isfinite(h.jkr_root) &&
         std::isfinite(h.jkr_root_trend);
}

template <class T>
void expect_finite(const char* what, const std::vector<T>& values) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!finite(values[i])) refuse(std::string(what) + " of entry " + std::to_string(i) + " is not finite");
}

void check_particles(const Particles& p) {
  const std::size_t n = p.size();
  if (n == 0) refuse("no spheres");
  expect_length("velocities", p.velocity_m_s.size(), n);
  expect_length("spins", p.spin_rad_s.size(), n);
  expect_length("forces", p.force_N.size(), n);
  expect_length("torques", p.torque_Nm.size(), n);
  expect_length("radii", p.radius_m.size(), n);
  expect_length("masses", p.mass_kg.size(), n);
  expect_length("inertias", p.inertia_kg_m2.size(), n);
  expect_length("driven flags", p.driven.size(), n);
  for (const auto* v : {&p.position_m, &p.velocity_m_s, &p.spin_rad_s, &p.force_N, &p.torque_Nm}) expect_finite("a sphere's state", *v);
}

void check_pairs(const std::vector<NeighborPair>& pairs, std::size_t n) {
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const NeighborPair& q = pairs[k];
    if (!(q.i < q.j && q.j < n)) refuse("pair " + std::to_string(k) + " (" + std::to_string(q.i) + ", " + std::to_string(q.j) +
                                        ") is not i < j < N = " + std::to_string(n));
    if (k > 0 && !(pairs[k - 1] < q)) refuse("the neighbour pairs are not sorted at pair " + std::to_string(k));
  }
}

}  // namespace

// Every sphere where a step leaves one: inside the periodic cell (wrapped), above the floor and
// below the escape ceiling (a state outside them ends a run as failed, and is never saved).
void Simulation::check_inside(const Particles& p, double ceiling_m) const {
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& r = p.position_m[i];
    const bool in_cell = !setup_.box.periodic() || (setup_.box.wrap_coordinate(r.x()) == r.x() && setup_.box.wrap_coordinate(r.y()) == r.y());
    const bool in_height = !(setup_.floor && r.z() < 0.0) && !(ceiling_m > 0.0 && r.z() > ceiling_m);
    if (!in_cell || !in_height) refuse("sphere " + std::to_string(i) + " lies outside the box, below the floor or above the ceiling");
  }
}

EngineState Simulation::save_state() const {
  if (sleeping_enabled())
    throw std::logic_error("a run with sleeping islands (fidelity.sleep_bound > 0) cannot be checkpointed: the islands' "
                           "state is not saved in a restart file");
  EngineState s;
  s.particles = particles_;
  s.pairs = neighbors_.pairs();
  s.pair_bonded.reserve(pair_bonded_.size());
  for (const BondFlag& f : pair_bonded_) s.pair_bonded.push_back(f.bonded ? 1 : 0);
  s.pair_history = pair_history_;
  s.floor_history = floor_history_;
  s.moved_since_build_m = moved_since_build_;
  s.near_floor = near_floor_;
  s.neighbor_builds = neighbors_.builds();
  s.rung = adaptive() ? rung_ : 0;
  s.time_step_s = setup_.time_step_s;
  s.near_pair_m = near_pair_m_;
  s.tally = tally_;
  s.time_s = time_s_;
  s.steps = steps_;
  s.lid_reflections = lid_reflections_;
  s.coasted_steps = coasted_steps_;
  s.coasted_time_s = coasted_time_s_;
  s.lid_m = setup_.lid_m;
  s.ceiling_m = setup_.ceiling_m;
  s.threads = team_.size();
  return s;
}

void Simulation::restore_state(EngineState s) {
  if (sleeping_enabled()) throw std::logic_error("a run with sleeping islands cannot be restored from a restart file");
  if (s.threads != team_.size())
    refuse("saved with " + std::to_string(s.threads) + " thread(s), this simulation has " + std::to_string(team_.size()) +
           " (the force sums are bit-identical per thread count only)");
  check_particles(s.particles);
  check_inside(s.particles, s.ceiling_m);
  const std::size_t n = s.particles.size();
  check_pairs(s.pairs, n);
  expect_length("pair flags", s.pair_bonded.size(), s.pairs.size());
  expect_length("pair histories", s.pair_history.size(), s.pairs.size());
  expect_length("floor histories", s.floor_history.size(), n);
  expect_length("drifts since the build", s.moved_since_build_m.size(), n);
  expect_finite("a pair history", s.pair_history);
  for (const auto& r : s.floor_history) expect_finite("a floor history", std::vector{r.history});
  expect_finite("a drift since the build", s.moved_since_build_m);
  for (std::size_t k = 0; k < s.near_floor.size(); ++k)
    if (s.near_floor[k] >= n || (k > 0 && s.near_floor[k - 1] >= s.near_floor[k])) refuse("the spheres near the floor are not sorted indices below N");
  if (adaptive() ? s.rung >= ladder_.size() || s.time_step_s != ladder_[s.rung] : s.rung != 0 || s.time_step_s != setup_.time_step_s)
    refuse("time step " + std::to_string(s.time_step_s) + " s at rung " + std::to_string(s.rung) + " is not on this run's ladder");
  for (double x : {s.near_pair_m, s.time_s, s.coasted_time_s, s.lid_m, s.ceiling_m, s.tally.min_s, s.tally.max_s})
    if (!std::isfinite(x) || x < 0.0) refuse("a clock or height is negative or not finite");
  if (s.coasted_steps > s.steps) refuse("more coasted steps than steps");

  particles_ = std::move(s.particles);
  neighbors_.restore(std::move(s.pairs), s.neighbor_builds);
  pair_bonded_.assign(s.pair_bonded.size(), BondFlag{});
  for (std::size_t k = 0; k < s.pair_bonded.size(); ++k) pair_bonded_[k].bonded = s.pair_bonded[k] != 0;
  pair_history_ = std::move(s.pair_history);
  floor_history_ = std::move(s.floor_history);
  moved_since_build_ = std::move(s.moved_since_build_m);
  near_floor_ = std::move(s.near_floor);
  if (adaptive()) rung_ = s.rung;
  setup_.time_step_s = s.time_step_s;
  derive_kicks();
  near_pair_m_ = s.near_pair_m;
  tally_ = s.tally;
  time_s_ = s.time_s;
  steps_ = s.steps;
  lid_reflections_ = s.lid_reflections;
  coasted_steps_ = s.coasted_steps;
  coasted_time_s_ = s.coasted_time_s;
  setup_.lid_m = s.lid_m;
  setup_.ceiling_m = s.ceiling_m;
  for (auto& f : member_force_) f.assign(n, Vec3::Zero());
  for (auto& t : member_torque_) t.assign(n, Vec3::Zero());
  failure_.clear();
}

}  // namespace adh::scene
