#include "scene/simulation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "contact/contact_kernel.hpp"
#include "core/lanes.hpp"

namespace adh::scene {

using contact::ContactHistory;
using contact::ContactRecord;
using contact::PairKinematics;
using contact::PairLoad;

struct Simulation::Access {
  template <class... Roles>
  static void force_loop(Simulation& sim, const ForceShare& share);
  template <class... Roles>
  struct LoopOf {
    static constexpr ForceLoop value = &force_loop<Roles...>;
  };
  static ForceLoop select(const contact::ModelFlags& f);
};

namespace {
// Contacts the force loop takes through its passes at a time: their staging (TouchingBlock,
// about 20 KB) stays in the first-level cache between the passes.
constexpr std::size_t kBlockContacts = 64;

// The pairs in contact of one block, found by the force loop's first pass, laid out field by
// field (one array per component) so that its second pass loads four contacts' values with one
// instruction. kLanes slots past the block take the padding.
struct TouchingBlock {
  static constexpr std::size_t kSlots = kBlockContacts + kLanes;
  std::array<std::uint32_t, kSlots> pair;  // index into the neighbour list and the pair history
  // In: n (from j to i), δ, v_i - v_j, Ω_i, Ω_j, r_i, r_j, and the history. Out: the history,
  // the loads on i (force, torque) and j (torque), and v_n and F·n for the adaptive step's probe.
  std::array<double, kSlots> nx, ny, nz, overlap, vx, vy, vz, wix, wiy, wiz, wjx, wjy, wjz, ri, rj, sx, sy, sz, rx,
      ry, rz, twist, root, trend, fx, fy, fz, tix, tiy, tiz, tjx, tjy, tjz, vn, fn;

