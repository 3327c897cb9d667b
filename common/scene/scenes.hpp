#pragma once
// The scenes a job spec can name. Each takes the shared preflight (params, model, time step)
// and returns its Result fields; the runner adds provenance.
#include <nlohmann/json.hpp>

#include "scene/runner.hpp"
#include "scene/scene_params.hpp"

namespace adh::scene {

struct Preflight {
  SceneParams params;
  contact::ContactModel model;
  TimeStep time_step;
  Validity validity;
  double impact_speed_m_s = 0;
};

// Everything that can be known before running; throws api::SpecError if the spec cannot run.
Preflight preflight(const nlohmann::json& spec);

// Scene bodies. They return the scene's result fields or set `error` and return them partially.
RunOutcome run_collision(const nlohmann::json& spec, const Preflight& pre, const RunControl& control);
RunOutcome run_pull_off(const nlohmann::json& spec, const Preflight& pre, const RunControl& control);
RunOutcome run_deposition(const nlohmann::json& spec, const Preflight& pre, const RunControl& control);

// Shared by scenes: progress/cancel bookkeeping every `interval` steps.
class Heartbeat {
 public:
  Heartbeat(const RunControl& control, std::uint64_t interval = 500);
  // Returns false when the run was cancelled.
  bool beat(std::uint64_t steps, double sim_time_s, double fraction, double kinetic_energy_J);
  // With the share of the estimated work done and the particle-steps it counts (Progress).
  bool beat(std::uint64_t steps, double sim_time_s, double fraction, double kinetic_energy_J, double work_fraction,
            double particle_steps);
  double wall_time_s() const;

 private:
  const RunControl& control_;
  std::uint64_t interval_;
  std::uint64_t next_ = 0;
  double start_;
};

}  // namespace adh::scene

namespace adh::scene {
// U0 of a deposition (given, or solved from Ad = w / (2 ρ U0² r_p)) and the largest speed a
// sphere reaches on landing, gravity included; deposition.cpp.
double deposition_velocity(const nlohmann::json& spec, const SceneParams& p);
// The slowest nominal impact a deposition may ask for, the schema's minimum of velocity_m_s.
inline constexpr double kMinImpactSpeed_m_s = 1e-3;
// Ad = w / (2 ρ U² r_p) at speed U, docs/physics.md (1), with the material as given (not reduced).
double adhesion_number(const SceneParams& p, double speed_m_s);
double deposition_impact_speed(const nlohmann::json& spec, const SceneParams& p);

// What a deposition will be, known before it runs: its arrivals, the fall before an impact, the
// gravity effect on the impact speed and its time cap.
struct DepositionPlan {
  double velocity_m_s = 0;   // U0
  std::size_t particle_count = 0;
  bool inlet = true;
  double fall_height_m = 0;  // to the bed's surface: H of the inlet; the column's top (to the floor)
  double column_top_m = 0;   // column: highest insertion height of a centre
  double arrival_rate_per_s = 0;     // inlet
  double inlet_volume_fraction = 0;  // inlet: φ_in = rate V0 / (U0 L²)
  double insertion_time_s = 0;       // inlet: time of the last arrival
  double fall_time_s = 0;    // over fall_height_m, gravity included
  double structure_window_s = 0;     // of the stop rule by structure
  int structure_quiet_windows = 0;   // quiet windows that rule needs
  double gravity_effect_predicted = 0;  // √(1 + 2 g H / U0²) − 1 (a landing in a valley falls further), 0 without gravity
  double froude = 0;         // U0 / √(g H); infinite without gravity
  bool held_by_gravity_alone = false;  // no adhesion, gravity on: only the weight gathers the bed
  double sim_time_cap_s = 0; // given, or the arrivals + 3 falls + 20000 contact times + 10 windows
};
DepositionPlan plan_deposition(const nlohmann::json& spec, const Preflight& pre);
// Warnings known before the run (a predicted gravity effect above 3 %).
std::vector<std::string> deposition_warnings(const DepositionPlan& plan);

// The cost of a run before it runs, for `adhpackd run --estimate` and POST /v1/jobs?dry_run=true
// (estimate.cpp). Its constants are calibrated against measured runs in docs/fidelity.md.
struct CostEstimate {
  double sim_time_s = 0;
  double steps = 0;
  double particle_steps = 0;
  double wall_time_s = 0;
  double max_wall_time_s = 0;  // at the simulated-time cap
  double mean_step_s = 0;      // the step the steps are counted at
  double settle_s = 0;         // inlet: the time counted after the last arrival, rebounds included
  double rebound_factor = 0;   // inlet: how much longer than without rebounds that is (1: none)
  std::string basis;
};
CostEstimate estimate_cost(const nlohmann::json& spec, const Preflight& pre, int threads);
nlohmann::json estimate_json(const CostEstimate& e);
}  // namespace adh::scene
