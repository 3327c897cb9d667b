#pragma once
// The contact regime of a run, docs/physics.md (2.10): what a physicist checks first before believing
// a JKR deposition. The Tabor parameter says whether JKR holds at all, a0/R whether its small-contact
// assumption does, and U0 over the sticking speed how far above sticking the spheres land (with a0/R
// the second number beside Ad that sets φ). The sticking speed is measured by the engine's own
// collision scene for the run's material, with its damping, by bisection on the impact speed.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "scene/scenes.hpp"

namespace adh::scene {

// z0: the equilibrium separation of the surfaces, the schema's material.equilibrium_separation_nm.
inline constexpr double kDefaultEquilibriumSeparation_m = 0.4e-9;
// Below this Tabor parameter the adhesion acts beyond the contact edge and JKR overestimates the neck
// (the DMT side); the paper states its spheres are above it.
inline constexpr double kJkrMinTabor = 1.0;

struct ContactRegime {
  double tabor_parameter = 0;              // μ_T = (R w² / (E*² z0³))^(1/3), R = r_p / 2, E* = E / (2 (1 - ν²))
  double a0_over_R = 0;                    // zero-load contact radius of the law in use over R, full stiffness
  bool dmt = false;                        // the law is DMT's (model.normal "dmt"), not JKR's
  double sticking_speed_undamped_m_s = 0;  // v_c = √(2 · 0.9355 F_C δ_C / m*): the JKR hysteresis alone (DMT: 0)
  double sticking_speed_m_s = 0;           // measured with the run's damping (0: not measured)
  double impact_speed_m_s = 0;             // U0 (0: the scene has none)
  std::vector<std::string> warnings;
};

// Tabor parameter, a0/R and the undamped sticking speed of a material at full stiffness: no
// preflight, no runs (the stored results' map coordinates, predict/material_map.hpp). All zero
// without adhesion.
ContactRegime material_regime(const SceneParams& p);

// The regime of a preflighted spec. With `measure_sticking` (depositions with adhesion), the head-on
// collision of two of its spheres is bisected for the speed below which they stick (~20 two-sphere
// runs, milliseconds to a second).
ContactRegime contact_regime(const nlohmann::json& spec, const Preflight& pre, bool measure_sticking);

// The fields a result and a dry run carry: tabor_parameter, a0_over_R, sticking speeds and the
// impact speed over each (null where there is none).
nlohmann::json regime_json(const ContactRegime& r);

}  // namespace adh::scene
