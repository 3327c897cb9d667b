// Sleeping islands, docs/physics.md (3.5): the bookkeeping of Simulation's sleeping path (which
// spheres rest, which islands they form, which pairs are evaluated, which islands wake). The
// step itself is Simulation::step_with_sleepers (simulation.cpp), beside step_all.
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "scene/simulation.hpp"

namespace adh::scene {

namespace {
// Union-find over sphere indices, with path halving: the islands of one look for resting spheres.
struct Islands {
  std::vector<std::uint32_t> parent;
  explicit Islands(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t root(std::uint32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(std::uint32_t a, std::uint32_t b) {
    a = root(a), b = root(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// The cell of a position on a grid of side `cell_m` (0: one cell for everything). Positions are
// wrapped into the periodic cell, so the floor of x / side is a cell index.
std::array<std::int64_t, 3> cell_of(const Vec3& x, double cell_m) {
  if (!(cell_m > 0.0)) return {0, 0, 0};
  return {static_cast<std::int64_t>(std::floor(x.x() / cell_m)), static_cast<std::int64_t>(std::floor(x.y() / cell_m)),
          static_cast<std::int64_t>(std::floor(x.z() / cell_m))};
}
}  // namespace

void Simulation::resize_sleep_state() {
  const std::size_t n = particles_.size();
  asleep_.resize(n, 0);
  island_of_.resize(n, kNoIsland);
  rest_since_s_.resize(n, -1.0);
  rest_force_.resize(n, Vec3::Zero());
  rest_torque_.resize(n, Vec3::Zero());
  rest_load_pending_.resize(n, 0);
}

// At rest: slow (|v| and the rim speed r |Ω| below the rest speed) and balanced (net force and
// moment over r below the rest force).
bool Simulation::at_rest(std::size_t i) const {
  const Particles& p = particles_;
  const SimulationSetup::Sleep& s = setup_.sleep;
  const double v2 = s.rest_speed_m_s * s.rest_speed_m_s, f = s.rest_force_N, r = p.radius_m[i];
  return !p.driven[i] && p.velocity_m_s[i].squaredNorm() < v2 && r * r * p.spin_rad_s[i].squaredNorm() < v2 &&
         p.force_N[i].norm() < f && p.torque_Nm[i].norm() < f * r;
}

// The spheres joined to the floor through bonded contacts (the bed): only these sleep, so a cluster
// at the top of a rebound, slow for a moment and held together by its own contacts, never does.
std::vector<std::uint8_t> Simulation::joined_to_floor() const {
  const std::size_t n = particles_.size();
  Islands joined(n);
  const auto& pairs = neighbors_.pairs();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (pair_bonded_[k].bonded) joined.join(pairs[k].i, pairs[k].j);
  }
  std::vector<std::uint8_t> on_floor(n, 0), in_bed(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (floor_history_[i].bonded) on_floor[joined.root(static_cast<std::uint32_t>(i))] = 1;
  }
  for (std::size_t i = 0; i < n; ++i) in_bed[i] = on_floor[joined.root(static_cast<std::uint32_t>(i))];
  return in_bed;
}

// Every check_every_steps steps: spheres at rest for the hold time whose bonded partners are at
// rest too (or asleep) fall asleep, with the sleepers they touch, as islands: the connected parts
// of their contacts within one cell of island_cell_m. A sleeper's velocity and spin are set to
// zero (it is held where it is, so its contacts see a sphere at rest).
void Simulation::put_resting_to_sleep() {
  const std::size_t n = particles_.size();
  Particles& p = particles_;
  std::vector<std::uint8_t> held(n, 0);
  std::size_t held_count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (asleep_[i]) continue;
    if (!at_rest(i)) {
      rest_since_s_[i] = -1.0;
      continue;
    }
    if (rest_since_s_[i] < 0.0) rest_since_s_[i] = time_s_;
    held[i] = time_s_ - rest_since_s_[i] >= setup_.sleep.hold_s;
    held_count += held[i];
  }
  if (held_count == 0) return;
  const std::vector<std::uint8_t> in_bed = joined_to_floor();
  for (std::size_t i = 0; i < n; ++i) held[i] = held[i] && in_bed[i];
  // A held sphere with a bonded partner that neither rests nor sleeps stays awake (it is the edge
  // between the moving spheres and an island).
  const auto& pairs = neighbors_.pairs();
  std::vector<std::uint8_t> candidate = held;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (!pair_bonded_[k].bonded) continue;
    const std::uint32_t i = pairs[k].i, j = pairs[k].j;
    const bool i_still = held[i] || asleep_[i], j_still = held[j] || asleep_[j];
    if (!j_still) candidate[i] = 0;
    if (!i_still) candidate[j] = 0;
  }
  if (std::none_of(candidate.begin(), candidate.end(), [](std::uint8_t c) { return c != 0; })) return;
  Islands islands(n);
  const double cell = setup_.sleep.island_cell_m;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (!pair_bonded_[k].bonded) continue;
    const std::uint32_t i = pairs[k].i, j = pairs[k].j;
    if (!(candidate[i] || asleep_[i]) || !(candidate[j] || asleep_[j])) continue;
    if (cell_of(p.position_m[i], cell) != cell_of(p.position_m[j], cell)) continue;
    islands.join(i, j);
  }
  std::vector<std::uint8_t> gains(n, 0);  // an island taking in a new sleeper
  for (std::size_t i = 0; i < n; ++i) {
    if (candidate[i]) gains[islands.root(static_cast<std::uint32_t>(i))] = 1;
  }
  if (sleepers_ == 0) near_floor_built_ = near_floor_;  // the floor list as built, sleepers in it
  for (std::size_t i = 0; i < n; ++i) {
    if (!(candidate[i] || asleep_[i])) continue;
    const std::uint32_t root = islands.root(static_cast<std::uint32_t>(i));
    if (candidate[i]) {
      asleep_[i] = 1;
      p.velocity_m_s[i].setZero();
      p.spin_rad_s[i].setZero();
      sleeper_moved2_ = std::max(sleeper_moved2_, moved_since_build_[i].squaredNorm());
    }
    if (gains[root]) island_of_[i] = root;
  }
  sleep_tally_.islands_slept += static_cast<std::uint64_t>(std::count(gains.begin(), gains.end(), std::uint8_t{1}));
  refresh_sleep_lists(true);
}

// The lists the sleeping path walks, from asleep_: the awake spheres, the pairs with an awake
// sphere (the force loop's), those of them with a sleeper (the boundary, watched for contacts made
// and broken), the sleepers on the boundary (their loads re-read at the next force loop), and the
// awake spheres near the floor. With no sleeper left the step is step_all's again.
void Simulation::refresh_sleep_lists(bool reread_loads) {
  const std::size_t n = particles_.size();
  // A sleeper new to the boundary (a pair with an awake sphere entered the list at a rebuild) has
  // no load read yet: it is read at the next force loop, as after a sleep or a wake-up.
  std::vector<std::uint8_t> was_boundary(n, 0);
  for (std::uint32_t i : boundary_sleepers_) was_boundary[i] = 1;
  awake_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (!asleep_[i]) awake_.push_back(static_cast<std::uint32_t>(i));
  }
  sleepers_ = n - awake_.size();
  active_pairs_.clear();
  boundary_pairs_.clear();
  boundary_sleepers_.clear();
  near_floor_.clear();
  if (sleepers_ == 0) {
    near_floor_ = near_floor_built_;
    near_floor_built_.clear();
    sleeper_moved2_ = 0.0;
    return;
  }
  const auto& pairs = neighbors_.pairs();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const std::uint32_t i = pairs[k].i, j = pairs[k].j;
    if (asleep_[i] && asleep_[j]) continue;
    active_pairs_.push_back(static_cast<std::uint32_t>(k));
    if (asleep_[i] || asleep_[j]) {
      const std::uint32_t sleeper = asleep_[i] ? i : j;
      boundary_pairs_.push_back({static_cast<std::uint32_t>(k), sleeper, pair_bonded_[k].bonded});
      boundary_sleepers_.push_back(sleeper);
    }
  }
  std::sort(boundary_sleepers_.begin(), boundary_sleepers_.end());
  boundary_sleepers_.erase(std::unique(boundary_sleepers_.begin(), boundary_sleepers_.end()), boundary_sleepers_.end());
  // After a sleep or a wake-up a sleeper's boundary may have other pairs than before: its load is
  // re-read at the next force loop. A rebuild of the list changes no pair's state, only its index.
  for (std::uint32_t i : boundary_sleepers_) {
    if (reread_loads || !was_boundary[i]) rest_load_pending_[i] = 1;
  }
  for (std::uint32_t i : near_floor_built_) {
    if (!asleep_[i]) near_floor_.push_back(i);
  }
}

