#pragma once
// The fidelity presets of docs/physics.md (7): the knobs each sets and the error bound measured for it by
// tests/bench/fidelity_study (docs/fidelity.md). One table, read by the spec reader, the result
// writer and the docs.
#include <string>

namespace adh::scene {

struct PresetKnobs {
  double stiffness_reduction;   // nominal λ = E_r / E, raised per spec by the speed rule and the validity guard
  double time_step_factor;      // s of docs/physics.md (3)
  double rest_energy_fraction;  // stop rule of docs/physics.md (4)
  bool adaptive_time_step;      // docs/physics.md (3.3), where the scene allows it
  // > 0: the speed rule. λ per spec is the largest in [nominal, 1] at which the adaptive step's
  // coarsest rung is this many times the `reference` preset's step of the same spec, so a scene
  // that is fast enough at full stiffness is not reduced (speed_reduction).
  double rung_over_reference = 0;
  // Deposition: sleeping islands' bound as a fraction of U0, docs/physics.md (3.5); 0: off.
  double sleep_bound = 0;
};

// Measured against the full-stiffness, half-step reference on the same seeds (docs/fidelity.md):
// the largest |Δφ| and |ΔZ| of the preset over the study's Ad and seeds.
struct ErrorBound {
  double phi;
  double z_mean;
};

// The date the preset table (knobs and bounds) last changed. Every deposition result carries it
// (`preset_revision`), so that two runs of one preset name but different definitions are never
// fitted together (GET /v1/mlp); results stored before revisions were recorded have none and are
// of the presets before this date.
inline constexpr const char* kPresetRevision = "2026-12-18c";

// Throws std::invalid_argument for a name that is not a preset (the schema keeps them out).
PresetKnobs preset_knobs(const std::string& preset);
ErrorBound preset_error_bound(const std::string& preset);

// What a reduction must keep small, at full stiffness: the JKR zero-load radius a0 / R and the
// Hertz overlap of the hardest impact δ_max / R.
struct ContactScale {
  double a0_over_R = 0;             // 0 without adhesion
  double impact_overlap_over_R = 0; // 0 without an impact
};

// Under the reduction a0 grows as λ^(-1/5) (a0 ∝ (w_r R² / E_r)^(1/3), w_r = w λ^(2/5)) and δ_max as
// λ^(-2/5) (Hertz, δ_max ∝ (m* U² / (E √R))^(2/5)). A preset keeps a0_r / R ≤ 0.1 (JKR's warning
// level, docs/physics.md (7)) and the impact's contact radius √(R δ_max) ≤ 0.3 R, so that a spec valid at
// full stiffness is never refused under a preset. Returns λ ≥ nominal.
double guarded_reduction(double nominal_lambda, const ContactScale& full);
constexpr double kPresetMaxA0OverR = 0.1;
constexpr double kPresetMaxImpactContactRadiusOverR = 0.3;

}  // namespace adh::scene
