#pragma once
// The physics of a normalised job spec in SI units, read once at the boundary, plus the
// derived model and time step every scene shares (docs/physics.md (3), (7), (8)).
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "contact/model.hpp"
#include "scene/fidelity.hpp"

namespace adh::scene {

struct Fidelity {
  std::string preset;               // draft | standard | reference
  double stiffness_reduction = 1;   // λ actually used
  std::string stiffness_reduction_source;  // "preset", "speed rule", "spec" or "validity guard"
  double time_step_factor = 1;      // s
  double time_step_override_s = 0;  // > 0: explicit Δt
  double rest_energy_fraction = 1e-8;  // stop rule of docs/physics.md (4), a knob of (7)
  bool knobs_from_preset = true;       // no knob set by hand: the preset's error bound applies
  // Deposition: hold a bed the stop rule calls at rest while the only spheres not in it are in
  // flight clear above it, alone or stuck together, and advance those alone (Simulation::coast).
  bool coast_flights = true;
  // Deposition: the time step follows the bed between the rule's step and its uncapped bound,
  // docs/physics.md (3.3).
  bool adaptive_time_step = false;
  double adaptive_crossing_fraction = 0;  // f of docs/physics.md (3.3) set by hand; 0: min(s, 1) · kAdaptiveCrossingFraction
  // Deposition: sleeping islands, docs/physics.md (3.5); the bound b as a fraction of U0 (0: off).
  double sleep_bound = 0;
};

struct SceneParams {
  std::string scene;
  std::uint64_t seed = 1;
  double radius_m = 0;
  contact::Material material;   // as given (full stiffness)
  double equilibrium_separation_m = 0.4e-9;  // z0: only the Tabor parameter uses it (scene/regime.hpp)
  contact::ModelFlags roles;
  bool gravity = true;
  Fidelity fidelity;
};

SceneParams read_scene_params(const nlohmann::json& spec);

// docs/physics.md (3): Δt = s · min(0.2 Δt_R, t_H / 20, T_eq / 20), and δ_C / (U0 Δt) ≥ 5.
struct TimeStep {
  double dt_s = 0;
  double rayleigh_s = 0;     // Δt_R
  double hertz_s = 0;        // t_H at the impact speed
  double neck_period_s = 0;  // T_eq (adhesion only)
  double resolution_cap_s = 0;  // δ_C / (5 U0) (adhesion only)
  double stability_bound_s = 0; // Verlet bound of the stiffest contact oscillation, and of the dashpot
  // m_t / η_T: the slip's effective mass over the tangential dashpot of a contact at rest, docs/physics.md
  // (3.4) (the normal one's m* / η_N without sliding); infinite without damping.
  double dashpot_time_s = 0;
  std::string limited_by;
  // Adaptive step only (else 0): the coarsest step, min(s · min(0.2 Δt_R, t_H / 20, T_eq / 20),
  // min(s, 1) · kDashpotStepFraction · m_t / η_T): the rule without the neck-resolution cap, which
  // the crossing probe enforces contact by contact instead. The crossing allowed per step as a fraction of δ_C:
  // min(s, 1) / 5 with the fixed step, min(s, 1) · kAdaptiveCrossingFraction with the adaptive one.
  double adaptive_max_s = 0;
  double resolution_fraction = 0.2;
};

// The adaptive step's default crossing per step, δ_C / 10 [project]: at δ_C / 5 (the fixed rule's own
// resolution at U0) it held every contact at the fixed rule's worst and shifted Z by +0.06 at Ad 1
// (docs/fidelity.md, "the adaptive step"); at δ_C / 10 Z is unchanged at Ad 1, 10 and 96.
constexpr double kAdaptiveCrossingFraction = 0.1;

// The explicit dashpot's step, as a fraction of m_t / η_T [project]: the slip velocity of a contact
// decays by (1 - Δt η_T / m_t) a step, and a sphere's few contacts add their rates. The default
// preset's adaptive step, at 0.98 m_t / η_T on its coarsest rung (r_p 5 um, E 1e8 Pa, e 0.3, Ad 96),
// made a bed twice as dense as the fixed step and LAMMPS (phi 0.36 against 0.18); at 0.49 and 0.59 it
// agreed with them (docs/physics-notes.md, "the dashpot bound").
constexpr double kDashpotStepFraction = 0.5;

TimeStep choose_time_step(const SceneParams& p, const contact::ContactModel& model, double impact_speed_m_s);

// x with three significant digits, for messages and notes ("7.63e-10").
std::string three_digits(double x);

// Refuses an explicit Δt above the stability bound or with δ_C / (U0 Δt) < 5, naming the knob.
void check_time_step(const TimeStep& t);

// Validity of JKR and of the reduction, docs/physics.md (7): a0/R > 0.1 warns, > 0.3 refuses; an impact
// whose Hertz overlap would pass the engine's limit (SimulationSetup::max_overlap_ratio) refuses.
struct Validity {
  double a0_over_R = 0;
  std::vector<std::string> warnings;
};
constexpr double kMaxImpactOverlapOverRadius = 0.25;
Validity check_validity(const contact::ContactModel& model, const SceneParams& p, double impact_speed_m_s);

// a0 / R and δ_max / R of a model at an impact speed (the largest of pair and floor).
ContactScale contact_scale(const contact::ContactModel& model, double impact_speed_m_s);

// A preset's nominal λ raised per spec: for a deposition under a preset with a speed rule (`draft`),
// all its knobs its own, to the largest λ at which the adaptive step's coarsest rung is rung_over_reference times the
// `reference` preset's step (speed_reduction; source "speed rule"), then so that the validity guards
// hold (fidelity.hpp; source "validity guard"). A λ given in the spec is left as it is, to be checked
// by check_validity.
void resolve_preset_reduction(SceneParams& p, double impact_speed_m_s);
// The speed rule's λ in [p.fidelity.stiffness_reduction, 1] (the rung coarsens as λ falls; bisected in log λ).
double speed_reduction(const SceneParams& p, double impact_speed_m_s, double rung_over_reference);

contact::ContactModel compose_model(const SceneParams& p);

nlohmann::json time_step_json(const TimeStep& t);
nlohmann::json model_json(const contact::ContactModel& m, const SceneParams& p);

}  // namespace adh::scene