// After the force loop of a step with sleepers: the islands to wake, as a flag per root. An island
// wakes when a contact on its edge is made or broken (a sphere landed on it or left it; the pair
// was evaluated in this step's loop, the lander's side included, since it has an awake sphere), or
// when a boundary sleeper's load (gravity and its boundary pairs') has moved from what it was at
// its first look by more than the wake force (its moment by more than r times it).
std::vector<std::uint8_t> Simulation::islands_to_wake() {
  std::vector<std::uint8_t> woken;
  auto wake = [&](std::uint32_t sleeper, bool by_contact) {
    if (woken.empty()) woken.assign(particles_.size(), 0);
    const std::uint32_t root = island_of_[sleeper];
    if (!woken[root]) sleep_tally_.woken_by_contact += by_contact;
    woken[root] = 1;
  };
  for (BoundaryPair& b : boundary_pairs_) {
    const bool now = pair_bonded_[b.pair].bonded;
    if (now != b.bonded) wake(b.sleeper, true);
    b.bonded = now;
  }
  const Particles& p = particles_;
  const double f = setup_.sleep.wake_force_N;
  for (std::uint32_t i : boundary_sleepers_) {
    if (rest_load_pending_[i]) {
      rest_force_[i] = p.force_N[i];
      rest_torque_[i] = p.torque_Nm[i];
      rest_load_pending_[i] = 0;
      continue;
    }
    if ((p.force_N[i] - rest_force_[i]).norm() > f || (p.torque_Nm[i] - rest_torque_[i]).norm() > f * p.radius_m[i]) {
      wake(i, false);
    }
  }
  return woken;
}