  static void put(std::size_t c, const Vec3& v, std::array<double, kSlots>& x, std::array<double, kSlots>& y,
                  std::array<double, kSlots>& z) {
    x[c] = v.x(), y[c] = v.y(), z[c] = v.z();
  }
  static LaneVec3 lanes(std::size_t c, const std::array<double, kSlots>& x, const std::array<double, kSlots>& y,
                        const std::array<double, kSlots>& z) {
    return {load_lanes(&x[c]), load_lanes(&y[c]), load_lanes(&z[c])};
  }
  static void store(const LaneVec3& v, std::size_t c, std::array<double, kSlots>& x, std::array<double, kSlots>& y,
                    std::array<double, kSlots>& z) {
    store_lanes(v.x, &x[c]), store_lanes(v.y, &y[c]), store_lanes(v.z, &z[c]);
  }
  static Vec3 at(std::size_t c, const std::array<double, kSlots>& x, const std::array<double, kSlots>& y,
                 const std::array<double, kSlots>& z) {
    return Vec3(x[c], y[c], z[c]);
  }
  // The slots from `count` up to the next multiple of kLanes repeat the last contact, so the
  // second pass computes on real values there (and its results are dropped).
  void pad(std::size_t count) {
    for (auto* f : {&nx, &ny, &nz, &overlap, &vx, &vy, &vz, &wix, &wiy, &wiz, &wjx, &wjy, &wjz, &ri, &rj, &sx, &sy,
                    &sz, &rx, &ry, &rz, &twist, &root, &trend}) {
      for (std::size_t c = count; c % kLanes != 0; ++c) (*f)[c] = (*f)[count - 1];
    }
  }
};

// The adaptive step's rate 1/Δt' for a contact of half-step normal speed v_n under its own normal
// force F_n, in a step of Δt: the next step's drift moves the overlap by
// Δt' (|v_n| + a (Δt + Δt') / 2) (the two half kicks between them), held to the allowed crossing
// c, with the pair's acceleration a = F_n / m* taken twice (each sphere's other contacts act too).
// A contact at its turning point (v_n = 0) is then still resolved by its acceleration.
inline double contact_crossing_rate(double v_n, double f_n, double inv_mass, double crossing, double dt) {
  const double a = 2.0 * std::abs(f_n) * inv_mass, v = std::abs(v_n) + 0.5 * a * dt;
  return (v + std::sqrt(v * v + 2.0 * a * crossing)) / (2.0 * crossing);
}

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
template <class... Roles>
[[gnu::flatten]] void Simulation::Access::force_loop(Simulation& sim, const ForceShare& share) {
  using Eval = contact::ContactEvaluator<Roles...>;
  // Everything the loop reads is copied into locals first (the coefficients too): Eigen's vector
  // stores may alias anything, so through references the compiler would reload every pointer and
  // coefficient after each force it adds.
  const Particles& p = sim.particles_;
  const Vec3* position = p.position_m.data();
  const Vec3* velocity = p.velocity_m_s.data();
  const Vec3* spin = p.spin_rad_s.data();
  const double* radius = p.radius_m.data();
  Vec3* const force = share.force;
  Vec3* const torque = share.torque;
  const double dt = sim.setup_.time_step_s;
  const double overlap_bound = sim.setup_.max_overlap_ratio;
  const Box& box = sim.setup_.box;
  const NeighborPair* const pairs = sim.neighbors_.pairs().data();
  ContactHistory* const pair_history = sim.pair_history_.data();
  Simulation::BondFlag* const pair_bonded = sim.pair_bonded_.data();
  const contact::PairCoefficients sphere = sim.setup_.model.sphere;
  // The adaptive step's probe (docs/physics.md (3.3)): the largest rate at which a contact's
  // normal speed |v_n| eats its allowed crossing, and at which a pair not yet touching but within
  // reach of the next step closes its gap plus that crossing. Off (null), it costs a test.
  const bool probe = share.crossing_rate != nullptr;
  const double inv_pair_mass = 1.0 / sphere.geometry.mass_kg;  // 1 / m*
  const double pair_crossing = sim.pair_crossing_m_, near_pair = sim.near_pair_m_;
  double rate = 0.0;
  // Three passes over each block of pairs. The first finds the contacts, one pair at a time. The
  // second solves their normal role (the JKR root is an iteration with a division at every
  // turn), carries their springs to the new normal and computes their loads, four contacts at a
  // time (core/lanes.hpp): a contact's load is a long chain of dependent arithmetic with
  // divisions and roots in it, and four independent chains fill the processor's vector units.
  // The third adds the loads to the spheres and stores the springs, one contact at a time, in the
  // order of the pairs (so that sums come out as they would one contact after the other). Blocks
  // of kBlockContacts keep a block's contacts in cache between the passes (over a whole share of
  // 1e5 spheres they would go to memory and back three times) and need no scratch on the heap.
  TouchingBlock t;
  for (std::size_t m = share.pair_begin; m < share.pair_end;) {
    std::size_t count = 0;
    for (; m < share.pair_end && count < kBlockContacts; ++m) {
      const std::size_t k = share.pair_index ? share.pair_index[m] : m;
      const std::uint32_t i = pairs[k].i, j = pairs[k].j;
      bool& bonded = pair_bonded[k].bonded;
      const Vec3 d = box.separation(position[i], position[j]);
      const double reach = radius[i] + radius[j];
      const double dist2 = d.squaredNorm();
      if (!bonded && dist2 >= reach * reach) {  // the common case: neighbours not touching
        if (probe && dist2 < (reach + near_pair) * (reach + near_pair)) {
          const double dist = std::sqrt(dist2);
          const double closing = -(velocity[i] - velocity[j]).dot(d) / dist;
          if (closing > 0.0) rate = std::max(rate, closing / (dist - reach + pair_crossing));
        }
        continue;
      }
      const double dist = std::sqrt(dist2);
      const double overlap = reach - dist;
      ContactHistory& h = pair_history[k];
      if (!Eval::keeps_contact(sphere, bonded, h, overlap)) continue;
      const std::size_t c = count++;
      t.pair[c] = static_cast<std::uint32_t>(k);
      t.put(c, d * (1.0 / dist), t.nx, t.ny, t.nz);
      t.overlap[c] = overlap;
      t.put(c, velocity[i] - velocity[j], t.vx, t.vy, t.vz);
      t.put(c, spin[i], t.wix, t.wiy, t.wiz);
      t.put(c, spin[j], t.wjx, t.wjy, t.wjz);
      t.ri[c] = radius[i], t.rj[c] = radius[j];
      t.put(c, h.sliding_m, t.sx, t.sy, t.sz);
      t.put(c, h.rolling_m, t.rx, t.ry, t.rz);
      t.twist[c] = h.twist_rad, t.root[c] = h.jkr_root, t.trend[c] = h.jkr_root_trend;
    }
    if (count == 0) continue;
    t.pad(count);
    for (std::size_t c = 0; c < count; c += kLanes) {
      const LaneVec3 n = t.lanes(c, t.nx, t.ny, t.nz);
      const Lanes overlap = load_lanes(&t.overlap[c]);
      // Levers to the contact plane (r - δ/2): a pair turning as a rigid body then has no slip.
      const Lanes lever_i = load_lanes(&t.ri[c]) - 0.5 * overlap, lever_j = load_lanes(&t.rj[c]) - 0.5 * overlap;
      const LaneVec3 spin_i = t.lanes(c, t.wix, t.wiy, t.wiz), spin_j = t.lanes(c, t.wjx, t.wjy, t.wjz);
      const contact::PairKinematicsOf<LaneVec3> kin{
          n, overlap, t.lanes(c, t.vx, t.vy, t.vz), lever_i * spin_i + lever_j * spin_j, spin_i - spin_j, lever_i, lever_j};
      contact::LaneHistory hist{t.lanes(c, t.sx, t.sy, t.sz), t.lanes(c, t.rx, t.ry, t.rz), load_lanes(&t.twist[c]),
                                load_lanes(&t.root[c]), load_lanes(&t.trend[c])};
      const contact::NormalEvalOf<Lanes> ne = Eval::normal(sphere, hist, overlap);
      Eval::carry_springs(hist, n);
      contact::PairLoadOf<LaneVec3> lane_load;
      Eval::apply(sphere, hist, kin, ne, dt, lane_load);
      t.store(hist.sliding_m, c, t.sx, t.sy, t.sz);
      t.store(hist.rolling_m, c, t.rx, t.ry, t.rz);
      store_lanes(hist.twist_rad, &t.twist[c]);
      store_lanes(hist.jkr_root, &t.root[c]);
      store_lanes(hist.jkr_root_trend, &t.trend[c]);
      t.store(lane_load.force_i, c, t.fx, t.fy, t.fz);
      t.store(lane_load.torque_i, c, t.tix, t.tiy, t.tiz);
      t.store(lane_load.torque_j, c, t.tjx, t.tjy, t.tjz);
      if (probe) {
        store_lanes(kin.velocity_m_s.dot(n), &t.vn[c]);
        store_lanes(lane_load.force_i.dot(n), &t.fn[c]);
      }
    }
    // The loads on i are summed in registers while successive contacts share i (the pairs are
    // sorted by i), in the same order as through memory; j is never i, so none of its loads
    // reaches the held sums.
    constexpr std::uint32_t kNone = ~std::uint32_t{0};
    std::uint32_t held = kNone;
    Vec3 force_held = Vec3::Zero(), torque_held = Vec3::Zero();
    for (std::size_t c = 0; c < count; ++c) {
      const std::uint32_t i = pairs[t.pair[c]].i, j = pairs[t.pair[c]].j;
      if (i != held) {
        if (held != kNone) force[held] = force_held, torque[held] = torque_held;
        held = i, force_held = force[i], torque_held = torque[i];
      }
      ContactHistory& h = pair_history[t.pair[c]];
      h.sliding_m = t.at(c, t.sx, t.sy, t.sz);
      h.rolling_m = t.at(c, t.rx, t.ry, t.rz);
      h.twist_rad = t.twist[c], h.jkr_root = t.root[c], h.jkr_root_trend = t.trend[c];
      const Vec3 f = t.at(c, t.fx, t.fy, t.fz);
      force_held += f;
      force[j] -= f;
      torque_held += t.at(c, t.tix, t.tiy, t.tiz);
      torque[j] += t.at(c, t.tjx, t.tjy, t.tjz);
      if (probe) rate = std::max(rate, contact_crossing_rate(t.vn[c], t.fn[c], inv_pair_mass, pair_crossing, dt));
      if (t.overlap[c] > overlap_bound * radius[i] && share.failure->empty()) {
        *share.failure = describe_overlap(i, j, t.overlap[c] / radius[i]);
      }
    }
    if (held != kNone) force[held] = force_held, torque[held] = torque_held;
  }
  if (probe) *share.crossing_rate = rate;
  if (!sim.setup_.floor) return;
  PairLoad load;
  const double floor_crossing = sim.floor_crossing_m_, near_floor = 0.5 * near_pair;
  const contact::PairCoefficients floor = sim.setup_.model.floor;
  const double inv_floor_mass = 1.0 / floor.geometry.mass_kg;
  ContactRecord* const floor_history = sim.floor_history_.data();
  const Vec3 up(0.0, 0.0, 1.0);
  // The share's spheres among those near the floor (the rest cannot touch it before the next
  // rebuild, nor come within the probe's reach: near_floor_).
  const auto& near = sim.near_floor_;
  const auto first = std::lower_bound(near.begin(), near.end(), share.sphere_begin);
  const auto last = std::lower_bound(first, near.end(), share.sphere_end);
  for (auto it = first; it != last; ++it) {
    const std::size_t i = *it;
    ContactRecord& h = floor_history[i];
    const double overlap = radius[i] - position[i].z();
    if (!h.bonded && overlap < 0.0) {
      if (probe && -overlap < near_floor && velocity[i].z() < 0.0) {
        rate = std::max(rate, -velocity[i].z() / (floor_crossing - overlap));
      }
      continue;
    }
    const double lever = radius[i] - overlap;  // centre to the floor plane
    PairKinematics kin{up, overlap, velocity[i], lever * spin[i], spin[i], lever, 0.0};
    if (!Eval::evaluate(floor, h, kin, dt, load)) continue;
    if (probe) {
      rate = std::max(rate, contact_crossing_rate(velocity[i].z(), load.force_i.z(), inv_floor_mass, floor_crossing, dt));
    }
    force[i] += load.force_i;
    torque[i] += load.torque_i;
    if (overlap > overlap_bound * radius[i] && share.failure->empty()) {
      *share.failure = describe_overlap(static_cast<std::uint32_t>(i), -1, overlap / radius[i]);
    }
  }
  if (probe) *share.crossing_rate = rate;
}

Simulation::ForceLoop Simulation::Access::select(const contact::ModelFlags& f) {
  // One force loop per combination of the role list's choices, generated from the list.
  return contact::RoleTable<ForceLoop, LoopOf, contact::ContactRoles>::lookup(f);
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
  floor_history_.assign(particles_.size(), ContactRecord{});
  build_ladder();
  derive_kicks();
  member_force_.assign(team_.size() - 1, std::vector<Vec3>(particles_.size(), Vec3::Zero()));
  member_torque_.assign(team_.size() - 1, std::vector<Vec3>(particles_.size(), Vec3::Zero()));
  member_failure_.assign(team_.size(), std::string());
  member_moved2_.assign(team_.size(), 0.0);
  member_reflections_.assign(team_.size(), 0);
  member_speed2_.assign(team_.size(), 0.0);
  member_crossing_rate_.assign(team_.size(), 0.0);
  force_loop_ = Access::select(setup_.model.flags);
  if (sleeping_enabled()) resize_sleep_state();
  for (Vec3& r : particles_.position_m) setup_.box.wrap(r);
  rebuild_neighbors();
  compute_forces();
}

void Simulation::derive_kicks() {
  const double dt = setup_.time_step_s;
  kick_velocity_.resize(particles_.size());
  kick_spin_.resize(particles_.size());
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    kick_velocity_[i] = 0.5 * dt / particles_.mass_kg[i];
    kick_spin_[i] = 0.5 * dt / particles_.inertia_kg_m2[i];
  }
}

// The rungs time_step_s · 2^(k/4) from two octaves below the step that holds a contact closing at U0
// (closing speeds above U0: a sphere landing on one that rebounds, two meeting head-on) up to
// max_time_step_s, and that bound. A quarter octave keeps the step within 19 % of what the bed
// allows while it moves rarely; without adhesion there is no δ_C to resolve and the rule's step is already the coarsest,
// so the step stays fixed. A run starts on the rule's own rung.
void Simulation::build_ladder() {
  ladder_.clear();
  const double finest = setup_.time_step_s, coarsest = setup_.max_time_step_s;
  pair_crossing_m_ = setup_.resolution_fraction * setup_.model.sphere.max_neck_stretch_m(setup_.model.flags.adhesion);
  floor_crossing_m_ = setup_.resolution_fraction * setup_.model.floor.max_neck_stretch_m(setup_.model.flags.adhesion);
  if (!(coarsest > finest) || !(pair_crossing_m_ > 0.0) || !(floor_crossing_m_ > 0.0)) return;
  if (!(setup_.resolution_fraction > 0.0 && setup_.resolution_fraction <= 0.2)) {
    throw std::invalid_argument("resolution_fraction must be in (0, 0.2]");
  }
  // The rule's step crosses δ_C / 5 at U0; a finer crossing f needs 0.2 / f of it, log2(0.2 / f) octaves.
  rungs_below_rule_ = kRungsBelowU0Step + static_cast<int>(std::ceil(4.0 * std::log2(0.2 / setup_.resolution_fraction) - 1e-9));
  for (int k = -rungs_below_rule_; finest * std::exp2(0.25 * k) < coarsest; ++k) ladder_.push_back(finest * std::exp2(0.25 * k));
  ladder_.push_back(coarsest);  // the top rung is the bound itself, not the rung below it
  rung_ = rungs_below_rule_;
  tally_ = {finest, finest, 0, 0};
}

// After a step: the next one is the coarsest rung at which no contact or near pair crosses more
// than its allowed crossing (rate × Δt ≤ 1); a step that even the finest rung cannot resolve is
// counted.
void Simulation::follow_bed(double crossing_rate_per_s) {
  std::size_t rung = ladder_.size() - 1;
  while (rung > 0 && crossing_rate_per_s * ladder_[rung] > 1.0) --rung;
  if (rung == 0 && crossing_rate_per_s * ladder_[0] > 1.0) ++tally_.steps_at_floor_needing_less;
  if (rung == rung_) return;
  rung_ = rung;
  setup_.time_step_s = ladder_[rung];
  derive_kicks();
  ++tally_.changes;
  tally_.min_s = std::min(tally_.min_s, ladder_[rung]);
  tally_.max_s = std::max(tally_.max_s, ladder_[rung]);
}

void Simulation::rebuild_neighbors() {
  moved_since_build_.assign(particles_.size(), Vec3::Zero());
  // Carry each bonded contact's history over to the new list by a merge of the two sorted lists.
  const std::vector<NeighborPair> old_pairs = neighbors_.pairs();
  std::vector<ContactHistory> old_history;
  std::vector<BondFlag> old_bonded;
  old_history.swap(pair_history_);
  old_bonded.swap(pair_bonded_);
  neighbors_.build(particles_.position_m, setup_.box);
  const auto& pairs = neighbors_.pairs();
  pair_history_.assign(pairs.size(), ContactHistory{});
  pair_bonded_.assign(pairs.size(), BondFlag{});
  std::size_t o = 0;
  for (std::size_t k = 0; k < pairs.size() && o < old_pairs.size(); ++k) {
    while (o < old_pairs.size() && old_pairs[o] < pairs[k]) ++o;
    if (o < old_pairs.size() && old_pairs[o] == pairs[k]) {
      pair_history_[k] = old_history[o];
      pair_bonded_[k] = old_bonded[o];
    }
  }
  find_near_floor(neighbors_.skin_m());
  if (sleepers_ > 0) {  // the pairs' indices moved, and no sphere has drifted since this build
    near_floor_built_ = near_floor_;
    sleeper_moved2_ = 0.0;
    refresh_sleep_lists(false);
  }
}

// The spheres bonded to the floor or less than reach_m above it. Until the next rebuild no sphere
// drifts more than half the skin less the adaptive step's lookahead L (rebuild_threshold2), so
// with a reach of one skin a sphere left out stays at least L above the floor: it can neither
// touch it nor come within the probe's reach (L), and the floor loop skips it. step() widens the
// list to every sphere in the rare step whose L exceeds the skin.
void Simulation::find_near_floor(double reach_m) {
  near_floor_.clear();
  if (!setup_.floor) return;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    if (floor_history_[i].bonded || particles_.position_m[i].z() - particles_.radius_m[i] < reach_m) {
      near_floor_.push_back(static_cast<std::uint32_t>(i));
    }
  }
}

