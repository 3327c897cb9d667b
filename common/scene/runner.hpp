#pragma once
// One entry point that runs any scene of a normalised job spec. The daemon's workers and the
// one-shot `adhpackd run` both call it; it never touches I/O except the optional snapshot file.
#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace adh::scene {

struct Progress {
  double fraction = 0.0;         // deposited fraction (deposition) or scene-specific progress, 0..1
  double sim_time_s = 0.0;       // simulated time so far
  std::uint64_t steps = 0;       // integration steps so far
  double kinetic_energy_J = 0.0; // total kinetic energy now
  double wall_time_s = 0.0;      // wall time since the run started
  // Of the work its dry-run estimate expects (particle-steps: spheres stepped, coasting left out),
  // the share done; < 0 where the scene has no estimate of it. A deposition's cost grows with the
  // spheres already in the box, so its deposited fraction runs ahead of its cost: the live ETA is
  // taken from this instead (a 200 000-sphere run showed an ETA 160x below its estimate at 0.6 %).
  double work_fraction = -1.0;
  double particle_steps = 0.0;   // spheres stepped so far, summed over steps (what work_fraction counts)
};

// The live ETA of a run: its wall time so far scaled by the work left, from work_fraction while the
// run is within its estimate, else from the deposited fraction; none until a measurable share is done.
std::optional<double> time_left_s(const Progress& p);

struct RunControl {
  std::function<void(const Progress&)> on_progress;  // called every few hundred steps (may be empty)
  const std::atomic<bool>* cancel = nullptr;          // checked every few hundred steps
  int threads = 1;
  std::string snapshot_path;  // if not empty and the scene is a deposition: write H5MD here
  // Restart files of a deposition (scene/checkpoint.hpp); refused with sleeping islands.
  struct Checkpointing {
    std::string path;        // if not empty: write the run's state here (atomically)
    double interval_s = 0;   // of wall time between two; > 0, or only `due` and the cap write one
    std::function<bool(std::uint64_t steps)> due;  // also after the step count this returns true for (tests)
    std::function<void(const std::string& path, std::uint64_t steps, double sim_time_s)> written;  // after each
  } checkpoint;
  std::string resume_path;   // if not empty: continue the run saved here (the same job, its cap aside)
};

enum class RunStatus { succeeded, failed, cancelled };

struct RunOutcome {
  RunStatus status = RunStatus::failed;
  nlohmann::json result;  // the Result document (also filled, partially, on failure)
  std::string error;      // reason when failed/cancelled
};

// `spec` must come from adh::api::normalize_job_spec. Never throws for physics failures:
// NaN/Inf, escape through the floor, runaway overlap end as RunStatus::failed with a reason.
RunOutcome run_job(const nlohmann::json& spec, const RunControl& control);

// Everything known before running, for `adhpackd run --estimate` and POST /v1/jobs?dry_run=true:
// the time step and what limits it, the derived model, the validity warnings and the cost estimate.
// Throws adh::api::SpecError when the spec cannot run (the same refusals run_job reports).
// With `measure_regime` false the contact regime's sticking speed is not measured (a bisection on
// the collision scene, up to a second): what the queue forecast and the daemon's wall-time limit
// use, for which only the estimate counts.
nlohmann::json dry_run(const nlohmann::json& spec, int threads, bool measure_regime = true);

// An estimate above this gets a warning in the dry run's warnings: a run of days is a decision.
inline constexpr double kLongRunWarning_s = 86400.0;

}  // namespace adh::scene