// Wakes the flagged islands after a step's second half kick: their spheres join the awake ones
// at rest, and the contacts that were frozen (with other sleepers, and with the floor) are
// evaluated once now, so the next half kick has every sphere's whole load. Those contacts were
// held, not stepped, while they slept, so this is their next step, not a second one. Returns the
// adaptive step's crossing rate of the contacts evaluated here.
double Simulation::wake_islands(const std::vector<std::uint8_t>& island_woken) {
  const std::size_t n = particles_.size();
  std::vector<std::uint8_t> waking(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (asleep_[i] && island_woken[island_of_[i]]) waking[i] = 1;
  }
  sleep_tally_.wake_ups += static_cast<std::uint64_t>(std::count(island_woken.begin(), island_woken.end(), std::uint8_t{1}));
  std::vector<std::uint32_t> frozen;
  const auto& pairs = neighbors_.pairs();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const std::uint32_t i = pairs[k].i, j = pairs[k].j;
    if (asleep_[i] && asleep_[j] && (waking[i] || waking[j])) frozen.push_back(static_cast<std::uint32_t>(k));
  }
  std::vector<std::uint32_t> floor_of_waking;
  for (std::uint32_t i : near_floor_built_) {
    if (waking[i]) floor_of_waking.push_back(i);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!waking[i]) continue;
    asleep_[i] = 0;
    island_of_[i] = kNoIsland;
    rest_since_s_[i] = -1.0;
    ++sleep_tally_.spheres_woken;
  }
  // The frozen pairs and the waking spheres' floor contacts through the force loop, on member 0's
  // arrays (the particles' own: the members' sums are already in), the floor loop pointed at the
  // waking spheres alone.
  double rate = 0.0;
  std::string failure;
  near_floor_.swap(floor_of_waking);
  ForceShare share{0, frozen.size(), 0, n, particles_.force_N.data(), particles_.torque_Nm.data(), &failure, frozen.data()};
  if (adaptive()) share.crossing_rate = &rate;
  force_loop_(*this, share);
  near_floor_.swap(floor_of_waking);
  if (failure_.empty() && !failure.empty()) failure_ = failure;
  refresh_sleep_lists(true);
  return rate;
}

void Simulation::wake_all() {
  if (sleepers_ == 0) return;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    if (asleep_[i]) ++sleep_tally_.spheres_woken;
    asleep_[i] = 0;
    island_of_[i] = kNoIsland;
    rest_since_s_[i] = -1.0;
  }
  ++sleep_tally_.wake_ups;
  refresh_sleep_lists(true);
}

}  // namespace adh::scene