// Member 0 accumulates into the particles' own arrays, member t > 0 into its buffers, which
// are then added in member order: the result is bit-identical for a given thread count, and
// identical to serial within round-off (the sums are only regrouped).
// Each team member but the first wrote its forces into a buffer of its own; summing them into the
// particles in member order (and clearing them for the next step) keeps a run bit-identical for
// one thread count. The first failure any member met is the step's.
void Simulation::gather_member_shares(std::size_t n, int members) {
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

void Simulation::compute_forces(bool probe) {
  const std::size_t n = particles_.size();
  const int members = team_.size();
  team_.run([&](int t) {
    for (std::size_t i = n * t / members; i < n * (t + 1) / members; ++i) {
      particles_.force_N[i] = particles_.driven[i] ? Vec3::Zero() : Vec3(particles_.mass_kg[i] * setup_.gravity_m_s2);
      particles_.torque_Nm[i].setZero();
    }
  });
  const std::size_t npairs = neighbors_.pairs().size();
  for (auto& f : member_failure_) f.clear();
  team_.run([&](int t) {
    auto share_of = [&](std::size_t total) { return std::pair{total * t / members, total * (t + 1) / members}; };
    const auto [p0, p1] = share_of(npairs);
    const auto [s0, s1] = share_of(n);
    Vec3* force = t == 0 ? particles_.force_N.data() : member_force_[t - 1].data();
    Vec3* torque = t == 0 ? particles_.torque_Nm.data() : member_torque_[t - 1].data();
    ForceShare share{p0, p1, s0, s1, force, torque, &member_failure_[t]};
    if (probe) share.crossing_rate = &member_crossing_rate_[t];
    force_loop_(*this, share);
  });
  gather_member_shares(n, members);
}

void Simulation::add_spheres(const std::vector<Vec3>& positions_m, const Vec3& velocity_m_s, double radius_m,
                             double density_kg_m3) {
  if (positions_m.empty()) return;
  for (Vec3 x : positions_m) {
    setup_.box.wrap(x);
    particles_.add(x, velocity_m_s, radius_m, density_kg_m3);
    particles_.force_N.back() = particles_.mass_kg.back() * setup_.gravity_m_s2;
  }
  const std::size_t n = particles_.size();
  floor_history_.resize(n, ContactRecord{});
  derive_kicks();
  for (auto& f : member_force_) f.assign(n, Vec3::Zero());
  for (auto& t : member_torque_) t.assign(n, Vec3::Zero());
  if (sleeping_enabled()) resize_sleep_state();
  rebuild_neighbors();
}

void Simulation::refresh_forces() {
  wake_all();  // an edited sphere may sit in an island whose contacts are frozen
  derive_kicks();
  for (Vec3& r : particles_.position_m) setup_.box.wrap(r);
  rebuild_neighbors();
  compute_forces();
}

// The per-sphere arrays of a step as raw pointers, with the scalars a step needs copied beside
// them. Eigen's vector stores may alias anything, so a loop that reached the arrays through
// Particles& and SimulationSetup& would reload every array pointer, bound and setting after each
// store; a SphereView copied into the loop keeps them in registers.
struct SphereView {
  Vec3* position;
  Vec3* velocity;
  Vec3* spin;
  const Vec3* force;
  const Vec3* torque;
  const std::uint8_t* driven;
  const double* kick_velocity;  // 0.5 Δt / m
  const double* kick_spin;      // 0.5 Δt / I
  Vec3* moved;                  // drift since the list was built
  double dt;
  Box box;
  double lid_m;
  bool floor;
  double ceiling_m;
};

namespace {
// The two halves of velocity Verlet for one sphere; step() and coast() share them so that a
// sphere in free flight follows the same arithmetic in both.
inline void half_kick(const SphereView& v, std::size_t i) {
  v.velocity[i] += v.kick_velocity[i] * v.force[i];
  v.spin[i] += v.kick_spin[i] * v.torque[i];
}
// Moves sphere i by Δt v (added to its drift too).
inline void move(const SphereView& v, std::size_t i) {
  const Vec3 dx = v.dt * v.velocity[i];
  v.position[i] += dx;
  v.moved[i] += dx;
}
// Whether sphere i has left the periodic cell or passed the lid: bound() has work to do.
inline bool out_of_bounds(const SphereView& v, std::size_t i) {
  const Vec3& r = v.position[i];
  const double side = v.box.side_m, lid = v.lid_m > 0.0 ? v.lid_m : std::numeric_limits<double>::infinity();
  const bool out_of_cell = v.box.periodic() && (r.x() < 0.0 || r.x() >= side || r.y() < 0.0 || r.y() >= side);
  return out_of_cell || r.z() > lid;
}
// Wraps sphere i into the periodic cell; returns true when the lid reflected it.
inline bool bound(const SphereView& v, std::size_t i) {
  v.box.wrap(v.position[i]);
  if (v.lid_m > 0.0 && v.position[i].z() > v.lid_m && v.velocity[i].z() > 0.0 && !v.driven[i]) {
    v.velocity[i].z() = -v.velocity[i].z();
    return true;
  }
  return false;
}
// Moves sphere i by Δt v, wraps it and reflects it off the lid; returns true when the lid did.
inline bool drift(const SphereView& v, std::size_t i) {
  move(v, i);
  return bound(v, i);
}
// The test of check_sphere without its messages, inline on the step's path: finite, above the
// floor, below the ceiling. (x - x is NaN for an infinite or NaN x, 0 otherwise.)
inline bool state_ok(const SphereView& v, std::size_t i) {
  const Vec3& r = v.position[i];
  const double probe = (r - r).sum() + (v.velocity[i] - v.velocity[i]).sum() + (v.spin[i] - v.spin[i]).sum();
  return probe == 0.0 && !(v.floor && r.z() < 0.0) && !(v.ceiling_m > 0.0 && r.z() > v.ceiling_m);
}

struct KickDriftTally {
  double moved2 = 0.0;            // largest squared drift since the build
  double speed2 = 0.0;            // largest squared speed of the drift
  std::uint64_t reflections = 0;  // lid reflections
};

// The first half of a step for spheres [begin, end): half kick and drift; with kSpeed (the
// adaptive step) the largest speed too.
template <bool kSpeed>
KickDriftTally kick_and_drift(const SphereView v, std::size_t begin, std::size_t end) {
  KickDriftTally tally;
  // Spheres leave the cell or pass the lid in few steps: the loop only notes that one did, and a
  // second loop wraps and reflects (what each sphere's drift would have done at once: nothing
  // else in the loop reads a position or the lid's reflection).
  bool any_out = false;
  for (std::size_t i = begin; i < end; ++i) {
    if (!v.driven[i]) half_kick(v, i);
    if constexpr (kSpeed) tally.speed2 = std::max(tally.speed2, v.velocity[i].squaredNorm());
    move(v, i);
    any_out |= out_of_bounds(v, i);
    tally.moved2 = std::max(tally.moved2, v.moved[i].squaredNorm());
  }
  if (any_out) {
    for (std::size_t i = begin; i < end; ++i) tally.reflections += bound(v, i);
  }
  return tally;
}

// The second half kick of spheres [begin, end); returns the first sphere whose state is not
// ok, or `end`.
std::size_t kick_and_check(const SphereView v, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    if (!v.driven[i]) half_kick(v, i);
  }
  // The state check over the share's numbers all at once, as flags (a loop the compiler runs
  // four or eight numbers at a time): x - x is not 0 for an infinite or NaN x. Only a share that
  // fails is searched sphere by sphere for the first that does.
  if (begin == end) return end;  // an empty share (fewer spheres than members): nothing to index
  const std::size_t count = 3 * (end - begin);
  const double* r = v.position[begin].data();
  const double* u = v.velocity[begin].data();
  const double* w = v.spin[begin].data();
  unsigned not_finite = 0;
  for (std::size_t k = 0; k < count; ++k) {
    not_finite |= unsigned(r[k] - r[k] != 0.0) | unsigned(u[k] - u[k] != 0.0) | unsigned(w[k] - w[k] != 0.0);
  }
  unsigned outside = 0;
  const double ceiling = v.ceiling_m > 0.0 ? v.ceiling_m : std::numeric_limits<double>::infinity();
  const double floor_z = v.floor ? 0.0 : -std::numeric_limits<double>::infinity();
  for (std::size_t k = 2; k < count; k += 3) outside |= unsigned(r[k] < floor_z) | unsigned(r[k] > ceiling);
  if (not_finite == 0 && outside == 0) return end;
  for (std::size_t i = begin; i < end; ++i) {
    if (!state_ok(v, i)) return i;
  }
  return end;
}
// The sleeping path's halves of a step (Simulation::step_with_sleepers): the same arithmetic as
// kick_and_drift and kick_and_check for the awake spheres listed in awake[begin, end).
template <bool kSpeed>
KickDriftTally kick_and_drift_listed(const SphereView v, const std::uint32_t* awake, std::size_t begin, std::size_t end) {
  KickDriftTally tally;
  bool any_out = false;
  for (std::size_t a = begin; a < end; ++a) {
    const std::size_t i = awake[a];
    if (!v.driven[i]) half_kick(v, i);
    if constexpr (kSpeed) tally.speed2 = std::max(tally.speed2, v.velocity[i].squaredNorm());
    move(v, i);
    any_out |= out_of_bounds(v, i);
    tally.moved2 = std::max(tally.moved2, v.moved[i].squaredNorm());
  }
  if (any_out) {
    for (std::size_t a = begin; a < end; ++a) tally.reflections += bound(v, awake[a]);
  }
  return tally;
}

// Returns the first listed sphere whose state is not ok, or kNotFound.
constexpr std::size_t kNotFound = ~std::size_t{0};
std::size_t kick_and_check_listed(const SphereView v, const std::uint32_t* awake, std::size_t begin, std::size_t end) {
  std::size_t bad = kNotFound;
  for (std::size_t a = begin; a < end; ++a) {
    const std::size_t i = awake[a];
    if (!v.driven[i]) half_kick(v, i);
    if (bad == kNotFound && !state_ok(v, i)) bad = i;
  }
  return bad;
}
}  // namespace

