#pragma once
// The DEM engine proper: particles, the periodic box with its floor, the Verlet list, the
// contact history and the velocity-Verlet integrator with rotation, docs/physics.md (2)-(3).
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
  bool floor = true;              // sphere-floor contact at z = 0, docs/physics.md (2.9)
  double ceiling_m = 0;           // > 0: a sphere above this height has escaped (run fails)
  // > 0: a reflecting lid at this height [project]. At Fr ≫ 1 gravity cannot bring back a sphere
  // that rebounds off the bed at low Ad, so the deposition closes its column with a lid that
  // reverses v_z without loss; the result counts the reflections.
  double lid_m = 0;
  double max_overlap_ratio = 0.25;  // δ / r_p beyond which the run fails (time step too large)
  double skin_ratio = 0.2;        // Verlet skin / r_p
  int threads = 1;                // force-loop threads; results are bit-identical per count
  // > time_step_s: the time step follows the bed, docs/physics.md (3.3). time_step_s is then the
  // rule's step for the scene's impact speed U0 and this the coarsest (the rule without its
  // neck-resolution cap); the step is the largest of a ladder time_step_s · 2^(k/4), from two
  // octaves below the rule's step up to this bound, at which no sphere pair or sphere-floor
  // contact crosses more than `resolution_fraction` δ_C in one step. 0 (or ≤ time_step_s): a
  // fixed step.
  double max_time_step_s = 0;
  double resolution_fraction = 0.2;  // min(s, 1) / 5 of the rule: δ_C / (U0 Δt) ≥ 5 at s = 1
  // Sleeping islands (docs/physics.md (3.5)): off while rest_speed_m_s is 0, and then the engine
  // is the one without them, step for step.
  struct Sleep {
    double rest_speed_m_s = 0;  // a sphere at rest: |v| and r |Ω| below this
    double rest_force_N = 0;    // ... its net force and moment / r below this
    double wake_force_N = 0;    // a sleeper whose boundary load moves by more wakes its island
    double hold_s = 0;          // ... for at least this long, in the bed, its bonded partners at rest too
    double island_cell_m = 0;           // an island is one connected part of the contacts within a cell
                                        // of this side (0: no cells), so a landing wakes a part of the bed
    std::uint64_t check_every_steps = 64;  // how often resting spheres are looked for
  } sleep;
};

// The adaptive step's record over a run (all zero with a fixed step).
struct TimeStepTally {
  double min_s = 0, max_s = 0;        // the finest and coarsest steps taken
  std::uint64_t changes = 0;          // times the step moved on its ladder
  std::uint64_t steps_at_floor_needing_less = 0;  // steps where even the finest rung (a quarter of the
                                                  // step holding U0) was coarser than the resolution asked
};

// One force-loop member's share of the work and its private output (simulation.cpp).
struct ForceShare {
  std::size_t pair_begin, pair_end, sphere_begin, sphere_end;
  Vec3* force;
  Vec3* torque;
  std::string* failure;
  const std::uint32_t* pair_index = nullptr;  // set: pairs are pair_index[pair_begin..pair_end)
  // Adaptive step only (else null): the largest rate |v_n| / (allowed crossing) of the share's
  // contacts and near pairs, whose inverse bounds the next step (simulation.cpp).
  double* crossing_rate = nullptr;
};

struct SphereView;  // simulation.cpp

// What sleeping islands saved and cost over a run (all zero with sleeping off).
struct SleepTally {
  std::uint64_t sphere_steps_skipped = 0;  // a sleeper's step: no integration, none of its contacts evaluated
  std::uint64_t islands_slept = 0;         // islands put to sleep (an island that takes in more sleepers counts again)
  std::uint64_t wake_ups = 0;              // islands woken
  std::uint64_t woken_by_contact = 0;      // ... of them by a contact made or broken on their boundary
  std::uint64_t spheres_woken = 0;
};

struct BondedPair {
  std::uint32_t i, j;
};

// Everything a Simulation carries from one step to the next, for a restart file
// (scene/checkpoint.hpp): with it restored, the next step() is the step the saved run would have
// taken, bit for bit. The Verlet list is saved as built (its pairs in order, each sphere's drift
// since the build), not rebuilt: a rebuild at the restart moves every later rebuild and the list's
// share of pairs per thread, and so the sums of the forces.
struct EngineState {
  Particles particles;
  std::vector<NeighborPair> pairs;
  std::vector<std::uint8_t> pair_bonded;               // aligned with pairs
  std::vector<contact::ContactHistory> pair_history;   // aligned with pairs
  std::vector<contact::ContactRecord> floor_history;   // one per sphere
  std::vector<Vec3> moved_since_build_m;               // one per sphere
  std::vector<std::uint32_t> near_floor;               // sorted sphere indices
  std::uint64_t neighbor_builds = 0;
  std::uint64_t rung = 0;          // the adaptive ladder's rung (0 with a fixed step)
  double time_step_s = 0;          // the step the next step() takes
  double near_pair_m = 0;
  TimeStepTally tally;
  double time_s = 0;
  std::uint64_t steps = 0, lid_reflections = 0, coasted_steps = 0;
  double coasted_time_s = 0;
  double lid_m = 0, ceiling_m = 0;
  int threads = 1;                 // the sums of the forces are bit-identical per thread count only
};

