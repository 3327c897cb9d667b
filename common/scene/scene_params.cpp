#include "scene/scene_params.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "api/job_spec.hpp"
#include "scene/fidelity.hpp"

namespace adh::scene {

using nlohmann::json;


SceneParams read_scene_params(const json& spec) {
  SceneParams p;
  p.scene = spec.at("scene");
  p.seed = spec.at("seed").get<std::uint64_t>();
  const json& part = spec.at("particles");
  const json& mat = spec.at("material");
  const json& model = spec.at("model");
  const json& fid = spec.at("fidelity");
  p.radius_m = part.at("radius_um").get<double>() * 1e-6;
  p.material.density_kg_m3 = part.at("density_kg_m3");
  p.material.youngs_modulus_Pa = mat.at("youngs_modulus_Pa");
  p.material.poisson_ratio = mat.at("poisson_ratio");
  p.material.work_of_adhesion_J_m2 = mat.at("work_of_adhesion_mJ_m2").get<double>() * 1e-3;
  p.material.friction_coefficient = mat.at("friction_coefficient");
  p.material.critical_rolling_angle_rad = mat.at("critical_rolling_angle_rad");
  p.material.restitution = mat.at("restitution");
  p.material.rolling_damping = mat.at("rolling_damping");
  p.equilibrium_separation_m = mat.at("equilibrium_separation_nm").get<double>() * 1e-9;
  p.material.damping_form =
      model.value("damping_form", std::string("calibrated")) == "marshall" ? contact::DampingForm::marshall
                                                                           : contact::DampingForm::calibrated;
  p.roles = {model.at("adhesion"), model.at("damping"), model.at("sliding"), model.at("twisting"), model.at("rolling")};
  p.roles.normal = model.value("normal", p.roles.adhesion ? "jkr" : "hertz");
  p.roles.adhesion = p.roles.adhesion && p.roles.normal != "hertz";
  p.gravity = model.at("gravity");

  p.fidelity.preset = fid.at("preset");
  const PresetKnobs knobs = preset_knobs(p.fidelity.preset);
  p.fidelity.time_step_factor = fid.value("time_step_factor", knobs.time_step_factor);
  p.fidelity.time_step_override_s = fid.value("time_step_s", 0.0);
  p.fidelity.rest_energy_fraction = fid.value("rest_energy_fraction", knobs.rest_energy_fraction);
  p.fidelity.coast_flights = fid.value("coast_flights", true);
  // The preset's choice holds where the scene can follow it: a pull-off is driven at a fixed number of
  // steps, and an explicit time step is a fixed one. Asked for by hand, either is an error instead.
  const bool preset_adaptive = knobs.adaptive_time_step && p.scene != "pull_off" && p.fidelity.time_step_override_s == 0.0;
  p.fidelity.adaptive_time_step = fid.value("adaptive_time_step", preset_adaptive);
  if (p.fidelity.adaptive_time_step && p.scene == "pull_off") {
    throw api::SpecError("/fidelity/adaptive_time_step",
                         "adaptive_time_step applies to the deposition and collision scenes; a pull-off is driven at "
                         "a fixed number of steps (pull_off.pull_steps)");
  }
  p.fidelity.adaptive_crossing_fraction = fid.value("adaptive_crossing_fraction", 0.0);
  if (p.fidelity.adaptive_crossing_fraction > 0.0 && !p.fidelity.adaptive_time_step) {
    throw api::SpecError("/fidelity/adaptive_crossing_fraction",
                         "adaptive_crossing_fraction applies with adaptive_time_step only (the fixed step's crossing is "
                         "set by time_step_factor)");
  }
  p.fidelity.sleep_bound = fid.value("sleep_bound", knobs.sleep_bound);
  if (fid.contains("sleep_bound") && p.fidelity.sleep_bound > 0.0 && p.scene != "deposition") {
    throw api::SpecError("/fidelity/sleep_bound",
                         "sleep_bound applies to the deposition scene only (a bed at rest); use 0 or leave it out");
  }
  if (p.fidelity.adaptive_time_step && p.fidelity.time_step_override_s > 0.0) {
    throw api::SpecError("/fidelity/adaptive_time_step",
                         "adaptive_time_step cannot be true with an explicit fidelity.time_step_s; set one of them");
  }
  // The preset's measured error bound holds only for the knobs it sets: a knob set by hand to another
  // value voids it (a hand-set reduction always does: the preset's own is raised per spec by the guard).
  const auto differs = [&](const char* knob, double preset_value) {
    return fid.contains(knob) && fid[knob].get<double>() != preset_value;
  };
  p.fidelity.knobs_from_preset = !differs("time_step_factor", knobs.time_step_factor) && !fid.contains("time_step_s") &&
                                 !differs("rest_energy_fraction", knobs.rest_energy_fraction) &&
                                 !fid.contains("stiffness_reduction") && !fid.contains("adaptive_crossing_fraction") &&
                                 !differs("sleep_bound", knobs.sleep_bound) &&
                                 p.fidelity.adaptive_time_step == preset_adaptive;
  if (fid.contains("stiffness_reduction")) {
    p.fidelity.stiffness_reduction = fid["stiffness_reduction"];
    p.fidelity.stiffness_reduction_source = "spec";
  } else {
    p.fidelity.stiffness_reduction = knobs.stiffness_reduction;  // nominal; resolve_preset_reduction guards it
    p.fidelity.stiffness_reduction_source = "preset";
  }
  // The reduction's w λ^(2/5) keeps JKR's sticking (docs/physics.md (7)), not DMT's (2.11); the guards only raise λ.
  if (p.roles.adhesion && p.roles.normal == contact::roles::Dmt::kName && p.fidelity.stiffness_reduction != 1.0) {
    const bool by_hand = p.fidelity.stiffness_reduction_source == "spec";
    throw api::SpecError(by_hand ? "/fidelity/stiffness_reduction" : "/fidelity/preset",
                         std::string(by_hand ? "stiffness_reduction " : "the preset \"" + p.fidelity.preset + "\" reduces the stiffness ") +
                             "and model.normal \"dmt\" do not go together: the reduction keeps JKR's sticking, not DMT's; "
                             "use stiffness_reduction 1 (the standard or reference preset)");
  }
  return p;
}

namespace {

// Hertz overlap of a head-on impact at U: δ = (15 m* U² / (16 E √R))^(2/5).
double hertz_impact_overlap(const contact::PairGeometry& g, double impact_speed_m_s) {
  return std::pow(15.0 * g.mass_kg * impact_speed_m_s * impact_speed_m_s / (16.0 * g.modulus_Pa * std::sqrt(g.radius_m)), 0.4);
}

}  // namespace

ContactScale contact_scale(const contact::ContactModel& m, double impact_speed_m_s) {
  ContactScale c;
  for (const contact::PairCoefficients* pc : {&m.sphere, &m.floor}) {
    const double R = pc->geometry.radius_m;
    if (m.flags.adhesion) c.a0_over_R = std::max(c.a0_over_R, pc->adhesive.zero_load_radius_m / R);
    if (impact_speed_m_s > 0.0) c.impact_overlap_over_R = std::max(c.impact_overlap_over_R, hertz_impact_overlap(pc->geometry, impact_speed_m_s) / R);
  }
  return c;
}

double speed_reduction(const SceneParams& p, double impact_speed_m_s, double rung_over_reference) {
  SceneParams ref = p;  // the `reference` preset's step of this spec: full stiffness, its fixed rule
  const PresetKnobs reference = preset_knobs("reference");
  ref.fidelity.stiffness_reduction = 1.0;
  ref.fidelity.time_step_factor = reference.time_step_factor;
  ref.fidelity.adaptive_time_step = false;
  const double wanted_s = rung_over_reference * choose_time_step(ref, compose_model(ref), impact_speed_m_s).dt_s;
  const auto rung_s = [&](double lambda) {
    SceneParams q = p;
    q.fidelity.stiffness_reduction = lambda;
    q.fidelity.adaptive_time_step = true;
    return choose_time_step(q, compose_model(q), impact_speed_m_s).adaptive_max_s;
  };
  const double floor = p.fidelity.stiffness_reduction;
  if (rung_s(1.0) >= wanted_s) return 1.0;
  if (rung_s(floor) <= wanted_s) return floor;
  double enough = floor, too_stiff = 1.0;  // the rung coarsens as λ falls
  for (int k = 0; k < 30; ++k) {  // log λ to 4.6 / 2^30 of its range
    const double mid = std::sqrt(enough * too_stiff);
    (rung_s(mid) >= wanted_s ? enough : too_stiff) = mid;
  }
  return enough;
}

void resolve_preset_reduction(SceneParams& p, double impact_speed_m_s) {
  if (p.fidelity.stiffness_reduction_source != "preset") return;
  const contact::ContactModel full = contact::compose(p.material, p.roles, p.radius_m);
  const double rung_over_reference = preset_knobs(p.fidelity.preset).rung_over_reference;
  // The rule is the preset's own, tuned to its step and factor: with a knob set by hand the nominal λ applies.
  if (rung_over_reference > 0.0 && p.scene == "deposition" && p.fidelity.knobs_from_preset) {
    const double by_speed = speed_reduction(p, impact_speed_m_s, rung_over_reference);
    if (by_speed > p.fidelity.stiffness_reduction) p.fidelity.stiffness_reduction_source = "speed rule";
    p.fidelity.stiffness_reduction = by_speed;
  }
  const double nominal = p.fidelity.stiffness_reduction;
  p.fidelity.stiffness_reduction = guarded_reduction(nominal, contact_scale(full, impact_speed_m_s));
  if (p.fidelity.stiffness_reduction > nominal) p.fidelity.stiffness_reduction_source = "validity guard";
}

contact::ContactModel compose_model(const SceneParams& p) {
  return contact::compose(p.material, p.roles, p.radius_m, {p.fidelity.stiffness_reduction});
}

namespace {
// m_t / η of the dashpot that damps fastest, over the sphere pair and the floor contact
// (docs/physics.md (3.4)). The tangential dashpot (η_T = η_N) acts on the slip of the contact
// point, whose effective mass with the spheres' rotation is m_t = (2/7) m* (I = 2/5 m r²); without
// sliding the normal one, on m*. Its contact radius is the resting contact's a0 (an adhesive
// contact), or the Hertz impact's at U0 without adhesion.
double dashpot_time(const contact::ContactModel& m, double impact_speed_m_s) {
  double shortest = std::numeric_limits<double>::infinity();
  if (!m.flags.damping) return shortest;
  const double slip_mass_fraction = m.flags.sliding ? 2.0 / 7.0 : 1.0;
  for (const contact::PairCoefficients* c : {&m.sphere, &m.floor}) {
    const auto& g = c->geometry;
    const double a = m.flags.adhesion ? c->adhesive.zero_load_radius_m
                     : impact_speed_m_s > 0.0 ? std::sqrt(g.radius_m * hertz_impact_overlap(g, impact_speed_m_s))
                                              : 0.0;
    const double eta = c->damping.coefficient_from_sqrt_radius(std::sqrt(a));
    if (eta > 0.0) shortest = std::min(shortest, slip_mass_fraction * g.mass_kg / eta);
  }
  return shortest;
}
// The stiffness of a contact at rest over E a0: JKR's neck 1.2, docs/physics.md (3.1); DMT's Hertz
// contact at its rest overlap δ0 = a0²/R, dF/dδ = (3/2)(4/3) E √R √δ0 = 2 E a0, (2.11).
double rest_stiffness_per_Ea(const contact::ContactModel& m) {
  return m.flags.normal == contact::roles::Dmt::kName ? 2.0 : 1.2;
}

// The length an impact must be resolved on: JKR's neck stretch δ_C, or DMT's rest overlap δ0 (no neck).
double resolved_length_m(const contact::PairCoefficients& c) {
  return c.adhesive.neck_stretch_m > 0.0 ? c.adhesive.neck_stretch_m : c.adhesive.rest_overlap_m;
}
}  // namespace

TimeStep choose_time_step(const SceneParams& p, const contact::ContactModel& m, double impact_speed) {
  TimeStep t;
  const double nu = p.material.poisson_ratio;
  const double shear = m.sphere.geometry.shear_modulus_Pa * 2.0 * (2.0 - nu);  // G_p (reduced)
  t.rayleigh_s = kPi * p.radius_m * std::sqrt(p.material.density_kg_m3 / shear) / (0.1631 * nu + 0.8766);
  t.hertz_s = std::numeric_limits<double>::infinity();
  t.neck_period_s = std::numeric_limits<double>::infinity();
  t.resolution_cap_s = std::numeric_limits<double>::infinity();
  t.dashpot_time_s = dashpot_time(m, impact_speed);
  for (const contact::PairCoefficients* c : {&m.sphere, &m.floor}) {
    const auto& g = c->geometry;
    if (impact_speed > 0.0) {
      t.hertz_s = std::min(t.hertz_s, 2.87 * std::pow(g.mass_kg * g.mass_kg / (g.radius_m * g.modulus_Pa * g.modulus_Pa * impact_speed), 0.2));
    }
    if (m.flags.adhesion) {
      t.neck_period_s = std::min(t.neck_period_s, 2.0 * kPi * std::sqrt(g.mass_kg / (rest_stiffness_per_Ea(m) * g.modulus_Pa *
                                                                                    c->adhesive.zero_load_radius_m)));
      if (impact_speed > 0.0) t.resolution_cap_s = std::min(t.resolution_cap_s, resolved_length_m(*c) / (5.0 * impact_speed));
    }
  }
  // The factor s scales the rule of docs/physics.md (3); below 1 it refines the neck resolution too, above 1
  // it never loosens that below δ_C / (U0 Δt) = 5 [project].
  const double s = p.fidelity.time_step_factor;
  struct Candidate { double dt; const char* name; };
  const Candidate candidates[] = {{s * 0.2 * t.rayleigh_s, "rayleigh"},
                                  {s * t.hertz_s / 20.0, "hertz"},
                                  {s * t.neck_period_s / 20.0, "neck"},
                                  {std::min(s, 1.0) * kDashpotStepFraction * t.dashpot_time_s, "dashpot"},
                                  {std::min(s, 1.0) * t.resolution_cap_s, "neck resolution"}};
  const Candidate* best = &candidates[0];
  for (const Candidate& c : candidates) best = c.dt < best->dt ? &c : best;
  t.dt_s = best->dt;
  t.limited_by = best->name;
  const double default_crossing = p.fidelity.adaptive_time_step ? kAdaptiveCrossingFraction : 0.2;
  t.resolution_fraction = p.fidelity.adaptive_crossing_fraction > 0.0 ? p.fidelity.adaptive_crossing_fraction
                                                                     : default_crossing * std::min(s, 1.0);
  if (p.fidelity.adaptive_time_step) {
    t.adaptive_max_s = std::min({candidates[0].dt, candidates[1].dt, candidates[2].dt, candidates[3].dt});
  }
  // Velocity Verlet on a contact oscillator of period T is stable for Δt < T / π (ω Δt < 2); the
  // Hertz impact is half a period, the neck oscillates with T_eq.
  // The explicit dashpot: at Δt = m_t / η_T one step would take the whole slip velocity away.
  t.stability_bound_s = std::min(std::min(2.0 * t.hertz_s, t.neck_period_s) / kPi, t.dashpot_time_s);
  if (p.fidelity.time_step_override_s > 0.0) {
    t.dt_s = p.fidelity.time_step_override_s;
    t.limited_by = "explicit";
  }
  return t;
}

std::string three_digits(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

void check_time_step(const TimeStep& t) {
  if (t.limited_by != "explicit") return;  // the rule meets both bounds by construction
  const auto fmt = three_digits;
  if (std::isfinite(t.stability_bound_s) && t.dt_s > t.stability_bound_s) {
    throw api::SpecError("/fidelity/time_step_s",
                         "time_step_s = " + fmt(t.dt_s) + " s is above the stability bound " + fmt(t.stability_bound_s) +
                             " s of the contact oscillation and its dashpot; lower fidelity.time_step_s or use fidelity.time_step_factor");
  }
  // resolution_cap_s = min over pair and floor of δ_C / (5 U0): above it δ_C / (U0 Δt) < 5.
  if (std::isfinite(t.resolution_cap_s) && t.dt_s > t.resolution_cap_s) {
    throw api::SpecError("/fidelity/time_step_s",
                         "delta_C / (U0 dt) = " + fmt(5.0 * t.resolution_cap_s / t.dt_s) +
                             " < 5 (delta_C: the JKR neck's stretch, or DMT's rest overlap): the contact is under-resolved "
                             "at this impact speed; lower fidelity.time_step_s to at most " +
                             fmt(t.resolution_cap_s) + " s");
  }
}

Validity check_validity(const contact::ContactModel& m, const SceneParams& p, double impact_speed_m_s) {
  Validity v;
  v.a0_over_R = m.flags.adhesion ? m.sphere.adhesive.zero_load_radius_m / m.sphere.geometry.radius_m : 0.0;
  const std::string law = m.flags.normal == contact::roles::Dmt::kName ? "DMT" : "JKR";
  const bool reduced = p.fidelity.stiffness_reduction < 1.0;
  const char* knob = reduced ? "/fidelity/stiffness_reduction" : "/material/youngs_modulus_Pa";
  const std::string raise = reduced ? "raise fidelity.stiffness_reduction" : "raise material.youngs_modulus_Pa";
  if (v.a0_over_R > 0.3) {
    throw api::SpecError(knob, "a0/R = " + std::to_string(v.a0_over_R) + " > 0.3: " + law + " is invalid this soft; " + raise);
  }
  if (v.a0_over_R > kPresetMaxA0OverR * (1.0 + 1e-9)) {  // a preset's guard lands on 0.1 itself
    v.warnings.push_back("a0/R = " + std::to_string(v.a0_over_R) + " > 0.1: " + law + "'s small-contact assumption is stretched");
  }
  // The engine fails a run whose overlap passes max_overlap_ratio r_p; one that must get there is refused.
  double worst_m = 0;
  if (impact_speed_m_s > 0.0)
    for (const contact::PairCoefficients* pc : {&m.sphere, &m.floor}) worst_m = std::max(worst_m, hertz_impact_overlap(pc->geometry, impact_speed_m_s));
  if (worst_m > kMaxImpactOverlapOverRadius * p.radius_m) {
    throw api::SpecError(knob, "the impact at " + std::to_string(impact_speed_m_s) + " m/s would overlap " +
                                   std::to_string(worst_m / p.radius_m) + " r_p (Hertz estimate), more than the engine's limit " +
                                   std::to_string(kMaxImpactOverlapOverRadius) + " r_p; " + raise + " or lower the impact speed");
  }
  return v;
}

json time_step_json(const TimeStep& t) {
  auto finite_or_null = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  return {{"time_step_s", t.dt_s},
          {"rayleigh_time_s", t.rayleigh_s},
          {"hertz_time_s", finite_or_null(t.hertz_s)},
          {"neck_period_s", finite_or_null(t.neck_period_s)},
          {"neck_resolution_cap_s", finite_or_null(t.resolution_cap_s)},
          {"stability_bound_s", finite_or_null(t.stability_bound_s)},
          {"dashpot_time_s", finite_or_null(t.dashpot_time_s)},
          {"limited_by", t.limited_by},
          {"adaptive", t.adaptive_max_s > 0.0},
          {"adaptive_max_time_step_s", t.adaptive_max_s > 0.0 ? json(t.adaptive_max_s) : json(nullptr)}};
}

json model_json(const contact::ContactModel& m, const SceneParams& p) {
  const auto& s = m.sphere;
  return {{"roles",
           {{"adhesion", m.flags.adhesion},
            {"normal", m.flags.normal},
            {"damping", m.flags.damping},
            {"sliding", m.flags.sliding},
            {"twisting", m.flags.twisting},
            {"rolling", m.flags.rolling},
            {"gravity", p.gravity}}},
          {"notes", m.notes},
          {"pull_off_force_N", s.limit_pull_off_N},
          {"contact_pull_off_force_N", s.adhesive.pull_off_force_N},
          {"zero_load_radius_m", s.adhesive.zero_load_radius_m},
          {"critical_overlap_m", s.adhesive.neck_stretch_m},
          {"damping_alpha", m.flags.damping ? s.damping.alpha : 0.0},
          {"damping_form", p.material.damping_form == contact::DampingForm::marshall ? "marshall" : "calibrated"},
          {"fidelity",
           {{"preset", p.fidelity.preset},
            {"stiffness_reduction", p.fidelity.stiffness_reduction},
            {"stiffness_reduction_source", p.fidelity.stiffness_reduction_source},
            {"time_step_factor", p.fidelity.time_step_factor},
            {"rest_energy_fraction", p.fidelity.rest_energy_fraction},
            {"coast_flights", p.fidelity.coast_flights}}}};
}

}  // namespace adh::scene