SphereView Simulation::sphere_view() {
  Particles& p = particles_;
  return {p.position_m.data(), p.velocity_m_s.data(), p.spin_rad_s.data(), p.force_N.data(),
          p.torque_Nm.data(), p.driven.data(), kick_velocity_.data(), kick_spin_.data(),
          moved_since_build_.data(), setup_.time_step_s, setup_.box, setup_.lid_m, setup_.floor,
          setup_.ceiling_m};
}

void Simulation::step() {
  if (!ok()) return;
  if (sleepers_ > 0) {
    step_with_sleepers();
  } else {
    step_all();
  }
  if (sleeping_enabled() && steps_ % setup_.sleep.check_every_steps == 0 && ok()) put_resting_to_sleep();
}

void Simulation::step_all() {
  const std::size_t n = particles_.size();
  const int members = team_.size();
  const SphereView view = sphere_view();
  // Half kick and drift (velocity Verlet; the half-step velocities feed the dashpots), each member
  // a contiguous share of the spheres. The list is rebuilt once some sphere has moved half the
  // skin since the last build.
  team_.run([&](int t) {
    const std::size_t begin = n * t / members, end = n * (t + 1) / members;
    const KickDriftTally tally = adaptive() ? kick_and_drift<true>(view, begin, end) : kick_and_drift<false>(view, begin, end);
    member_moved2_[t] = tally.moved2;
    member_speed2_[t] = tally.speed2;
    member_reflections_[t] = tally.reflections;
  });
  double moved2 = 0.0, speed2 = 0.0;
  for (int t = 0; t < members; ++t) {
    moved2 = std::max(moved2, member_moved2_[t]);
    speed2 = std::max(speed2, member_speed2_[t]);
    lid_reflections_ += member_reflections_[t];
  }
  // How far a sphere may drift in the next step (adaptive step only: a fixed step's is far below
  // the skin), and so how close a pair must be to touch in it.
  const double lookahead = adaptive() ? 2.0 * std::sqrt(speed2) * ladder_.back() : 0.0;
  near_pair_m_ = 2.0 * lookahead;  // the closing of a pair over the next step, with a factor 2 for speed-ups
  if (moved2 > rebuild_threshold2(lookahead)) rebuild_neighbors();
  if (lookahead >= neighbors_.skin_m() && near_floor_.size() < n) find_near_floor(std::numeric_limits<double>::infinity());
  compute_forces(adaptive());
  time_s_ += setup_.time_step_s;
  ++steps_;
  // The second half kick, and the state check of each sphere while it is at hand.
  team_.run([&](int t) {
    std::string& failure = member_failure_[t];
    failure.clear();
    const std::size_t end = n * (t + 1) / members;
    const std::size_t bad = kick_and_check(view, n * t / members, end);
    if (bad != end) check_sphere(bad, failure);
  });
  for (const auto& f : member_failure_) {
    if (failure_.empty() && !f.empty()) failure_ = f;  // the lowest sphere index first, as serially
  }
  if (adaptive()) follow_bed(*std::max_element(member_crossing_rate_.begin(), member_crossing_rate_.end()));
}

