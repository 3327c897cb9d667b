// The two-sphere validation scenes of the engine issue: head-on collision (or sphere onto the
// floor) and quasi-static pull-off. They run the full engine, contact lifecycle included.
#include <algorithm>
#include <cmath>
#include <utility>

#include "scene/scenes.hpp"
#include "scene/simulation.hpp"

namespace adh::scene {

using nlohmann::json;

namespace {

SimulationSetup base_setup(const Preflight& pre, bool floor) {
  SimulationSetup s;
  s.model = pre.model;
  s.time_step_s = pre.time_step.dt_s;
  s.max_time_step_s = pre.time_step.adaptive_max_s;
  s.resolution_fraction = pre.time_step.resolution_fraction;
  s.gravity_m_s2 = pre.params.gravity ? Vec3(0, 0, -kGravity_m_s2) : Vec3::Zero();
  s.floor = floor;
  return s;
}

double normal_elastic_force(const contact::PairCoefficients& c, const contact::ModelFlags& f, double overlap_m) {
  if (!f.adhesion) return c.hertz.evaluate(overlap_m).force_N;
  return f.normal == contact::roles::Dmt::kName ? c.dmt.evaluate(overlap_m).force_N : c.jkr.evaluate(overlap_m).force_N;
}

bool in_contact(const Simulation& sim, bool floor) {
  return floor ? sim.bonded_floor_contacts() > 0 : !sim.bonded_pairs().empty();
}

}  // namespace

RunOutcome run_collision(const json& spec, const Preflight& pre, const RunControl& control) {
  const bool floor = spec["collision"].value("target", "sphere") == "floor";
  const double v = spec["collision"]["velocity_m_s"];
  const double r = pre.params.radius_m;
  const double dt = pre.time_step.dt_s;
  const double gap = 10.0 * v * dt;  // ten steps of free approach
  Particles p;
  if (floor) {
    p.add(Vec3(0, 0, r + gap), Vec3(0, 0, -v), r, pre.params.material.density_kg_m3);
  } else {
    p.add(Vec3(-r - 0.5 * gap, 0, 10 * r), Vec3(0.5 * v, 0, 0), r, pre.params.material.density_kg_m3);
    p.add(Vec3(r + 0.5 * gap, 0, 10 * r), Vec3(-0.5 * v, 0, 0), r, pre.params.material.density_kg_m3);
  }
  Simulation sim(base_setup(pre, floor), std::move(p));
  const auto& coeff = floor ? pre.model.floor : pre.model.sphere;
  const contact::ModelFlags& flags = pre.model.flags;

  // A contact that outlives many collision times is stuck (without damping it rings forever).
  const double t_contact_scale = std::max(pre.time_step.hertz_s, std::isfinite(pre.time_step.neck_period_s) ? pre.time_step.neck_period_s : 0.0);
  const double cap_s = 20.0 * gap / v + 200.0 * t_contact_scale;
  const double e0 = sim.kinetic_energy_J();

  Heartbeat heartbeat(control);
  double contact_start = -1, contact_end = -1, max_overlap = 0, max_tension = 0;
  auto overlap_now = [&] {
    const auto& x = sim.particles().position_m;
    return floor ? r - x[0].z() : 2 * r - (x[0] - x[1]).norm();
  };
  // Contact times are interpolated to the threshold crossings (δ = 0 to make, δ = -δ_C or 0 to
  // break): at the ~20 steps per collision of the default rule, whole steps would be 5 % coarse.
  const double make_at = 0.0, break_at = flags.adhesion ? -coeff.adhesive.neck_stretch_m : 0.0;
  double taken = dt;  // the last step's Δt (an adaptive step moves it)
  auto crossing = [&](double previous, double now, double threshold) {
    return sim.time_s() - taken + taken * (threshold - previous) / (now - previous);
  };
  double previous_overlap = overlap_now();
  while (sim.ok() && sim.time_s() < cap_s) {
    taken = sim.time_step_s();
    sim.step();
    const bool touching = in_contact(sim, floor);
    const double overlap = overlap_now();
    const double last_overlap = std::exchange(previous_overlap, overlap);
    if (touching) {
      if (contact_start < 0) contact_start = crossing(last_overlap, overlap, make_at);
      max_overlap = std::max(max_overlap, overlap);
      max_tension = std::max(max_tension, -normal_elastic_force(coeff, flags, overlap));
    } else if (contact_start >= 0) {
      contact_end = crossing(last_overlap, overlap, break_at);
      break;
    }
    if (!heartbeat.beat(sim.steps(), sim.time_s(), std::min(1.0, sim.time_s() / cap_s), sim.kinetic_energy_J())) {
      return {RunStatus::cancelled, json::object(), "cancelled"};
    }
  }
  RunOutcome out;
  json& res = out.result;
  res["steps"] = sim.steps();
  res["sim_time_s"] = sim.time_s();
  if (!sim.ok()) {
    out.status = RunStatus::failed;
    out.error = sim.failure();
    return out;
  }
  if (contact_start < 0) {
    out.status = RunStatus::failed;
    out.error = "the spheres never touched within the simulated-time cap";
    return out;
  }
  const bool stuck = contact_end < 0;
  const auto& vel = sim.particles().velocity_m_s;
  const double rebound = floor ? vel[0].z() : vel[1].x() - vel[0].x();  // separation speed, > 0 when apart
  res["stuck"] = stuck;
  res["restitution"] = stuck ? 0.0 : std::max(rebound, 0.0) / v;
  res["contact_time_s"] = stuck ? json(nullptr) : json(contact_end - contact_start);
  res["max_overlap_m"] = max_overlap;
  res["max_tensile_force_N"] = max_tension;
  res["kinetic_energy_ratio"] = sim.kinetic_energy_J() / e0;
  res["impact_velocity_m_s"] = v;
  res["target"] = floor ? "floor" : "sphere";
  if (stuck) res["note"] = "contact still bonded after the cap of " + std::to_string(cap_s) + " s: the sphere stuck";
  out.status = RunStatus::succeeded;
  return out;
}

RunOutcome run_pull_off(const json& spec, const Preflight& pre, const RunControl& control) {
  const double r = pre.params.radius_m;
  const contact::AdhesiveScales& law = pre.model.sphere.adhesive;
  const double dt = pre.time_step.dt_s;
  const double zero_load_overlap = law.rest_overlap_m;  // JKR: A = 1, docs/physics.md (2.2); DMT: a0²/R (2.11)
  const auto pull_steps = spec["pull_off"]["pull_steps"].get<std::uint64_t>();
  // Displacement control: the break comes at -δ_C, where JKR's stable branch ends (2.3), or at 0 for DMT.
  const double pull_speed = (zero_load_overlap + law.neck_stretch_m) / (static_cast<double>(pull_steps) * dt);
  Particles p;
  p.add(Vec3(0, 0, 10 * r), Vec3::Zero(), r, pre.params.material.density_kg_m3);
  p.add(Vec3(2 * r - zero_load_overlap, 0, 10 * r), Vec3(pull_speed, 0, 0), r, pre.params.material.density_kg_m3);
  p.driven[0] = p.driven[1] = 1;
  Simulation sim(base_setup(pre, false), std::move(p));

  Heartbeat heartbeat(control);
  double max_tension = 0, break_overlap = 0;
  bool broke = false;
  const std::uint64_t max_steps = 2 * pull_steps;
  while (sim.ok() && sim.steps() < max_steps) {
    sim.step();
    const auto& x = sim.particles().position_m;
    const double overlap = 2 * r - (x[1] - x[0]).norm();
    if (sim.bonded_pairs().empty()) {
      broke = true;
      break_overlap = overlap;
      break;
    }
    max_tension = std::max(max_tension, -sim.particles().force_N[1].x());
    if (!heartbeat.beat(sim.steps(), sim.time_s(), double(sim.steps()) / max_steps, 0.0)) {
      return {RunStatus::cancelled, json::object(), "cancelled"};
    }
  }
  RunOutcome out;
  out.result = {{"steps", sim.steps()}, {"sim_time_s", sim.time_s()}, {"pull_speed_m_s", pull_speed}};
  if (!sim.ok() || !broke) {
    out.status = RunStatus::failed;
    out.error = sim.ok() ? "the contact did not break within twice the planned pull" : sim.failure();
    return out;
  }
  out.result["pull_off_force_N"] = max_tension;
  out.result["separation_overlap_m"] = break_overlap;
  out.result["critical_overlap_m"] = law.neck_stretch_m;
  out.result["theory_pull_off_force_N"] = law.pull_off_force_N;
  out.status = RunStatus::succeeded;
  return out;
}

}  // namespace adh::scene
