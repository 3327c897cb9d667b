#include "scene/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "contact/contact_kernel.hpp"

namespace adh::scene {

using contact::ContactHistory;
using contact::PairKinematics;
using contact::PairLoad;

struct Simulation::Access {
  template <bool A, bool D, bool S, bool T, bool R>
  static void force_loop(Simulation& sim, const ForceShare& share);
  static ForceLoop select(const contact::ModelFlags& f);
};

namespace {
std::string describe_overlap(std::uint32_t i, std::int64_t j, double ratio) {
  std::ostringstream msg;
  msg << "overlap of sphere " << i << " with " << (j < 0 ? std::string("the floor") : "sphere " + std::to_string(j))
      << " reached " << ratio << " r_p (bound " << "exceeded): the time step is too large for this impact";
  return msg.str();
}
}  // namespace

// One member's share of the force loop: the pairs [pair_begin, pair_end) and the floor contacts
// of spheres [sphere_begin, sphere_end), with the roles fixed at compile time. Loads go into the
// member's own buffers, so members never write the same memory; each pair's history belongs to
// exactly one member.
template <bool A, bool D, bool S, bool T, bool R>
void Simulation::Access::force_loop(Simulation& sim, const ForceShare& share) {
  using Eval = contact::ContactEvaluator<A, D, S, T, R>;
  const Particles& p = sim.particles_;
  Vec3* force = share.force;
  Vec3* torque = share.torque;
  const auto& model = sim.setup_.model;
  const double dt = sim.setup_.time_step_s;
  const double overlap_bound = sim.setup_.max_overlap_ratio;
  const auto& pairs = sim.neighbors_.pairs();
  PairLoad load;
  for (std::size_t k = share.pair_begin; k < share.pair_end; ++k) {
    const std::uint32_t i = pairs[k].i, j = pairs[k].j;
    ContactHistory& h = sim.pair_history_[k];
    const Vec3 d = sim.setup_.box.separation(p.position_m[i], p.position_m[j]);
    const double reach = p.radius_m[i] + p.radius_m[j];
    const double dist2 = d.squaredNorm();
    if (!h.bonded && dist2 >= reach * reach) continue;  // the common case: neighbours not touching
    const double dist = std::sqrt(dist2);
    // Levers to the contact plane (r - δ/2): a pair turning as a rigid body then has no slip.
    const double overlap = reach - dist;
    const double lever_i = p.radius_m[i] - 0.5 * overlap, lever_j = p.radius_m[j] - 0.5 * overlap;
    PairKinematics kin{d / dist,
                       overlap,
                       p.velocity_m_s[i] - p.velocity_m_s[j],
                       lever_i * p.spin_rad_s[i] + lever_j * p.spin_rad_s[j],
                       p.spin_rad_s[i] - p.spin_rad_s[j],
                       lever_i,
                       lever_j};
    if (!Eval::evaluate(model.sphere, h, kin, dt, load)) continue;
    force[i] += load.force_i;
    force[j] -= load.force_i;
    torque[i] += load.torque_i;
    torque[j] += load.torque_j;
    if (kin.overlap_m > overlap_bound * p.radius_m[i] && share.failure->empty()) {
      *share.failure = describe_overlap(i, j, kin.overlap_m / p.radius_m[i]);
    }
  }
  if (!sim.setup_.floor) return;
  const Vec3 up(0.0, 0.0, 1.0);
  for (std::size_t i = share.sphere_begin; i < share.sphere_end; ++i) {
    ContactHistory& h = sim.floor_history_[i];
    const double overlap = p.radius_m[i] - p.position_m[i].z();
    if (!h.bonded && overlap < 0.0) continue;
    const double lever = p.radius_m[i] - overlap;  // centre to the floor plane
    PairKinematics kin{up, overlap, p.velocity_m_s[i], lever * p.spin_rad_s[i], p.spin_rad_s[i], lever, 0.0};
    if (!Eval::evaluate(model.floor, h, kin, dt, load)) continue;
    force[i] += load.force_i;
    torque[i] += load.torque_i;
    if (overlap > overlap_bound * p.radius_m[i] && share.failure->empty()) {
      *share.failure = describe_overlap(static_cast<std::uint32_t>(i), -1, overlap / p.radius_m[i]);
    }
  }
}

Simulation::ForceLoop Simulation::Access::select(const contact::ModelFlags& f) {
  // 32 instantiations; the index is the flag bits.
  static constexpr ForceLoop table[32] = {
#define ADH_LOOP(n) &force_loop<bool((n) & 16), bool((n) & 8), bool((n) & 4), bool((n) & 2), bool((n) & 1)>
      ADH_LOOP(0),  ADH_LOOP(1),  ADH_LOOP(2),  ADH_LOOP(3),  ADH_LOOP(4),  ADH_LOOP(5),  ADH_LOOP(6),
      ADH_LOOP(7),  ADH_LOOP(8),  ADH_LOOP(9),  ADH_LOOP(10), ADH_LOOP(11), ADH_LOOP(12), ADH_LOOP(13),
      ADH_LOOP(14), ADH_LOOP(15), ADH_LOOP(16), ADH_LOOP(17), ADH_LOOP(18), ADH_LOOP(19), ADH_LOOP(20),
      ADH_LOOP(21), ADH_LOOP(22), ADH_LOOP(23), ADH_LOOP(24), ADH_LOOP(25), ADH_LOOP(26), ADH_LOOP(27),
      ADH_LOOP(28), ADH_LOOP(29), ADH_LOOP(30), ADH_LOOP(31),
#undef ADH_LOOP
  };
  const int index = (f.adhesion ? 16 : 0) | (f.damping ? 8 : 0) | (f.sliding ? 4 : 0) | (f.twisting ? 2 : 0) |
                    (f.rolling ? 1 : 0);
  return table[index];
}

namespace {
double max_radius(const Particles& p) {
  double r_max = 0.0;
  for (double r : p.radius_m) r_max = std::max(r_max, r);
  return r_max;
}
// The list must hold every pair a bonded neck can still join: 2 r + δ_C under adhesion.
double list_cutoff(const SimulationSetup& s, const Particles& p) {
  return 2.0 * max_radius(p) + s.model.sphere.max_neck_stretch_m(s.model.flags.adhesion);
}
double list_skin(const SimulationSetup& s, const Particles& p) {
  return std::max(s.skin_ratio * max_radius(p), 2.0 * s.model.sphere.max_neck_stretch_m(s.model.flags.adhesion));
}
}  // namespace

Simulation::Simulation(SimulationSetup setup, Particles particles)
    : setup_(std::move(setup)),
      particles_(std::move(particles)),
      neighbors_(list_cutoff(setup_, particles_), list_skin(setup_, particles_)),
      team_(setup_.threads) {
  if (!(setup_.time_step_s > 0.0) || !std::isfinite(setup_.time_step_s)) {
    throw std::invalid_argument("time step must be positive and finite");
  }
  floor_history_.assign(particles_.size(), ContactHistory{});
  member_force_.assign(team_.size() - 1, std::vector<Vec3>(particles_.size(), Vec3::Zero()));
  member_torque_.assign(team_.size() - 1, std::vector<Vec3>(particles_.size(), Vec3::Zero()));
  member_failure_.assign(team_.size(), std::string());
  force_loop_ = Access::select(setup_.model.flags);
  for (Vec3& r : particles_.position_m) setup_.box.wrap(r);
  rebuild_neighbors();
  compute_forces();
}

void Simulation::rebuild_neighbors() {
  // Carry each bonded contact's history over to the new list by a merge of the two sorted lists.
  const std::vector<NeighborPair> old_pairs = neighbors_.pairs();
  std::vector<ContactHistory> old_history;
  old_history.swap(pair_history_);
  neighbors_.build(particles_.position_m, setup_.box);
  const auto& pairs = neighbors_.pairs();
  pair_history_.assign(pairs.size(), ContactHistory{});
  std::size_t o = 0;
  for (std::size_t k = 0; k < pairs.size() && o < old_pairs.size(); ++k) {
    while (o < old_pairs.size() && old_pairs[o] < pairs[k]) ++o;
    if (o < old_pairs.size() && old_pairs[o] == pairs[k]) pair_history_[k] = old_history[o];
  }
}

// Member 0 accumulates into the particles' own arrays, member t > 0 into its buffers, which
// are then added in member order: the result is bit-identical for a given thread count, and
// identical to serial within round-off (the sums are only regrouped).
void Simulation::compute_forces() {
  const std::size_t n = particles_.size();
  for (std::size_t i = 0; i < n; ++i) {
    particles_.force_N[i] = particles_.driven[i] ? Vec3::Zero() : Vec3(particles_.mass_kg[i] * setup_.gravity_m_s2);
    particles_.torque_Nm[i].setZero();
  }
  const int members = team_.size();
  const std::size_t npairs = neighbors_.pairs().size();
  for (auto& f : member_failure_) f.clear();
  team_.run([&](int t) {
    auto share_of = [&](std::size_t total) { return std::pair{total * t / members, total * (t + 1) / members}; };
    const auto [p0, p1] = share_of(npairs);
    const auto [s0, s1] = share_of(n);
    Vec3* force = t == 0 ? particles_.force_N.data() : member_force_[t - 1].data();
    Vec3* torque = t == 0 ? particles_.torque_Nm.data() : member_torque_[t - 1].data();
    force_loop_(*this, ForceShare{p0, p1, s0, s1, force, torque, &member_failure_[t]});
  });
  if (members > 1) {
    team_.run([&](int t) {
      for (std::size_t i = n * t / members; i < n * (t + 1) / members; ++i) {
        for (int m = 0; m < members - 1; ++m) {
          particles_.force_N[i] += member_force_[m][i];
          particles_.torque_Nm[i] += member_torque_[m][i];
          member_force_[m][i].setZero();
          member_torque_[m][i].setZero();
        }
      }
    });
  }
  for (const auto& f : member_failure_) {
    if (failure_.empty() && !f.empty()) failure_ = f;
  }
}

void Simulation::refresh_forces() {
  for (Vec3& r : particles_.position_m) setup_.box.wrap(r);
  rebuild_neighbors();
  compute_forces();
}

void Simulation::step() {
  if (!ok()) return;
  const double dt = setup_.time_step_s;
  Particles& p = particles_;
  const std::size_t n = p.size();
  // Half kick and drift (velocity Verlet; the half-step velocities feed the dashpots).
  for (std::size_t i = 0; i < n; ++i) {
    if (!p.driven[i]) {
      p.velocity_m_s[i] += (0.5 * dt / p.mass_kg[i]) * p.force_N[i];
      p.spin_rad_s[i] += (0.5 * dt / p.inertia_kg_m2[i]) * p.torque_Nm[i];
    }
    p.position_m[i] += dt * p.velocity_m_s[i];
    setup_.box.wrap(p.position_m[i]);
    if (setup_.lid_m > 0.0 && p.position_m[i].z() > setup_.lid_m && p.velocity_m_s[i].z() > 0.0 && !p.driven[i]) {
      p.velocity_m_s[i].z() = -p.velocity_m_s[i].z();
      ++lid_reflections_;
    }
  }
  if (neighbors_.needs_rebuild(p.position_m, setup_.box)) rebuild_neighbors();
  compute_forces();
  for (std::size_t i = 0; i < n; ++i) {
    if (p.driven[i]) continue;
    p.velocity_m_s[i] += (0.5 * dt / p.mass_kg[i]) * p.force_N[i];
    p.spin_rad_s[i] += (0.5 * dt / p.inertia_kg_m2[i]) * p.torque_Nm[i];
  }
  time_s_ += dt;
  ++steps_;
  check_state();
}

// NaN/Inf, a sphere through the floor or out of the top end the run as failed, never as a result.
void Simulation::check_state() {
  const Particles& p = particles_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& r = p.position_m[i];
    if (!r.allFinite() || !p.velocity_m_s[i].allFinite() || !p.spin_rad_s[i].allFinite()) {
      failure_ = "non-finite state of sphere " + std::to_string(i) + " at step " + std::to_string(steps_);
      return;
    }
    if (setup_.floor && r.z() < 0.0) {
      failure_ = "sphere " + std::to_string(i) + " passed through the floor at step " + std::to_string(steps_);
      return;
    }
    if (setup_.ceiling_m > 0.0 && r.z() > setup_.ceiling_m) {
      failure_ = "sphere " + std::to_string(i) + " left the box through the open top at step " +
                 std::to_string(steps_);
      return;
    }
  }
}

double Simulation::kinetic_energy_J() const {
  double e = 0.0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    e += 0.5 * particles_.mass_kg[i] * particles_.velocity_m_s[i].squaredNorm() +
         0.5 * particles_.inertia_kg_m2[i] * particles_.spin_rad_s[i].squaredNorm();
  }
  return e;
}

std::vector<BondedPair> Simulation::bonded_pairs() const {
  std::vector<BondedPair> out;
  const auto& pairs = neighbors_.pairs();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (pair_history_[k].bonded) out.push_back({pairs[k].i, pairs[k].j});
  }
  return out;
}

std::size_t Simulation::bonded_floor_contacts() const {
  std::size_t count = 0;
  for (const auto& h : floor_history_) count += h.bonded ? 1 : 0;
  return count;
}

}  // namespace adh::scene