// step_all() for a bed with sleepers (docs/physics.md (3.5)): only the awake spheres are kicked
// and moved, only the pairs with an awake sphere evaluated (a sleeper's side of such a pair is a
// sphere at rest where it is), and each sleeper's floor contact and contacts with other sleepers
// stay as they are. After the force loop, an island whose edge gained or lost a contact, or whose
// boundary load moved beyond the bound, wakes (after the second half kick, which it did not take).
void Simulation::step_with_sleepers() {
  const std::size_t awake = awake_.size();
  const int members = team_.size();
  const SphereView view = sphere_view();
  const std::uint32_t* list = awake_.data();
  team_.run([&](int t) {
    const std::size_t begin = awake * t / members, end = awake * (t + 1) / members;
    const KickDriftTally tally =
        adaptive() ? kick_and_drift_listed<true>(view, list, begin, end) : kick_and_drift_listed<false>(view, list, begin, end);
    member_moved2_[t] = tally.moved2;
    member_speed2_[t] = tally.speed2;
    member_reflections_[t] = tally.reflections;
  });
  double moved2 = sleeper_moved2_, speed2 = 0.0;
  for (int t = 0; t < members; ++t) {
    moved2 = std::max(moved2, member_moved2_[t]);
    speed2 = std::max(speed2, member_speed2_[t]);
    lid_reflections_ += member_reflections_[t];
  }
  const double lookahead = adaptive() ? 2.0 * std::sqrt(speed2) * ladder_.back() : 0.0;
  near_pair_m_ = 2.0 * lookahead;
  if (moved2 > rebuild_threshold2(lookahead)) rebuild_neighbors();  // refreshes the sleeping lists
  if (lookahead >= neighbors_.skin_m() && near_floor_built_.size() < particles_.size()) {
    find_near_floor(std::numeric_limits<double>::infinity());
    near_floor_built_ = near_floor_;
    refresh_sleep_lists(false);
  }
  compute_forces_of_awake(adaptive());
  time_s_ += setup_.time_step_s;
  ++steps_;
  sleep_tally_.sphere_steps_skipped += sleepers_;
  const std::vector<std::uint8_t> woken = islands_to_wake();
  list = awake_.data();  // a rebuild above refreshed the list (same spheres)
  team_.run([&](int t) {
    std::string& failure = member_failure_[t];
    failure.clear();
    const std::size_t bad = kick_and_check_listed(view, list, awake * t / members, awake * (t + 1) / members);
    if (bad != kNotFound) check_sphere(bad, failure);
  });
  for (const auto& f : member_failure_) {
    if (failure_.empty() && !f.empty()) failure_ = f;
  }
  double rate = adaptive() ? *std::max_element(member_crossing_rate_.begin(), member_crossing_rate_.end()) : 0.0;
  if (!woken.empty()) rate = std::max(rate, wake_islands(woken));
  if (adaptive()) follow_bed(rate);
}

