#pragma once
// Restart files of a deposition (docs/lab-admin.md, "Restart files"): everything run_deposition
// carries from one step to the next, so that a run killed at any moment and resumed from its last
// checkpoint ends bit-identical to the run that was never interrupted (same thread count). The
// container is snapshot/checkpoint.hpp's; here is what each array means and the checks that make
// a foreign, tampered or truncated file a refusal naming the file and the cause, before anything
// of it is used.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "scene/insertion.hpp"
#include "scene/simulation.hpp"

namespace adh::scene {

// run_deposition's own variables between two iterations of its loop.
struct DepositionLoopState {
  double lid_m = 0, inlet_z_m = 0, next_window_s = 0;
  double particle_steps = 0;       // spheres stepped so far (the live ETA's basis)
  std::uint64_t flights = 0;       // coasted flights
  std::uint64_t flyers_at_stop = 0;
};

// The first-impact log (deposition.cpp ImpactLog): per sphere seen so far, its last free-flight
// state and its impact speed (< 0: none yet).
struct ImpactLogState {
  std::vector<std::uint8_t> seen;
  std::vector<double> speed_m_s, vx_m_s, vy_m_s, energy_J_kg, impact_speed_m_s;
};

// The structure stop rule's watch (deposition.cpp StructureWatch).
struct StructureWatchState {
  std::vector<Vec3> reference_m;        // positions at the last window boundary (empty: none yet)
  std::vector<std::uint64_t> contacts;  // sorted contact keys then
  double phi = 0;
  double contact_change_per_sphere = 0, phi_change = 0, energy_fraction = 0, max_move_radii = 0;  // NaN before a reading
  std::uint64_t quiet_windows = 0;
};

struct DepositionState {
  EngineState engine;
  Inlet::State inlet;
  DepositionLoopState loop;
  ImpactLogState impacts;
  StructureWatchState structure;
};

// Where a resumed run took up its interrupted one.
struct ResumeInfo {
  double sim_time_s = 0;
  std::uint64_t steps = 0;
  bool cap_changed = false;  // the spec differs from the checkpoint's in deposition.max_sim_time_s alone
};

// Why the job `spec` (normalised) cannot be checkpointed, or "" when it can: a deposition with
// sleeping islands (fidelity.sleep_bound > 0), whose islands' state a restart file does not hold.
std::string checkpoint_refusal(const nlohmann::json& spec);

// Writes the state, with the header naming the job (its canonical spec, spec hash and the code
// version), atomically. Throws std::runtime_error on I/O failure.
void write_deposition_checkpoint(const std::string& path, const DepositionState& state, const nlohmann::json& spec);

// Reads and checks a checkpoint for the job `spec` (normalised) whose spheres have this radius and
// density: the format, the code version and the spec must be this run's (the spec may differ in
// deposition.max_sim_time_s alone, to continue a run past its cap), and every array must have the
// shape and range its meaning allows. Throws std::runtime_error naming the file and the cause.
DepositionState read_deposition_checkpoint(const std::string& path, const nlohmann::json& spec, double radius_m,
                                           double density_kg_m3, ResumeInfo& info);

}  // namespace adh::scene