class Simulation {
 public:
  Simulation(SimulationSetup setup, Particles particles);

  // One velocity-Verlet step; a no-op once the run has failed.
  void step();
  void run(std::uint64_t steps) {
    for (std::uint64_t s = 0; s < steps && ok(); ++s) step();
  }

  // Advances only `flyers`, spheres that touch nothing but each other, by up to `max_steps` steps
  // under gravity and their mutual contacts (the lid rule included) while every other sphere is
  // held where it is: a sphere in flight then costs a few nanoseconds a step instead of the whole
  // bed's contact loop. For the flyers these are step()'s own operations, so the flight of a free
  // sphere is bit-identical to stepping; holding the rest is the approximation, which the
  // deposition takes only for a bed its stop rule calls at rest. Stops after the step that brings
  // a flyer below `clear_height_m`, two flyers that are not bonded closer than
  // `clear_distance_m`, or a bond between flyers broken, so no contact is made while coasting.
  // Throws std::logic_error if a flyer touches the floor or a sphere that is not a flyer. Returns
  // the steps taken; time and steps advance.
  std::uint64_t coast(const std::vector<std::uint32_t>& flyers, std::uint64_t max_steps, double clear_height_m,
                      double clear_distance_m);
  std::uint64_t coasted_steps() const noexcept { return coasted_steps_; }
  // Simulated time spent coasting (a fixed step: coasted steps × Δt, as it always was reported).
  double coasted_time_s() const noexcept {
    return adaptive() ? coasted_time_s_ : static_cast<double>(coasted_steps_) * setup_.time_step_s;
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
  // The step the next step() takes (setup().time_step_s, which the adaptive step moves).
  double time_step_s() const noexcept { return setup_.time_step_s; }
  bool adaptive() const noexcept { return !ladder_.empty(); }
  const TimeStepTally& time_step_tally() const noexcept { return tally_; }

  double kinetic_energy_J() const;
  std::vector<BondedPair> bonded_pairs() const;
  std::size_t bonded_floor_contacts() const;
  const std::vector<contact::ContactRecord>& floor_history() const noexcept { return floor_history_; }

  // Sleeping islands (SimulationSetup::sleep): whether sphere i sleeps, how many do, the record.
  bool sleeping_enabled() const noexcept { return setup_.sleep.rest_speed_m_s > 0.0; }
  bool asleep(std::size_t i) const noexcept { return !asleep_.empty() && asleep_[i] != 0; }
  std::size_t sleeper_count() const noexcept { return sleepers_; }
  const SleepTally& sleep_tally() const noexcept { return sleep_tally_; }
  // Wakes every island (before editing particles by hand; refresh_forces does it).
  void wake_all();

  // Recomputes forces for the current state without moving anything (after editing particles).
  void refresh_forces();

  // Adds spheres between steps (an inlet): they join the arrays after the existing ones, so every
  // pair's index and history holds, and the list is rebuilt at once. The caller places them clear
  // of every other sphere and the floor (no contact at insertion), so their force is gravity's
  // alone and nothing else's force changes; no contact is evaluated twice in a step.
  void add_spheres(const std::vector<Vec3>& positions_m, const Vec3& velocity_m_s, double radius_m,
                   double density_kg_m3);
  // Moves the reflecting lid (SimulationSetup::lid_m) and the escape ceiling above it, e.g. up
  // with an inlet above a growing bed.
  void set_lid(double lid_m, double ceiling_m) noexcept {
    setup_.lid_m = lid_m;
    setup_.ceiling_m = ceiling_m;
  }

  // The state between two steps (simulation_state.cpp). Throws std::logic_error while sleeping
  // islands are enabled: their state is not saved, so such a run cannot be checkpointed.
  EngineState save_state() const;
  // Puts a saved state back into a Simulation made from the same setup (threads included);
  // throws std::invalid_argument naming what does not fit it (a sorted list of pairs of existing
  // spheres, arrays of one length, a rung of this ladder and its step, finite numbers).
  void restore_state(EngineState state);

  // Implementation detail of the templated force loop (defined in simulation.cpp).
  struct Access;

 private:
  SphereView sphere_view();
  std::uint64_t coast_free(const std::vector<std::uint32_t>& flyers, std::uint64_t max_steps, double clear_height_m,
                           double clear_distance_m);
  std::uint64_t coast_clusters(const std::vector<std::uint32_t>& flyers, const std::vector<std::uint32_t>& internal,
                               const std::vector<std::uint8_t>& joined, std::uint64_t max_steps, double clear_height_m,
                               double clear_distance_m);
  void count_coasted_step() noexcept {
    time_s_ += setup_.time_step_s;
    coasted_time_s_ += setup_.time_step_s;
    ++steps_;
    ++coasted_steps_;
  }
  void build_ladder();
  void follow_bed(double crossing_rate_per_s);
  double rebuild_threshold2(double lookahead_m) const;
  void rebuild_neighbors();
  void find_near_floor(double reach_m);
  void derive_kicks();
  void compute_forces(bool probe = false);
  void gather_member_shares(std::size_t n, int members);  // the team members' forces into the particles
  void check_state();
  // Sleeping islands (sleep.cpp; the step's sleeping path in simulation.cpp).
  void step_all();
  void step_with_sleepers();
  void compute_forces_of_awake(bool probe);
  void put_resting_to_sleep();
  void refresh_sleep_lists(bool reread_loads);
  std::vector<std::uint8_t> islands_to_wake();
  double wake_islands(const std::vector<std::uint8_t>& island_woken);
  void resize_sleep_state();
  bool at_rest(std::size_t i) const;
  std::vector<std::uint8_t> joined_to_floor() const;
  void check_sphere(std::size_t i, std::string& failure) const;  // a non-finite or escaped sphere
  void check_inside(const Particles& p, double ceiling_m) const;  // restore_state: every sphere in the box

  SimulationSetup setup_;
  Particles particles_;
  NeighborList neighbors_;
  // Aligned with neighbors_.pairs(): whether each pair is in contact, and its history (read only
  // for pairs in contact; contact/history.hpp says why the two are apart).
  struct BondFlag {
    bool bonded = false;
  };
  std::vector<BondFlag> pair_bonded_;
  std::vector<contact::ContactHistory> pair_history_;
  std::vector<contact::ContactRecord> floor_history_; // one per particle
  // The spheres that can touch the floor before the list is next rebuilt, in index order: those
  // bonded to it or within a skin of it at the build (find_near_floor). The floor loop walks these
  // instead of every sphere and its 80-byte history, which at 1e5 spheres streamed 8 MB a step for
  // the few that touch (docs/performance.md).
  std::vector<std::uint32_t> near_floor_;
  // Velocity-Verlet factors 0.5 Δt/m and 0.5 Δt/I, derived once (the same doubles step() computed
  // per step before), and each sphere's displacement since the list was built.
  std::vector<double> kick_velocity_, kick_spin_;
  std::vector<Vec3> moved_since_build_;
  ThreadTeam team_;
  std::vector<std::vector<Vec3>> member_force_, member_torque_;  // members 1..T-1
  std::vector<std::string> member_failure_;
  std::vector<double> member_moved2_;               // largest squared drift since the build, per member
  std::vector<std::uint64_t> member_reflections_;   // lid reflections of this step, per member
  std::vector<double> member_speed2_;               // largest squared speed of the drift, per member
  std::vector<double> member_crossing_rate_;        // adaptive step: ForceShare::crossing_rate, per member
  // The adaptive step's ladder (empty: fixed step), the rung in use and the allowed crossings
  // (resolution_fraction δ_C of the sphere pairs and of the floor).
  // Two octaves below the step that holds a contact closing at U0 to the allowed crossing (the
  // rule's own step at δ_C / 5, half of it at δ_C / 10, ...).
  static constexpr int kRungsBelowU0Step = 8;
  int rungs_below_rule_ = kRungsBelowU0Step;
  std::vector<double> ladder_;
  std::size_t rung_ = 0;
  double pair_crossing_m_ = 0, floor_crossing_m_ = 0;
  double near_pair_m_ = 0;  // a pair within this gap of touching can touch in the next step
  TimeStepTally tally_;
  using ForceLoop = void (*)(Simulation&, const ForceShare&);
  ForceLoop force_loop_ = nullptr;
  double time_s_ = 0;
  std::uint64_t steps_ = 0;
  std::uint64_t lid_reflections_ = 0;
  std::uint64_t coasted_steps_ = 0;
  double coasted_time_s_ = 0;
  std::string failure_;
  // Sleeping islands (empty with sleeping off). awake_ lists the spheres stepped, in index order;
  // with no sleeper the step takes the path without any of this.
  struct BoundaryPair {
    std::uint32_t pair, sleeper;
    bool bonded;  // at the last look: a change is a contact made or broken on an island's edge
  };
  static constexpr std::uint32_t kNoIsland = ~std::uint32_t{0};
  std::vector<std::uint8_t> asleep_;
  std::vector<std::uint32_t> island_of_;       // a sleeper's island (its root sphere), else kNoIsland
  std::vector<double> rest_since_s_;           // when sphere i came to rest (< 0: it moves)
  std::vector<std::uint32_t> awake_;
  std::vector<std::uint32_t> active_pairs_;    // list pairs with an awake sphere: the only ones evaluated
  std::vector<BoundaryPair> boundary_pairs_;   // active pairs with a sleeper
  std::vector<std::uint32_t> boundary_sleepers_;  // sleepers in a boundary pair, each once
  std::vector<Vec3> rest_force_, rest_torque_; // a boundary sleeper's load at its first look
  std::vector<std::uint8_t> rest_load_pending_;
  std::vector<std::uint32_t> near_floor_built_;  // find_near_floor's list, sleepers in it
  std::size_t sleepers_ = 0;
  double sleeper_moved2_ = 0;                  // largest squared drift since the build among sleepers
  SleepTally sleep_tally_;
};

}  // namespace adh::scene