// compute_forces over the active pairs (those with an awake sphere) and the awake spheres' floor
// contacts (near_floor_ holds only those while some sleep). A sleeper's load is then gravity and
// its boundary pairs', the part islands_to_wake watches.
void Simulation::compute_forces_of_awake(bool probe) {
  const std::size_t n = particles_.size();
  const int members = team_.size();
  team_.run([&](int t) {
    for (std::size_t i = n * t / members; i < n * (t + 1) / members; ++i) {
      particles_.force_N[i] = particles_.driven[i] ? Vec3::Zero() : Vec3(particles_.mass_kg[i] * setup_.gravity_m_s2);
      particles_.torque_Nm[i].setZero();
    }
  });
  const std::size_t npairs = active_pairs_.size();
  for (auto& f : member_failure_) f.clear();
  team_.run([&](int t) {
    Vec3* force = t == 0 ? particles_.force_N.data() : member_force_[t - 1].data();
    Vec3* torque = t == 0 ? particles_.torque_Nm.data() : member_torque_[t - 1].data();
    ForceShare share{npairs * t / members, npairs * (t + 1) / members, n * t / members, n * (t + 1) / members,
                     force, torque, &member_failure_[t], active_pairs_.data()};
    if (probe) share.crossing_rate = &member_crossing_rate_[t];
    force_loop_(*this, share);
  });
  gather_member_shares(n, members);
}

// The list holds every pair within the skin at its build, so a pair outside it is still apart by
// skin − 2 × (largest drift since). A fixed step rebuilds once that drift passes half the skin,
// the classic rule (lookahead 0: a step moves a sphere far less than the skin). The adaptive step
// looks one coarsest step ahead as well: the next step's drift, at up to twice today's largest
// speed, cannot close an unlisted pair's gap, and the near pairs the probe sees are all in the list.
double Simulation::rebuild_threshold2(double lookahead_m) const {
  const double half = 0.5 * neighbors_.skin_m() - lookahead_m;
  return half > 0.0 ? half * half : 0.0;
}

namespace {
// Steps in which no two flyers can close half the slack between their nearest pair and the clear
// distance: the closing is at most 2 (v_max + g T) T over a time T.
std::uint64_t steps_within_slack(const Particles& p, const std::vector<std::uint32_t>& flyers, double slack_m,
                                 double g, double dt) {
  double v_max = 0.0;
  for (std::uint32_t i : flyers) v_max = std::max(v_max, p.velocity_m_s[i].norm());
  double t = std::numeric_limits<double>::infinity();
  if (v_max > 0.0) t = std::min(t, slack_m / (8.0 * v_max));
  if (g > 0.0) t = std::min(t, std::sqrt(slack_m / (8.0 * g)));
  return std::isfinite(t) ? std::max<std::uint64_t>(1, static_cast<std::uint64_t>(t / dt)) : ~std::uint64_t{0};
}

double nearest_flyer_distance(const Particles& p, const Box& box, const std::vector<std::uint32_t>& flyers) {
  double d2 = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < flyers.size(); ++a)
    for (std::size_t b = a + 1; b < flyers.size(); ++b)
      d2 = std::min(d2, box.separation(p.position_m[flyers[a]], p.position_m[flyers[b]]).squaredNorm());
  return std::sqrt(d2);
}
}  // namespace

std::uint64_t Simulation::coast(const std::vector<std::uint32_t>& flyers, std::uint64_t max_steps,
                                double clear_height_m, double clear_distance_m) {
  if (!ok() || flyers.empty()) return 0;
  // Each flyer's slot, and the bonded pairs among the flyers (a cluster that left the bed whole).
  const std::size_t count = flyers.size();
  std::vector<std::int64_t> slot(particles_.size(), -1);
  for (std::size_t a = 0; a < count; ++a) {
    const std::uint32_t i = flyers[a];
    if (floor_history_[i].bonded || particles_.driven[i]) {
      throw std::logic_error("coast: sphere " + std::to_string(i) + " is not in flight");
    }
    slot[i] = static_cast<std::int64_t>(a);
  }
  std::vector<std::uint32_t> internal;
  std::vector<std::uint8_t> joined(count * count, 0);
  const auto& pairs = neighbors_.pairs();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (!pair_bonded_[k].bonded) continue;
    const std::int64_t a = slot[pairs[k].i], b = slot[pairs[k].j];
    if (a < 0 && b < 0) continue;
    if (a < 0 || b < 0) {
      throw std::logic_error("coast: sphere " + std::to_string(a < 0 ? pairs[k].j : pairs[k].i) +
                             " touches a sphere that is held");
    }
    internal.push_back(static_cast<std::uint32_t>(k));
    joined[a * count + b] = joined[b * count + a] = 1;
  }
  return internal.empty() ? coast_free(flyers, max_steps, clear_height_m, clear_distance_m)
                          : coast_clusters(flyers, internal, joined, max_steps, clear_height_m, clear_distance_m);
}

std::uint64_t Simulation::coast_free(const std::vector<std::uint32_t>& flyers, std::uint64_t max_steps,
                                     double clear_height_m, double clear_distance_m) {
  Particles& p = particles_;
  const double dt = setup_.time_step_s;
  const double g = setup_.gravity_m_s2.norm();
  const SphereView view = sphere_view();
  std::uint64_t taken = 0;
  while (taken < max_steps) {
    const double slack = nearest_flyer_distance(p, setup_.box, flyers) - clear_distance_m;
    if (slack <= 0.0) break;
    const std::uint64_t batch = std::min(max_steps - taken, steps_within_slack(p, flyers, slack, g, dt));
    for (std::uint64_t k = 0; k < batch; ++k) {
      bool clear = true;
      for (std::uint32_t i : flyers) {
        half_kick(view, i);  // gravity alone, as compute_forces would set
        if (drift(view, i)) ++lid_reflections_;
        half_kick(view, i);
        clear = clear && p.position_m[i].z() >= clear_height_m;
      }
      count_coasted_step();
      ++taken;
      if (!clear) {
        check_state();
        return taken;
      }
    }
    check_state();
    if (!ok()) break;
  }
  return taken;
}

// Flyers with contacts among themselves: step()'s operations on the flyers alone, their mutual
// contacts through the force loop (the list is not rebuilt while coasting, so the pairs' indices
// hold). Internal forces can turn a cluster's members at any rate, so the distances between
// flyers of different clusters are checked every step, and the coast stops when a bond breaks.
std::uint64_t Simulation::coast_clusters(const std::vector<std::uint32_t>& flyers,
                                         const std::vector<std::uint32_t>& internal,
                                         const std::vector<std::uint8_t>& joined, std::uint64_t max_steps,
                                         double clear_height_m, double clear_distance_m) {
  Particles& p = particles_;
  const SphereView view = sphere_view();
  const std::size_t count = flyers.size();
  auto apart = [&] {
    for (std::size_t a = 0; a < count; ++a)
      for (std::size_t b = a + 1; b < count; ++b)
        if (!joined[a * count + b] &&
            setup_.box.separation(p.position_m[flyers[a]], p.position_m[flyers[b]]).squaredNorm() <
                clear_distance_m * clear_distance_m)
          return false;
    return true;
  };
  auto intact = [&] {
    return std::all_of(internal.begin(), internal.end(), [&](std::uint32_t k) { return pair_bonded_[k].bonded; });
  };
  std::uint64_t taken = 0;
  if (!apart()) return 0;
  std::string& failure = member_failure_[0];
  while (taken < max_steps && ok()) {
    for (std::uint32_t i : flyers) {
      half_kick(view, i);
      if (drift(view, i)) ++lid_reflections_;
      p.force_N[i] = Vec3(p.mass_kg[i] * setup_.gravity_m_s2);  // as compute_forces sets it
      p.torque_Nm[i].setZero();
    }
    failure.clear();
    force_loop_(*this, ForceShare{0, internal.size(), 0, 0, p.force_N.data(), p.torque_Nm.data(), &failure,
                                  internal.data()});
    if (failure_.empty() && !failure.empty()) failure_ = failure;
    bool clear = true;
    for (std::uint32_t i : flyers) {
      half_kick(view, i);
      clear = clear && p.position_m[i].z() >= clear_height_m;
    }
    count_coasted_step();
    ++taken;
    if (!clear || !intact() || !apart()) break;
  }
  check_state();
  return taken;
}

// NaN/Inf, a sphere through the floor or out of the top end the run as failed, never as a result.
void Simulation::check_state() {
  for (std::size_t i = 0; i < particles_.size() && failure_.empty(); ++i) check_sphere(i, failure_);
}

[[gnu::cold]] void Simulation::check_sphere(std::size_t i, std::string& failure) const {
  const Particles& p = particles_;
  const Vec3& r = p.position_m[i];
  if (!r.allFinite() || !p.velocity_m_s[i].allFinite() || !p.spin_rad_s[i].allFinite()) {
    failure = "non-finite state of sphere " + std::to_string(i) + " at step " + std::to_string(steps_);
  } else if (setup_.floor && r.z() < 0.0) {
    failure = "sphere " + std::to_string(i) + " passed through the floor at step " + std::to_string(steps_);
  } else if (setup_.ceiling_m > 0.0 && r.z() > setup_.ceiling_m) {
    failure = "sphere " + std::to_string(i) + " left the box through the open top at step " + std::to_string(steps_);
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
    if (pair_bonded_[k].bonded) out.push_back({pairs[k].i, pairs[k].j});
  }
  return out;
}

std::size_t Simulation::bonded_floor_contacts() const {
  std::size_t count = 0;
  for (const auto& h : floor_history_) count += h.bonded ? 1 : 0;
  return count;
}

}  // namespace adh::scene
